//! Force intervals from recorded pushes (issue: "calibration from logged pushes"; paper §7.2.3
//! leaves the bounds "to be determined empirically"): each push's final state is known (a log's
//! push event) or identified from its landing jump (the contact's jump along the fence, from the
//! contact vertex to the foot of the centre of mass on the landing edge, §7.1.2), and each state
//! and direction gets the interval of its forces widened to a normal tolerance interval for the
//! number of pushes seen.

use fo_geom::{PushModel, Rotation};
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::intervals::{ForceInterval, ForceIntervals};
use crate::plan::PartRef;

/// The `format` of a readings file.
pub const READINGS_FORMAT: &str = "fo-readings/1";

/// One recorded push: how the part turned, the force just before its landing, and, when known,
/// its final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedPush {
    /// The rotation direction read.
    pub direction: Rotation,
    /// The force just before the landing (N).
    pub force_n: f64,
    /// The landing's jump of the contact along the fence (m, signed as fo-sense reports it).
    pub jump_m: f64,
    /// The final state, when the recording says (a `/fo/push` event); else identified from
    /// the jump.
    pub state: Option<usize>,
}

/// Settings of [`calibrate`]. Every field has a default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationConfig {
    /// Share of future readings an interval is to hold. Default 0.99.
    pub coverage: f64,
    /// Confidence that it does, for the number of pushes seen. Default 0.95.
    pub confidence: f64,
    /// Fewest pushes of a state and direction to calibrate it; fewer leave it to the model's
    /// interval. Default 5.
    pub min_pushes: usize,
    /// A jump identifies a state when it is within this fraction of the state's model jump
    /// (or `jump_floor_m`, if more). Default 0.35: a real landing's centre of pressure need not
    /// come to rest on the centre of mass's foot.
    pub jump_tolerance: f64,
    /// Least absolute jump tolerance (m). Default 0.002.
    pub jump_floor_m: f64,
    /// A force more than this many robust standard deviations (1.4826 × the median absolute
    /// deviation) from its state's median is an outlier, left out. Default 8.
    pub outlier_sigmas: f64,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        Self {
            coverage: 0.99,
            confidence: 0.95,
            min_pushes: 5,
            jump_tolerance: 0.35,
            jump_floor_m: 0.002,
            outlier_sigmas: 8.0,
        }
    }
}

/// The forces seen for one state and direction, and the interval calibrated from them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservedForces {
    /// The state.
    pub state: usize,
    /// The direction it was reached by.
    pub direction: Rotation,
    /// Pushes seen.
    pub pushes: usize,
    /// Mean force (N).
    pub mean_n: f64,
    /// Sample standard deviation (N).
    pub std_n: f64,
    /// Smallest and largest force seen (N).
    pub min_n: f64,
    /// Largest force seen (N).
    pub max_n: f64,
    /// The calibrated interval (N): the tolerance interval, and at least [min, max].
    pub lo_n: f64,
    /// Upper end of the calibrated interval (N).
    pub hi_n: f64,
}

/// A recorded push that fits no state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "why", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Unfit {
    /// No state reached by this direction lands with a jump near this one.
    NoStateForJump {
        /// Index of the push among those given.
        push: usize,
        /// Its direction.
        direction: Rotation,
        /// Its jump (m).
        jump_m: f64,
    },
    /// Several states land with a jump near this one.
    Ambiguous {
        /// Index of the push.
        push: usize,
        /// Its direction.
        direction: Rotation,
        /// Its jump (m).
        jump_m: f64,
        /// The states it could be.
        states: Vec<usize>,
    },
    /// The state given cannot be reached by the direction read, or does not exist.
    Impossible {
        /// Index of the push.
        push: usize,
        /// The state given.
        state: usize,
        /// Its direction.
        direction: Rotation,
    },
    /// The force is far from the others of its state and direction.
    Outlier {
        /// The state.
        state: usize,
        /// The direction.
        direction: Rotation,
        /// The force (N).
        force_n: f64,
    },
    /// The force is not a finite number ≥ 0.
    BadForce {
        /// Index of the push.
        push: usize,
        /// The force (N).
        force_n: f64,
    },
}

/// What a set of recorded pushes says about a part's force readings.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// Per state and direction with at least `min_pushes` pushes.
    pub observed: Vec<ObservedForces>,
    /// States and directions a push can reach but too few pushes did (with the count).
    pub unobserved: Vec<(usize, Rotation, usize)>,
    /// Pushes that fit no state.
    pub unfit: Vec<Unfit>,
    /// The settings used.
    pub config: CalibrationConfig,
}

impl Calibration {
    /// The calibrated intervals, for [`crate::Planner::with_force_intervals`].
    #[must_use]
    pub fn intervals(&self, source: &str) -> ForceIntervals {
        ForceIntervals {
            source: source.to_owned(),
            intervals: intervals_of(&self.observed),
            uncertainty: None,
        }
    }
}

/// A state and direction that too few pushes reached to calibrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unobserved {
    /// The state.
    pub state: usize,
    /// The direction.
    pub direction: Rotation,
    /// Pushes that reached it.
    pub pushes: usize,
}

/// A readings file (`fo calibrate -o`, `fo plan --readings`): a calibration of one part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadingsFile {
    /// [`READINGS_FORMAT`].
    pub format: String,
    /// The part calibrated.
    pub part: PartRef,
    /// Share of readings each interval is to hold.
    pub coverage: f64,
    /// Confidence that it does.
    pub confidence: f64,
    /// Pushes used (those that fit a state).
    pub pushes: usize,
    /// Pushes that fit no state.
    pub unfit: usize,
    /// The calibrated states and directions.
    pub observed: Vec<ObservedForces>,
    /// The states and directions left to the model's interval.
    #[serde(default)]
    pub unobserved: Vec<Unobserved>,
}

impl ReadingsFile {
    /// The file of a calibration of `part`.
    #[must_use]
    pub fn of(part: PartRef, calibration: &Calibration) -> Self {
        Self {
            format: READINGS_FORMAT.to_owned(),
            part,
            coverage: calibration.config.coverage,
            confidence: calibration.config.confidence,
            pushes: calibration.observed.iter().map(|o| o.pushes).sum(),
            unfit: calibration.unfit.len(),
            observed: calibration.observed.clone(),
            unobserved: calibration
                .unobserved
                .iter()
                .map(|&(state, direction, pushes)| Unobserved {
                    state,
                    direction,
                    pushes,
                })
                .collect(),
        }
    }

    /// The intervals to plan with, after checking the file is of this format and of the part
    /// whose content hash is `part_hash`.
    pub fn intervals(&self, part_hash: &str, source: &str) -> Result<ForceIntervals, PlanError> {
        if self.format != READINGS_FORMAT {
            return Err(PlanError::BadReadings {
                why: format!("format {:?} is not {READINGS_FORMAT:?}", self.format),
            });
        }
        if self.part.hash != part_hash {
            return Err(PlanError::BadReadings {
                why: format!(
                    "calibrated for part {:?} (hash {}), not this one (hash {part_hash})",
                    self.part.name, self.part.hash
                ),
            });
        }
        let fraction = |v: f64| v > 0.0 && v < 1.0;
        if !(fraction(self.coverage) && fraction(self.confidence)) {
            return Err(PlanError::BadReadings {
                why: format!(
                    "coverage {} and confidence {} must lie in (0, 1)",
                    self.coverage, self.confidence
                ),
            });
        }
        for o in &self.observed {
            let chain = [0.0, o.lo_n, o.min_n, o.mean_n, o.max_n, o.hi_n];
            if !(chain.iter().all(|v| v.is_finite()) && chain.is_sorted() && o.hi_n > 0.0) {
                return Err(PlanError::ReadingsOutOfOrder {
                    state: o.state,
                    direction: o.direction,
                    lo_n: o.lo_n,
                    min_n: o.min_n,
                    mean_n: o.mean_n,
                    max_n: o.max_n,
                    hi_n: o.hi_n,
                });
            }
        }
        Ok(ForceIntervals {
            source: format!("{source} ({} pushes)", self.pushes),
            intervals: intervals_of(&self.observed),
            uncertainty: None,
        })
    }
}

/// Calibrates the force intervals of the part of `model` from `pushes`.
pub fn calibrate(
    model: &PushModel,
    pushes: &[RecordedPush],
    config: &CalibrationConfig,
) -> Result<Calibration, PlanError> {
    let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v < hi;
    if !(ok(config.coverage, 0.0, 1.0) && ok(config.confidence, 0.0, 1.0)) {
        return Err(PlanError::BadCalibration {
            why: "coverage and confidence must lie in (0, 1)",
        });
    }
    if !(config.outlier_sigmas.is_finite() && config.outlier_sigmas > 0.0) {
        return Err(PlanError::BadCalibration {
            why: "outlier_sigmas must be a finite number > 0",
        });
    }
    if config.min_pushes < 2 {
        return Err(PlanError::BadCalibration {
            why: "min_pushes must be at least 2 (a spread needs two pushes)",
        });
    }
    let n = model.n();
    let c = model.center_of_mass();
    let reachable = |s: usize, d: Rotation| {
        model.states().get(s).is_some_and(|st| {
            let (lo, hi) = st.resting_range(d);
            hi - lo > 1e-9
        })
    };
    let mut forces: Vec<[Vec<f64>; 2]> = vec![[Vec::new(), Vec::new()]; n];
    let mut unfit = Vec::new();
    for (k, p) in pushes.iter().enumerate() {
        if !(p.force_n.is_finite() && p.force_n >= 0.0) {
            unfit.push(Unfit::BadForce {
                push: k,
                force_n: p.force_n,
            });
            continue;
        }
        let state = match p.state {
            Some(s) if reachable(s, p.direction) => s,
            Some(s) => {
                unfit.push(Unfit::Impossible {
                    push: k,
                    state: s,
                    direction: p.direction,
                });
                continue;
            }
            None => {
                let jump = p.jump_m.abs();
                let near: Vec<usize> = (0..n)
                    .filter(|&s| reachable(s, p.direction))
                    .filter(|&s| {
                        let model_jump = model.states()[s].landing_jump_m(p.direction, c);
                        let tol = (config.jump_tolerance * model_jump).max(config.jump_floor_m);
                        (jump - model_jump).abs() <= tol
                    })
                    .collect();
                match near.as_slice() {
                    [s] => *s,
                    [] => {
                        unfit.push(Unfit::NoStateForJump {
                            push: k,
                            direction: p.direction,
                            jump_m: p.jump_m,
                        });
                        continue;
                    }
                    _ => {
                        unfit.push(Unfit::Ambiguous {
                            push: k,
                            direction: p.direction,
                            jump_m: p.jump_m,
                            states: near,
                        });
                        continue;
                    }
                }
            }
        };
        forces[state][dir_index(p.direction)].push(p.force_n);
    }
    let k = tolerance_factor(config.coverage, config.confidence);
    let mut observed = Vec::new();
    let mut unobserved = Vec::new();
    for (s, per_dir) in forces.iter().enumerate() {
        for d in Rotation::BOTH {
            let f = &per_dir[dir_index(d)];
            if f.len() < config.min_pushes {
                if reachable(s, d) {
                    unobserved.push((s, d, f.len()));
                }
                continue;
            }
            // A reading far from the others of its state (a misread push) is left out and
            // reported, so that one cannot widen the interval to others' readings.
            let (f, outliers) = split_outliers(f, config.outlier_sigmas);
            for &force_n in &outliers {
                unfit.push(Unfit::Outlier {
                    state: s,
                    direction: d,
                    force_n,
                });
            }
            if f.len() < config.min_pushes {
                unobserved.push((s, d, f.len()));
                continue;
            }
            let m = f.len() as f64;
            let mean = f.iter().sum::<f64>() / m;
            let var = f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0);
            let std = var.sqrt();
            let min = f.iter().copied().fold(f64::INFINITY, f64::min);
            let max = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let kf = k(f.len());
            observed.push(ObservedForces {
                state: s,
                direction: d,
                pushes: f.len(),
                mean_n: mean,
                std_n: std,
                min_n: min,
                max_n: max,
                lo_n: (mean - kf * std).min(min).max(0.0),
                hi_n: (mean + kf * std).max(max),
            });
        }
    }
    Ok(Calibration {
        observed,
        unobserved,
        unfit,
        config: *config,
    })
}

/// The readings within `sigmas` robust standard deviations of their median, and the others.
/// The robust deviation is 1.4826 × the median absolute deviation (the standard deviation of
/// a normal population), at least 1 % of the median so that identical readings keep their
/// near neighbours.
fn split_outliers(f: &[f64], sigmas: f64) -> (Vec<f64>, Vec<f64>) {
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let m = v.len() / 2;
        if v.len() % 2 == 1 {
            v[m]
        } else {
            0.5 * (v[m - 1] + v[m])
        }
    };
    let mut sorted = f.to_vec();
    let med = median(&mut sorted);
    let mut dev: Vec<f64> = f.iter().map(|x| (x - med).abs()).collect();
    let sigma = (1.4826 * median(&mut dev)).max(0.01 * med.abs());
    f.iter()
        .copied()
        .partition(|x| (x - med).abs() <= sigmas * sigma)
}

/// The calibrated intervals of `observed`.
fn intervals_of(observed: &[ObservedForces]) -> Vec<ForceInterval> {
    observed
        .iter()
        .map(|o| ForceInterval {
            state: o.state,
            direction: o.direction,
            lo_n: o.lo_n,
            hi_n: o.hi_n,
        })
        .collect()
}

fn dir_index(d: Rotation) -> usize {
    match d {
        Rotation::Cw => 0,
        Rotation::Ccw => 1,
    }
}

/// The two-sided normal tolerance factor k(n) for `coverage` p and `confidence` γ, Howe's
/// approximation: k = z_{(1+p)/2} · √((n − 1)(1 + 1/n) / χ²_{1−γ, n−1}), the χ² quantile by
/// Wilson and Hilferty's approximation. The interval mean ± k·s holds a share p of the
/// population with confidence γ.
fn tolerance_factor(coverage: f64, confidence: f64) -> impl Fn(usize) -> f64 {
    let z_p = normal_quantile(0.5 * (1.0 + coverage));
    let z_a = normal_quantile(1.0 - confidence);
    move |n| {
        let nu = (n as f64 - 1.0).max(1.0);
        let h = 2.0 / (9.0 * nu);
        let chi2 = nu * (1.0 - h + z_a * h.sqrt()).powi(3);
        let n = n as f64;
        z_p * (nu * (1.0 + 1.0 / n) / chi2.max(1e-12)).sqrt()
    }
}

/// The standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantiles_match_the_tables() {
        for (p, z) in [
            (0.5, 0.0),
            (0.975, 1.959_964),
            (0.995, 2.575_829),
            (0.05, -1.644_854),
            (0.001, -3.090_232),
        ] {
            assert!((normal_quantile(p) - z).abs() < 1e-5, "{p}");
        }
    }

    #[test]
    fn tolerance_factors_match_published_tables() {
        // Two-sided normal tolerance factors for p = 0.99, γ = 0.95 (NIST/SEMATECH
        // e-Handbook §7.2.6.3; Howe's approximation is within about 1 % of the exact values).
        let k = tolerance_factor(0.99, 0.95);
        for (n, exact) in [(10usize, 4.433), (20, 3.615), (50, 3.126), (100, 2.934)] {
            let got = k(n);
            assert!(
                (got / exact - 1.0).abs() < 0.02,
                "n = {n}: {got} vs {exact}"
            );
        }
        // More pushes, a tighter factor, tending to z_{0.995}.
        assert!(k(10_000) < k(100) && (k(1_000_000) - 2.5758).abs() < 0.01);
    }

    /// A hand-written readings file whose numbers contradict each other is refused, naming
    /// the entry and its numbers; a consistent one is planned with as written.
    #[test]
    fn readings_out_of_order_are_refused() {
        let entry = |mean_n: f64, lo_n: f64| ObservedForces {
            state: 2,
            direction: Rotation::Ccw,
            pushes: 5,
            mean_n,
            std_n: 0.1,
            min_n: 0.9,
            max_n: 1.1,
            lo_n,
            hi_n: 1.5,
        };
        let file = |observed: Vec<ObservedForces>| ReadingsFile {
            format: READINGS_FORMAT.to_owned(),
            part: PartRef {
                name: "p".into(),
                hash: "h".into(),
            },
            coverage: 0.99,
            confidence: 0.95,
            pushes: 5,
            unfit: 0,
            observed,
            unobserved: Vec::new(),
        };
        let ok = file(vec![entry(1.0, 0.5)]).intervals("h", "r.toml");
        let ok = ok.expect("consistent readings");
        assert_eq!(ok.intervals.len(), 1);
        for (mean, lo) in [(2.0, 0.5), (1.0, 0.95), (f64::NAN, 0.5), (1.0, -0.1)] {
            match file(vec![entry(mean, lo)]).intervals("h", "r.toml") {
                Err(PlanError::ReadingsOutOfOrder {
                    state, direction, ..
                }) => {
                    assert_eq!((state, direction), (2, Rotation::Ccw));
                }
                other => panic!("mean {mean}, lo {lo}: {other:?}"),
            }
        }
    }
}
