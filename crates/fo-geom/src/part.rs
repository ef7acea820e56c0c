//! The part model: a validated outline, its convex hull, centre of mass, mass and friction,
//! loaded from a part file (TOML, or JSON by extension) as DESIGN.md "Part files" defines.

use std::path::Path;

use nalgebra::Point2;
use serde::Deserialize;

use crate::error::{PartError, PartErrorKind};
use crate::{hull, number, polygon, push, sweep};

/// Largest coordinate magnitude accepted (m): a conveyor part is smaller than 10 m.
pub const MAX_COORDINATE_M: f64 = 10.0;
/// Smallest part size accepted (m): 0.1 mm across.
pub const MIN_EXTENT_M: f64 = 1e-4;
/// Lightest part accepted (kg): 1 mg.
pub const MIN_MASS_KG: f64 = 1e-6;
/// Heaviest part accepted (kg): 10 t.
pub const MAX_MASS_KG: f64 = 1e4;
/// The centre of mass must lie inside the hull by at least this fraction of the part's extent:
/// closer to an edge the part balances on that edge and the support pressure collapses onto it.
pub const MIN_COM_MARGIN: f64 = 1e-3;
/// Most stable states a part may have: state sets are `u64` bitsets.
pub const MAX_STABLE_STATES: usize = 64;
/// Smallest part–belt friction coefficient accepted: 0.01, below PTFE on polished steel
/// (about 0.04); less would make every force of the model vanish.
pub const MIN_FRICTION: f64 = 0.01;
/// Largest part–belt friction coefficient accepted: 2, above rubber on rubber.
pub const MAX_FRICTION: f64 = 2.0;
/// Longest part name accepted (characters): names head tables and plans.
pub const MAX_NAME_CHARS: usize = 200;
/// Largest part file read (bytes): 8 MiB, room for an outline of about 200 000 vertices.
pub const MAX_PART_FILE_BYTES: u64 = 8 << 20;

/// Everything needed to build a [`Part`] in code, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PartSpec {
    /// Part name, non-empty.
    pub name: String,
    /// Outline vertices (m), clockwise or counter-clockwise, first vertex not repeated.
    pub outline_m: Vec<Point2<f64>>,
    /// Centre of mass (m); `None` means the area centroid of the outline.
    pub center_of_mass_m: Option<Point2<f64>>,
    /// Mass (kg), positive.
    pub mass_kg: f64,
    /// Part–belt Coulomb friction coefficient, in [[`MIN_FRICTION`], [`MAX_FRICTION`]].
    pub friction: f64,
}

/// A validated planar part. Contact uses the convex hull; area and mass use the outline.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    name: String,
    outline: Vec<Point2<f64>>,
    hull: Vec<Point2<f64>>,
    center_of_mass: Point2<f64>,
    centroid: Point2<f64>,
    area_m2: f64,
    extent_m: f64,
    mass_kg: f64,
    friction: f64,
}

/// The part file as written on disk (DESIGN.md "Part files").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartFile {
    name: String,
    #[serde(default)]
    units: Option<String>,
    mass_kg: f64,
    friction: f64,
    outline: Vec<Vec<f64>>,
    #[serde(default)]
    center_of_mass: Option<Vec<f64>>,
}

impl Part {
    /// Validates `spec` and builds the part. Errors name the part and the offending field.
    ///
    /// The scalar fields are checked first, then the vertices one by one, then the outline as
    /// a whole: every check costs O(n log n) at most in the number of vertices n.
    pub fn new(spec: PartSpec) -> Result<Self, PartError> {
        let origin = format!("part \"{}\"", spec.name.escape_debug());
        let err = |field: &str, kind| PartError::new(origin.clone(), Some(field), kind);
        check_name(&spec.name).map_err(|kind| err("name", kind))?;
        if !(spec.mass_kg.is_finite() && spec.mass_kg > 0.0) {
            return Err(err("mass_kg", PartErrorKind::NonPositiveMass(spec.mass_kg)));
        }
        if !(MIN_MASS_KG..=MAX_MASS_KG).contains(&spec.mass_kg) {
            return Err(err(
                "mass_kg",
                PartErrorKind::Absurd(format!(
                    "{} kg is outside what a conveyor carries ({MIN_MASS_KG} to {MAX_MASS_KG} kg)",
                    number::short(spec.mass_kg)
                )),
            ));
        }
        if !(spec.friction.is_finite() && (MIN_FRICTION..=MAX_FRICTION).contains(&spec.friction)) {
            return Err(err(
                "friction",
                PartErrorKind::FrictionOutOfRange(spec.friction),
            ));
        }
        let mut outline = spec.outline_m;
        let extent = validate_vertices(&outline).map_err(|(field, kind)| err(&field, kind))?;
        let area = polygon::signed_area(&outline);
        let flat = area.abs() <= 1e-9 * extent * extent;
        if let Some((a, b)) = sweep::self_intersection(&outline) {
            // A collinear outline folds onto itself; "zero area" says more than "intersects".
            let kind = if flat && all_collinear(&outline) {
                PartErrorKind::ZeroArea
            } else {
                PartErrorKind::SelfIntersecting { a, b }
            };
            return Err(err("outline", kind));
        }
        if flat {
            return Err(err("outline", PartErrorKind::ZeroArea));
        }
        if area < 0.0 {
            outline.reverse();
        }
        let hull = hull::convex_hull(&outline);
        let (_, width) = hull::diameter_and_width(&hull);
        if width < MIN_EXTENT_M {
            return Err(err(
                "outline",
                PartErrorKind::Absurd(format!(
                    "the part is {} mm thin at its narrowest; at least {} mm is needed",
                    number::short(width * 1e3),
                    MIN_EXTENT_M * 1e3
                )),
            ));
        }
        let centroid = polygon::centroid(&outline);
        let center_of_mass = match spec.center_of_mass_m {
            Some(c) if !(c.x.is_finite() && c.y.is_finite()) => {
                return Err(err("center_of_mass", PartErrorKind::NonFinite));
            }
            Some(c) => c,
            None => centroid,
        };
        // Where the centre of mass is the outline's own centroid, an outline so thin that it
        // is not inside by the margin is the outline's fault.
        let com_field = if spec.center_of_mass_m.is_some() {
            "center_of_mass"
        } else {
            "outline"
        };
        if !strictly_inside_convex(&hull, center_of_mass, MIN_COM_MARGIN * extent) {
            return Err(err(com_field, PartErrorKind::CenterOfMassOutsideHull));
        }
        let n = push::stable_edges(&hull, center_of_mass).len();
        if n > MAX_STABLE_STATES {
            return Err(err("outline", PartErrorKind::TooManyStableStates(n)));
        }
        if n == 0 {
            return Err(err(com_field, PartErrorKind::NoStableState));
        }
        Ok(Self {
            name: spec.name,
            area_m2: area.abs(),
            extent_m: extent,
            outline,
            hull,
            center_of_mass,
            centroid,
            mass_kg: spec.mass_kg,
            friction: spec.friction,
        })
    }

    /// Loads a part file: TOML, or JSON when the extension is `.json`.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, PartError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = read_capped(path, MAX_PART_FILE_BYTES)
            .map_err(|kind| PartError::new(origin.clone(), None, kind))?;
        let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match extension.to_ascii_lowercase().as_str() {
            "json" => Self::from_json_str(&text, &origin),
            "toml" => Self::from_toml_str(&text, &origin),
            _ => Err(PartError::new(
                origin,
                None,
                PartErrorKind::UnknownFormat(extension.to_owned()),
            )),
        }
    }

    /// Parses a TOML part file; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, PartError> {
        let file: PartFile = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count());
            let message = e.message().trim().replace('\n', " ");
            PartError::new(origin, None, PartErrorKind::Parse { line, message })
        })?;
        Self::from_file(file, origin)
    }

    /// Parses a JSON part file; `origin` names it in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, PartError> {
        let file: PartFile = serde_json::from_str(text).map_err(|e| {
            let line = (e.line() > 0).then_some(e.line());
            let mut message = e.to_string();
            if let Some(at) = message.find(" at line ") {
                message.truncate(at);
            }
            PartError::new(origin, None, PartErrorKind::Parse { line, message })
        })?;
        Self::from_file(file, origin)
    }

    fn from_file(file: PartFile, origin: &str) -> Result<Self, PartError> {
        let scale = match file.units.as_deref() {
            None | Some("mm") => 1e-3,
            Some("m") => 1.0,
            Some(other) => {
                return Err(PartError::new(
                    origin,
                    Some("units"),
                    PartErrorKind::UnknownUnits(other.to_owned()),
                ));
            }
        };
        let point = |p: &[f64], field: String| match p {
            [x, y] => Ok(Point2::new(x * scale, y * scale)),
            _ => Err(PartError::new(
                origin,
                Some(&field),
                PartErrorKind::NotAPoint(p.len()),
            )),
        };
        let outline_m = file
            .outline
            .iter()
            .enumerate()
            .map(|(i, p)| point(p, format!("outline[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let center_of_mass_m = file
            .center_of_mass
            .as_deref()
            .map(|c| point(c, "center_of_mass".into()))
            .transpose()?;
        let spec = PartSpec {
            name: file.name,
            outline_m,
            center_of_mass_m,
            mass_kg: file.mass_kg,
            friction: file.friction,
        };
        Self::new(spec).map_err(|e| e.with_origin(origin))
    }

    /// Part name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Outline vertices (m), counter-clockwise.
    #[must_use]
    pub fn outline(&self) -> &[Point2<f64>] {
        &self.outline
    }

    /// Convex hull vertices (m), counter-clockwise, no collinear vertices.
    #[must_use]
    pub fn hull(&self) -> &[Point2<f64>] {
        &self.hull
    }

    /// Centre of mass (m).
    #[must_use]
    pub fn center_of_mass(&self) -> Point2<f64> {
        self.center_of_mass
    }

    /// Area centroid of the outline (m).
    #[must_use]
    pub fn centroid(&self) -> Point2<f64> {
        self.centroid
    }

    /// Area of the outline (m²).
    #[must_use]
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// Mass (kg).
    #[must_use]
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Part–belt Coulomb friction coefficient.
    #[must_use]
    pub fn friction(&self) -> f64 {
        self.friction
    }

    /// Friction force of the part sliding in pure translation, μ·m·g (N).
    #[must_use]
    pub fn sliding_friction_n(&self) -> f64 {
        self.friction * self.mass_kg * crate::GRAVITY_M_S2
    }

    /// Largest distance between two outline vertices (m).
    #[must_use]
    pub fn extent_m(&self) -> f64 {
        self.extent_m
    }

    /// A stable 64-bit FNV-1a digest of everything that defines the part (name, outline, centre
    /// of mass, mass, friction), as 16 hex digits: plans record it to refuse a changed part.
    #[must_use]
    pub fn content_hash(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |bytes: &[u8]| {
            for b in bytes {
                h ^= u64::from(*b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        feed(self.name.as_bytes());
        for p in &self.outline {
            feed(&p.x.to_le_bytes());
            feed(&p.y.to_le_bytes());
        }
        feed(&self.center_of_mass.x.to_le_bytes());
        feed(&self.center_of_mass.y.to_le_bytes());
        feed(&self.mass_kg.to_le_bytes());
        feed(&self.friction.to_le_bytes());
        format!("{h:016x}")
    }

    /// The spec this part was built from (counter-clockwise outline, explicit centre of mass).
    #[must_use]
    pub fn to_spec(&self) -> PartSpec {
        PartSpec {
            name: self.name.clone(),
            outline_m: self.outline.clone(),
            center_of_mass_m: Some(self.center_of_mass),
            mass_kg: self.mass_kg,
            friction: self.friction,
        }
    }
}

/// Vertex-level checks: count, finiteness, magnitude, size and repeated consecutive vertices;
/// the part's extent (m).
fn validate_vertices(outline: &[Point2<f64>]) -> Result<f64, (String, PartErrorKind)> {
    if outline.len() < 3 {
        return Err((
            "outline".into(),
            PartErrorKind::TooFewVertices(outline.len()),
        ));
    }
    for (i, p) in outline.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err((format!("outline[{i}]"), PartErrorKind::NonFinite));
        }
        if p.x.abs() > MAX_COORDINATE_M || p.y.abs() > MAX_COORDINATE_M {
            return Err((
                format!("outline[{i}]"),
                PartErrorKind::Absurd(format!(
                    "coordinate ({}, {}) m is more than {MAX_COORDINATE_M} m from the origin along an axis",
                    number::short(p.x),
                    number::short(p.y)
                )),
            ));
        }
    }
    let size = extent(outline);
    if size < MIN_EXTENT_M {
        return Err((
            "outline".into(),
            PartErrorKind::Absurd(format!(
                "the part is {:.3e} m across; at least {MIN_EXTENT_M} m is needed",
                size
            )),
        ));
    }
    let n = outline.len();
    for i in 0..n {
        let j = (i + 1) % n;
        if (outline[i] - outline[j]).norm() <= 1e-9 * size {
            return Err((
                format!("outline[{j}]"),
                PartErrorKind::RepeatedVertex { index: j, next: i },
            ));
        }
    }
    Ok(size)
}

/// Whether every point lies on the line through the first two (relative tolerance).
fn all_collinear(points: &[Point2<f64>]) -> bool {
    let (a, b) = (points[0], points[1]);
    let d = b - a;
    points
        .iter()
        .all(|p| d.perp(&(p - a)).abs() <= 1e-12 * d.norm_squared().max((p - a).norm_squared()))
}

/// Largest distance between two of `points` (m): the diameter of their convex hull.
fn extent(points: &[Point2<f64>]) -> f64 {
    hull::diameter_and_width(&hull::monotone_hull(points)).0
}

/// A name refused, or accepted: not blank, at most [`MAX_NAME_CHARS`] characters, no control
/// characters (a newline or a tab would break the tables, plans and graphs it heads) and no
/// bidirectional-text controls (U+202A–U+202E, U+2066–U+2069: they reorder what is printed
/// after them).
fn check_name(name: &str) -> Result<(), PartErrorKind> {
    if name.trim().is_empty() {
        return Err(PartErrorKind::EmptyName);
    }
    let chars = name.chars().count();
    if chars > MAX_NAME_CHARS {
        return Err(PartErrorKind::NameTooLong {
            chars,
            max: MAX_NAME_CHARS,
        });
    }
    let bidi = |c: char| matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}');
    if let Some((index, c)) = name
        .chars()
        .enumerate()
        .find(|&(_, c)| c.is_control() || bidi(c))
    {
        return Err(PartErrorKind::ControlCharacterInName { index, c });
    }
    Ok(())
}

/// The text of the file at `path`, refused past `limit` bytes (a link to `/dev/zero` must not
/// fill the memory) or when it is not UTF-8.
fn read_capped(path: &Path, limit: u64) -> Result<String, PartErrorKind> {
    use std::io::Read;
    let unreadable = |e: std::io::Error| PartErrorKind::Unreadable(e.to_string());
    let file = std::fs::File::open(path).map_err(unreadable)?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > limit {
        return Err(PartErrorKind::TooLarge { limit_bytes: limit });
    }
    String::from_utf8(bytes).map_err(|e| {
        PartErrorKind::Unreadable(format!(
            "not UTF-8 text (byte {} is not)",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Whether `p` is inside the counter-clockwise convex polygon `hull` by more than `margin` (m).
fn strictly_inside_convex(hull: &[Point2<f64>], p: Point2<f64>, margin: f64) -> bool {
    let n = hull.len();
    (0..n).all(|i| {
        let a = hull[i];
        let b = hull[(i + 1) % n];
        let d = b - a;
        d.perp(&(p - a)) / d.norm() > margin
    })
}
