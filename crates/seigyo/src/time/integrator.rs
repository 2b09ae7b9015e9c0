//! The delay-equation integrator behind [`crate::time::simulate`]: breakpoints, the stored history of
//! states and delayed channels, and the exact step for a cubic input (Van Loan's augmented exponential).

use super::simulate::{Dense, Input, Response};
use crate::error::{Error, Result};
use crate::linalg::{self, Mat};
use crate::ss::DelaySs;
use crate::tf::Tf;

/// Inverse Vandermonde for nodes sigma = 0, 1/3, 2/3, 1: maps node values to coefficients of 1, s, s^2, s^3.
const VINV: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [-5.5, 9.0, -4.5, 1.0],
    [9.0, -22.5, 18.0, -4.5],
    [-4.5, 13.5, -13.5, 4.5],
];

pub(crate) fn cubic(v: [f64; 4]) -> [f64; 4] {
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

pub(super) fn simulate_core(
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
    if let Input::Samples { t, .. } | Input::Held { t, .. } = input {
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
        if k % 1024 == 0 {
            crate::cancel::check()?;
        }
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
