//! A part's push mechanics, built once and passed around: the part, its push model and its
//! limit-surface ideal forces (paper §4.1–4.3, §7.2), so that the planner, the simulator and
//! every command read one value instead of assembling it again.

use std::sync::OnceLock;

use crate::pressure::{SupportPatch, support_patches};
use crate::{GeomError, IdealForces, LimitSurface, LimitSurfaceConfig, Part, PushModel};

/// The part, its [`PushModel`] and its ideal forces per stable state.
///
/// The push model is built at once (it is cheap); the ideal forces are computed from the
/// limit surface on first use and kept, so a direction-only planner never pays for them.
///
/// ```
/// use fo_geom::{Mechanics, Part, Rotation};
///
/// let part = Part::from_toml_str(
///     r#"
///     name = "block"
///     mass_kg = 0.2
///     friction = 0.37
///     outline = [[0, 0], [40, 0], [40, 20], [0, 20]]
///     "#,
///     "block.toml",
/// )?;
/// let mechanics = Mechanics::new(&part);
/// assert_eq!(mechanics.push_model().n(), 4);
/// let forces = mechanics.ideal_forces()?;
/// assert!(forces[0].for_direction(Rotation::Cw) < part.sliding_friction_n());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Mechanics {
    part: Part,
    model: PushModel,
    surface: LimitSurfaceConfig,
    ideal: OnceLock<Result<Vec<IdealForces>, GeomError>>,
    /// The support patches of the first count asked for, with that count.
    patches: OnceLock<(usize, Result<Vec<SupportPatch>, GeomError>)>,
}

impl Mechanics {
    /// The mechanics of `part` with the default limit-surface settings.
    #[must_use]
    pub fn new(part: &Part) -> Self {
        Self::with_limit_surface(part, &LimitSurfaceConfig::default())
    }

    /// The mechanics of `part` with these limit-surface settings.
    #[must_use]
    pub fn with_limit_surface(part: &Part, surface: &LimitSurfaceConfig) -> Self {
        Self {
            part: part.clone(),
            model: PushModel::new(part),
            surface: *surface,
            ideal: OnceLock::new(),
            patches: OnceLock::new(),
        }
    }

    /// The part.
    #[must_use]
    pub fn part(&self) -> &Part {
        &self.part
    }

    /// Its push model.
    #[must_use]
    pub fn push_model(&self) -> &PushModel {
        &self.model
    }

    /// The limit-surface settings the ideal forces are computed with.
    #[must_use]
    pub fn limit_surface_config(&self) -> &LimitSurfaceConfig {
        &self.surface
    }

    /// Ideal fence forces per stable state (N), in state order (paper §7.2): computed on the
    /// first call.
    pub fn ideal_forces(&self) -> Result<&[IdealForces], GeomError> {
        self.ideal
            .get_or_init(|| LimitSurface::new(&self.part, &self.surface)?.ideal_forces(&self.model))
            .as_deref()
            .map_err(Clone::clone)
    }

    /// The part's support patches for about `cells` cells ([`support_patches`]): kept for the
    /// first count asked for, so that a simulator making many pushes of one part clips its
    /// outline once; another count is computed afresh.
    pub fn support_patches(&self, cells: usize) -> Result<Vec<SupportPatch>, GeomError> {
        let (count, patches) = self
            .patches
            .get_or_init(|| (cells, support_patches(&self.part, cells)));
        if *count == cells {
            patches.clone()
        } else {
            support_patches(&self.part, cells)
        }
    }

    /// The smallest force the part presses on the fence with (N): the least ideal force of any
    /// state and direction, or μ·m·g if that is less.
    pub fn min_force_n(&self) -> Result<f64, GeomError> {
        Ok(self
            .ideal_forces()?
            .iter()
            .map(|f| f.cw_n.min(f.ccw_n))
            .fold(self.part.sliding_friction_n(), f64::min))
    }
}
