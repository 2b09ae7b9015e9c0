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
//! cubic interpolation of smooth signals, `O(h^4)`; stiffness costs nothing.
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
    gam: [Vec<f64>; 4],
}

struct Sys {
    n: usize,
    ni: usize, // 1 + nd
    nd: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>, // (1 + nd) × n
    d: Vec<f64>, // (1 + nd) × (1 + nd)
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
            a: flat(&p.a),
            b: flat(&p.b),
            c: flat(&p.c),
            d: flat(&p.d),
            tau: ss.tau.clone(),
        }
    }

    fn stepper(&self, h: f64) -> Result<Stepper> {
        let (n, ni) = (self.n, self.ni);
        let dim = n + 4 * ni;
        let mut m = Mat::<f64>::zeros(dim, dim);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = self.a[i * n + j] * h;
            }
            for j in 0..ni {
                m[(i, n + j)] = self.b[i * ni + j] * h;
            }
        }
        for blk in 0..3 {
            for j in 0..ni {
                m[(n + blk * ni + j, n + (blk + 1) * ni + j)] = h;
            }
        }
        let e = linalg::expm(m.as_ref())?;
        let mut phi = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                phi[i * n + j] = e[(i, j)];
            }
        }
        let gam: [Vec<f64>; 4] = core::array::from_fn(|blk| {
            let mut g = vec![0.0; n * ni];
            for i in 0..n {
                for j in 0..ni {
                    g[i * ni + j] = e[(i, n + blk * ni + j)];
                }
            }
            g
        });
        Ok(Stepper { phi, gam })
    }
}

/// Stored solution of one step, for delayed look-ups and dense output.
struct StepRec {
    t0: f64,
    h: f64,
    x0: Vec<f64>,
    x1: Vec<f64>,
    dx0: Vec<f64>,
    dx1: Vec<f64>,
    /// Cubic coefficients (in sigma) of each delay channel's input w_i on the step.
    wc: Vec<[f64; 4]>,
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

/// Simulates `g` for the input on the output times `t_out` (increasing, from 0). The internal step is at
/// most `h_max` (and at most the smallest delay).
pub fn simulate(g: &Tf, input: &Input<'_>, t_out: &[f64], h_max: Option<f64>) -> Result<Response> {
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
    if !g.is_proper() {
        return Err(Error::Unsupported(format!(
            "the model {g} is improper: its response to a step contains impulses (an ideal derivative acting on a step); add a derivative filter, e.g. Td*s/(Td/N*s + 1)"
        )));
    }
    let lft = DelaySs::from_tf(g)?;
    let sys = Sys::from(&lft);
    let horizon = *t_out.last().unwrap_or(&0.0);
    if !(horizon > 0.0) {
        return Err(Error::InvalidInput("the horizon must be positive".into()));
    }
    let tau_min = sys
        .tau
        .iter()
        .cloned()
        .filter(|t| *t > 0.0)
        .fold(f64::INFINITY, f64::min);
    let mut hmax = h_max.unwrap_or(horizon / 2000.0).min(horizon / 50.0);
    if tau_min.is_finite() {
        hmax = hmax.min(tau_min);
    }
    // Neutral: a delay channel feeds a delay channel directly.
    let (n, ni, nd) = (sys.n, sys.ni, sys.nd);
    let neutral = (0..nd).any(|i| (0..nd).any(|j| sys.d[(1 + i) * ni + 1 + j] != 0.0));
    let mut nodes: Vec<f64> = t_out.to_vec();
    nodes.insert(0, 0.0);
    let bps = breakpoints(&sys.tau, horizon, neutral);
    let nbp = bps.len();
    nodes.extend(bps);
    if let Input::Samples { t, .. } = input {
        nodes.extend(t.iter().cloned().filter(|x| *x > 0.0 && *x < horizon));
    }
    nodes.sort_by(f64::total_cmp);
    nodes.dedup_by(|a, b| {
        (*a - *b).abs() <= 1e-12 * a.abs().max(1e-300) || (*a - *b).abs() <= 1e-13 * horizon
    });
    // Subdivide long intervals.
    let mut grid = Vec::with_capacity(nodes.len());
    for w in nodes.windows(2) {
        grid.push(w[0]);
        let gap = w[1] - w[0];
        if gap > hmax * (1.0 + 1e-9) {
            let k = (gap / hmax).ceil() as usize;
            for i in 1..k {
                grid.push(w[0] + gap * i as f64 / k as f64);
            }
        }
    }
    grid.push(*nodes.last().unwrap_or(&horizon));
    if grid.len() > MAX_STEPS {
        return Err(Error::InvalidInput(format!(
            "the simulation would need {} steps (more than {MAX_STEPS}): shorten the horizon",
            grid.len()
        )));
    }
    // Transition matrices, cached by step length.
    let mut cache: Vec<(f64, Stepper)> = Vec::new();
    let mut recs: Vec<StepRec> = Vec::with_capacity(grid.len());
    let mut x = vec![0.0; n];
    let mut cursors = vec![0usize; nd * 4];
    let mut y_nodes = Vec::with_capacity(grid.len());
    let mut yc = Vec::with_capacity(grid.len());
    // Times that differ by rounding (0.3 + 0.3 + 0.3 against 0.9) are the same instant: a delayed look-up
    // that lands within `snap` of a node takes the node's side, so a jump re-emitted by a delay lands on the
    // breakpoint placed for it.
    let snap = 1e-11 * horizon.max(1e-300);
    let lookup = |recs: &[StepRec], cur: &mut usize, ch: usize, t: f64, left: bool| -> f64 {
        // z_ch(t) for t in the past.
        if t < -snap || (t <= snap && left) {
            return 0.0;
        }
        let t = t.max(0.0);
        let mut k = (*cur).min(recs.len().saturating_sub(1));
        // Move the cursor (monotone in practice; both directions for safety).
        while k + 1 < recs.len() {
            let end = recs[k].t0 + recs[k].h;
            if t > end + snap || (!left && t >= end - snap) {
                k += 1;
            } else {
                break;
            }
        }
        while k > 0 {
            let start = recs[k].t0;
            if t < start - snap || (left && t <= start + snap) {
                k -= 1;
            } else {
                break;
            }
        }
        *cur = k;
        let r = &recs[k];
        let s = ((t - r.t0) / r.h).clamp(0.0, 1.0);
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
            s * (1.0 - s) * (1.0 - s),
            s * s * (3.0 - 2.0 * s),
            s * s * (s - 1.0),
        );
        let row = 1 + ch;
        let mut z = 0.0;
        for q in 0..n {
            let xq = h00 * r.x0[q] + h10 * r.h * r.dx0[q] + h01 * r.x1[q] + h11 * r.h * r.dx1[q];
            z += sys.c[row * n + q] * xq;
        }
        z += sys.d[row * ni] * input.at(t, left);
        for l in 0..nd {
            let dl = sys.d[row * ni + 1 + l];
            if dl != 0.0 {
                let c = r.wc[l];
                z += dl * (c[0] + s * (c[1] + s * (c[2] + s * c[3])));
            }
        }
        z
    };
    for k in 0..grid.len() - 1 {
        let t0 = grid[k];
        let h = grid[k + 1] - t0;
        // Node values of v = [u; w] at sigma = 0, 1/3, 2/3 (right limits) and 1 (left limit).
        let mut vn = vec![[0.0f64; 4]; ni];
        for (j, sg) in [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().enumerate() {
            let left = j == 3;
            let t = if j == 3 { grid[k + 1] } else { t0 + sg * h };
            vn[0][j] = input.at(t, left);
            for ch in 0..nd {
                let tl = t - sys.tau[ch];
                vn[1 + ch][j] = lookup(&recs, &mut cursors[ch * 4 + j], ch, tl, left);
            }
        }
        let coef: Vec<[f64; 4]> = vn.iter().map(|v| cubic(*v)).collect();
        // Taylor-form coefficients d_m = m! c_m / h^m.
        let st = match cache.iter().position(|(hh, _)| (hh - h).abs() <= 1e-14 * h) {
            Some(i) => i,
            None => {
                cache.push((h, sys.stepper(h)?));
                cache.len() - 1
            }
        };
        let stp = &cache[st].1;
        let fact = [1.0, 1.0 / h, 2.0 / (h * h), 6.0 / (h * h * h)];
        let mut x1 = vec![0.0; n];
        for i in 0..n {
            let mut acc = 0.0;
            for q in 0..n {
                acc += stp.phi[i * n + q] * x[q];
            }
            for m in 0..4 {
                for j in 0..ni {
                    acc += stp.gam[m][i * ni + j] * coef[j][m] * fact[m];
                }
            }
            x1[i] = acc;
        }
        let deriv = |xx: &[f64], node: usize| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let mut acc = 0.0;
                    for q in 0..n {
                        acc += sys.a[i * n + q] * xx[q];
                    }
                    for j in 0..ni {
                        acc += sys.b[i * ni + j] * vn[j][node];
                    }
                    acc
                })
                .collect()
        };
        let dx0 = deriv(&x, 0);
        let dx1 = deriv(&x1, 3);
        // Output y at the four nodes of this step, for the output samples and the dense cubic.
        let yv = |xx: &[f64], node: usize| -> f64 {
            let mut acc = 0.0;
            for q in 0..n {
                acc += sys.c[q] * xx[q];
            }
            for j in 0..ni {
                acc += sys.d[j] * vn[j][node];
            }
            acc
        };
        let hermite = |s: f64| -> Vec<f64> {
            let (h00, h10, h01, h11) = (
                (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
                s * (1.0 - s) * (1.0 - s),
                s * s * (3.0 - 2.0 * s),
                s * s * (s - 1.0),
            );
            (0..n)
                .map(|q| h00 * x[q] + h10 * h * dx0[q] + h01 * x1[q] + h11 * h * dx1[q])
                .collect()
        };
        let y0 = yv(&x, 0);
        let ya = yv(&hermite(1.0 / 3.0), 1);
        let yb = yv(&hermite(2.0 / 3.0), 2);
        let y1 = yv(&x1, 3);
        y_nodes.push(y0);
        yc.push(cubic([y0, ya, yb, y1]));
        if !x1.iter().all(|v| v.is_finite()) {
            return Err(Error::Numerical(format!(
                "the response overflowed at t = {t0:.6e} s (an unstable model)"
            )));
        }
        recs.push(StepRec {
            t0,
            h,
            x0: x.clone(),
            x1: x1.clone(),
            dx0,
            dx1,
            wc: coef[1..].to_vec(),
        });
        x = x1;
    }
    // The last sample is a right limit too: a jump re-emitted exactly at the horizon is included.
    {
        let t_end = *grid.last().unwrap_or(&horizon);
        let mut y_end = input.at(t_end, false) * sys.d[0];
        for q in 0..n {
            y_end += sys.c[q] * x[q];
        }
        for ch in 0..nd {
            if sys.d[1 + ch] != 0.0 {
                y_end += sys.d[1 + ch]
                    * lookup(&recs, &mut cursors[ch * 4], ch, t_end - sys.tau[ch], false);
            }
        }
        y_nodes.push(y_end);
    }
    // Output samples: the internal nodes at the output times (right limits, left limit at the end).
    let mut y = Vec::with_capacity(t_out.len());
    let mut gi = 0;
    for &t in t_out {
        while gi + 1 < grid.len() && grid[gi] < t - 1e-13 * horizon.max(1.0) {
            gi += 1;
        }
        y.push(y_nodes[gi.min(y_nodes.len() - 1)]);
    }
    Ok(Response {
        t: t_out.to_vec(),
        y,
        horizon_s: horizon,
        internal_steps: grid.len() - 1,
        breakpoints: nbp,
        dense: Dense { t: grid, yc },
    })
}

/// `n` equally spaced times from 0 to `horizon`.
pub fn time_grid(horizon: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| horizon * i as f64 / (n - 1) as f64)
        .collect()
}

/// Unit step response on `n` points up to `horizon`.
pub fn step(g: &Tf, horizon: f64, n: usize) -> Result<Response> {
    check_horizon(horizon, n)?;
    simulate(g, &Input::Step, &time_grid(horizon, n), None)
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
mod tests {
    use super::*;
    use crate::expr::parse;

    /// First order plus delay: `y(t) = K (1 - e^{-(t-L)/T})` for `t >= L`.
    #[test]
    fn foptd_step_is_exact() {
        let (k, tt, l) = (2.0, 0.7, 0.33);
        let g = parse(&format!("{k}*exp(-{l}*s)/({tt}*s+1)")).unwrap();
        let r = step(&g, 5.0, 1001).unwrap();
        for (t, y) in r.t.iter().zip(r.y.iter()) {
            let want = if *t < l {
                0.0
            } else {
                k * (1.0 - (-(t - l) / tt).exp())
            };
            assert!(
                (y - want).abs() <= 1e-6 * want.abs().max(1e-3),
                "t={t}: {y} vs {want}"
            );
        }
    }
}
