//! Ideal forces (paper §7.2.1, eq. 7–8) against a dense reference: an adaptive quadrature of the
//! friction wrench over the outline's triangles, refined until it stops changing, and the
//! paper's inverse problem solved on it by Newton's method on the centre of rotation. On every
//! shipped part, the filleted parts and random convex and non-convex parts the limit surface's
//! forces agree within 1e-4 relative; they do not depend on how finely the outline is drawn,
//! and mirror images swap CW and CCW.

mod strategies;

use fo_geom::angle::unit;
use fo_geom::pressure::Pressure;
use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PartSpec, PushModel, Rotation};
use nalgebra::{Matrix2, Point2, Vector2, Vector3};
use proptest::prelude::*;

/// Every part file in `parts/`, with its file name.
fn library() -> Vec<(String, Part)> {
    fo_testkit::part_files()
        .iter()
        .map(|p| {
            let part = Part::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.display().to_string(), part)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The reference: friction integrated by an adaptive degree-5 rule on triangles.
// ---------------------------------------------------------------------------------------------

/// 5-point Gauss–Legendre rule on [0, 1]: (node, weight).
fn gauss5() -> [(f64, f64); 5] {
    let (a, b) = (
        (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0,
        (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0,
    );
    let (wa, wb) = (
        (322.0 + 13.0 * 70f64.sqrt()) / 900.0,
        (322.0 - 13.0 * 70f64.sqrt()) / 900.0,
    );
    [
        ((1.0 - b) / 2.0, wb / 2.0),
        ((1.0 - a) / 2.0, wa / 2.0),
        (0.5, 128.0 / 450.0),
        ((1.0 + a) / 2.0, wa / 2.0),
        ((1.0 + b) / 2.0, wb / 2.0),
    ]
}

/// The reference friction of one part: the paper's eq. 7 integrated numerically, with the
/// pressure of [`Pressure`] (tested on its own: weight and resultant) over its loaded region,
/// where it is linear. Adaptive on squares: a square's integral is taken over the loaded region
/// clipped to it, as the signed fan of triangles from an apex o to the piece's edges, each by a
/// 5 × 5 Gauss rule in collapsed coordinates r = o + u·((1 − v)·a + v·b); with o the centre of
/// rotation r_c when that is near, the friction's direction depends on v alone, so its kink at
/// r_c is gone. The square's integral is
/// compared with the sum over the square's four quarters, and where they differ by more than
/// the square's share of the tolerance each quarter is refined.
struct Reference {
    outline: Vec<Point2<f64>>,
    lo: Point2<f64>,
    side_m: f64,
    /// p(c) (Pa) and ∇p (Pa/m): the pressure, linear over the loaded region.
    p_c: f64,
    gradient: Vector2<f64>,
    mu: f64,
    c: Point2<f64>,
    scale_m: f64,
    mu_m_g: f64,
    area_m2: f64,
    rule: [(f64, f64); 5],
}

/// The part of `poly` on the positive side of the line n·p = offset (Sutherland–Hodgman).
fn clip(poly: &[Point2<f64>], normal: Vector2<f64>, offset: f64) -> Vec<Point2<f64>> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (vp, vq) = (
            normal.dot(&p.coords) - offset,
            normal.dot(&q.coords) - offset,
        );
        if vp >= 0.0 {
            out.push(p);
        }
        if (vp >= 0.0) != (vq >= 0.0) {
            out.push(p + (q - p) * (vp / (vp - vq)));
        }
    }
    out
}

impl Reference {
    fn new(part: &Part) -> Self {
        let pressure = Pressure::new(part).expect("pressure");
        let outline = pressure.loaded_region_m();
        let (mut lo, mut hi) = (outline[0], outline[0]);
        for p in &outline {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        Self {
            lo,
            side_m: (hi - lo).max() * (1.0 + 1e-9),
            outline,
            p_c: pressure.at_pa(part.center_of_mass()),
            gradient: pressure.gradient_pa_m(),
            mu: part.friction(),
            c: part.center_of_mass(),
            scale_m: part.extent_m(),
            mu_m_g: part.sliding_friction_n(),
            area_m2: part.area_m2(),
            rule: gauss5(),
        }
    }

    /// (f_x, f_y, m/L) of μ·p·unit(k̂ × (r − r_c))·s at one point (N per m²), s = ±1, with p
    /// the loaded region's linear pressure continued beyond it (the signed fan reaches out).
    fn integrand(&self, r: Point2<f64>, center: Point2<f64>, sense: f64) -> Vector3<f64> {
        let p = self.p_c + self.gradient.dot(&(r - self.c));
        let d = r - center;
        let len = d.norm();
        if len == 0.0 {
            return Vector3::zeros();
        }
        let dir = Vector2::new(-d.y, d.x) * (sense * self.mu * p / len);
        Vector3::new(dir.x, dir.y, (r - self.c).perp(&dir) / self.scale_m)
    }

    /// The rule over the loaded region's part in the square with lower corner `corner` and
    /// side `h`.
    fn square(&self, corner: Point2<f64>, h: f64, center: Point2<f64>, sense: f64) -> Vector3<f64> {
        let piece = clip(&self.outline, Vector2::x(), corner.x);
        let piece = clip(&piece, -Vector2::x(), -(corner.x + h));
        let piece = clip(&piece, Vector2::y(), corner.y);
        let piece = clip(&piece, -Vector2::y(), -(corner.y + h));
        // The fan's apex: r_c when it is near (its kink then lies at the apex, where the
        // collapsed rule does not see it), else the square's centre (a far r_c would make the
        // fan's triangles long and cancelling).
        let middle = corner + Vector2::new(h, h) / 2.0;
        let apex = if (center - middle).norm() < 2.0 * h {
            center
        } else {
            middle
        };
        let mut sum = Vector3::zeros();
        for i in 0..piece.len() {
            let (a, b) = (piece[i] - apex, piece[(i + 1) % piece.len()] - apex);
            if a.perp(&b) == 0.0 {
                continue;
            }
            // Sub-edges that each subtend at most 10° from the apex, so that the direction of
            // the friction varies smoothly along each.
            let angle = a.perp(&b).atan2(a.dot(&b));
            let pieces = (angle.abs() / 10f64.to_radians()).ceil().max(1.0) as usize;
            let point_at = |theta: f64| {
                // Where the ray from r_c at angle `theta` from a meets the segment ab.
                let ray = nalgebra::Rotation2::new(theta) * a;
                let t = a.perp(&ray) / (a - b).perp(&ray);
                a + (b - a) * t
            };
            let mut from = a;
            for k in 1..=pieces {
                let to = if k == pieces {
                    b
                } else {
                    point_at(angle * k as f64 / pieces as f64)
                };
                let jacobian = from.perp(&to);
                for (u, wu) in &self.rule {
                    for (v, wv) in &self.rule {
                        let r = apex + (from * (1.0 - v) + to * *v) * *u;
                        sum += self.integrand(r, center, sense) * (wu * wv * u * jacobian);
                    }
                }
                from = to;
            }
        }
        sum
    }

    fn adaptive(
        &self,
        corner: Point2<f64>,
        h: f64,
        whole: Vector3<f64>,
        (center, sense, tol): (Point2<f64>, f64, f64),
        depth: usize,
    ) -> Vector3<f64> {
        let half = h / 2.0;
        let quarters = [(0.0, 0.0), (half, 0.0), (0.0, half), (half, half)]
            .map(|(dx, dy)| corner + Vector2::new(dx, dy));
        let parts = quarters.map(|q| self.square(q, half, center, sense));
        let sum: Vector3<f64> = parts.iter().sum();
        // The square's share of the tolerance: by its area over the part's (at least a
        // square of the starting grid's size, so that empty corners do not refine forever).
        let allowed = tol * self.mu_m_g * (h * h / self.area_m2).min(1.0);
        let error = (sum - whole).norm();
        if !error.is_finite() || error < allowed || depth >= 30 {
            return sum;
        }
        quarters
            .iter()
            .zip(parts)
            .map(|(q, w)| self.adaptive(*q, half, w, (center, sense, tol), depth + 1))
            .sum()
    }

    /// Friction wrench (f_x, f_y, m/L) of a rotation about `center` (CCW when sense > 0),
    /// refined to `tol` relative to μmg, from an 8 × 8 grid over the bounding square.
    fn wrench(&self, center: Point2<f64>, sense: f64, tol: f64) -> Vector3<f64> {
        let h = self.side_m / 8.0;
        let mut total = Vector3::zeros();
        for i in 0..8 {
            for j in 0..8 {
                let corner = self.lo + Vector2::new(i as f64, j as f64) * h;
                let whole = self.square(corner, h, center, sense);
                total += self.adaptive(corner, h, whole, (center, sense, tol), 0);
            }
        }
        total
    }

    /// The paper's eq. 8: the centre of rotation whose wrench is parallel to `applied` (a unit
    /// 3-vector in (f, m/L)), by Newton's method on the two components of the wrench's
    /// direction across `applied`, with a finite-difference Jacobian, from `start`. Returns
    /// the force magnitude (N).
    fn ideal_force(&self, applied: Vector3<f64>, start: Point2<f64>, sense: f64, tol: f64) -> f64 {
        let seed = if applied.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (seed - applied * applied.dot(&seed)).normalize();
        let e2 = applied.cross(&e1);
        let across = |w: &Vector3<f64>| {
            let u = w.normalize();
            Vector2::new(e1.dot(&u), e2.dot(&u))
        };
        let mut center = start;
        let mut w = self.wrench(center, sense, tol);
        let step = 1e-4 * self.scale_m;
        // Beyond 100 extents the motion is nearly a translation: the force hardly depends on
        // where the centre of rotation is, and finite differences of it are noise. The
        // reference wrench there is only required to be parallel (asserted below).
        let newton = (start - self.c).norm() < 100.0 * self.scale_m;
        for _ in 0..if newton { 4 } else { 0 } {
            let g = across(&w);
            if g.norm() < tol {
                break;
            }
            let gx = across(&self.wrench(center + Vector2::x() * step, sense, tol));
            let gy = across(&self.wrench(center + Vector2::y() * step, sense, tol));
            let jac = Matrix2::from_columns(&[(gx - g) / step, (gy - g) / step]);
            let Some(delta) = jac.lu().solve(&(-g)) else {
                break;
            };
            center += delta;
            w = self.wrench(center, sense, tol);
            if delta.norm() < 1e-8 * self.scale_m {
                break; // converged as far as the quadrature's tolerance lets it
            }
        }
        assert!(
            w.normalize().dot(&applied) > 1.0 - 1e-10,
            "parallel: {w} vs {applied}"
        );
        Vector2::new(w.x, w.y).norm()
    }
}

/// The applied wrench of the fence at the contact before landing, as a unit (f, m/L).
fn fence_wrench(part: &Part, contact: Point2<f64>, psi_rad: f64) -> Vector3<f64> {
    let f = -unit(psi_rad);
    let m = (contact - part.center_of_mass()).perp(&f) / part.extent_m();
    Vector3::new(f.x, f.y, m).normalize()
}

/// Checks every state's CW and CCW force of `part` against the reference, refined from 1e-7
/// by tenfold steps until two refinements agree to 1e-8 of μmg. Returns the largest relative
/// difference.
fn check_against_reference(name: &str, part: &Part) -> f64 {
    let model = PushModel::new(part);
    let surface = LimitSurface::new(part, &LimitSurfaceConfig::default()).expect("surface");
    let forces = surface.ideal_forces(&model).expect("forces");
    let reference = Reference::new(part);
    let mut worst = 0.0_f64;
    for (state, f) in model.states().iter().zip(&forces) {
        for direction in [Rotation::Cw, Rotation::Ccw] {
            let contact = state.contact_vertex(direction);
            let applied = fence_wrench(part, contact, state.psi_rad);
            let motion = surface
                .motion_for_wrench(&fo_geom::Wrench {
                    force_n: -unit(state.psi_rad),
                    moment_nm: (contact - part.center_of_mass()).perp(&-unit(state.psi_rad)),
                })
                .expect("solves");
            let Some(start) = motion.twist.center_of_rotation(part.center_of_mass()) else {
                panic!("{name}: a vertex contact rotates the part");
            };
            let sense = motion.twist.angular_rad_s.signum();
            let mut tol = 1e-7;
            let mut previous = reference.ideal_force(applied, start, sense, tol);
            let converged = loop {
                tol /= 10.0;
                let next = reference.ideal_force(applied, start, sense, tol);
                let change = (next - previous).abs() / part.sliding_friction_n();
                previous = next;
                if change < 1e-8 || tol < 1e-10 {
                    break next;
                }
            };
            let got = f.for_direction(direction);
            let rel = (got - converged).abs() / converged;
            assert!(
                rel < 1e-4,
                "{name}: state {} {direction:?}: {got} N vs reference {converged} N ({rel:e})",
                state.id
            );
            worst = worst.max(rel);
        }
    }
    worst
}

#[test]
fn every_shipped_part_matches_the_reference_quadrature() {
    let parts = library();
    assert!(
        parts.iter().any(|(n, _)| n.contains("filleted")),
        "the filleted parts ship"
    );
    for (name, part) in &parts {
        let worst = check_against_reference(name, part);
        eprintln!("{name}: largest relative difference {worst:.1e}");
    }
}

proptest! {
    #![proptest_config(strategies::config(200))]

    #[test]
    fn random_parts_match_the_reference_quadrature(
        outline in strategies::outline(),
        vertex in 0usize..14,
        fraction in 0.0f64..0.7,
    ) {
        let Some(part) = strategies::part_with_offset_com(outline, vertex, fraction) else {
            return Ok(());
        };
        check_against_reference("random", &part);
    }
}

// ---------------------------------------------------------------------------------------------
// Independence from the outline's resolution, and mirror symmetry.
// ---------------------------------------------------------------------------------------------

/// A 40 × 20 mm rectangle with 5 mm fillets, `vertices` vertices on the arcs (a multiple of 4,
/// both tangent points of every fillet included), μ = 0.3 and 0.2 kg.
fn filleted_rectangle(vertices: usize) -> Part {
    Part::new(PartSpec {
        name: format!("filleted-{vertices}"),
        outline_m: fo_testkit::filleted_rectangle_outline(vertices),
        center_of_mass_m: None,
        mass_kg: 0.2,
        friction: 0.3,
    })
    .expect("a valid filleted rectangle")
}

/// The CW and CCW forces of the state lying on the side with outward normal `psi_deg`.
fn forces_on(part: &Part, psi_deg: f64) -> (f64, f64) {
    let model = PushModel::new(part);
    let forces = LimitSurface::new(part, &LimitSurfaceConfig::default())
        .and_then(|s| s.ideal_forces(&model))
        .expect("forces");
    let state = model
        .states()
        .iter()
        .find(|s| (s.psi_rad.to_degrees() - psi_deg).abs() < 1e-6)
        .unwrap_or_else(|| panic!("{}: no state at {psi_deg}°", part.name()));
    (forces[state.id].cw_n, forces[state.id].ccw_n)
}

#[test]
fn a_filleted_rectangle_converges_with_its_vertex_count_and_stays_symmetric() {
    // The chord polygon of a fillet of radius r with k sides per quarter loses area
    // ∝ r²/k² per corner: from 64 vertices on the forces agree within 1e-3 of 10 000.
    // (At 16 vertices each fillet is three 30° facets: a coarser part, 2e-3 away.)
    let fine = forces_on(&filleted_rectangle(10_000), 90.0);
    for vertices in [16, 64, 256, 1024, 4000] {
        let part = filleted_rectangle(vertices);
        for psi in [0.0, 90.0, 180.0, 270.0] {
            let (cw, ccw) = forces_on(&part, psi);
            // Mirror symmetric about both axes: CW and CCW agree, so do opposite sides.
            assert!(
                (cw - ccw).abs() < 1e-9 * cw,
                "{vertices}: ψ {psi}: {cw} vs {ccw}"
            );
        }
        let (cw, _) = forces_on(&part, 90.0);
        let allowed = if vertices == 16 { 3e-3 } else { 1e-3 };
        assert!(
            (cw / fine.0 - 1.0).abs() < allowed,
            "{vertices} vertices: {cw} vs {} at 10 000",
            fine.0
        );
    }
    assert!((fine.0 - fine.1).abs() < 1e-9 * fine.0);
}

#[test]
fn a_zigzag_outline_does_not_drift() {
    // The 40 × 20 mm rectangle whose long sides are drawn as 2·k teeth 5 µm deep (inward, so
    // the hull and the states stay the rectangle's): the area lost is 0.1 mm² of 800 whatever
    // k, and the forces stay within 1e-3 of the plain rectangle's from 10 to 2500 teeth.
    let (w, h, depth) = (0.04, 0.02, 5e-6);
    let zigzag = |k: usize| -> Part {
        let mut outline = Vec::new();
        for i in 0..2 * k {
            let x = w * i as f64 / (2 * k) as f64;
            outline.push(Point2::new(x, if i % 2 == 1 { depth } else { 0.0 }));
        }
        outline.push(Point2::new(w, 0.0));
        for i in 0..2 * k {
            let x = w - w * i as f64 / (2 * k) as f64;
            outline.push(Point2::new(x, if i % 2 == 1 { h - depth } else { h }));
        }
        outline.push(Point2::new(0.0, h));
        Part::new(PartSpec {
            name: format!("zigzag-{k}"),
            outline_m: outline,
            center_of_mass_m: None,
            mass_kg: 0.2,
            friction: 0.37,
        })
        .expect("a valid zigzag rectangle")
    };
    let plain = Part::new(PartSpec {
        name: "plain".into(),
        outline_m: vec![
            Point2::new(0.0, 0.0),
            Point2::new(w, 0.0),
            Point2::new(w, h),
            Point2::new(0.0, h),
        ],
        center_of_mass_m: None,
        mass_kg: 0.2,
        friction: 0.37,
    })
    .expect("valid");
    for psi in [0.0, 90.0] {
        let (want, _) = forces_on(&plain, psi);
        for k in [10, 100, 2500] {
            let (cw, ccw) = forces_on(&zigzag(k), psi);
            for f in [cw, ccw] {
                assert!(
                    (f / want - 1.0).abs() < 1e-3,
                    "{k} teeth, ψ {psi}: {f} vs {want}"
                );
            }
        }
    }
}

/// The part mirrored in the line x = 0 (outline reversed to stay counter-clockwise).
fn mirrored(part: &Part) -> Part {
    let spec = part.to_spec();
    let flip = |p: &Point2<f64>| Point2::new(-p.x, p.y);
    Part::new(PartSpec {
        outline_m: spec.outline_m.iter().rev().map(flip).collect(),
        center_of_mass_m: spec.center_of_mass_m.as_ref().map(flip),
        ..spec
    })
    .expect("a mirrored part is valid")
}

/// Mirroring maps a state at ψ to one at π − ψ and swaps its CW and CCW landings.
fn assert_mirror_swaps_directions(name: &str, part: &Part) {
    let image = mirrored(part);
    let (model, image_model) = (PushModel::new(part), PushModel::new(&image));
    let config = LimitSurfaceConfig::default();
    let forces = LimitSurface::new(part, &config)
        .and_then(|s| s.ideal_forces(&model))
        .expect("forces");
    let image_forces = LimitSurface::new(&image, &config)
        .and_then(|s| s.ideal_forces(&image_model))
        .expect("forces");
    assert_eq!(model.n(), image_model.n(), "{name}");
    for s in model.states() {
        let target = fo_geom::angle::wrap_2pi(std::f64::consts::PI - s.psi_rad);
        let m = image_model
            .states()
            .iter()
            .find(|t| fo_geom::angle::circular_distance(t.psi_rad, target) < 1e-9)
            .unwrap_or_else(|| panic!("{name}: no mirror of state {}", s.id));
        let (a, b) = (forces[s.id], image_forces[m.id]);
        assert!(
            (a.cw_n - b.ccw_n).abs() < 1e-9 * a.cw_n && (a.ccw_n - b.cw_n).abs() < 1e-9 * a.ccw_n,
            "{name}: state {}: {a:?} vs mirror {b:?}",
            s.id
        );
    }
}

#[test]
fn mirror_images_swap_cw_and_ccw_on_every_shipped_part() {
    for (name, part) in library() {
        assert_mirror_swaps_directions(&name, &part);
    }
}

proptest! {
    #![proptest_config(strategies::config(200))]

    #[test]
    fn mirror_images_swap_cw_and_ccw(
        outline in strategies::outline(),
        vertex in 0usize..14,
        fraction in 0.0f64..0.7,
    ) {
        if let Some(part) = strategies::part_with_offset_com(outline, vertex, fraction) {
            assert_mirror_swaps_directions("random", &part);
        }
    }
}
