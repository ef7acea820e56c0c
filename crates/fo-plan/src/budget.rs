//! How long the optimal planners may search: a [`Budget`] of wall-clock time and/or state-set
//! expansions, and the meter that spends it. Past it a planner answers with the best plan it
//! has (never worse than the greedy plan) and the lower bound it proved, instead of failing.

use std::time::{Duration, Instant};

use crate::error::PlanError;

/// The default time limit of one planner call (s): [`Budget::default`].
pub const DEFAULT_TIME_LIMIT_S: f64 = 10.0;

/// The search budget of one planner call ([`crate::Planner::plan`], [`crate::Planner::plan_from`]).
///
/// The greedy plan is always made in full first (it is polynomial, apart from the sets where no
/// push shrinks the set, which it plans blind or by search without limit); the budget bounds the
/// optimal search after it. When the budget runs out the plan is the best one found so far
/// (`Plan::optimal` false, `Plan::lower_bound` the length the search proved no plan beats).
/// Default: [`DEFAULT_TIME_LIMIT_S`] seconds, no expansion limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Wall-clock time one planner call may search (s, finite and ≥ 0); `None`: no time limit.
    /// A time limit makes the outcome depend on the machine's speed; 0 gives the greedy plan
    /// with the bounds its tables prove.
    pub time_limit_s: Option<f64>,
    /// State-set expansions one planner call may make; `None`: no limit. Unlike the clock, the
    /// count gives the same plan on every machine.
    pub max_expansions: Option<u64>,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            time_limit_s: Some(DEFAULT_TIME_LIMIT_S),
            max_expansions: None,
        }
    }
}

impl Budget {
    /// No limit: the optimal search runs until it proves the optimum.
    pub const UNLIMITED: Self = Self {
        time_limit_s: None,
        max_expansions: None,
    };

    /// At most `max_expansions` set expansions, no time limit (the same outcome on every
    /// machine).
    #[must_use]
    pub fn expansions(max_expansions: u64) -> Self {
        Self {
            time_limit_s: None,
            max_expansions: Some(max_expansions),
        }
    }

    /// At most `time_limit_s` seconds of search, no expansion limit.
    #[must_use]
    pub fn seconds(time_limit_s: f64) -> Self {
        Self {
            time_limit_s: Some(time_limit_s),
            max_expansions: None,
        }
    }

    /// The budget, checked: [`PlanError::BadTimeLimit`] when the time limit is negative or
    /// not finite.
    pub fn validate(self) -> Result<Self, PlanError> {
        match self.time_limit_s {
            Some(t) if !(t.is_finite() && t >= 0.0) => {
                Err(PlanError::BadTimeLimit { time_limit_s: t })
            }
            _ => Ok(self),
        }
    }
}

/// Expansions between two looks at the clock (an expansion takes microseconds, a look tens of
/// nanoseconds).
const CLOCK_EVERY: u64 = 16;

/// A budget being spent: the expansions made so far and the deadline. Once spent it stays
/// spent.
#[derive(Debug, Clone)]
pub(crate) struct Meter {
    expansions: u64,
    max_expansions: u64,
    deadline: Option<Instant>,
    spent: bool,
}

impl Meter {
    /// A meter for `budget` whose clock starts now. A time limit too large for the clock is no
    /// limit.
    pub fn start(budget: &Budget) -> Self {
        let now = Instant::now();
        let deadline = budget.time_limit_s.and_then(|t| {
            Duration::try_from_secs_f64(t)
                .ok()
                .and_then(|d| now.checked_add(d))
        });
        let max_expansions = budget.max_expansions.unwrap_or(u64::MAX);
        let mut meter = Self {
            expansions: 0,
            max_expansions,
            deadline,
            spent: false,
        };
        meter.spent = max_expansions == 0 || meter.past_deadline();
        meter
    }

    /// A meter that never runs out.
    pub fn unlimited() -> Self {
        Self::start(&Budget::UNLIMITED)
    }

    fn past_deadline(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Spends one expansion: `true` when the budget allowed it, `false` (from then on) when it
    /// is spent.
    pub fn spend(&mut self) -> bool {
        if self.spent {
            return false;
        }
        if self.expansions >= self.max_expansions
            || (self.expansions.is_multiple_of(CLOCK_EVERY) && self.past_deadline())
        {
            self.spent = true;
            return false;
        }
        self.expansions += 1;
        true
    }

    /// Whether the budget ran out (a search answer given since may not be a proof).
    pub fn is_spent(&self) -> bool {
        self.spent
    }

    /// A meter for a trial within this one: the same deadline and expansions so far, and at
    /// most `extra` expansions more.
    pub fn capped(&self, extra: u64) -> Self {
        let max_expansions = self
            .max_expansions
            .min(self.expansions.saturating_add(extra));
        Self {
            max_expansions,
            spent: self.spent || self.expansions >= max_expansions,
            ..self.clone()
        }
    }

    /// Takes the expansions a trial meter (from [`Meter::capped`]) made as this meter's own;
    /// spent if that leaves none or the deadline passed.
    pub fn absorb(&mut self, trial: &Meter) {
        self.expansions = self.expansions.max(trial.expansions);
        self.spent = self.spent
            || self.expansions >= self.max_expansions
            || (trial.spent && self.past_deadline());
    }

    /// Expansions made so far.
    pub fn expansions(&self) -> u64 {
        self.expansions
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_expansion_limit_allows_exactly_that_many() {
        for limit in [0, 1, 5, 100] {
            let mut m = Meter::start(&Budget::expansions(limit));
            let allowed = (0..limit + 10).filter(|_| m.spend()).count() as u64;
            assert_eq!(allowed, limit);
            assert!(m.is_spent());
            assert_eq!(m.expansions(), limit);
            assert!(!m.spend(), "stays spent");
        }
    }

    #[test]
    fn a_capped_trial_counts_against_its_meter() {
        let mut m = Meter::start(&Budget::expansions(10));
        assert!(m.spend() && m.spend());
        let mut trial = m.capped(5);
        assert_eq!((0..20).filter(|_| trial.spend()).count(), 5);
        assert!(trial.is_spent());
        m.absorb(&trial);
        assert_eq!(m.expansions(), 7);
        assert!(!m.is_spent());
        assert_eq!((0..20).filter(|_| m.spend()).count(), 3);
        // A cap past the meter's own limit is the meter's limit.
        let mut m = Meter::start(&Budget::expansions(3));
        let mut trial = m.capped(100);
        assert_eq!((0..20).filter(|_| trial.spend()).count(), 3);
        m.absorb(&trial);
        assert!(m.is_spent());
    }

    #[test]
    fn a_zero_time_limit_is_spent_at_once_and_none_never() {
        let mut m = Meter::start(&Budget::seconds(0.0));
        assert!(m.is_spent() && !m.spend());
        let mut m = Meter::unlimited();
        assert!((0..10_000).all(|_| m.spend()) && !m.is_spent());
        // Too large for the clock: no limit.
        let mut m = Meter::start(&Budget::seconds(1e300));
        assert!(m.spend());
    }

    #[test]
    fn a_time_limit_runs_out() {
        // The clock read before the meter's: its deadline is at least 20 ms after this.
        let t = Instant::now();
        let mut m = Meter::start(&Budget::seconds(0.02));
        while m.spend() {
            assert!(t.elapsed() < Duration::from_secs(5), "never ran out");
        }
        assert!(t.elapsed() >= Duration::from_millis(20));
    }

    #[test]
    fn bad_time_limits_are_refused() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(Budget::seconds(bad).validate().is_err(), "{bad}");
        }
        assert_eq!(Budget::seconds(0.0).validate(), Ok(Budget::seconds(0.0)));
        assert_eq!(Budget::default().time_limit_s, Some(DEFAULT_TIME_LIMIT_S));
    }
}
