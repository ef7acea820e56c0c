//! Synthetic pushes from the push model of a part (fo-geom): the contact location profile of
//! the vertex slipping along the fence, the jump to the foot of the centre of mass when the
//! edge lands (and earlier jumps where the part rolls over unstable edges), fence forces from
//! the ideal-force model, then μ·m·g of pure translation; seen through a sensor model with
//! Gaussian noise, quantisation, bias, a landing spike and timing jitter.
#![allow(dead_code)] // each test file uses a different part of it

use std::f64::consts::TAU;

use fo_geom::angle::unit;
use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PushModel, Rotation};
use fo_sense::WrenchSample;
use nalgebra::{Point2, Vector2, Vector3};

/// SplitMix64 with Box–Muller normals: small, seeded, reproducible.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box–Muller).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
    }
}

/// The force/torque sensor between the true wrench and the samples.
#[derive(Debug, Clone, Copy)]
pub struct SensorModel {
    /// Gaussian noise on each force channel (N).
    pub force_noise_n: f64,
    /// Gaussian noise on each torque channel (N·m).
    pub torque_noise_nm: f64,
    /// Force per count (N); the paper's sensor: 0.04. 0 = no quantisation.
    pub force_count_n: f64,
    /// Torque per count (N·m). 0 = no quantisation.
    pub torque_count_nm: f64,
    /// Constant offsets (N, N·m).
    pub force_bias_n: Vector3<f64>,
    pub torque_bias_nm: Vector3<f64>,
    /// Sample times are i/rate plus a uniform jitter of ± this (s).
    pub time_jitter_s: f64,
}

impl SensorModel {
    pub fn ideal() -> Self {
        Self {
            force_noise_n: 0.0,
            torque_noise_nm: 0.0,
            force_count_n: 0.0,
            torque_count_nm: 0.0,
            force_bias_n: Vector3::zeros(),
            torque_bias_nm: Vector3::zeros(),
            time_jitter_s: 0.0,
        }
    }

    /// Standard deviation of a force channel, quantisation (q/√12) included (N).
    pub fn effective_force_noise_n(&self) -> f64 {
        (self.force_noise_n.powi(2) + self.force_count_n.powi(2) / 12.0).sqrt()
    }

    /// Standard deviation of a torque channel, quantisation included (N·m).
    pub fn effective_torque_noise_nm(&self) -> f64 {
        (self.torque_noise_nm.powi(2) + self.torque_count_nm.powi(2) / 12.0).sqrt()
    }

    fn quantise(v: f64, q: f64) -> f64 {
        if q > 0.0 { (v / q).round() * q } else { v }
    }

    /// What the sensor reports for a true wrench.
    pub fn measure(
        &self,
        t_s: f64,
        f: Vector3<f64>,
        m: Vector3<f64>,
        rng: &mut Rng,
    ) -> WrenchSample {
        let mut force = f + self.force_bias_n;
        let mut torque = m + self.torque_bias_nm;
        for k in 0..3 {
            force[k] = Self::quantise(
                force[k] + self.force_noise_n * rng.gaussian(),
                self.force_count_n,
            );
            torque[k] = Self::quantise(
                torque[k] + self.torque_noise_nm * rng.gaussian(),
                self.torque_count_nm,
            );
        }
        WrenchSample {
            t_s,
            force_n: force,
            torque_nm: torque,
        }
    }
}

/// The landing transient.
#[derive(Debug, Clone, Copy)]
pub struct Spike {
    /// Peak force as a multiple of the force after landing.
    pub factor: f64,
    /// Decay time constant (s); the spike lasts 4 of them.
    pub tau_s: f64,
    /// During the spike the contact overshoots the foot of the centre of mass by this fraction
    /// of the jump (the far end of the edge slapping down).
    pub overshoot: f64,
}

/// One push.
#[derive(Debug, Clone, Copy)]
pub struct Scenario {
    /// Fence face x = x_f in the sensor frame (m).
    pub fence_x_m: f64,
    pub rate_hz: f64,
    /// Facing angle when the part first touches the fence (rad).
    pub phi0_rad: f64,
    /// Rotation rate while turning (rad/s).
    pub omega_rad_s: f64,
    /// y of the centre of mass in the sensor frame (m).
    pub com_y_m: f64,
    /// Height of the contact above the sensor origin (m): gives m_y = h·f_x.
    pub contact_z_m: f64,
    /// Free approach before contact, with zero force (s).
    pub approach_s: f64,
    /// Rise of the force at first contact (s).
    pub rise_s: f64,
    /// Pushing after the landing (s).
    pub after_s: f64,
    /// Zero-force tail after the part is lifted (s).
    pub tail_s: f64,
    pub spike: Option<Spike>,
}

impl Scenario {
    pub fn new(phi0_rad: f64) -> Self {
        Self {
            fence_x_m: -0.05,
            rate_hz: 1000.0,
            phi0_rad,
            omega_rad_s: 2.0,
            com_y_m: 0.0,
            contact_z_m: 0.01,
            approach_s: 0.03,
            rise_s: 0.003,
            after_s: 0.3,
            tail_s: 0.03,
            spike: None,
        }
    }
}

/// What really happened in a synthetic push.
#[derive(Debug, Clone)]
pub struct Truth {
    pub direction: Option<Rotation>,
    pub state: usize,
    /// Every contact jump in order (m, signed): unstable edges, then the landing.
    pub jumps_m: Vec<f64>,
    /// Times of those jumps (s).
    pub jump_times_s: Vec<f64>,
    /// Ideal force just before landing (N), `None` for a flat push.
    pub force_before_n: Option<f64>,
    /// μ·m·g (N).
    pub force_after_n: f64,
    /// Contact location noise (standard deviation, m) of this push's sensor, see
    /// [`Truth::location_noise_for`].
    pub location_noise_m: f64,
    /// Contact location just before landing, sensor frame (m).
    pub noise_contact_y_m: f64,
    /// Force the noise is evaluated at: before landing, or μ·m·g for a flat push (N).
    pub noise_force_n: f64,
    pub fence_x_m: f64,
}

/// A part with its push model and limit surface, built once.
pub struct Bench {
    pub part: Part,
    pub model: PushModel,
    pub surface: LimitSurface,
}

impl Bench {
    /// The part with its mass replaced (the paper added 2 kg to its 200 g parts, §8.1).
    pub fn new(part: &Part, mass_kg: f64) -> Self {
        let mut spec = part.to_spec();
        spec.mass_kg = mass_kg;
        let part = Part::new(spec).expect("a shipped part stays valid with another mass");
        let model = PushModel::new(&part);
        let config = LimitSurfaceConfig::default();
        let surface = LimitSurface::new(&part, &config).expect("limit surface of a shipped part");
        Self {
            part,
            model,
            surface,
        }
    }

    /// Largest distance from the centre of mass to a hull vertex (m).
    pub fn max_radius_m(&self) -> f64 {
        let c = self.model.center_of_mass();
        self.model
            .hull()
            .iter()
            .map(|v| (v - c).norm())
            .fold(0.0, f64::max)
    }

    /// Supporting hull vertex at facing φ.
    fn support(&self, phi: f64) -> Point2<f64> {
        let u = unit(phi);
        let c = self.model.center_of_mass();
        *self
            .model
            .hull()
            .iter()
            .max_by(|a, b| (*a - c).dot(&u).total_cmp(&(*b - c).dot(&u)))
            .expect("hull")
    }

    /// Contact location relative to the centre of mass's y (m): the supporting vertex's offset
    /// across the fence, (v − c)·(−sin φ, cos φ) (the world y of part-frame vectors at facing φ).
    fn contact_offset(&self, phi: f64) -> f64 {
        (self.support(phi) - self.model.center_of_mass()).dot(&Vector2::new(-phi.sin(), phi.cos()))
    }

    /// Builds the samples of one push and the truth behind them.
    pub fn push(
        &self,
        sc: &Scenario,
        sensor: &SensorModel,
        rng: &mut Rng,
    ) -> (Vec<WrenchSample>, Truth) {
        let out = self
            .model
            .push(sc.phi0_rad)
            .expect("facing not on a basin boundary");
        let st = &self.model.states()[out.state];
        let psi = st.psi_rad;
        // φ0 unwrapped next to ψ.
        let phi0 = psi + fo_geom::angle::wrap_pi(sc.phi0_rad - psi);
        let mu_mg = self.part.sliding_friction_n();
        let dir = out.direction;
        let sign = match out.direction {
            Some(Rotation::Cw) => 1.0,
            Some(Rotation::Ccw) => -1.0,
            None => 0.0,
        };
        let rotate_s = (psi - phi0).abs() / sc.omega_rad_s;
        let t_contact = sc.approach_s;
        let t_land = t_contact + rotate_s;
        // Jumps: every change of supporting vertex along the way, and the landing. The
        // rotation splits into segments of one contact vertex each.
        let eps = 1e-6;
        let mut jumps = Vec::new();
        let mut jump_times = Vec::new();
        let mut bounds = vec![phi0];
        if dir.is_some() {
            let steps = 4000;
            let d = (psi - phi0) / steps as f64;
            let mut prev = self.support(phi0);
            for k in 1..=steps {
                let phi = if k == steps {
                    psi - sign * eps
                } else {
                    phi0 + d * k as f64
                };
                let v = self.support(phi);
                if (v - prev).norm() > 1e-12 {
                    jumps.push(self.contact_offset(phi) - self.contact_offset(phi - d));
                    jump_times.push(t_contact + (phi - phi0).abs() / sc.omega_rad_s);
                    bounds.push(phi - d / 2.0);
                    prev = v;
                }
            }
            jumps.push(-self.contact_offset(psi - sign * eps));
            jump_times.push(t_land);
        }
        bounds.push(psi - sign * eps);
        // Ideal force at the start, middle and end of each segment with its own vertex,
        // interpolated quadratically inside the segment.
        let segments: Vec<(f64, f64, [f64; 3])> = bounds
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let mid = 0.5 * (a + b);
                let vertex = self.support(mid);
                let f = |phi: f64| {
                    if dir.is_some() {
                        self.surface.ideal_force(vertex, phi).expect("ideal force")
                    } else {
                        mu_mg
                    }
                };
                (a, b, [f(a), f(mid), f(b)])
            })
            .collect();
        let force_at = |phi: f64| -> f64 {
            let (a, b, f) = segments
                .iter()
                .find(|(a, b, _)| (phi - a) * (phi - b) <= 0.0)
                .copied()
                .unwrap_or(*segments.last().expect("one segment"));
            let s = if b == a {
                1.0
            } else {
                ((phi - a) / (b - a)).clamp(0.0, 1.0)
            };
            // Lagrange through s = 0, 1/2, 1.
            f[0] * (2.0 * s - 1.0) * (s - 1.0)
                + f[1] * 4.0 * s * (1.0 - s)
                + f[2] * s * (2.0 * s - 1.0)
        };
        let force_before = dir.map(|_| segments.last().expect("one segment").2[2]);
        let y_before = self.contact_offset(psi - sign * eps);

        let dt = 1.0 / sc.rate_hz;
        let total = sc.approach_s + rotate_s + sc.after_s + sc.tail_s;
        let count = (total / dt).ceil() as usize;
        let t_lift = t_land + sc.after_s;
        let mut samples = Vec::with_capacity(count);
        for i in 0..count {
            let t = i as f64 * dt;
            let (fx, y_rel) = if t < t_contact || t >= t_lift {
                (0.0, 0.0)
            } else if t < t_land {
                let phi = phi0 + sign * sc.omega_rad_s * (t - t_contact);
                let rise = ((t - t_contact) / sc.rise_s).min(1.0);
                (force_at(phi) * rise, self.contact_offset(phi))
            } else {
                let rise = if dir.is_none() {
                    ((t - t_contact) / sc.rise_s).min(1.0)
                } else {
                    1.0
                };
                let mut fx = mu_mg * rise;
                let mut y = 0.0;
                if let (Some(sp), Some(_)) = (sc.spike, dir) {
                    let age = t - t_land;
                    if age < 4.0 * sp.tau_s {
                        let decay = (-age / sp.tau_s).exp();
                        fx *= 1.0 + (sp.factor - 1.0) * decay;
                        y = -y_before * sp.overshoot * decay;
                    }
                }
                (fx, y)
            };
            let y = sc.com_y_m + y_rel;
            // Wrench on the fence at (x_f, y, h): f = (f_x, 0, 0), m = r × f = (0, h·f_x, −y·f_x).
            let f = Vector3::new(fx, 0.0, 0.0);
            let m = Vector3::new(0.0, sc.contact_z_m * fx, -y * fx);
            let jitter = if sensor.time_jitter_s > 0.0 {
                rng.range(-1.0, 1.0) * sensor.time_jitter_s
            } else {
                0.0
            };
            samples.push(sensor.measure(t + jitter, f, m, rng));
        }
        let mut truth = Truth {
            direction: dir,
            state: out.state,
            jumps_m: jumps,
            jump_times_s: jump_times,
            force_before_n: force_before,
            force_after_n: mu_mg,
            location_noise_m: 0.0,
            noise_contact_y_m: sc.com_y_m + if dir.is_some() { y_before } else { 0.0 },
            noise_force_n: force_before.unwrap_or(mu_mg),
            fence_x_m: sc.fence_x_m,
        };
        truth.location_noise_m = truth.location_noise_for(sensor);
        (samples, truth)
    }
}

/// The shipped parts that load (the library grows while the tests run against it).
pub fn shipped_parts() -> Vec<Part> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../parts");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("parts/ directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        // The filleted parts roll over their corners' facets in steps of a few tenths of a
        // millimetre, below any detector's floor: the generator's every-vertex-a-step truth
        // does not hold for them (fo-sim's pushes check them as real pushes).
        .filter(|p| {
            !p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("filleted-"))
        })
        .collect();
    paths.sort();
    paths
        .iter()
        .filter_map(|p| Part::from_path(p).ok())
        .collect()
}

/// A facing angle at least `margin_rad` from every basin boundary, every stable angle and
/// every unstable edge normal, so that every step is well inside the push.
pub fn facing_clear_of_events(model: &PushModel, margin_rad: f64, rng: &mut Rng) -> f64 {
    let mut events: Vec<f64> = Vec::new();
    for s in model.states() {
        events.extend([s.psi_rad, s.basin.lo_rad, s.basin.hi_rad]);
    }
    events.extend(model.unstable_edges().iter().map(|e| e.normal_rad));
    // A part with many short facets (a filleted corner) may have no angle that far from all
    // of them: the margin halves after every thousand draws.
    let mut margin = margin_rad;
    loop {
        for _ in 0..1000 {
            let phi = rng.range(0.0, TAU);
            if events
                .iter()
                .all(|&e| fo_geom::angle::circular_distance(phi, e) > margin)
            {
                return phi;
            }
        }
        margin *= 0.5;
    }
}

/// Jumps of the contact location close enough in time to be one landing for the detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpGroup {
    /// Sum of the jumps (m).
    pub jump_m: f64,
    /// How many jumps.
    pub count: usize,
    pub first_t_s: f64,
    pub last_t_s: f64,
}

impl Truth {
    /// The jumps grouped so that consecutive groups are at least `min_gap_s` apart.
    pub fn jump_groups(&self, min_gap_s: f64) -> Vec<JumpGroup> {
        let mut groups: Vec<JumpGroup> = Vec::new();
        for (&j, &t) in self.jumps_m.iter().zip(&self.jump_times_s) {
            match groups.last_mut() {
                Some(g) if t - g.last_t_s < min_gap_s => {
                    g.jump_m += j;
                    g.count += 1;
                    g.last_t_s = t;
                }
                _ => groups.push(JumpGroup {
                    jump_m: j,
                    count: 1,
                    first_t_s: t,
                    last_t_s: t,
                }),
            }
        }
        groups
    }

    /// The contact-location noise (standard deviation, m) at the force before landing and the
    /// contact location there, through this sensor (eq. 6 partials in quadrature).
    pub fn location_noise_for(&self, sensor: &SensorModel) -> f64 {
        let f = self.noise_force_n;
        let sf = sensor.effective_force_noise_n();
        let sm = sensor.effective_torque_noise_nm();
        ((sf * self.noise_contact_y_m / f).powi(2)
            + (sf * self.fence_x_m / f).powi(2)
            + (sm / f).powi(2))
        .sqrt()
    }
}
