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

use serde::Serialize;

use super::{Form, Pid, Structure, Tuning, TuningWarning, loops};
use crate::error::{Error, Result};
use crate::fit::FitMethod;
use crate::tf::Tf;
use crate::time::{Input, StepOptions, simulate, time_grid};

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

const POINTS: usize = 400;

fn build(form: Form, n: Option<f64>, x: &[f64]) -> Pid {
    let kp = x[0].exp();
    let ki = x[1].exp();
    let kd = if form == Form::Pid { x[2].exp() } else { 0.0 };
    let tf = match n {
        Some(n) if kd > 0.0 => kd / kp / n,
        _ => 0.0,
    };
    Pid { kp, ki, kd, tf }
}

/// The start: AMIGO on the plant or its FOPTD fit, else Ziegler–Nichols ultimate sensitivity.
fn start_design(g: &Tf, form: Form) -> Result<Pid> {
    let f = if form == Form::Pid {
        Form::Pid
    } else {
        Form::Pi
    };
    super::rule(g, super::Rule::Amigo, f, FitMethod::Step)
        .or_else(|_| super::zn_ultimate(g, f))
        .map(|t| t.pid)
        .map_err(|e| {
            Error::Unsupported(format!(
                "no start design for the optimisation (AMIGO and Ziegler-Nichols both fail: {e})"
            ))
        })
}

/// The simulated quantities of one design on one plant.
struct Eval {
    stable: bool,
    objective: f64,
    overshoot_pct: f64,
    rise_time: Option<f64>,
    /// Largest |y - 1| after the settling specification, relative to the band.
    settle_excess: f64,
    u_max: f64,
    pm_deg: f64,
    gm_db: f64,
    ms: f64,
}

fn integral(c: Criterion, t: &[f64], e: &[f64]) -> f64 {
    let f = |i: usize| match c {
        Criterion::Iae => e[i].abs(),
        Criterion::Ise => e[i] * e[i],
        Criterion::Itae => t[i] * e[i].abs(),
    };
    (1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (f(i) + f(i - 1)))
        .sum()
}

fn evaluate(
    g: &Tf,
    pid: &Pid,
    p: &Problem<'_>,
    t: &[f64],
    need_response: bool,
    need_freq: bool,
) -> Result<Eval> {
    let lp = loops(g, pid, p.structure)?;
    let bad = Eval {
        stable: false,
        objective: f64::INFINITY,
        overshoot_pct: f64::INFINITY,
        rise_time: None,
        settle_excess: f64::INFINITY,
        u_max: f64::INFINITY,
        pm_deg: -180.0,
        gm_db: -100.0,
        ms: f64::INFINITY,
    };
    let (stable, pm, gm) = if need_freq && (p.spec.pm_deg.is_some() || p.spec.gm_db.is_some()) {
        let m = crate::freq::margins(&lp.open_loop)?;
        (
            m.closed_loop_stable,
            m.phase_margin_deg.unwrap_or(180.0),
            m.gain_margin_db.unwrap_or(100.0),
        )
    } else {
        (
            crate::freq::nyquist_stability(&lp.open_loop)?.stable,
            180.0,
            100.0,
        )
    };
    if !stable {
        return Ok(bad);
    }
    let ms = if need_freq && p.spec.ms.is_some() {
        crate::freq::sensitivity(&lp.open_loop, None)?.ms
    } else {
        1.0
    };
    let mut ev = Eval {
        stable,
        objective: 0.0,
        overshoot_pct: 0.0,
        rise_time: None,
        settle_excess: 0.0,
        u_max: 0.0,
        pm_deg: pm,
        gm_db: gm,
        ms,
    };
    let h_max = Some(t[t.len() - 1] / 500.0);
    let r = if need_response || p.input == StepInput::Reference {
        Some(simulate(&lp.reference, &Input::Step, t, h_max)?)
    } else {
        None
    };
    ev.objective = match p.input {
        StepInput::Reference => match &r {
            Some(r) => {
                let e: Vec<f64> = r.y.iter().map(|v| 1.0 - v).collect();
                integral(p.criterion, t, &e)
            }
            // simulated above for every reference-step criterion
            None => f64::INFINITY,
        },
        StepInput::Disturbance => {
            let d = simulate(&lp.disturbance, &Input::Step, t, h_max)?;
            integral(p.criterion, t, &d.y)
        }
    };
    if let Some(r) = &r {
        // the metrics of `step_info`: crossings interpolated and the peak refined on the dense solution,
        // so that the constraints see what the final report sees
        let info = crate::time::step_info(r, Some(1.0), true, &p.step);
        ev.overshoot_pct = info.overshoot_pct.unwrap_or(0.0);
        ev.rise_time = info.rise_time;
        if let Some(ts) = p.spec.settling_time {
            let band = p.step.settling_band;
            let mut worst = (r.eval(ts) - 1.0).abs();
            for (ti, yi) in t.iter().zip(&r.y) {
                if *ti >= ts {
                    worst = worst.max((yi - 1.0).abs());
                }
            }
            ev.settle_excess = worst / band;
        }
        if p.spec.u_max.is_some() {
            if !lp.control.is_proper() {
                return Err(Error::Unsupported(
                    "a control-effort limit needs a proper control signal: give a derivative filter (N)"
                        .into(),
                ));
            }
            let u = simulate(&lp.control, &Input::Step, t, h_max)?;
            ev.u_max = u.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        }
    }
    Ok(ev)
}

/// The specification as bounds `(name, limit, upper, scale)` in a fixed order (`upper`: the value must stay
/// below the limit).
fn bounds(s: &Spec) -> Vec<(&'static str, f64, bool, f64)> {
    let mut v = Vec::new();
    let mut add = |name, x: Option<f64>, upper, scale: fn(f64) -> f64| {
        if let Some(x) = x {
            v.push((name, x, upper, scale(x)));
        }
    };
    add("overshoot_pct", s.overshoot_pct, true, |x| x.max(1.0));
    add("rise_time", s.rise_time, true, |x| x);
    add("settling_time", s.settling_time, true, |x| x);
    add("pm_deg", s.pm_deg, false, |x| x.abs().max(1.0));
    add("gm_db", s.gm_db, false, |x| x.abs().max(1.0));
    add("ms", s.ms, true, |x| x);
    add("u_max", s.u_max, true, |x| x);
    v
}

/// The slack of a bound relative to its scale: `>= 0` when met, `-1` when the value is undefined.
fn slack((_, limit, upper, scale): (&'static str, f64, bool, f64), value: Option<f64>) -> f64 {
    match value {
        Some(v) if upper => (limit - v) / scale,
        Some(v) => (v - limit) / scale,
        None => -1.0,
    }
}

/// Constraint values `c >= 0` when met, scaled to be comparable (relative to their bounds). The settling
/// time is enforced as an envelope (`|y - 1| <= band` after it), which is continuous in the gains.
fn constraint_values(p: &Problem<'_>, e: &Eval, out: &mut Vec<f64>) {
    for b in bounds(&p.spec) {
        out.push(if !e.stable {
            -1.0
        } else {
            match b.0 {
                "overshoot_pct" => slack(b, Some(e.overshoot_pct)),
                "rise_time" => slack(b, e.rise_time),
                "settling_time" => 1.0 - e.settle_excess,
                "pm_deg" => slack(b, Some(e.pm_deg)),
                "gm_db" => slack(b, Some(e.gm_db)),
                "ms" => slack(b, Some(e.ms)),
                _ => slack(b, Some(e.u_max)),
            }
        });
    }
}

fn count_constraints(s: &Spec) -> usize {
    bounds(s).len()
}

/// The largest span `slow/fast` of time scales (s) the optimiser's simulations accept: a simulation
/// resolves the fastest scale over a horizon set by the slowest, so its cost grows with the ratio.
pub const MAX_TIME_SCALE_RATIO: f64 = 1e4;

/// The fastest and slowest time scales (s) of a plant: `1/|r|` over its nonzero poles and zeros and its
/// positive delays; `None` when it has none.
fn time_scales(g: &Tf) -> Result<Option<(f64, f64)>> {
    let mut v = Vec::new();
    for q in [g.num(), g.den()] {
        for (tau, poly) in q.terms() {
            if *tau > 0.0 {
                v.push(*tau);
            }
            if poly.degree() > 0 {
                v.extend(
                    poly.roots()?
                        .iter()
                        .filter(|z| z.norm() > 0.0)
                        .map(|z| 1.0 / z.norm()),
                );
            }
        }
    }
    Ok(v.iter().cloned().fold(None, |acc: Option<(f64, f64)>, x| {
        Some(acc.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))))
    }))
}

/// Refuses plant sets whose simulations would cost without bound (see [`MAX_TIME_SCALE_RATIO`]).
fn check_cost(plants: &[Tf]) -> Result<()> {
    let mut span: Option<(f64, f64)> = None;
    for g in plants {
        if let Some((lo, hi)) = time_scales(g)? {
            span = Some(span.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
    }
    if let Some((fast, slow)) = span {
        if !(slow / fast <= MAX_TIME_SCALE_RATIO) {
            return Err(Error::InvalidInput(format!(
                "the plants' time scales (time constants and delays) span {fast:.3e} s to {slow:.3e} s, a ratio {:.1e} above the {MAX_TIME_SCALE_RATIO:.0e} the tuning simulations accept (each would resolve the fastest scale over a horizon set by the slowest: the cost is unbounded); narrow the uncertainty range",
                slow / fast
            )));
        }
    }
    Ok(())
}

fn check_problem(p: &Problem<'_>) -> Result<()> {
    if p.plants.is_empty() {
        return Err(Error::InvalidInput("no plant to tune for".into()));
    }
    check_cost(p.plants)?;
    if !matches!(p.form, Form::Pi | Form::Pid) {
        return Err(Error::Unsupported(
            "optimisation tuning designs PI or PID controllers".into(),
        ));
    }
    if let Some(n) = p.n {
        if !(n > 0.0 && n.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "the filter divisor N must be positive, got {n}"
            )));
        }
    }
    let s = &p.spec;
    for (name, v, strictly_positive) in [
        ("overshoot", s.overshoot_pct, false),
        ("rise time", s.rise_time, true),
        ("settling time", s.settling_time, true),
        ("Ms", s.ms, true),
        ("u_max", s.u_max, true),
    ] {
        if let Some(x) = v {
            if !(x.is_finite() && (x > 0.0 || (!strictly_positive && x >= 0.0))) {
                return Err(Error::InvalidInput(format!(
                    "the {name} bound must be {}, got {x}",
                    if strictly_positive {
                        "positive"
                    } else {
                        "non-negative"
                    }
                )));
            }
        }
    }
    if let Some(ms) = s.ms {
        if ms <= 1.0 {
            return Err(Error::InvalidInput(format!(
                "Ms >= 1 for every loop: a bound of {ms} cannot be met"
            )));
        }
    }
    for (name, v) in [("phase margin", s.pm_deg), ("gain margin", s.gm_db)] {
        if let Some(x) = v {
            if !x.is_finite() {
                return Err(Error::InvalidInput(format!(
                    "the {name} bound must be finite"
                )));
            }
        }
    }
    if let Some(h) = p.horizon {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "the horizon must be positive, got {h}"
            )));
        }
    }
    Ok(())
}

/// Minimises the criterion on the nominal plant subject to the specification on every plant. The result's
/// [`Tuning::optimization`] reports each constraint's achieved value from an independent analysis (fresh
/// automatic horizon, exact delay) and whether all are met; a warning says when they are not.
pub fn optimize(p: &Problem<'_>) -> Result<Tuning> {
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

fn optimize_positive(p: &Problem<'_>) -> Result<Tuning> {
    let nominal = &p.plants[0];
    let start = start_design(nominal, p.form)?;
    let horizon = match p.horizon {
        Some(h) => h,
        None => {
            let lp = loops(nominal, &start, p.structure)?;
            let a = crate::time::step_analysis(&lp.reference, None, 200, &p.step)?;
            let mut h = a.response.horizon_s;
            if let Some(ts) = p.spec.settling_time {
                h = h.max(1.5 * ts);
            }
            h
        }
    };
    let t = time_grid(horizon, POINTS);
    pm_reachable(p, nominal, &start)?;
    let x0: Vec<f64> = if p.form == Form::Pid {
        vec![
            start.kp.max(1e-6).ln(),
            start.ki.max(1e-6).ln(),
            start.kd.max(1e-3 * start.kp.max(1e-6)).ln(),
        ]
    } else {
        vec![start.kp.max(1e-6).ln(), start.ki.max(1e-6).ln()]
    };
    let span = 1000f64.ln();
    let bounds: Vec<(f64, f64)> = x0.iter().map(|x| (x - span, x + span)).collect();
    let need_response = count_constraints(&p.spec) > 0;
    let evals = std::cell::Cell::new(0usize);
    let failure = std::cell::RefCell::new(None::<Error>);
    // the objective and all constraints of one point, cached: COBYLA asks for them separately
    let cache = std::cell::RefCell::new((Vec::<f64>::new(), 0.0f64, Vec::<f64>::new()));
    let point = |x: &[f64]| -> (f64, Vec<f64>) {
        {
            let c = cache.borrow();
            if c.0.as_slice() == x {
                return (c.1, c.2.clone());
            }
        }
        evals.set(evals.get() + 1);
        let pid = build(p.form, p.n, x);
        let mut cons = Vec::new();
        let mut obj = f64::INFINITY;
        for (i, g) in p.plants.iter().enumerate() {
            match evaluate(g, &pid, p, &t, need_response, true) {
                Ok(e) => {
                    if i == 0 {
                        obj = e.objective;
                    }
                    constraint_values(p, &e, &mut cons);
                }
                Err(err) => {
                    if matches!(err, Error::Unsupported(_) | Error::InvalidInput(_)) {
                        failure.borrow_mut().get_or_insert(err);
                    }
                    for _ in 0..count_constraints(&p.spec) {
                        cons.push(-1.0);
                    }
                }
            }
        }
        // an unstable or failed design: a large objective that still points back (distance from the start)
        if !obj.is_finite() {
            obj = 1e6 * (1.0 + x.iter().zip(&x0).map(|(a, b)| (a - b).abs()).sum::<f64>());
        }
        *cache.borrow_mut() = (x.to_vec(), obj, cons.clone());
        (obj, cons)
    };
    let ncons = count_constraints(&p.spec) * p.plants.len();
    // Should the result still violate a constraint, the run restarts from it with the constraints tightened
    // by the violation found, up to four times.
    // The constraints are enforced with a relative margin of 1e-5 so that the result still meets them when
    // measured by the independent analysis (whose metrics agree to ~1e-7).
    let margin = std::cell::Cell::new(1e-5f64);
    // COBYLA's own merit function may stop at an infeasible point when a constraint is strongly curved
    // (seen on overshoot bounds); an exact (linear) penalty on the violation in the objective steers it
    // back, and the constraints are still passed to it.
    let weight = 10.0 * point(&x0).0.abs().max(1e-12);
    let objective = |x: &[f64], _: &mut ()| {
        let (f, c) = point(x);
        let viol: f64 = c.iter().map(|v| (margin.get() - v).max(0.0)).sum();
        f + weight * viol
    };
    let cons_fns: Vec<Box<dyn Fn(&[f64], &mut ()) -> f64 + '_>> = (0..ncons)
        .map(|k| {
            let point = &point;
            let margin = &margin;
            Box::new(move |x: &[f64], _: &mut ()| point(x).1[k] - margin.get())
                as Box<dyn Fn(&[f64], &mut ()) -> f64>
        })
        .collect();
    let cons_refs: Vec<&dyn Fn(&[f64], &mut ()) -> f64> =
        cons_fns.iter().map(|f| f.as_ref()).collect();
    let tol = cobyla::StopTols {
        xtol_rel: 1e-6,
        ..Default::default()
    };
    let mut x = x0.clone();
    let mut obj = f64::INFINITY;
    let mut rho = 0.5;
    let mut met_in_search = count_constraints(&p.spec) == 0;
    for _attempt in 0..5 {
        let res = cobyla::minimize(
            objective,
            &x,
            &bounds,
            &cons_refs,
            (),
            600,
            cobyla::RhoBeg::All(rho),
            Some(tol.clone()),
        );
        if let Some(e) = failure.borrow_mut().take() {
            return Err(e);
        }
        x = match res {
            Ok((_, x, _)) | Err((_, x, _)) => x,
        };
        obj = point(&x).0;
        let worst = point(&x).1.iter().cloned().fold(f64::INFINITY, f64::min);
        met_in_search = worst >= 0.0;
        if worst >= 0.0 {
            break;
        }
        margin.set(margin.get() - 1.5 * worst);
        rho = 0.1;
    }
    let pid = build(p.form, p.n, &x);
    let report = report(p, &pid, obj, horizon, evals.get(), start).map_err(|e| {
        if met_in_search {
            e
        } else {
            // the analysis of a design that already misses the specification failed: say what failed first
            Error::Unsupported(format!(
                "specification cannot be met: the optimiser's best design ({pid:?}) violates it, and its analysis fails: {e}"
            ))
        }
    })?;
    let mut warnings = Vec::new();
    if !report.all_met {
        let failed: Vec<&'static str> = report
            .constraints
            .iter()
            .filter(|c| !c.met)
            .map(|c| c.name)
            .collect();
        warnings.push(TuningWarning::SpecNotMet { failed });
    }
    let mut tu = Tuning::new(
        pid,
        format!(
            "optimisation (COBYLA) of {:?} for a {:?} step, {:?}{}{}",
            p.criterion,
            p.input,
            p.form,
            if count_constraints(&p.spec) > 0 {
                " subject to the specification"
            } else {
                ""
            },
            if p.plants.len() > 1 {
                format!(" on {} plants", p.plants.len())
            } else {
                String::new()
            }
        ),
        warnings,
    );
    tu.structure = p.structure;
    tu.optimization = Some(report);
    Ok(tu)
}

/// An early, necessary test of a phase-margin bound on the nominal plant, inside the optimiser's search
/// box (each gain within 1000x of the start design's). At a crossover `wc` with the margin `PM` the
/// controller must equal `T = e^{j(PM - 180 deg)}/G(j wc)`: `kp = Re T`, and
/// `kd wc - ki/wc = Im T`, i.e. `ki = wc (kd wc - Im T)` (`kd = 0` for PI). With the ideal derivative on a
/// plant of relative degree 1 the loop is neutral and needs `kd |lim jw G(jw)| < 1` (else infinitely many
/// right-half-plane roots). If no `wc` on a dense grid admits gains inside the box, the specification
/// cannot be met and the optimisation is not started (it would only find designs ever slower).
fn pm_reachable(p: &Problem<'_>, g: &Tf, start: &Pid) -> Result<()> {
    let Some(pm) = p.spec.pm_deg else {
        return Ok(());
    };
    let span = 1000.0;
    let inside = |x: f64, x0: f64| x0 > 0.0 && x >= x0 / span && x <= x0 * span;
    let kd0 = start.kd.max(1e-3 * start.kp.max(1e-6));
    // the neutral bound on kd (ideal derivative, relative degree 1)
    let kd_max = match (p.form, p.n, g.as_rational_delay()) {
        (Form::Pid, None, Some((n, d, _))) if d.degree() == n.degree() + 1 => {
            1.0 / (n.leading() / d.leading()).abs()
        }
        _ => f64::INFINITY,
    };
    let (lo, hi) = crate::freq::default_range(g);
    let grid = crate::freq::logspace(lo * 1e-3, hi * 1e3, 4000);
    let rot = crate::linalg::C64::from_polar(1.0, (pm - 180.0).to_radians());
    let mut witnesses: Vec<Pid> = Vec::new();
    for &w in &grid {
        let gw = g.eval_jw(w);
        if !(gw.norm() > 0.0 && gw.norm().is_finite()) {
            continue;
        }
        let t = rot / gw;
        let (kp, im) = (t.re, t.im);
        if !(kp > 0.0 && inside(kp, start.kp)) {
            continue;
        }
        match p.form {
            Form::Pid => {
                // kd over its admissible interval; ki = w (kd w - im) grows with kd
                let kd_lo = (kd0 / span).max(if im > 0.0 { im / w } else { 0.0 });
                let kd_hi = (kd0 * span).min(kd_max);
                if kd_lo.partial_cmp(&kd_hi) != Some(std::cmp::Ordering::Less) {
                    continue;
                }
                let (ki_lo, ki_hi) = (w * (kd_lo * w - im), w * (kd_hi * w - im));
                let ok =
                    ki_hi > 0.0 && ki_hi >= start.ki / span && ki_lo.max(0.0) <= start.ki * span;
                if ok {
                    // the least derivative that keeps ki inside the box
                    let kd = kd_lo.max((start.ki / span / w + im) / w).min(kd_hi);
                    let tf = p.n.map_or(0.0, |n| kd / kp / n);
                    witnesses.push(Pid {
                        kp,
                        ki: w * (kd * w - im),
                        kd,
                        tf,
                    });
                }
            }
            _ => {
                if im < 0.0 && inside(-w * im, start.ki) {
                    witnesses.push(Pid {
                        kp,
                        ki: -w * im,
                        kd: 0.0,
                        tf: 0.0,
                    });
                }
            }
        }
    }
    // the candidates cross over with the margin at one frequency; the loop's margin is the least over
    // its crossovers and it must be stable: probe up to 40 of them (spread over the band)
    let step = witnesses.len().div_ceil(40).max(1);
    let probed = witnesses.iter().step_by(step).count();
    let reached = witnesses.iter().step_by(step).any(|c| {
        let Ok(lp) = loops(g, c, p.structure) else {
            return false;
        };
        let stable = crate::stability::characteristic_roots(lp.reference.den(), 3)
            .map(|r| r.stable)
            .unwrap_or(false);
        stable
            && crate::freq::margins(&lp.open_loop)
                .map(|m| m.phase_margin_deg.is_none_or(|x| x >= pm - 0.5))
                .unwrap_or(false)
    });
    if reached {
        Ok(())
    } else if !witnesses.is_empty() {
        Err(Error::Unsupported(format!(
            "specification cannot be met: PM {pm} deg — of the {:?} controllers (gains within 1000x of the start design) that cross over with that phase margin on the nominal plant {g}, none of the {probed} probed is stable with that margin at every crossover (checked before optimising)",
            p.form
        )))
    } else {
        Err(Error::Unsupported(format!(
            "specification cannot be met: PM {pm} deg — no {:?} with gains within 1000x of the start design ({start:?}) crosses over with that phase margin on the nominal plant {g} (checked before optimising)",
            p.form
        )))
    }
}

/// The result's constraints from an independent analysis of each plant's loop (automatic horizon).
fn report(
    p: &Problem<'_>,
    pid: &Pid,
    objective: f64,
    horizon: f64,
    evaluations: usize,
    start: Pid,
) -> Result<Optimization> {
    let bs = bounds(&p.spec);
    let mut rows: Vec<ConstraintReport> = Vec::new();
    // per row, the slack of its worst plant
    let mut worst = Vec::new();
    let mut final_objective = None;
    for (i, g) in p.plants.iter().enumerate() {
        let a = super::analyze(g, pid, p.structure, &p.step, 1000)?;
        if i == 0 {
            // the nominal plant's reported step: its exact integral is the objective users see
            let info = match p.input {
                StepInput::Reference => &a.step.info,
                StepInput::Disturbance => &a.disturbance_step.info,
            };
            final_objective = match p.criterion {
                Criterion::Iae => info.iae,
                Criterion::Ise => info.ise,
                Criterion::Itae => info.itae,
            };
        }
        let stable = a.margins.closed_loop_stable && a.roots.stable;
        let info = &a.step.info;
        let mut entries = vec![(("stable", 1.0, false, 1.0), Some(stable as u8 as f64))];
        for &b in &bs {
            let value = match b.0 {
                "overshoot_pct" => info.overshoot_pct,
                "rise_time" => info.rise_time,
                "settling_time" => info.settling_time,
                "pm_deg" => a.margins.phase_margin_deg.or(Some(f64::INFINITY)),
                "gm_db" => a.margins.gain_margin_db.or(Some(f64::INFINITY)),
                "ms" => {
                    Some(crate::freq::sensitivity(&loops(g, pid, p.structure)?.open_loop, None)?.ms)
                }
                _ => a
                    .control
                    .as_ref()
                    .map(|u| u.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
            };
            entries.push((b, value));
        }
        for (k, (b, value)) in entries.into_iter().enumerate() {
            let sl = slack(b, value);
            let met = stable && sl >= -1e-9;
            let row = ConstraintReport {
                name: b.0,
                limit: b.1,
                value,
                met,
                active: b.0 != "stable" && sl.abs() < 0.02,
                worst_plant: i,
            };
            if i == 0 {
                rows.push(row);
                worst.push(sl);
            } else if sl < worst[k] {
                let all_met = rows[k].met && met;
                rows[k] = ConstraintReport {
                    met: all_met,
                    ..row
                };
                worst[k] = sl;
            } else if !met {
                rows[k].met = false;
            }
        }
    }
    let all_met = rows.iter().all(|r| r.met);
    Ok(Optimization {
        objective: final_objective.unwrap_or(objective),
        search_objective: objective,
        criterion: p.criterion,
        input: p.input,
        constraints: rows,
        all_met,
        evaluations,
        plants: p.plants.len(),
        horizon_s: horizon,
        start,
    })
}

/// Frequency-domain tuning like MATLAB's `pidtune`: the loop crosses over at `wc` (rad/s) with phase margin
/// `pm_deg`. PI: `C(j wc) = e^{j(pm - pi)}/G(j wc)` gives `kp = Re C`, `ki = -wc Im C` directly. PID (ideal
/// derivative) with the ratio `Ti = 4 Td`: with `x = wc Ti`, the controller's phase `phi` needs
/// `x/4 - 1/x = tan(phi)`, so `x = 2 (tan(phi) + sqrt(tan(phi)^2 + 1))`, and `K = |C| cos(phi)`. With a
/// derivative filter (`N`) the two conditions are solved by Newton's method from the ideal solution. The
/// result is checked with the exact delay: stability, the achieved crossover and margin (warnings if the
/// requested crossover is not the loop's only one).
pub fn loopshape(g: &Tf, form: Form, wc: f64, pm_deg: f64, n: Option<f64>) -> Result<Tuning> {
    if !(wc > 0.0 && wc.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the crossover frequency must be positive, got {wc}"
        )));
    }
    if !(pm_deg > 0.0 && pm_deg < 90.0) {
        return Err(Error::InvalidInput(format!(
            "the phase margin must be between 0 and 90 deg, got {pm_deg}"
        )));
    }
    let gw = g.eval_jw(wc);
    if !(gw.norm() > 0.0 && gw.norm().is_finite()) {
        return Err(Error::Unsupported(format!(
            "the plant's response at {wc} rad/s is {gw}: no controller can set the crossover there"
        )));
    }
    let target = crate::linalg::C64::from_polar(1.0, (pm_deg - 180.0).to_radians()) / gw;
    let phi = target.arg();
    let mut warnings = Vec::new();
    let pid = match form {
        Form::Pi => {
            if !(phi < 0.0 && phi > -core::f64::consts::FRAC_PI_2) {
                return Err(Error::Unsupported(format!(
                    "a PI controller has a phase in (-90, 0) deg; the crossover at {wc} rad/s with PM {pm_deg} deg needs {:.2} deg (use PID or another crossover)",
                    phi.to_degrees()
                )));
            }
            Pid::new(target.re, -wc * target.im, 0.0, 0.0)?
        }
        Form::Pid => {
            if !(phi.abs() < core::f64::consts::FRAC_PI_2) {
                return Err(Error::Unsupported(format!(
                    "a PID controller's phase lies in (-90, 90) deg; the crossover at {wc} rad/s with PM {pm_deg} deg needs {:.2} deg",
                    phi.to_degrees()
                )));
            }
            let tp = phi.tan();
            let x = 2.0 * (tp + (tp * tp + 1.0).sqrt());
            let ti = x / wc;
            let k = target.norm() * phi.cos();
            let ideal = Pid::new(k, k / ti, k * ti / 4.0, 0.0)?;
            match n {
                None => ideal,
                Some(nn) => filtered_pid(ideal, nn, wc, target)?,
            }
        }
        _ => {
            return Err(Error::Unsupported(
                "loop shaping designs PI or PID controllers".into(),
            ));
        }
    };
    let l = pid.tf()?.mul(g)?;
    let m = crate::freq::margins(&l)?;
    if m.crossings.gain.len() > 1 {
        warnings.push(TuningWarning::SeveralCrossovers {
            count: m.crossings.gain.len(),
        });
    }
    let mut t = Tuning::new(
        pid,
        format!(
            "loop shaping (pidtune-like): crossover {wc} rad/s, phase margin {pm_deg} deg, {form:?}{}",
            if form == Form::Pid { ", Ti = 4 Td" } else { "" }
        ),
        warnings,
    );
    t.structure = Structure::Pid;
    // an unstable loop (the exact delay, by the characteristic roots) is an error, not a design
    super::rules::check_closed_loop(g, t)
}

/// Newton on `(K, Ti)` (with `Td = Ti/4`, `tf = Td/N`) for `C(j wc) = target`.
fn filtered_pid(ideal: Pid, n: f64, wc: f64, target: crate::linalg::C64) -> Result<Pid> {
    if !(n > 0.0 && n.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the filter divisor N must be positive, got {n}"
        )));
    }
    let c_of = |k: f64, ti: f64| -> crate::linalg::C64 {
        let td = ti / 4.0;
        let s = crate::linalg::C64::new(0.0, wc);
        k * (1.0 + 1.0 / (ti * s) + td * s / (td / n * s + 1.0))
    };
    let (mut k, mut ti) = (ideal.kp, ideal.kp / ideal.ki);
    for _ in 0..50 {
        let r = c_of(k, ti) - target;
        if r.norm() <= 1e-13 * target.norm() {
            break;
        }
        let (hk, ht) = (1e-7 * k, 1e-7 * ti);
        let dk = (c_of(k + hk, ti) - c_of(k, ti)) / hk;
        let dt = (c_of(k, ti + ht) - c_of(k, ti)) / ht;
        // 2x2 real system [Re dk, Re dt; Im dk, Im dt] [ak; at] = -[Re r; Im r]
        let det = dk.re * dt.im - dt.re * dk.im;
        if det.abs() < 1e-300 {
            break;
        }
        let ak = (-r.re * dt.im + dt.re * r.im) / det;
        let at = (-dk.re * r.im + r.re * dk.im) / det;
        k += ak;
        ti += at;
        if !(k > 0.0 && ti > 0.0) {
            return Err(Error::Unsupported(
                "with this derivative filter no PID with Ti = 4 Td meets the crossover and margin"
                    .into(),
            ));
        }
    }
    if (c_of(k, ti) - target).norm() > 1e-8 * target.norm() {
        return Err(Error::Numerical(
            "the filtered loop-shaping equations did not converge".into(),
        ));
    }
    let td = ti / 4.0;
    Pid::new(k, k / ti, k * td, td / n)
}

#[cfg(test)]
mod tests;
