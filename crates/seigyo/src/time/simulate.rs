//! Simulation of delay models: the input signal, the response with its dense output, `simulate*`, `step`,
//! `impulse` and the output grid (the method is described in the module [`crate::time`]).

use serde::Serialize;

use super::integrator::simulate_core;
use crate::error::{Error, Result};
use crate::tf::Tf;

/// The input signal.
#[derive(Clone, Debug)]
pub enum Input<'a> {
    /// Unit step at `t = 0`.
    Step,
    /// Samples `(t_k, u_k)`, linear between samples, held at the last value, zero before the first time.
    Samples {
        /// Increasing times (s).
        t: &'a [f64],
        /// Values.
        u: &'a [f64],
    },
    /// Samples `(t_k, u_k)` held from each time to the next (a zero-order hold, what a DAC outputs), held at
    /// the last value, zero before the first time. The jumps are simulated exactly (the sample times are
    /// nodes of the integrator, with left and right limits).
    Held {
        /// Increasing times (s).
        t: &'a [f64],
        /// Values.
        u: &'a [f64],
    },
}

impl Input<'_> {
    /// `u(t)`, right-continuous (`left = true`: the left limit).
    pub(super) fn at(&self, t: f64, left: bool) -> f64 {
        match self {
            Input::Step => {
                if t > 0.0 || (t == 0.0 && !left) {
                    1.0
                } else {
                    0.0
                }
            }
            Input::Samples { t: ts, u } => {
                if ts.is_empty() || t < ts[0] || (t == ts[0] && left) {
                    return 0.0;
                }
                let k = ts.partition_point(|&x| x <= t);
                if k >= ts.len() {
                    return u[ts.len() - 1];
                }
                let (t0, t1) = (ts[k - 1], ts[k]);
                u[k - 1] + (u[k] - u[k - 1]) * (t - t0) / (t1 - t0)
            }
            Input::Held { t: ts, u } => {
                if ts.is_empty() || t < ts[0] || (t == ts[0] && left) {
                    return 0.0;
                }
                let k = if left {
                    ts.partition_point(|&x| x < t)
                } else {
                    ts.partition_point(|&x| x <= t)
                };
                u[k.clamp(1, ts.len()) - 1]
            }
        }
    }
}

/// A simulated response, with its dense interpolant for grid-independent metrics.
#[derive(Clone, Debug, Serialize)]
pub struct Response {
    /// Output times (s).
    pub t: Vec<f64>,
    /// Output samples `y(t)` (right limits at jumps).
    pub y: Vec<f64>,
    /// Simulated horizon (s).
    pub horizon_s: f64,
    /// Number of internal steps taken (including breakpoint steps).
    pub internal_steps: usize,
    /// Breakpoints placed on the grid (times where a delay re-emits a discontinuity).
    pub breakpoints: usize,
    /// Estimated largest error of the samples (Richardson: the same simulation with every internal step
    /// halved, see [`simulate_refined`]); `None` when not estimated.
    pub error_estimate: Option<f64>,
    #[serde(skip)]
    pub(super) dense: Dense,
}

#[derive(Clone, Debug, Default)]
pub(super) struct Dense {
    /// Per internal node: time, output right limit; per step: output at the three interior nodes
    /// (s = h/3, 2h/3) and the left limit at the end, for cubic interpolation of y.
    pub(super) t: Vec<f64>,
    /// Cubic coefficients of y on each step in the local variable sigma in [0, 1].
    pub(super) yc: Vec<[f64; 4]>,
}

impl Response {
    /// A response from output samples `(t, y)` and the simulator's per-step cubics on `nodes` (see
    /// [`crate::sim::StepCubics`]), for the metrics; `error_estimate` its stated accuracy.
    pub(crate) fn from_cubics(
        t: Vec<f64>,
        y: Vec<f64>,
        nodes: Vec<f64>,
        yc: Vec<[f64; 4]>,
        error_estimate: Option<f64>,
    ) -> Response {
        Response {
            horizon_s: t.last().copied().unwrap_or(0.0),
            internal_steps: yc.len(),
            breakpoints: 0,
            error_estimate,
            dense: Dense { t: nodes, yc },
            t,
            y,
        }
    }

    /// `y(t)` at any time inside the horizon, from the per-step cubics (accuracy of the simulation).
    pub fn eval(&self, t: f64) -> f64 {
        let d = &self.dense;
        if d.t.len() < 2 || t <= d.t[0] {
            return self.y.first().copied().unwrap_or(0.0);
        }
        let k =
            d.t.partition_point(|&x| x <= t)
                .saturating_sub(1)
                .min(d.yc.len() - 1);
        let h = d.t[k + 1] - d.t[k];
        let s = ((t - d.t[k]) / h).clamp(0.0, 1.0);
        let c = d.yc[k];
        c[0] + s * (c[1] + s * (c[2] + s * c[3]))
    }

    /// Internal node times (the steps of the dense interpolant).
    pub fn nodes(&self) -> &[f64] {
        &self.dense.t
    }
}

/// Simulates `g` for the input on the output times `t_out` (increasing, from 0). The internal step is at
/// most `h_max` (default: horizon/2000), at most the smallest delay, and short enough for the fastest mode
/// (`0.2/|p|` for the largest pole magnitude of the undelayed denominator). Between breakpoints the steps are
/// uniform; the output samples are read from the per-step cubics of `y`.
pub fn simulate(g: &Tf, input: &Input<'_>, t_out: &[f64], h_max: Option<f64>) -> Result<Response> {
    let mut r = simulate_many(&[g], input, t_out, h_max)?;
    Ok(r.swap_remove(0))
}

/// [`simulate`] for several transfer functions with one common denominator (the responses of one loop that
/// share its characteristic equation), in one pass: one realization, one history, one set of steps.
pub fn simulate_many(
    gs: &[&Tf],
    input: &Input<'_>,
    t_out: &[f64],
    h_max: Option<f64>,
) -> Result<Vec<Response>> {
    simulate_core(gs, input, t_out, h_max, 1.0)
}

/// Relative accuracy [`simulate_refined`] aims at: the Richardson estimate of every sample's error at most
/// this fraction of the response's largest magnitude.
pub const TARGET_REL_ERROR: f64 = 1e-9;

/// [`simulate_many`] with an error estimate: the simulation is repeated with every internal step halved
/// (up to five times) until `max_i |y_h(t_i) - y_{h/2}(t_i)|` is at most [`TARGET_REL_ERROR`] times
/// `max_i |y(t_i)|`. That difference is the estimate reported: the method is `O(h^4)`, so the finer
/// solution's error is about 1/15 of it (Richardson), and the factor 15 is kept as a safety margin for the
/// dense output between samples and for steps not yet in the asymptotic regime (the differential test
/// `simulation_matches_method_of_steps_reference` checks that the true error stays below it). The finer solution is returned with [`Response::error_estimate`] set (`None` when the
/// step limit prevented a comparison).
pub fn simulate_refined(
    gs: &[&Tf],
    input: &Input<'_>,
    t_out: &[f64],
    h_max: Option<f64>,
) -> Result<Vec<Response>> {
    let mut prev = simulate_core(gs, input, t_out, h_max, 1.0)?;
    let mut refine = 1.0;
    for _ in 0..5 {
        refine *= 2.0;
        let next = match simulate_core(gs, input, t_out, h_max, refine) {
            Ok(v) => v,
            Err(Error::InvalidInput(_)) => break,
            Err(e) => return Err(e),
        };
        if next[0].internal_steps <= prev[0].internal_steps {
            break;
        }
        let mut done = true;
        let mut next = next;
        for (a, b) in prev.iter().zip(next.iter_mut()) {
            let est =
                a.y.iter()
                    .zip(&b.y)
                    .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            let scale = b.y.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            b.error_estimate = Some(est);
            if est.is_nan() || est > TARGET_REL_ERROR * scale {
                done = false;
            }
        }
        prev = next;
        if done {
            break;
        }
    }
    Ok(prev)
}

/// `n` equally spaced times from 0 to `horizon`.
pub fn time_grid(horizon: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| horizon * i as f64 / (n - 1) as f64)
        .collect()
}

/// Unit step response on `n` points up to `horizon`, refined until its error estimate is at most
/// [`TARGET_REL_ERROR`] of its peak ([`simulate_refined`]).
///
/// ```
/// // The step response of 1/(s + 1) is 1 - e^{-t}; with a delay of 0.5 s it starts 0.5 s later.
/// let r = seigyo::time::step(&"1/(s+1)".parse()?, 5.0, 51)?;
/// assert!((r.eval(1.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-7);
/// let r = seigyo::time::step(&"exp(-0.5*s)/(s+1)".parse()?, 5.0, 51)?;
/// assert!(r.eval(0.4).abs() < 1e-15 && (r.eval(1.5) - (1.0 - (-1.0f64).exp())).abs() < 1e-7);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn step(g: &Tf, horizon: f64, n: usize) -> Result<Response> {
    check_horizon(horizon, n)?;
    let mut r = simulate_refined(&[g], &Input::Step, &time_grid(horizon, n), None)?;
    Ok(r.swap_remove(0))
}

/// Impulse response: the step response of `s G(s)`. A model with a direct feedthrough has an impulse of
/// weight `G(inf)` at `t = 0` (and at its delays), which is refused here with that explanation.
pub fn impulse(g: &Tf, horizon: f64, n: usize) -> Result<Response> {
    check_horizon(horizon, n)?;
    if !g.is_strictly_proper() {
        return Err(Error::Unsupported(format!(
            "the model {g} has a direct feedthrough: its impulse response contains Dirac impulses; use a strictly proper model"
        )));
    }
    let sg = g.mul(&Tf::s())?;
    simulate(&sg, &Input::Step, &time_grid(horizon, n), None)
}

pub(super) fn check_horizon(horizon: f64, n: usize) -> Result<()> {
    if !(horizon.is_finite() && horizon > 0.0) {
        return Err(Error::InvalidInput(format!(
            "the horizon must be a positive time, got {horizon}"
        )));
    }
    if !(2..=10_000_000).contains(&n) {
        return Err(Error::InvalidInput(format!(
            "the number of points must be between 2 and 1e7, got {n}"
        )));
    }
    Ok(())
}
