//! Optimisation-based PID tuning on exact-delay simulations (seed 001 §3.1 "IAE/ISE/ITAE-optimal", §4.9.1
//! NCD-style specification tuning) and frequency-domain tuning to a crossover and phase margin (like
//! MATLAB's `pidtune`).
//!
//! The optimiser is COBYLA (the `cobyla` crate, a translation of NLopt's): derivative-free and with
//! inequality constraints treated one by one, which suits step-response specifications. The gains are
//! searched in logarithmic coordinates (they stay positive) within three decades of a rule-based start
//! (AMIGO on the plant or its fitted FOPTD model, else Ziegler–Nichols ultimate). Every evaluation checks
//! closed-loop stability by the Nyquist count with the exact delay before simulating, and the reported
//! metrics of the result come from a fresh, independent analysis (automatic horizon, exact delay).
//!
//! Files: this one (the problem, the specification, the report types and [`optimize`]), `objective`
//! (the simulated quantities of one design and the constraints), `checks` (the inputs, the plants' time
//! scales, phase-margin reachability), `search` (COBYLA and the independent report) and `loopshape`
//! ([`loopshape`]).

use serde::Serialize;

use super::{Form, Pid, Structure, Tuning, TuningWarning, loops};
use crate::cancel::Cancel;
use crate::error::{Error, Result};
use crate::fit::FitMethod;
use crate::tf::Tf;
use crate::time::{Input, StepOptions, simulate, time_grid};

mod checks;
mod loopshape;
mod objective;
mod search;

use checks::*;
pub use loopshape::loopshape;
use objective::*;
use search::*;

/// The integral criterion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// `int |e| dt`.
    Iae,
    /// `int e^2 dt`.
    Ise,
    /// `int t |e| dt`.
    Itae,
}

/// Which step the criterion measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StepInput {
    /// A unit reference step: `e = r - y`.
    Reference,
    /// A unit step disturbance at the plant input: `e = -y`.
    Disturbance,
}

/// Step-response and loop specifications (all optional; `None` is no constraint). Design files read it
/// as their `[spec]` table.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Largest overshoot of the reference step (%).
    pub overshoot_pct: Option<f64>,
    /// Largest rise time (s) between the [`StepOptions::rise`] thresholds.
    pub rise_time: Option<f64>,
    /// Largest settling time (s): after it the reference step stays within the settling band.
    pub settling_time: Option<f64>,
    /// Smallest phase margin (deg).
    pub pm_deg: Option<f64>,
    /// Smallest gain margin (dB).
    pub gm_db: Option<f64>,
    /// Largest maximum sensitivity `Ms`.
    pub ms: Option<f64>,
    /// Largest `|u|` during the unit reference step.
    pub u_max: Option<f64>,
}

impl Spec {
    /// True when no bound is set.
    pub fn is_empty(&self) -> bool {
        bounds(self).is_empty()
    }
}

/// A design problem for [`optimize`].
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// The plants: the first is the nominal one (the objective is measured on it), the constraints must hold
    /// on all of them (vertices and samples of an uncertainty range).
    pub plants: &'a [Tf],
    /// PI or PID.
    pub form: Form,
    /// Structure of the controller.
    pub structure: Structure,
    /// Derivative filter divisor `N` (`tf = Td/N`); `None` for the ideal derivative.
    pub n: Option<f64>,
    /// The criterion minimised.
    pub criterion: Criterion,
    /// The step it is measured on.
    pub input: StepInput,
    /// Constraints.
    pub spec: Spec,
    /// Step metrics' definitions (rise thresholds, settling band).
    pub step: StepOptions,
    /// Simulation horizon (s); default from the start design's settled response (at least 1.5x the settling
    /// specification).
    pub horizon: Option<f64>,
    /// Stops the search ([`crate::cancel`]): checked at every evaluation (one simulation per plant) and in
    /// the simulations and stability counts underneath; a cancelled search returns
    /// [`Error::Cancelled`]. Default (`Cancel::default()`): never cancelled.
    pub cancel: Cancel,
}

/// One constraint of the result, on its worst plant.
#[derive(Clone, Debug, Serialize)]
pub struct ConstraintReport {
    /// `overshoot_pct`, `rise_time`, `settling_time`, `pm_deg`, `gm_db`, `ms`, `u_max`, `stable`.
    pub name: &'static str,
    /// The bound.
    pub limit: f64,
    /// The achieved value on the worst plant (an independent analysis of the result).
    pub value: Option<f64>,
    /// Whether it holds on every plant.
    pub met: bool,
    /// Whether it is active: within 2 % of its bound on the worst plant.
    pub active: bool,
    /// Index of the worst plant in [`Problem::plants`].
    pub worst_plant: usize,
}

/// What the optimiser found.
#[derive(Clone, Debug, Serialize)]
pub struct Optimization {
    /// The criterion's value on the nominal plant, from the final analysis of the result (the exact error
    /// integral of the step the analysis reports, on its horizon): the same number as that step's
    /// `iae`/`ise`/`itae`.
    pub objective: f64,
    /// The value the search minimised (its own horizon and grid; within about 1e-4 of [`Self::objective`]).
    pub search_objective: f64,
    /// The criterion.
    pub criterion: Criterion,
    /// The step it was measured on.
    pub input: StepInput,
    /// The constraints as checked on the result.
    pub constraints: Vec<ConstraintReport>,
    /// All constraints met on all plants.
    pub all_met: bool,
    /// Objective evaluations (each: one exact-delay simulation per plant).
    pub evaluations: usize,
    /// Plants the constraints were enforced on.
    pub plants: usize,
    /// Simulation horizon (s).
    pub horizon_s: f64,
    /// The start design.
    pub start: Pid,
}

/// The parameter points a robust design is checked on, for a box of parameter ranges `[lo, hi]`: the
/// nominal (midpoints) first, then every vertex (`2^p`), then `interior` points of the Halton sequence
/// (bases 2, 3, 5, ...) — deterministic, so a design is reproducible. At most 6 parameters.
pub fn uncertainty_samples(ranges: &[[f64; 2]], interior: usize) -> Result<Vec<Vec<f64>>> {
    const PRIMES: [usize; 6] = [2, 3, 5, 7, 11, 13];
    if ranges.is_empty() || ranges.len() > PRIMES.len() {
        return Err(Error::InvalidInput(format!(
            "an uncertainty box needs 1 to {} parameters, got {}",
            PRIMES.len(),
            ranges.len()
        )));
    }
    for r in ranges {
        if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
            return Err(Error::InvalidInput(format!(
                "an uncertain parameter needs LO <= HI, got [{}, {}]",
                r[0], r[1]
            )));
        }
    }
    let p = ranges.len();
    let mut out = vec![
        ranges
            .iter()
            .map(|r| 0.5 * (r[0] + r[1]))
            .collect::<Vec<_>>(),
    ];
    for mask in 0..(1usize << p) {
        out.push(
            ranges
                .iter()
                .enumerate()
                .map(|(k, r)| if mask >> k & 1 == 1 { r[1] } else { r[0] })
                .collect(),
        );
    }
    for i in 1..=interior {
        out.push(
            ranges
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    // the radical inverse of i in base PRIMES[k]
                    let (mut f, mut x, mut n) = (1.0, 0.0, i);
                    while n > 0 {
                        f /= PRIMES[k] as f64;
                        x += f * (n % PRIMES[k]) as f64;
                        n /= PRIMES[k];
                    }
                    r[0] + x * (r[1] - r[0])
                })
                .collect(),
        );
    }
    Ok(out)
}

/// Minimises the criterion on the nominal plant subject to the specification on every plant. The result's
/// [`Tuning::optimization`] reports each constraint's achieved value from an independent analysis (fresh
/// automatic horizon, exact delay) and whether all are met; a warning says when they are not.
pub fn optimize(p: &Problem<'_>) -> Result<Tuning> {
    p.cancel.run(|| optimize_checked(p))
}

fn optimize_checked(p: &Problem<'_>) -> Result<Tuning> {
    check_problem(p)?;
    // the gains are searched positive: for plants of negative gain, design for -G and negate (the loops
    // are the same); plants of both signs cannot share a controller of fixed sign
    let signs: Vec<Option<f64>> = p
        .plants
        .iter()
        .map(super::rules::low_frequency_sign)
        .collect();
    let t = if signs.iter().all(|s| *s == Some(-1.0)) {
        let neg: Vec<Tf> = p.plants.iter().map(Tf::neg).collect();
        let q = Problem {
            plants: &neg,
            ..p.clone()
        };
        super::rules::negated(
            optimize_positive(&q)?,
            "the plants' low-frequency gain is negative",
        )
    } else if signs.iter().any(|s| *s == Some(-1.0)) {
        return Err(Error::Unsupported(
            "the plants' low-frequency gains have both signs: no controller of one sign stabilises them all"
                .into(),
        ));
    } else {
        optimize_positive(p)?
    };
    let mut t = t;
    for g in p.plants.iter().rev() {
        t = super::rules::check_closed_loop(g, t)?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests;
