//! Time responses with exact delays: step, impulse and arbitrary inputs of models with input, output and
//! internal delays, without any Padé approximation.
//!
//! Method. The model is put in its linear-fractional form ([`DelaySs`]): `x' = A x + B [u; w]`,
//! `[y; z] = C x + D [u; w]`, `w_i(t) = z_i(t - tau_i)`. Time advances on a grid that contains every output
//! time and every *breakpoint* `t = sum_i n_i tau_i` where the delays re-emit the input's discontinuity
//! (all of them for neutral loops, where the jumps never smooth out; sums of up to six delays for
//! retarded ones, after which the jump sits in the sixth derivative). No step is longer than the smallest
//! delay, so every delayed value is already known. On each step the inputs `[u; w]` are a cubic through
//! four nodes (delayed values read from the stored solution: states by cubic Hermite interpolation, delayed
//! channels from their stored cubics), and the state is advanced *exactly* for that cubic input:
//! `x(h) = e^{Ah} x(0) + sum_m Gamma_m d_m`, with `e^{Ah}` and `Gamma_m = int_0^h e^{A(h-s)} B s^m/m! ds` from
//! one matrix exponential of an augmented matrix (Van Loan, IEEE TAC 23, 1978). The local error is that of
//! cubic interpolation of smooth signals, `O(h^4)`; stiffness costs nothing. The grid is graded: after each
//! hard node the step resolves the fast modes (`0.1/|p|`) only until they have decayed, so a transient
//! 1e8 times faster than the horizon is resolved in a few dozen steps. [`simulate_refined`] (used by
//! [`step`] and the step analyses) halves every step until two solutions agree to [`TARGET_REL_ERROR`] of
//! the peak and reports the difference as [`Response::error_estimate`]; the differential test
//! `tests/diff_time.rs` checks it against the delay-operator series (the method of steps in closed form).
//!
//! An improper model (an ideal derivative acting on a step) is refused: its response contains impulses.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::linalg::{self, Mat};
use crate::ss::DelaySs;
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
}

impl Input<'_> {
    /// `u(t)`, right-continuous (`left = true`: the left limit).
    fn at(&self, t: f64, left: bool) -> f64 {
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
    dense: Dense,
}

#[derive(Clone, Debug, Default)]
struct Dense {
    /// Per internal node: time, output right limit; per step: output at the three interior nodes
    /// (s = h/3, 2h/3) and the left limit at the end, for cubic interpolation of y.
    t: Vec<f64>,
    /// Cubic coefficients of y on each step in the local variable sigma in [0, 1].
    yc: Vec<[f64; 4]>,
}

impl Response {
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

/// Inverse Vandermonde for nodes sigma = 0, 1/3, 2/3, 1: maps node values to coefficients of 1, s, s^2, s^3.
const VINV: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [-5.5, 9.0, -4.5, 1.0],
    [9.0, -22.5, 18.0, -4.5],
    [-4.5, 13.5, -13.5, 4.5],
];

fn cubic(v: [f64; 4]) -> [f64; 4] {
    let mut c = [0.0; 4];
    for m in 0..4 {
        c[m] = VINV[m][0] * v[0] + VINV[m][1] * v[1] + VINV[m][2] * v[2] + VINV[m][3] * v[3];
    }
    c
}

/// Step transition matrices for one step length: `Phi` (n×n) and `Gamma_m` (n×ni each), row-major.
struct Stepper {
    phi: Vec<f64>,
    /// For node `j` (sigma = 0, 1/3, 2/3, 1): `sum_m Gamma_m m!/h^m VINV[m][j]`, so that
    /// `x(h) = Phi x(0) + sum_j G_j v_j` for the cubic through the node values `v_j`.
    gn: [Vec<f64>; 4],
}

struct Sys {
    n: usize,
    ni: usize, // 1 + nd
    nd: usize,
    no: usize, // outputs y
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>, // (no + nd) × n
    d: Vec<f64>, // (no + nd) × (1 + nd)
    tau: Vec<f64>,
}

impl Sys {
    fn from(ss: &DelaySs) -> Sys {
        let p = &ss.p;
        let (n, ni) = (p.nstates(), p.ninputs());
        let flat = |m: &Mat<f64>| -> Vec<f64> {
            let mut v = Vec::with_capacity(m.nrows() * m.ncols());
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    v.push(m[(i, j)]);
                }
            }
            v
        };
        Sys {
            n,
            ni,
            nd: ni - 1,
            no: ss.outputs,
            a: flat(p.a_mat()),
            b: flat(p.b_mat()),
            c: flat(p.c_mat()),
            d: flat(p.d_mat()),
            tau: ss.tau.clone(),
        }
    }

    fn stepper(&self, h: f64) -> Result<Stepper> {
        let (n, ni) = (self.n, self.ni);
        let dim = n + 4 * ni;
        let mut m = vec![0.0; dim * dim];
        for i in 0..n {
            for j in 0..n {
                m[i * dim + j] = self.a[i * n + j] * h;
            }
            for j in 0..ni {
                m[i * dim + n + j] = self.b[i * ni + j] * h;
            }
        }
        for blk in 0..3 {
            for j in 0..ni {
                m[(n + blk * ni + j) * dim + n + (blk + 1) * ni + j] = h;
            }
        }
        let ev = linalg::expm_small(&m, dim)?;
        let e = |i: usize, j: usize| ev[i * dim + j];
        let mut phi = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                phi[i * n + j] = e(i, j);
            }
        }
        let gam: [Vec<f64>; 4] = core::array::from_fn(|blk| {
            let mut g = vec![0.0; n * ni];
            for i in 0..n {
                for j in 0..ni {
                    g[i * ni + j] = e(i, n + blk * ni + j);
                }
            }
            g
        });
        let fact = [1.0, 1.0 / h, 2.0 / (h * h), 6.0 / (h * h * h)];
        let gn: [Vec<f64>; 4] = core::array::from_fn(|node| {
            (0..n * ni)
                .map(|idx| (0..4).map(|m| gam[m][idx] * fact[m] * VINV[m][node]).sum())
                .collect()
        });
        Ok(Stepper { phi, gn })
    }
}

/// Most internal steps a simulation may take.
pub const MAX_STEPS: usize = 2_000_000;
/// Most breakpoints placed on the grid.
pub const MAX_BREAKPOINTS: usize = 20_000;

fn breakpoints(tau: &[f64], horizon: f64, neutral: bool) -> Vec<f64> {
    let mut d: Vec<f64> = tau.iter().cloned().filter(|t| *t > 0.0).collect();
    d.sort_by(f64::total_cmp);
    d.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs());
    let max_order = if neutral { usize::MAX } else { 6 };
    let mut out = vec![0.0];
    let mut frontier = vec![0.0];
    let mut order = 0;
    while !frontier.is_empty() && order < max_order && out.len() < MAX_BREAKPOINTS {
        order += 1;
        let mut next = Vec::new();
        for &b in &frontier {
            for &t in &d {
                let v = b + t;
                if v < horizon {
                    next.push(v);
                }
            }
        }
        next.sort_by(f64::total_cmp);
        next.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(1.0));
        out.extend(next.iter().cloned());
        frontier = next;
        if out.len() > MAX_BREAKPOINTS {
            break;
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(1.0));
    out.truncate(MAX_BREAKPOINTS);
    out
}

/// The stored solution: node times and, per step and delay channel, the cubic (in the local variable
/// `sigma` in [0, 1]) through the channel's output `z` at the step's four nodes. A delayed value is one
/// cubic evaluation; `z` is smooth inside a step because no breakpoint lies inside one.
struct History {
    grid: Vec<f64>,
    zc: Vec<[f64; 4]>,
}

fn hermite_weights(s: f64) -> (f64, f64, f64, f64) {
    (
        (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
        s * (1.0 - s) * (1.0 - s),
        s * s * (3.0 - 2.0 * s),
        s * s * (s - 1.0),
    )
}

#[inline]
fn eval_cubic(c: &[f64; 4], s: f64) -> f64 {
    c[0] + s * (c[1] + s * (c[2] + s * c[3]))
}

impl History {
    /// `z_ch(t)` (`t` in the past), right limit or left limit (`left`). Times within `snap` of a node are
    /// that node: a jump re-emitted by a delay lands on the breakpoint placed for it even when
    /// `0.3 + 0.3 + 0.3` and `0.9` differ in the last bit.
    #[inline]
    fn lookup(
        &self,
        nd: usize,
        steps_done: usize,
        cur: &mut usize,
        ch: usize,
        t: f64,
        left: bool,
        snap: f64,
    ) -> f64 {
        if t < -snap || (t <= snap && left) || steps_done == 0 {
            return 0.0;
        }
        let g = &self.grid;
        let mut k = (*cur).min(steps_done - 1);
        while k + 1 < steps_done {
            let end = g[k + 1];
            if t > end + snap || (!left && t >= end - snap) {
                k += 1;
            } else {
                break;
            }
        }
        while k > 0 {
            let start = g[k];
            if t < start - snap || (left && t <= start + snap) {
                k -= 1;
            } else {
                break;
            }
        }
        *cur = k;
        let s = ((t.max(0.0) - g[k]) / (g[k + 1] - g[k])).clamp(0.0, 1.0);
        let s = if s * (g[k + 1] - g[k]) <= snap {
            0.0
        } else if (1.0 - s) * (g[k + 1] - g[k]) <= snap {
            1.0
        } else {
            s
        };
        eval_cubic(&self.zc[k * nd + ch], s)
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

fn simulate_core(
    gs: &[&Tf],
    input: &Input<'_>,
    t_out: &[f64],
    h_max: Option<f64>,
    refine: f64,
) -> Result<Vec<Response>> {
    let Some(g) = gs.first().copied() else {
        return Err(Error::InvalidInput("no model to simulate".into()));
    };
    if t_out.len() < 2 {
        return Err(Error::InvalidInput(
            "a simulation needs at least two output times".into(),
        ));
    }
    if t_out.iter().any(|t| !t.is_finite())
        || t_out.windows(2).any(|w| w[1] <= w[0])
        || t_out[0] < 0.0
    {
        return Err(Error::InvalidInput(
            "output times must be finite, nonnegative and increasing".into(),
        ));
    }
    for gk in gs {
        if !gk.is_proper() {
            return Err(Error::Unsupported(format!(
                "the model {gk} is improper: its response to a step contains impulses (an ideal derivative acting on a step); add a derivative filter, e.g. Td*s/(Td/N*s + 1)"
            )));
        }
    }
    let lft = DelaySs::from_tfs(gs)?;
    let sys = Sys::from(&lft);
    let no = sys.no;
    let horizon = *t_out.last().unwrap_or(&0.0);
    if !(horizon > 0.0) {
        return Err(Error::InvalidInput("the horizon must be positive".into()));
    }
    let (n, ni, nd) = (sys.n, sys.ni, sys.nd);
    // A delay channel whose output is the external input alone (an input or output delay, not a loop) is
    // read from the input directly: it needs no stored history, and its delay does not bound the step.
    let input_only: Vec<bool> = (0..nd)
        .map(|ch| {
            let row = no + ch;
            sys.c[row * n..(row + 1) * n].iter().all(|v| *v == 0.0)
                && (0..nd).all(|j| sys.d[row * ni + 1 + j] == 0.0)
        })
        .collect();
    let tau_min = sys
        .tau
        .iter()
        .zip(&input_only)
        .filter(|(t, io)| **t > 0.0 && !**io)
        .map(|(t, _)| *t)
        .fold(f64::INFINITY, f64::min);
    let div = refine.max(1.0);
    let mut hglob = h_max.unwrap_or(horizon / 500.0).min(horizon / 50.0);
    if tau_min.is_finite() {
        hglob = hglob.min(tau_min);
    }
    hglob /= div;
    // Fast modes: a pole p of the undelayed denominator limits the step to 0.1/|p| until it has decayed
    // (40/|Re p| after the last hard node, e^-40 ~ 4e-18); an undamped or growing mode limits it always.
    // After that the step grows by at most a factor 2 per step up to the slow limit, so a stiff transient
    // costs a few dozen steps per hard node whatever the horizon.
    let fast: Vec<(f64, f64)> = g.den().terms()[0]
        .1
        .roots()
        .map(|r| {
            r.iter()
                .filter(|z| z.norm() > 0.0)
                .map(|z| {
                    let until = if z.re < 0.0 {
                        40.0 / -z.re
                    } else {
                        f64::INFINITY
                    };
                    (0.1 / z.norm() / div, until)
                })
                .filter(|(c, _)| *c < hglob)
                .collect()
        })
        .unwrap_or_default();
    let h_floor = horizon / MAX_STEPS as f64;
    // A transient cap (a mode that decays within the horizon) costs a bounded number of steps per hard node
    // and is honoured exactly; a persistent one and the slow limit are floored so that the step count stays
    // bounded, and if the transients alone exceed the limit every cap is floored (the refinement then
    // reports no error estimate).
    let cap_at = |tl: f64, floor_all: bool| -> f64 {
        fast.iter()
            .filter(|(_, until)| tl < *until)
            .fold(hglob.max(h_floor), |m, (c, until)| {
                m.min(if floor_all || *until >= horizon {
                    c.max(h_floor)
                } else {
                    *c
                })
            })
    };
    let neutral = (0..nd).any(|i| (0..nd).any(|j| sys.d[(no + i) * ni + 1 + j] != 0.0));
    let snap = 1e-11 * horizon;
    // Hard nodes: 0, breakpoints, input sample times, the horizon.
    let bps = breakpoints(&sys.tau, horizon, neutral);
    let nbp = bps.len();
    let mut hard: Vec<f64> = bps;
    hard.push(horizon);
    if let Input::Samples { t, .. } = input {
        hard.extend(t.iter().cloned().filter(|x| *x > 0.0 && *x < horizon));
    }
    hard.sort_by(f64::total_cmp);
    hard.dedup_by(|a, b| (*a - *b).abs() <= snap);
    // Graded grid: in each segment between hard nodes, steps limited by the live fast modes and growing by at
    // most 2 per step, then uniform steps up to the next hard node.
    let build = |floor_all: bool| -> Option<(Vec<f64>, Vec<f64>)> {
        let mut grid = Vec::with_capacity((horizon / hglob).min(1e7) as usize + hard.len() + 2);
        let mut hs: Vec<f64> = Vec::with_capacity(grid.capacity());
        grid.push(hard[0]);
        for w in hard.windows(2) {
            let (a, b) = (w[0], w[1]);
            let mut t = a;
            let mut hp = f64::INFINITY;
            loop {
                let cap = cap_at(t - a, floor_all);
                let h = cap.min(2.0 * hp);
                let rem = b - t;
                if rem <= h * (1.0 + 1e-9) {
                    break;
                }
                if h >= cap_at(b - a, floor_all) * (1.0 - 1e-12) {
                    break;
                }
                t += h;
                grid.push(t);
                hs.push(h);
                hp = h;
                if grid.len() > MAX_STEPS {
                    return None;
                }
            }
            let len = b - t;
            let hu = cap_at(t - a, floor_all).min(2.0 * hp);
            let m = ((len / hu) * (1.0 - 1e-12)).ceil().max(1.0);
            if grid.len() as f64 + m > MAX_STEPS as f64 {
                return None;
            }
            let m = m as usize;
            for i in 1..m {
                grid.push(t + len * i as f64 / m as f64);
            }
            grid.push(b);
            hs.extend(std::iter::repeat_n(len / m as f64, m));
        }
        Some((grid, hs))
    };
    let Some((grid, hs)) = build(false).or_else(|| build(true)) else {
        return Err(Error::InvalidInput(format!(
            "the simulation would need more than {MAX_STEPS} steps: shorten the horizon"
        )));
    };
    let steps = grid.len() - 1;
    let mut hist = History {
        grid,
        zc: vec![[0.0; 4]; steps * nd],
    };
    // Node-major work arrays: xn[j] and vn[j] are the states and inputs at node j of the current step.
    // An input-only channel: `z = D_zu u`, delayed exactly (a time within `snap` of the input's start is it).
    let input_delayed = |ch: usize, t: f64, left: bool| -> f64 {
        let td = t - sys.tau[ch];
        let td = if td.abs() <= snap { 0.0 } else { td };
        sys.d[(no + ch) * ni] * input.at(td, left)
    };
    let mut xn: [Vec<f64>; 4] = core::array::from_fn(|_| vec![0.0; n]);
    let mut vn: [Vec<f64>; 4] = core::array::from_fn(|_| vec![0.0; ni]);
    let mut dx0 = vec![0.0; n];
    let mut dx1 = vec![0.0; n];
    let mut ycs: Vec<Vec<[f64; 4]>> = (0..no).map(|_| Vec::with_capacity(steps)).collect();
    let mut cache: Vec<Stepper> = Vec::new();
    let mut cache_ix: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    let mut cursors = vec![0usize; nd * 4];
    let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
    let hw = [hermite_weights(1.0 / 3.0), hermite_weights(2.0 / 3.0)];
    for k in 0..steps {
        let hk = hs[k];
        let st_idx = match cache_ix.get(&hk.to_bits()) {
            Some(i) => *i,
            None => {
                cache.push(sys.stepper(hk)?);
                cache_ix.insert(hk.to_bits(), cache.len() - 1);
                cache.len() - 1
            }
        };
        let t0 = hist.grid[k];
        let t1 = hist.grid[k + 1];
        let h = t1 - t0;
        for (j, sg) in [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().enumerate() {
            let left = j == 3;
            let t = if j == 3 { t1 } else { t0 + sg * h };
            let v = &mut vn[j];
            v[0] = input.at(t, left);
            for ch in 0..nd {
                if input_only[ch] {
                    v[1 + ch] = input_delayed(ch, t, left);
                    continue;
                }
                v[1 + ch] = hist.lookup(
                    nd,
                    k,
                    &mut cursors[ch * 4 + j],
                    ch,
                    t - sys.tau[ch],
                    left,
                    snap,
                );
            }
        }
        let stp = &cache[st_idx];
        // x(h) = Phi x(0) + sum_j G_j v_j
        {
            let (head, tail) = xn.split_at_mut(3);
            let x = &head[0];
            let x1 = &mut tail[0];
            for (i, x1i) in x1.iter_mut().enumerate() {
                let mut acc = dot(&stp.phi[i * n..(i + 1) * n], x);
                for (j, vj) in vn.iter().enumerate() {
                    acc += dot(&stp.gn[j][i * ni..(i + 1) * ni], vj);
                }
                *x1i = acc;
            }
        }
        if !xn[3].iter().all(|v| v.is_finite()) {
            return Err(Error::Numerical(format!(
                "the response left the range of f64 at t = {t0:.6e} s (it grows without bound if the system is \
                 unstable; a stable one overflows only through huge gains or transients)"
            )));
        }
        for i in 0..n {
            let arow = &sys.a[i * n..(i + 1) * n];
            let brow = &sys.b[i * ni..(i + 1) * ni];
            dx0[i] = dot(arow, &xn[0]) + dot(brow, &vn[0]);
            dx1[i] = dot(arow, &xn[3]) + dot(brow, &vn[3]);
        }
        // Interior states by cubic Hermite interpolation.
        for (jj, &(h00, h10, h01, h11)) in hw.iter().enumerate() {
            let (lo, hi) = xn.split_at_mut(jj + 1);
            let x = &lo[0];
            let (mid, end) = hi.split_at_mut(2 - jj);
            let target = &mut mid[0];
            let x1 = &end[0];
            for q in 0..n {
                target[q] = h00 * x[q] + h10 * h * dx0[q] + h01 * x1[q] + h11 * h * dx1[q];
            }
        }
        // Outputs y (rows 0..no) and z (rows no..) at the four nodes, as cubics.
        for row in 0..no + nd {
            let crow = &sys.c[row * n..(row + 1) * n];
            let drow = &sys.d[row * ni..(row + 1) * ni];
            let v = [
                dot(crow, &xn[0]) + dot(drow, &vn[0]),
                dot(crow, &xn[1]) + dot(drow, &vn[1]),
                dot(crow, &xn[2]) + dot(drow, &vn[2]),
                dot(crow, &xn[3]) + dot(drow, &vn[3]),
            ];
            if row < no {
                ycs[row].push(cubic(v));
            } else {
                hist.zc[k * nd + row - no] = cubic(v);
            }
        }
        xn.swap(0, 3);
    }
    let x = &xn[0];
    // The last sample is a right limit too: a jump re-emitted exactly at the horizon is included.
    let t_end = hist.grid[steps];
    let mut delayed_end = vec![0.0; nd];
    for (ch, de) in delayed_end.iter_mut().enumerate() {
        if input_only[ch] {
            *de = input_delayed(ch, t_end, false);
        } else if (0..no).any(|r| sys.d[r * ni + 1 + ch] != 0.0) {
            *de = hist.lookup(
                nd,
                steps,
                &mut cursors[ch * 4],
                ch,
                t_end - sys.tau[ch],
                false,
                snap,
            );
        }
    }
    let u_end = input.at(t_end, false);
    let grid = hist.grid;
    let mut out = Vec::with_capacity(no);
    for (r, yc) in ycs.into_iter().enumerate() {
        let mut y_end = u_end * sys.d[r * ni];
        for q in 0..n {
            y_end += sys.c[r * n + q] * x[q];
        }
        for (ch, de) in delayed_end.iter().enumerate() {
            y_end += sys.d[r * ni + 1 + ch] * de;
        }
        // Output samples from the step cubics (right-continuous; the end from its right limit).
        let mut y = Vec::with_capacity(t_out.len());
        let mut k = 0usize;
        for &t in t_out {
            if t >= t_end - snap {
                y.push(y_end);
                continue;
            }
            while k + 1 < steps && t >= grid[k + 1] - snap {
                k += 1;
            }
            let hk = grid[k + 1] - grid[k];
            let s = ((t - grid[k]) / hk).clamp(0.0, 1.0);
            let c = yc[k];
            y.push(if (t - grid[k]).abs() <= snap {
                c[0]
            } else {
                c[0] + s * (c[1] + s * (c[2] + s * c[3]))
            });
        }
        out.push(Response {
            t: t_out.to_vec(),
            y,
            horizon_s: horizon,
            internal_steps: steps,
            breakpoints: nbp,
            error_estimate: None,
            dense: Dense {
                t: grid.clone(),
                yc,
            },
        });
    }
    Ok(out)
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

fn check_horizon(horizon: f64, n: usize) -> Result<()> {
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

#[cfg(test)]
mod tests;

// -------------------------------------------------------------------------------------------------------
// Step metrics
// -------------------------------------------------------------------------------------------------------

/// Options of [`step_info`]: the conventions' defaults are a 2 % band, 10–90 % rise and a unit reference.
#[derive(Clone, Copy, Debug)]
pub struct StepOptions {
    /// Settling band as a fraction of `|yss - y0|` (0.02 = 2 %).
    pub settling_band: f64,
    /// Rise thresholds (fractions of the move).
    pub rise: (f64, f64),
    /// The reference `r` the error integrals are measured against, `e = r - y`: 1 for a unit reference step,
    /// 0 for a disturbance step (the output should stay at 0, `e = -y`).
    pub reference: f64,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            settling_band: 0.02,
            rise: (0.1, 0.9),
            reference: 1.0,
        }
    }
}

impl StepOptions {
    /// Checks the definitions (the one check of the CLI, design files and the studio): a finite reference,
    /// a settling band in `(0, 1)`, rise thresholds `0 <= lo < hi <= 1`.
    pub fn validate(&self) -> Result<()> {
        if !self.reference.is_finite() {
            return Err(Error::InvalidInput(format!(
                "the reference of the error integrals must be finite, got {}",
                self.reference
            )));
        }
        if !(self.settling_band > 0.0 && self.settling_band < 1.0) {
            return Err(Error::InvalidInput(format!(
                "the settling band must be in (0, 1), got {}",
                self.settling_band
            )));
        }
        if !(self.rise.0 >= 0.0 && self.rise.0 < self.rise.1 && self.rise.1 <= 1.0) {
            return Err(Error::InvalidInput(format!(
                "rise thresholds must satisfy 0 <= lo < hi <= 1, got {},{}",
                self.rise.0, self.rise.1
            )));
        }
        Ok(())
    }

    /// These options for a disturbance step: error integrals of `e = 0 - y`.
    pub fn for_disturbance(&self) -> StepOptions {
        StepOptions {
            reference: 0.0,
            ..*self
        }
    }
}

/// Step-response metrics as the conventions define them (`stepinfo`). `None` is JSON `null`: a value that
/// does not exist (no settling within the horizon, an unstable response, no move to measure).
///
/// Definitions (docs/conventions.md, "Step-response metrics"; the same as MATLAB's `stepinfo` for a model,
/// which measures from `yinit = 0`, the value before the step, to `yfinal`, the steady-state value, with
/// overshoot `100 (ymax - yfinal)/(yfinal - yinit)`): `y0 = y(0-) = 0` (the model is at rest before the step,
/// so a biproper model's jump `y(0+) = G(inf)` is part of the move), `yss` the DC gain, the normalised
/// response `r(t) = (y - y0)/(yss - y0)`. Crossing times are found on the simulation's dense output by
/// bisection, the peak and the undershoot by golden section around the best node, the error integrals exactly
/// on each step's cubic (split at its sign changes): none depends on the horizon or on the output grid once
/// the response has settled. A response that returns to its initial value (`yss = y0`: a disturbance
/// rejected by integral action) has no rise or overshoot; its peak is the largest deviation and its settling
/// time the last time `|y - yss|` leaves `band` times that deviation (MATLAB's older definition: a fraction
/// of the peak error).
#[derive(Clone, Debug, Serialize)]
pub struct StepInfo {
    /// From the first crossing of `y0 + lo (yss - y0)` to the first crossing of `y0 + hi (yss - y0)` (s).
    pub rise_time: Option<f64>,
    /// The last time `|y - yss|` leaves `band |yss - y0|` (s).
    pub settling_time: Option<f64>,
    /// `100 (max r - 1)` for the normalised response `r = (y - y0)/(yss - y0)`, at least 0.
    pub overshoot_pct: Option<f64>,
    /// `100 max(-r)`: an initial move opposite to `yss`, at least 0.
    pub undershoot_pct: Option<f64>,
    /// `y` at the largest `r` (the extreme value in the direction of the move).
    pub peak: Option<f64>,
    /// When it occurs (s).
    pub peak_time: Option<f64>,
    /// `yss`: the DC gain of a stable model.
    pub steady_state: Option<f64>,
    /// `r - yss` for the reference `r` of [`StepOptions::reference`].
    pub steady_state_error: Option<f64>,
    /// `int |e| dt`, `e = r - y` ([`StepOptions::reference`]), over the horizon.
    pub iae: Option<f64>,
    /// `int e^2 dt`.
    pub ise: Option<f64>,
    /// `int t |e| dt`.
    pub itae: Option<f64>,
    /// The reference `r` of the error integrals.
    pub reference: f64,
    /// The simulated horizon (s).
    pub horizon_s: f64,
    /// The verdict on the model's stability (from its characteristic roots).
    pub stable: bool,
    /// Notes (why a value is missing).
    pub notes: Vec<String>,
}

/// The crossing of zero by `f` in `[a, b]` (`b` if `f` does not change sign there), by the shared root
/// refinement of [`crate::freq`].
fn refine_crossing(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (fa, fb) = (f(a), f(b));
    if fa == 0.0 {
        return a;
    }
    if fa * fb > 0.0 {
        return b;
    }
    crate::freq::bisect(f, a, b)
}

/// The largest value of `f` over the nodes, refined by golden section between the neighbours of the best
/// node (kept only if it improves on the node): `(t, f(t))`.
fn peak_near(nodes: &[f64], f: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let (mut ib, mut best) = (0usize, f64::NEG_INFINITY);
    for (k, &t) in nodes.iter().enumerate() {
        let v = f(t);
        if v > best {
            best = v;
            ib = k;
        }
    }
    let mut out = (nodes[ib], best);
    if nodes.len() >= 2 {
        let lo = nodes[ib.saturating_sub(1)];
        let hi = nodes[(ib + 1).min(nodes.len() - 1)];
        if hi > lo {
            let (tm, vm) = crate::freq::refine_peak(f, lo, hi);
            if vm > best {
                out = (tm, vm);
            }
        }
    }
    out
}

/// `int_a^b sum_m c_m s^m ds`.
fn poly_integral(c: &[f64], a: f64, b: f64) -> f64 {
    let (mut pa, mut pb, mut acc) = (a, b, 0.0);
    for (m, cm) in c.iter().enumerate() {
        acc += cm * (pb - pa) / (m + 1) as f64;
        pa *= a;
        pb *= b;
    }
    acc
}

/// `(int |e|, int e^2, int t |e|)` over one step `[t0, t0 + h]` on which `e(sigma) = sum_m e_m sigma^m`,
/// `sigma = (t - t0)/h`: exact for the cubic, `|e|` split at its sign changes (located on 16 subintervals and
/// refined by bisection).
fn step_integrals(e: [f64; 4], t0: f64, h: f64) -> (f64, f64, f64) {
    let ev = |s: f64| e[0] + s * (e[1] + s * (e[2] + s * e[3]));
    let mut cuts = vec![0.0];
    let mut prev = ev(0.0);
    for i in 1..=16 {
        let s = i as f64 / 16.0;
        let v = ev(s);
        if prev * v < 0.0 {
            cuts.push(crate::freq::bisect(&ev, (i - 1) as f64 / 16.0, s));
        }
        prev = v;
    }
    cuts.push(1.0);
    // t e(sigma) = (t0 + h sigma) e(sigma)
    let mut te = [0.0; 5];
    for m in 0..4 {
        te[m] += t0 * e[m];
        te[m + 1] += h * e[m];
    }
    let mut sq = [0.0; 7];
    for i in 0..4 {
        for j in 0..4 {
            sq[i + j] += e[i] * e[j];
        }
    }
    let (mut iae, mut itae) = (0.0, 0.0);
    for w in cuts.windows(2) {
        iae += poly_integral(&e, w[0], w[1]).abs();
        itae += poly_integral(&te, w[0], w[1]).abs();
    }
    (h * iae, h * poly_integral(&sq, 0.0, 1.0), h * itae)
}

/// Metrics of a simulated unit-step response with final value `yss` (`None`: the response does not settle
/// to a finite value, e.g. an integrator), for a model whose stability verdict is `stable`, with the
/// definitions of [`StepInfo`].
pub fn step_info(r: &Response, yss: Option<f64>, stable: bool, opt: &StepOptions) -> StepInfo {
    let horizon = r.horizon_s;
    let nodes = r.nodes();
    let reference = opt.reference;
    let mut notes = Vec::new();
    // Steps on which |e| stays below the simulation's accuracy (its error estimate, at least 1e-14 of the
    // peak) are noise, not error: skipped, so that rounding in a long settled tail does not accumulate into
    // the ITAE (t |e| with t up to the horizon).
    let ypk = r.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let noise = r.error_estimate.unwrap_or(0.0).max(1e-14 * ypk);
    let (mut iae, mut ise, mut itae) = (0.0, 0.0, 0.0);
    for (k, c) in r
        .dense
        .yc
        .iter()
        .enumerate()
        .take(nodes.len().saturating_sub(1))
    {
        let (a, b) = (nodes[k], nodes[k + 1]);
        let e = [reference - c[0], -c[1], -c[2], -c[3]];
        if e.iter().map(|v| v.abs()).sum::<f64>() <= noise {
            continue;
        }
        let (i1, i2, i3) = step_integrals(e, a, b - a);
        iae += i1;
        ise += i2;
        itae += i3;
    }
    let finite = |x: f64| x.is_finite().then_some(x);
    let mut info = StepInfo {
        rise_time: None,
        settling_time: None,
        overshoot_pct: None,
        undershoot_pct: None,
        peak: None,
        peak_time: None,
        steady_state: yss,
        steady_state_error: yss.map(|v| reference - v),
        iae: finite(iae),
        ise: finite(ise),
        itae: finite(itae),
        reference,
        horizon_s: horizon,
        stable,
        notes: Vec::new(),
    };
    if !stable {
        notes.push("the model is unstable: the response does not settle; no step metrics".into());
        info.steady_state = None;
        info.steady_state_error = None;
        info.iae = None;
        info.ise = None;
        info.itae = None;
        info.notes = notes;
        return info;
    }
    let Some(yss) = yss else {
        notes.push("the response has no finite final value (the model has a pole at s = 0)".into());
        info.notes = notes;
        return info;
    };
    if nodes.len() < 2 {
        info.notes = notes;
        return info;
    }
    let band = opt.settling_band;
    // y0 = y(0-) = 0: the model is at rest before the step (MATLAB's yinit = 0 for a model).
    let y0 = 0.0;
    let mv = yss - y0;
    let dev = |t: f64| (r.eval(t) - y0).abs();
    let (td, dmax) = peak_near(nodes, &dev);
    if mv.abs() <= 1e-9 * dmax || mv == 0.0 {
        // A response that returns to where it started (a disturbance rejected by integral action).
        notes.push(
            "the final value equals the initial value: no rise or overshoot; peak is the largest deviation from it, settling is within the band times that deviation"
                .into(),
        );
        info.peak = Some(r.eval(td));
        info.peak_time = Some(td);
        let lim = band * dmax;
        let off = |t: f64| (r.eval(t) - yss).abs() - lim;
        let node_off: Vec<f64> = nodes.iter().map(|&t| off(t)).collect();
        match node_off.iter().rposition(|&v| v > 0.0) {
            None => info.settling_time = Some(0.0),
            Some(i) if i + 1 >= nodes.len() => notes.push(format!(
                "the response does not return into {:.3} % of its peak deviation within the horizon",
                band * 100.0
            )),
            Some(i) => {
                info.settling_time = Some(refine_crossing(&off, nodes[i], nodes[i + 1]));
            }
        }
        info.notes = notes;
        return info;
    }
    let norm = |t: f64| (r.eval(t) - y0) / mv;
    // Right limits at the nodes (y(0+) at t = 0).
    let node_r: Vec<f64> = nodes.iter().map(|&t| norm(t)).collect();
    let first_cross = |level: f64| -> Option<f64> {
        let i = node_r.iter().position(|&v| v >= level)?;
        if i == 0 {
            return Some(nodes[0]);
        }
        Some(refine_crossing(
            &|t| norm(t) - level,
            nodes[i - 1],
            nodes[i],
        ))
    };
    let (lo, hi) = opt.rise;
    if let (Some(a), Some(b)) = (first_cross(lo), first_cross(hi)) {
        info.rise_time = Some(b - a);
    } else {
        notes.push("the response does not reach the rise thresholds within the horizon".into());
    }
    // Settling: last node outside the band, refined on the dense output.
    let outside = |v: f64| (v - 1.0).abs() > band;
    match node_r.iter().rposition(|&v| outside(v)) {
        None => info.settling_time = Some(0.0),
        Some(i) if i + 1 >= nodes.len() => {
            notes.push(format!(
                "the response does not settle into the {:.3} % band within the horizon",
                band * 100.0
            ));
        }
        Some(i) => {
            let (a, b) = (nodes[i], nodes[i + 1]);
            let side = if node_r[i] > 1.0 {
                1.0 + band
            } else {
                1.0 - band
            };
            info.settling_time = Some(refine_crossing(&|t| norm(t) - side, a, b));
        }
    }
    // Peak (largest r) and undershoot (smallest r), refined by golden section around the best node.
    let (tp, rp) = peak_near(nodes, &norm);
    info.peak_time = Some(tp);
    info.peak = Some(y0 + rp * mv);
    info.overshoot_pct = Some(100.0 * (rp - 1.0).max(0.0));
    let (_, neg_min) = peak_near(nodes, &|t| -norm(t));
    info.undershoot_pct = Some(100.0 * neg_min.max(0.0));
    info.notes = notes;
    info
}

// -------------------------------------------------------------------------------------------------------
// Step analysis: horizon, stability, metrics
// -------------------------------------------------------------------------------------------------------

/// A step analysis: the response, its metrics, and how the horizon was chosen.
#[derive(Clone, Debug, Serialize)]
pub struct StepAnalysis {
    /// Metrics.
    pub info: StepInfo,
    /// The simulated response.
    pub response: Response,
    /// True if the horizon was chosen automatically.
    pub horizon_auto: bool,
    /// Spectral abscissa of the model (largest real part of its characteristic roots).
    pub spectral_abscissa: f64,
}

/// A horizon from the dynamics: `7/|alpha|` (the slowest mode decays to 0.1 %) plus twice the largest delay,
/// with `alpha` the spectral abscissa; at least five times the largest delay. For an unstable model, five
/// e-foldings of the fastest-growing mode.
pub fn auto_horizon(g: &Tf, abscissa: f64) -> f64 {
    let tau = g.delays().iter().cloned().fold(0.0, f64::max);
    let t = if abscissa < -1e-9 {
        7.0 / abscissa.abs() + 2.0 * tau
    } else if abscissa > 1e-9 {
        5.0 / abscissa + tau
    } else {
        // A pole on the axis (an integrator): use the other dynamics.
        let f = crate::freq::feature_frequencies(g);
        let lo = f.iter().cloned().fold(f64::INFINITY, f64::min);
        if lo.is_finite() {
            20.0 / lo + 2.0 * tau
        } else {
            10.0 + 2.0 * tau
        }
    };
    t.max(5.0 * tau).max(1e-9)
}

fn check_step_request(t_final: Option<f64>, points: usize, opt: &StepOptions) -> Result<()> {
    if let Some(t) = t_final {
        check_horizon(t, points)?;
    }
    opt.validate()?;
    Ok(())
}

/// Step response and metrics of `g`: horizon `t_final` or automatic (extended up to three times until the
/// response settles), `points` output samples.
///
/// ```
/// use seigyo::time::{StepOptions, step_analysis};
/// // 1/(s + 1): y = 1 - e^{-t} crosses 10 % at ln(10/9) and 90 % at ln 10, so the rise time is ln 9; it
/// // enters the 2 % band for good at ln 50; no overshoot. IAE = int_0^T e^{-t} dt = 1 - e^{-T} over the
/// // reported horizon T, ISE = (1 - e^{-2T})/2.
/// let a = step_analysis(&"1/(s+1)".parse()?, None, 200, &StepOptions::default())?;
/// let (i, t) = (&a.info, a.info.horizon_s);
/// assert!((i.rise_time.unwrap() - 9f64.ln()).abs() < 1e-7);
/// assert!((i.settling_time.unwrap() - 50f64.ln()).abs() < 1e-7);
/// assert!(i.overshoot_pct.unwrap() < 1e-9 && i.steady_state == Some(1.0));
/// assert!((i.iae.unwrap() - (1.0 - (-t).exp())).abs() < 1e-7);
/// assert!((i.ise.unwrap() - 0.5 * (1.0 - (-2.0 * t).exp())).abs() < 1e-7);
/// // A dead time of 0.3 s shifts the settling time, not the rise time; a 5 % band gives ln 20 + 0.3.
/// let opt = StepOptions { settling_band: 0.05, ..StepOptions::default() };
/// let a = step_analysis(&"exp(-0.3*s)/(s+1)".parse()?, None, 200, &opt)?;
/// assert!((a.info.rise_time.unwrap() - 9f64.ln()).abs() < 1e-7);
/// assert!((a.info.settling_time.unwrap() - (20f64.ln() + 0.3)).abs() < 1e-7);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn step_analysis(
    g: &Tf,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
) -> Result<StepAnalysis> {
    check_step_request(t_final, points, opt)?;
    let roots = crate::stability::characteristic_roots(g.den(), 3)?;
    step_analysis_with_roots(g, t_final, points, opt, &roots)
}

/// [`step_analysis`] with the characteristic roots of `g`'s denominator already computed (several responses
/// of one loop share them).
pub fn step_analysis_with_roots(
    g: &Tf,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
    roots: &crate::stability::CharacteristicRoots,
) -> Result<StepAnalysis> {
    check_step_request(t_final, points, opt)?;
    step_analysis_inner(g, t_final, points, opt, roots, 500.0)
}

/// [`step_analysis_with_roots`] with the internal step at most `horizon/250` instead of `horizon/500`, for
/// analyses that report metrics (the per-step cubic history makes the error `O(h^4)`; the test
/// `coarse_step_metrics_agree` bounds the metrics' change by 1e-6, the integrals' by their quadrature error).
pub fn step_analysis_coarse(
    g: &Tf,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
    roots: &crate::stability::CharacteristicRoots,
) -> Result<StepAnalysis> {
    check_step_request(t_final, points, opt)?;
    step_analysis_inner(g, t_final, points, opt, roots, 250.0)
}

fn step_analysis_inner(
    g: &Tf,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
    roots: &crate::stability::CharacteristicRoots,
    h_div: f64,
) -> Result<StepAnalysis> {
    let mut v = step_analysis_joint(&[g], t_final, points, &[*opt], roots, h_div)?;
    Ok(v.swap_remove(0))
}

/// Step analyses of several transfer functions with one common denominator, whose characteristic roots are
/// `roots`, from one joint simulation ([`simulate_refined`]); the horizon is chosen (and extended until it
/// settles) for the first. `opts` gives each model's options (its reference: 1 for a reference step, 0 for
/// a disturbance step); the last one applies to the models beyond it. The internal step is at most
/// `horizon/250` before refinement (see [`step_analysis_coarse`]).
pub fn step_analysis_many(
    gs: &[&Tf],
    t_final: Option<f64>,
    points: usize,
    opts: &[StepOptions],
    roots: &crate::stability::CharacteristicRoots,
) -> Result<Vec<StepAnalysis>> {
    for o in opts {
        check_step_request(t_final, points, o)?;
    }
    step_analysis_joint(gs, t_final, points, opts, roots, 250.0)
}

/// One entry point for step analyses: a request with the model and, optionally, the horizon, the number
/// of output points, the metric options, precomputed characteristic roots and the coarser internal step.
/// It runs [`step_analysis`], [`step_analysis_with_roots`] or [`step_analysis_coarse`] as the request says
/// (those stay for existing callers; new code uses this).
///
/// ```
/// use seigyo::time::{StepOptions, StepRequest};
/// // 1/(s + 1) with a 5 % band: y = 1 - e^{-t} enters the band for good at ln 20 over a 10 s horizon.
/// let g = "1/(s+1)".parse()?;
/// let opt = StepOptions { settling_band: 0.05, ..StepOptions::default() };
/// let a = StepRequest::new(&g).horizon(10.0).points(101).options(opt).run()?;
/// assert!((a.info.settling_time.unwrap() - 20f64.ln()).abs() < 1e-7);
/// assert_eq!((a.response.t.len(), a.horizon_auto), (101, false));
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct StepRequest<'a> {
    g: &'a Tf,
    t_final: Option<f64>,
    points: usize,
    options: StepOptions,
    roots: Option<&'a crate::stability::CharacteristicRoots>,
    coarse: bool,
}

impl<'a> StepRequest<'a> {
    /// A step analysis of `g` with the defaults: automatic horizon, 500 points, [`StepOptions::default`].
    pub fn new(g: &'a Tf) -> Self {
        StepRequest {
            g,
            t_final: None,
            points: 500,
            options: StepOptions::default(),
            roots: None,
            coarse: false,
        }
    }

    /// A fixed horizon (s) instead of the automatic one.
    pub fn horizon(mut self, t_final: f64) -> Self {
        self.t_final = Some(t_final);
        self
    }

    /// The number of output samples.
    pub fn points(mut self, points: usize) -> Self {
        self.points = points;
        self
    }

    /// The metric options (settling band, rise thresholds, reference of the error integrals).
    pub fn options(mut self, options: StepOptions) -> Self {
        self.options = options;
        self
    }

    /// The characteristic roots of `g`'s denominator, already computed (several responses of one loop
    /// share them).
    pub fn roots(mut self, roots: &'a crate::stability::CharacteristicRoots) -> Self {
        self.roots = Some(roots);
        self
    }

    /// The internal step at most `horizon/250` instead of `horizon/500` (see [`step_analysis_coarse`]).
    pub fn coarse(mut self) -> Self {
        self.coarse = true;
        self
    }

    /// Runs the analysis.
    pub fn run(&self) -> Result<StepAnalysis> {
        let (g, t, n, o) = (self.g, self.t_final, self.points, &self.options);
        let computed;
        let roots = match self.roots {
            Some(r) => r,
            None => {
                check_step_request(t, n, o)?;
                computed = crate::stability::characteristic_roots(g.den(), 3)?;
                &computed
            }
        };
        if self.coarse {
            step_analysis_coarse(g, t, n, o, roots)
        } else {
            step_analysis_with_roots(g, t, n, o, roots)
        }
    }
}

fn step_analysis_joint(
    gs: &[&Tf],
    t_final: Option<f64>,
    points: usize,
    opts: &[StepOptions],
    roots: &crate::stability::CharacteristicRoots,
    h_div: f64,
) -> Result<Vec<StepAnalysis>> {
    let Some(g) = gs.first().copied() else {
        return Err(Error::InvalidInput("no model to analyse".into()));
    };
    let Some(last) = opts.last().copied() else {
        return Err(Error::InvalidInput("no step options".into()));
    };
    let opt_of = |k: usize| opts.get(k).copied().unwrap_or(last);
    let stable = roots.stable;
    let abscissa = roots.spectral_abscissa;
    let yss: Vec<Option<f64>> = gs
        .iter()
        .map(|gk| if stable { gk.dc_gain() } else { None })
        .collect();
    let mut horizon = t_final.unwrap_or_else(|| auto_horizon(g, abscissa));
    let mut tries = 0;
    loop {
        let resps = simulate_refined(
            gs,
            &Input::Step,
            &time_grid(horizon, points),
            Some(horizon / h_div),
        )?;
        let info0 = step_info(&resps[0], yss[0], stable, &opt_of(0));
        let settled = info0.settling_time.is_some() || !stable || yss[0].is_none();
        if t_final.is_some() || settled || tries >= 3 {
            return Ok(resps
                .into_iter()
                .zip(&yss)
                .enumerate()
                .map(|(k, (response, y))| StepAnalysis {
                    info: if k == 0 {
                        info0.clone()
                    } else {
                        step_info(&response, *y, stable, &opt_of(k))
                    },
                    response,
                    horizon_auto: t_final.is_none(),
                    spectral_abscissa: abscissa,
                })
                .collect());
        }
        horizon *= 2.0;
        tries += 1;
    }
}

#[cfg(test)]
mod metric_tests;

// -------------------------------------------------------------------------------------------------------
// Loops: plant and controller
// -------------------------------------------------------------------------------------------------------

/// Which step enters the unity-feedback loop `u = C (r - y)`, `y = G (u + d)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopInput {
    /// A unit reference step `r`: `y = CG/(1+CG) r`, `u = C/(1+CG) r`.
    Reference,
    /// A unit step `d` at the plant input: `y = G/(1+CG) d`, `u = -CG/(1+CG) d` (the controller's output).
    InputDisturbance,
}

/// Output and control signal of a loop, both simulated with the exact delays.
#[derive(Clone, Debug, Serialize)]
pub struct LoopStep {
    /// The output response and its metrics.
    pub output: StepAnalysis,
    /// The control signal on the same times.
    pub u: Vec<f64>,
}

/// Step response of the loop of plant `g` and controller `c` to a reference or input-disturbance step,
/// with the control signal. A controller with an ideal derivative makes `u` improper (an impulse at each
/// step): that is refused with the explanation, as for any improper model.
pub fn loop_step(
    g: &Tf,
    c: &Tf,
    which: LoopInput,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
) -> Result<LoopStep> {
    let l = c.mul(g)?;
    let (y_tf, u_tf) = match which {
        LoopInput::Reference => (l.feedback_unity()?, c.feedback(g)?),
        LoopInput::InputDisturbance => (g.feedback(c)?, l.feedback_unity()?.neg()),
    };
    if !u_tf.is_proper() {
        return Err(Error::Unsupported(format!(
            "the control signal u = {u_tf} is improper: the controller's ideal derivative puts an impulse into u at the step; add a derivative filter (Td*s/(Td/N*s + 1))"
        )));
    }
    let opt = match which {
        LoopInput::Reference => *opt,
        // the output should stay at 0: the error integrals are those of e = -y
        LoopInput::InputDisturbance => opt.for_disturbance(),
    };
    let mut output = step_analysis(&y_tf, t_final, points, &opt)?;
    if which == LoopInput::InputDisturbance {
        output.info.notes.push("input-disturbance response: y should return to 0; the error integrals are of e = -y; rise/overshoot refer to the move from 0 to the final value".into());
    }
    let u = simulate(
        &u_tf,
        &Input::Step,
        &output.response.t,
        Some(output.response.horizon_s / 500.0),
    )?
    .y;
    Ok(LoopStep { output, u })
}

#[cfg(test)]
mod loop_tests;
