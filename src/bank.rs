//! The estimator bank: a scenario's estimators fed side by side, each with its history — shared by the closed-loop
//! runner (fed while the vehicle is airborne) and the replay (fed every row of a log).
//!
//! One rule for divergence, here only: an estimator that refuses a sample or produces a non-finite estimate is
//! marked diverged and is never fed again; everything it did up to then is kept.

use quadest_estimator::{BLOCK_COUNT, Estimator, PARAMETER_COUNT, Sample};

use crate::outcome::{EstimatePoint, EstimatorRun};
use crate::scenario::EstimatorSpec;
use crate::trace::{EstimatorSample, Trace};

/// Why the bank could not be built from the estimators' settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BankError {
    /// Two estimators share a name (their columns and recording paths would collide).
    #[error("two estimators are named {name:?}")]
    DuplicateName {
        /// The name.
        name: String,
    },
    /// An estimator's settings are invalid.
    #[error("estimator {name}: {field}: {reason}")]
    Invalid {
        /// Estimator name.
        name: String,
        /// Offending field.
        field: String,
        /// Why.
        reason: String,
    },
}

/// What an estimator last reported (NaN and not excited before its first update).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latest {
    /// Estimate a1…a7.
    pub estimate: [f64; PARAMETER_COUNT],
    /// λmin per block.
    pub lambda_min: [f64; BLOCK_COUNT],
    /// The monitor's relative standard error per parameter [1] (infinite while it has too little data).
    pub relative_standard_error: [f64; PARAMETER_COUNT],
    /// Excitation verdict per block.
    pub excited: [bool; BLOCK_COUNT],
}

impl Latest {
    const NONE: Latest = Latest {
        estimate: [f64::NAN; PARAMETER_COUNT],
        lambda_min: [f64::NAN; BLOCK_COUNT],
        relative_standard_error: [f64::NAN; PARAMETER_COUNT],
        excited: [false; BLOCK_COUNT],
    };
}

/// One estimator of the bank.
#[derive(Debug)]
struct Member {
    estimator: Estimator,
    run: EstimatorRun,
    latest: Latest,
}

/// The estimators of a scenario (or an estimators file), in order.
#[derive(Debug)]
pub struct EstimatorBank {
    members: Vec<Member>,
}

impl EstimatorBank {
    /// Builds one estimator per spec, its configuration made for `physics_rate_hz` (the rate its `rate_hz` must
    /// divide; `None` for a replay, which has no physics rate: each estimator's own rate). `history_capacity`
    /// reserves room for that many estimates per estimator.
    ///
    /// # Errors
    /// [`BankError::DuplicateName`], [`BankError::Invalid`] for the first estimator (in order) whose settings are
    /// invalid.
    pub fn new(
        specs: &[EstimatorSpec],
        physics_rate_hz: Option<f64>,
        history_capacity: usize,
    ) -> Result<Self, BankError> {
        let mut members = Vec::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            if specs[..i].iter().any(|other| other.name == spec.name) {
                return Err(BankError::DuplicateName { name: spec.name.clone() });
            }
            let invalid = |field: String, reason: String| BankError::Invalid { name: spec.name.clone(), field, reason };
            let (_, estimator) = spec
                .build(physics_rate_hz.unwrap_or(spec.rate_hz))
                .map_err(|(field, reason)| invalid(field, reason))?;
            members.push(Member {
                estimator,
                run: EstimatorRun {
                    name: spec.name.clone(),
                    law: spec.law.name().to_owned(),
                    history: Vec::with_capacity(history_capacity),
                    lambda_min: [0.0; BLOCK_COUNT],
                    relative_standard_error: [f64::INFINITY; PARAMETER_COUNT],
                    criterion: spec.excitation.criterion(),
                    first_excited_s: [None; BLOCK_COUNT],
                    diverged: false,
                    updates: 0,
                },
                latest: Latest::NONE,
            });
        }
        Ok(Self { members })
    }

    /// Number of estimators.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// True without estimators.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// Feeds `sample` to estimator `k` (nothing when it has diverged), with the `truth` a1…a7 its history keeps
    /// beside the estimate; marks it diverged when it refuses the sample or its estimate is not finite.
    pub fn feed(&mut self, k: usize, sample: &Sample, truth: [f64; PARAMETER_COUNT]) {
        let Some(member) = self.members.get_mut(k) else {
            return;
        };
        let run = &mut member.run;
        if run.diverged {
            return;
        }
        match member.estimator.update(sample) {
            Ok(d) => {
                let estimate: [f64; PARAMETER_COUNT] = d.estimate.into();
                if estimate.iter().all(|v| v.is_finite()) {
                    run.history.push(EstimatePoint { time_s: sample.time_s, estimate, truth });
                    run.lambda_min = d.excitation.lambda_min;
                    run.relative_standard_error = d.excitation.relative_standard_error;
                    run.updates = d.updates;
                    run.first_excited_s = d.excitation.first_excited_s;
                    member.latest = Latest {
                        estimate,
                        lambda_min: d.excitation.lambda_min,
                        relative_standard_error: d.excitation.relative_standard_error,
                        excited: d.excitation.excited,
                    };
                } else {
                    run.diverged = true;
                }
            }
            Err(_) => run.diverged = true,
        }
    }

    /// Feeds `sample` to every estimator, in order (see [`Self::feed`]).
    pub fn feed_all(&mut self, sample: &Sample, truth: [f64; PARAMETER_COUNT]) {
        for k in 0..self.members.len() {
            self.feed(k, sample, truth);
        }
    }

    /// True when estimator `k` has diverged (or does not exist).
    pub fn has_diverged(&self, k: usize) -> bool {
        self.members.get(k).is_none_or(|m| m.run.diverged)
    }

    /// True when estimator `k` has produced at least one estimate.
    pub fn has_estimates(&self, k: usize) -> bool {
        self.members.get(k).is_some_and(|m| !m.run.history.is_empty())
    }

    /// What estimator `k` last reported.
    pub fn latest(&self, k: usize) -> Latest {
        self.members.get(k).map_or(Latest::NONE, |m| m.latest)
    }

    /// Position of the estimator named `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.members.iter().position(|m| m.run.name == name)
    }

    /// Each estimator's latest estimate, NaN once diverged (in order).
    pub fn estimates_unless_diverged(&self) -> Vec<[f64; PARAMETER_COUNT]> {
        self.members
            .iter()
            .map(|m| if m.run.diverged { [f64::NAN; PARAMETER_COUNT] } else { m.latest.estimate })
            .collect()
    }

    /// Each estimator's recorded values now, `active` where it is being `fed` and has not diverged (in order).
    pub fn trace_samples(&self, fed: bool) -> impl Iterator<Item = EstimatorSample> + '_ {
        self.members.iter().map(move |m| EstimatorSample {
            estimate: m.latest.estimate,
            lambda_min_blocks: m.latest.lambda_min,
            relative_standard_error: m.latest.relative_standard_error,
            active: fed && !m.run.diverged,
        })
    }

    /// An empty trace with the columns of every estimator.
    pub fn empty_trace(&self) -> Trace {
        Trace::with_estimators(self.members.iter().map(|m| (m.run.name.as_str(), m.run.law.as_str())))
    }

    /// Name of estimator `k` (empty when it does not exist).
    pub fn name(&self, k: usize) -> &str {
        self.members.get(k).map_or("", |m| m.run.name.as_str())
    }

    /// What every estimator did, in order.
    pub fn into_runs(self) -> Vec<EstimatorRun> {
        self.members.into_iter().map(|m| m.run).collect()
    }
}
