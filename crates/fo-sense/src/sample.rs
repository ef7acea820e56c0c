//! One force/torque sample in the sensor frame.

use nalgebra::Vector3;

/// One F/T sample in the sensor frame (DESIGN.md "Sensor frame"): axes parallel to the world
/// (x downstream, y across the belt, z up), origin at the sensor. The wrench is the one the
/// part applies to the fence, so `force_n.x > 0` while the part pushes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSample {
    /// Sample time (s).
    pub t_s: f64,
    /// Force the part applies to the fence (N).
    pub force_n: Vector3<f64>,
    /// Moment of that force about the sensor origin (N·m).
    pub torque_nm: Vector3<f64>,
}

impl WrenchSample {
    /// A planar sample: force (f_x, f_y) in the fence plane and moment m_z about the sensor's z
    /// axis; the other components are zero.
    #[must_use]
    pub fn planar(t_s: f64, fx_n: f64, fy_n: f64, mz_nm: f64) -> Self {
        Self {
            t_s,
            force_n: Vector3::new(fx_n, fy_n, 0.0),
            torque_nm: Vector3::new(0.0, 0.0, mz_nm),
        }
    }

    /// Whether the time and all six wrench components are finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.t_s.is_finite()
            && self.force_n.iter().all(|v| v.is_finite())
            && self.torque_nm.iter().all(|v| v.is_finite())
    }
}
