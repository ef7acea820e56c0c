//! Contact location along the fence from a measured wrench (paper §7.1.1, eq. 5 and the
//! y = (x_f·f_y − m_z)/f_x form of §7.1.4).

use nalgebra::Vector3;

use crate::WrenchSample;

/// The applied wrench axis l(λ) = l₀ + λ·f of a measured wrench (paper eq. 5, after Bicchi,
/// Salisbury and Brock): the line along which the measured force acts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchAxis {
    /// l₀ = f × m / |f|², the point of the axis closest to the sensor origin (m).
    pub point_m: Vector3<f64>,
    /// The direction of the axis: the measured force itself (N).
    pub force_n: Vector3<f64>,
}

impl WrenchAxis {
    /// The wrench axis of a sample (eq. 5), or `None` when |f| is below `min_force_n` or the
    /// sample is not finite (a pure moment has no axis).
    #[must_use]
    pub fn of(sample: &WrenchSample, min_force_n: f64) -> Option<Self> {
        let f = sample.force_n;
        let norm2 = f.norm_squared();
        if !sample.is_finite() || norm2 == 0.0 || norm2.sqrt() < min_force_n {
            return None;
        }
        Some(Self {
            point_m: f.cross(&sample.torque_nm) / norm2,
            force_n: f,
        })
    }

    /// Where the axis meets the fence plane x = `fence_x_m` (paper §7.1.1: intersect l(λ) with
    /// the pusher): λ = (x_f − l₀ₓ)/f_x, point l₀ + λ·f (m). `None` when the axis is parallel to
    /// the fence (f_x = 0).
    #[must_use]
    pub fn fence_point_m(&self, fence_x_m: f64) -> Option<Vector3<f64>> {
        let fx = self.force_n.x;
        if fx == 0.0 || !fx.is_finite() {
            return None;
        }
        let lambda = (fence_x_m - self.point_m.x) / fx;
        Some(self.point_m + self.force_n * lambda)
    }
}

/// Contact location y along the fence (m, sensor frame), from the paper's planar form
/// y = (x_f·f_y − m_z)/f_x (§7.1.4, the wrench axis of eq. 5 intersected with the fence x = x_f).
///
/// Returns `None` (no contact) when f_x is below `min_force_n` — the part is not pressing on
/// the fence hard enough to locate a contact, and nothing is divided by it — or when the
/// sample holds a NaN or infinity.
#[must_use]
pub fn contact_location_m(sample: &WrenchSample, fence_x_m: f64, min_force_n: f64) -> Option<f64> {
    let fx = sample.force_n.x;
    // Finite first (so the comparisons are meaningful); `fx > 0` also refuses a zero
    // threshold with zero force.
    if !sample.is_finite() || !fence_x_m.is_finite() || fx < min_force_n || fx <= 0.0 {
        return None;
    }
    let y = (fence_x_m * sample.force_n.y - sample.torque_nm.z) / fx;
    y.is_finite().then_some(y)
}

/// Variance of the contact location of one sample (m²) from independent noise of standard
/// deviation `force_noise_n` on f_x and f_y and `torque_noise_nm` on m_z: the partial
/// derivatives of eq. 6, |∂y/∂f_x| = |y|/f_x, |∂y/∂f_y| = |x_f|/f_x, |∂y/∂m_z| = 1/f_x,
/// combined in quadrature (eq. 6 adds them linearly, Taylor's upper bound; for independent
/// random errors the quadrature sum is the standard deviation).
#[must_use]
pub(crate) fn location_variance_m2(
    y_m: f64,
    fx_n: f64,
    fence_x_m: f64,
    force_noise_n: f64,
    torque_noise_nm: f64,
) -> f64 {
    let inv = 1.0 / fx_n;
    let a = force_noise_n * y_m * inv;
    let b = force_noise_n * fence_x_m * inv;
    let c = torque_noise_nm * inv;
    a * a + b * b + c * c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A force (f_x, f_y) applied at the fence point (x_f, y) has moment m_z = x_f·f_y − y·f_x
    /// about the sensor origin; the location must come back.
    fn sample_at(fence_x_m: f64, y_m: f64, fx: f64, fy: f64) -> WrenchSample {
        WrenchSample::planar(0.0, fx, fy, fence_x_m * fy - y_m * fx)
    }

    #[test]
    fn recovers_the_point_of_application() {
        for &(xf, y, fx, fy) in &[
            (-0.05, 0.012, 3.0, 0.0),
            (0.08, -0.03, 7.5, 0.4),
            (-0.1, 0.0, 1.0, -0.2),
        ] {
            let s = sample_at(xf, y, fx, fy);
            let got = contact_location_m(&s, xf, 0.1).unwrap();
            assert!((got - y).abs() < 1e-12, "{got} vs {y}");
        }
    }

    #[test]
    fn equation_5_axis_meets_the_fence_at_the_same_point() {
        // A non-planar sample: m_x, m_y only move the axis in z; f_z = 0 keeps eq. 6 exact.
        let xf = -0.05;
        let mut s = sample_at(xf, 0.021, 4.0, 0.3);
        s.torque_nm.x = 0.07;
        s.torque_nm.y = -0.02;
        let axis = WrenchAxis::of(&s, 0.1).unwrap();
        let p = axis.fence_point_m(xf).unwrap();
        assert!((p.x - xf).abs() < 1e-12);
        assert!((p.y - 0.021).abs() < 1e-12);
        assert!((p.y - contact_location_m(&s, xf, 0.1).unwrap()).abs() < 1e-12);
        // The axis carries the moment: m = r × f for any point r on it.
        let m = p.cross(&s.force_n);
        assert!((m.z - s.torque_nm.z).abs() < 1e-12);
    }

    #[test]
    fn closed_form_of_l0_for_a_planar_wrench() {
        // eq. 5: l₀ = (f_y·m_z, −f_x·m_z)/(f_x² + f_y²).
        let s = WrenchSample::planar(0.0, 2.0, 1.0, 0.3);
        let l0 = WrenchAxis::of(&s, 0.0).unwrap().point_m;
        assert!((l0.x - 1.0 * 0.3 / 5.0).abs() < 1e-15);
        assert!((l0.y + 2.0 * 0.3 / 5.0).abs() < 1e-15);
        assert_eq!(l0.z, 0.0);
    }

    #[test]
    fn too_little_force_is_no_contact() {
        let s = sample_at(-0.05, 0.01, 0.05, 0.0);
        assert_eq!(contact_location_m(&s, -0.05, 0.1), None);
        assert_eq!(
            contact_location_m(&WrenchSample::planar(0.0, -3.0, 0.0, 0.0), -0.05, 0.0),
            None
        );
        assert_eq!(
            contact_location_m(&WrenchSample::planar(0.0, 0.0, 0.0, 0.0), -0.05, 0.0),
            None
        );
        assert_eq!(
            contact_location_m(&WrenchSample::planar(0.0, f64::NAN, 0.0, 0.0), -0.05, 0.1),
            None
        );
        assert_eq!(
            contact_location_m(&WrenchSample::planar(0.0, 1.0, 0.0, f64::NAN), -0.05, 0.1),
            None
        );
        assert!(WrenchAxis::of(&WrenchSample::planar(0.0, 0.0, 0.0, 1.0), 0.0).is_none());
    }

    #[test]
    fn variance_matches_the_partial_derivatives() {
        // Finite differences of y = (x f_y − m_z)/f_x against the analytic partials.
        let (xf, fx, fy, mz) = (-0.05_f64, 4.0_f64, 0.0_f64, -0.08_f64);
        let y = |fx: f64, fy: f64, mz: f64| (xf * fy - mz) / fx;
        let h = 1e-6;
        let dfx = (y(fx + h, fy, mz) - y(fx - h, fy, mz)) / (2.0 * h);
        let dfy = (y(fx, fy + h, mz) - y(fx, fy - h, mz)) / (2.0 * h);
        let dmz = (y(fx, fy, mz + h) - y(fx, fy, mz - h)) / (2.0 * h);
        let (sf, sm) = (0.03, 0.002);
        let want = (dfx * sf).powi(2) + (dfy * sf).powi(2) + (dmz * sm).powi(2);
        let got = location_variance_m2(y(fx, fy, mz), fx, xf, sf, sm);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    }
}
