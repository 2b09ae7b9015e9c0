//! The hybrid integration loop: continuous states by DOP853 with dense output, modes fixed within a step
//! and switched at located events, sampled blocks updated at their instants, delays served from the
//! stored history, and every discontinuity's echo `t + tau` a step boundary.

use serde::Serialize;

use seigyo_runtime::{PositionPid, VelocityPid};

use super::diagram::{Block, Diagram, Lti, PidAlgorithm, Timing};
use super::dop853::{Rhs, Work};
use super::history::{History, NODES};
use crate::error::{Error, Result};

/// Largest number of output points.
pub const MAX_POINTS: usize = 1_000_000;
use super::ECHO_DEPTH;
/// Events at one instant before the simulation is stopped as chattering (a Zeno loop).
const MAX_EVENTS_AT_ONE_TIME: usize = 200;
/// Events kept in the result (the count is complete).
const MAX_EVENTS_KEPT: usize = 10_000;

/// Options of [`simulate`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimOptions {
    /// Simulated time (s).
    pub horizon_s: f64,
    /// Output points, uniform on `[0, horizon]` (2 to [`MAX_POINTS`]).
    pub points: usize,
    /// Relative tolerance of the local error per step.
    pub rtol: f64,
    /// Absolute tolerance of the local error per step.
    pub atol: f64,
    /// Largest step (s); default `horizon/50` (also the resolution of event detection: a guard that
    /// crosses and re-crosses within one step is not seen).
    pub h_max_s: Option<f64>,
    /// Largest number of steps before the simulation is stopped.
    pub max_steps: usize,
    /// Also record every signal's cubic on every step ([`SimResult::steps`]): the dense output that
    /// metrics integrate exactly across the corners at breakpoints and events.
    pub record_steps: bool,
}

impl SimOptions {
    /// `horizon` seconds, 501 points, `rtol = 1e-10`, `atol = 1e-12`.
    pub fn new(horizon_s: f64) -> SimOptions {
        SimOptions {
            horizon_s,
            points: 501,
            rtol: 1e-10,
            atol: 1e-12,
            h_max_s: None,
            max_steps: 2_000_000,
            record_steps: false,
        }
    }

    /// The number of output points.
    pub fn points(mut self, points: usize) -> SimOptions {
        self.points = points;
        self
    }

    /// The tolerances.
    pub fn tolerances(mut self, rtol: f64, atol: f64) -> SimOptions {
        self.rtol = rtol;
        self.atol = atol;
        self
    }

    /// The largest step.
    pub fn h_max(mut self, h: f64) -> SimOptions {
        self.h_max_s = Some(h);
        self
    }

    fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidInput(format!("simulation options: {m}")));
        if !(self.horizon_s > 0.0 && self.horizon_s.is_finite()) {
            return bad(format!(
                "the horizon must be positive and finite (got {})",
                self.horizon_s
            ));
        }
        if !(2..=MAX_POINTS).contains(&self.points) {
            return bad(format!(
                "points must be 2 to {MAX_POINTS} (got {})",
                self.points
            ));
        }
        if !(self.rtol >= 1e-14 && self.rtol < 1.0 && self.atol > 0.0 && self.atol.is_finite()) {
            return bad(format!(
                "the tolerances must be 1e-14 <= rtol < 1 and atol > 0 (got {}, {})",
                self.rtol, self.atol
            ));
        }
        if let Some(h) = self.h_max_s {
            if !(h > 0.0 && h.is_finite()) {
                return bad(format!("h_max must be positive (got {h})"));
            }
        }
        if self.max_steps == 0 {
            return bad("max_steps must be positive".into());
        }
        Ok(())
    }
}

/// One recorded signal.
#[derive(Clone, Debug, Serialize)]
pub struct Trace {
    /// `block` for a one-output block, `block.k` for output `k` of several (`block.name` for the named
    /// outputs of a nonlinear plant).
    pub name: String,
    /// Values at [`SimResult::t`] (right limits at jumps).
    pub values: Vec<f64>,
}

/// The mode of a block with a nonlinearity at each output time.
#[derive(Clone, Debug, Serialize)]
pub struct ModeTrace {
    /// The block.
    pub block: String,
    /// The mode's names (`values` index them), or empty for a quantizer (whose values are its levels).
    pub labels: Vec<&'static str>,
    /// The mode at each output time.
    pub values: Vec<i64>,
}

/// A located mode switch.
#[derive(Clone, Debug, Serialize)]
pub struct SimEvent {
    /// Its time (s), located on the step's interpolant to a few rounding units of the step.
    pub t: f64,
    /// The block.
    pub block: String,
    /// The mode before.
    pub from: i64,
    /// The mode after.
    pub to: i64,
}

/// What the integration did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SimStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Mode switches.
    pub events: usize,
    /// Sample-instant updates of sampled blocks.
    pub samples: usize,
    /// Breakpoints reached (source discontinuities and their echoes through the delays).
    pub breakpoints: usize,
}

/// The result of [`simulate`].
#[derive(Clone, Debug, Serialize)]
pub struct SimResult {
    /// Output times (s).
    pub t: Vec<f64>,
    /// Every user block's outputs.
    pub signals: Vec<Trace>,
    /// The modes of the blocks with nonlinearities.
    pub modes: Vec<ModeTrace>,
    /// The first mode switches (at most 10 000; [`SimStats::events`] counts all).
    pub events: Vec<SimEvent>,
    /// Counts.
    pub stats: SimStats,
    /// The options used.
    pub options: SimOptions,
    /// With [`SimOptions::record_steps`]: the step ends and each signal's cubic per step.
    #[serde(skip)]
    pub steps: Option<StepCubics>,
}

/// Every signal as one cubic per integration step: on `[nodes[k], nodes[k + 1]]`,
/// `y = c[0] + c[1] s + c[2] s^2 + c[3] s^3` with `s` in `[0, 1]`, through the values at `s = 0, 1/3,
/// 2/3, 1` (right limit at the start, left limit at the end).
#[derive(Clone, Debug, Default)]
pub struct StepCubics {
    /// Step ends (s).
    pub nodes: Vec<f64>,
    /// Per signal (in the order of [`SimResult::signals`]), one cubic per step.
    pub cubics: Vec<Vec<[f64; 4]>>,
}

impl SimResult {
    /// The recorded values of the signal `name` (see [`Trace::name`]).
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        self.signals
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.values.as_slice())
    }

    /// The recorded modes of block `name`.
    pub fn mode(&self, name: &str) -> Option<&ModeTrace> {
        self.modes.iter().find(|m| m.block == name)
    }
}

enum PidRun {
    Position(PositionPid<f64>),
    Velocity(VelocityPid<f64>),
}

/// The compiled diagram.
struct Sys<'a> {
    d: &'a Diagram,
    /// The absolute tolerance (the backlash's margin against chattering reads it).
    atol: f64,
    order: Vec<(usize, usize)>,
    out_off: Vec<usize>,
    x_off: Vec<usize>,
    nout: usize,
    nx: usize,
    /// Per block: its index in the histories (delay blocks).
    hist_of: Vec<Option<usize>>,
    taus: Vec<f64>,
    /// The delays whose output kinks matter to the integration (they reach a state's derivative or a
    /// moded block, through pass-through blocks and other delays): only their echoes `t + tau` become
    /// step boundaries. A delay read only by sampled blocks (a measurement delay in front of a digital
    /// controller) needs none: a sample reads its value at an instant, from the exact history.
    echo_taus: Vec<f64>,
    /// Blocks with a mode.
    moded: Vec<usize>,
    /// Whether a guard needs the slope of a signal (a backlash's input).
    needs_slope: bool,
    /// Sampled blocks with their timing.
    sampled: Vec<(usize, Timing)>,
    /// How many passes through the delays a discontinuity is followed for: unlimited (`u8::MAX`) when
    /// a delay's output reaches a delay's input through blocks that all pass their input straight
    /// through in a cycle (a neutral loop, whose jumps never die out), else [`ECHO_DEPTH`] plus the
    /// number of delays (a chain of delays re-emits a jump once per delay).
    echo_depth: u8,
}

/// Everything that is constant during a step.
struct Discrete {
    mode: Vec<i64>,
    /// Per block: a backlash's held output (free) or its output at the last step end (engaged); a rate
    /// limiter's output at the last step end (tracking) or at the start of its ramp (`mode_t`).
    mode_val: Vec<f64>,
    mode_t: Vec<f64>,
    /// Output values of sampled blocks (indexed like the outputs).
    held: Vec<f64>,
    /// Per sampled block (same index as `Sys::sampled`): its state, the next sample index, a pending
    /// output `(time, values)` under a computation delay.
    xd: Vec<Vec<f64>>,
    next_k: Vec<u64>,
    pending: Vec<Option<(f64, Vec<f64>)>>,
    pid: Vec<Option<PidRun>>,
    hist: Vec<History>,
}

impl<'a> Sys<'a> {
    fn compile(d: &'a Diagram) -> Result<Sys<'a>> {
        let order = d.order()?;
        let nb = d.nodes.len();
        let (mut out_off, mut x_off) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        let (mut nout, mut nx) = (0, 0);
        let mut hist_of = vec![None; nb];
        let mut taus = Vec::new();
        let mut moded = Vec::new();
        let mut sampled = Vec::new();
        for (b, node) in d.nodes.iter().enumerate() {
            out_off.push(nout);
            x_off.push(nx);
            nout += node.block.ports().1;
            nx += node.block.nstates();
            match &node.block {
                Block::Delay { tau, .. } => {
                    hist_of[b] = Some(taus.len());
                    taus.push(*tau);
                }
                b_ if b_.is_moded() => moded.push(b),
                Block::Discrete(db) => sampled.push((b, db.timing)),
                Block::Pid(p) => sampled.push((b, p.timing)),
                _ => {}
            }
        }
        // moded blocks in evaluation order, so that settling them runs downstream
        let pos: Vec<usize> = {
            let mut p = vec![0; nb];
            for (k, &(b, _)) in order.iter().enumerate().rev() {
                p[b] = k;
            }
            p
        };
        moded.sort_by_key(|&b| pos[b]);
        sampled.sort_by_key(|&(b, _)| pos[b]);
        let echo_depth = if neutral(d, &hist_of) {
            u8::MAX
        } else {
            ECHO_DEPTH.saturating_add(u8::try_from(taus.len()).unwrap_or(u8::MAX))
        };
        let needs_slope = moded.iter().any(|&b| slope_guarded(&d.nodes[b].block));
        let echo_taus = echo_needed(d, &hist_of)
            .into_iter()
            .zip(&taus)
            .filter_map(|(need, &tau)| need.then_some(tau))
            .collect();
        Ok(Sys {
            d,
            atol: 1e-12,
            needs_slope,
            order,
            out_off,
            x_off,
            nout,
            nx,
            hist_of,
            taus,
            echo_taus,
            moded,
            sampled,
            echo_depth,
        })
    }

    fn initial(&self) -> Result<(Vec<f64>, Discrete)> {
        let mut x = vec![0.0; self.nx];
        let mut hist = Vec::new();
        let mut xd = Vec::new();
        let mut pid = Vec::new();
        for (b, node) in self.d.nodes.iter().enumerate() {
            match &node.block {
                Block::Lti(l) => x[self.x_off[b]..self.x_off[b] + l.n].copy_from_slice(&l.x0),
                Block::Nonlinear(nb) => {
                    x[self.x_off[b]..self.x_off[b] + nb.x0.len()].copy_from_slice(&nb.x0)
                }
                Block::Delay { initial, .. } => hist.push(History::new(*initial)),
                _ => {}
            }
        }
        for &(b, _) in &self.sampled {
            match &self.d.nodes[b].block {
                Block::Discrete(db) => {
                    xd.push(db.sys.x0.clone());
                    pid.push(None);
                }
                Block::Pid(p) => {
                    xd.push(Vec::new());
                    pid.push(Some(match p.algorithm {
                        PidAlgorithm::Position => PidRun::Position(PositionPid::new(p.cfg)),
                        PidAlgorithm::Velocity => {
                            PidRun::Velocity(VelocityPid::new(&p.cfg).ok_or_else(|| {
                                Error::InvalidInput(format!(
                                    "block '{}': the velocity algorithm needs integral action (Ti)",
                                    self.d.nodes[b].name
                                ))
                            })?)
                        }
                    }));
                }
                _ => {}
            }
        }
        let ns = self.sampled.len();
        Ok((
            x,
            Discrete {
                mode: vec![0; self.d.nodes.len()],
                mode_val: self
                    .d
                    .nodes
                    .iter()
                    .map(|n| match n.block {
                        Block::Backlash { initial, .. } | Block::RateLimiter { initial, .. } => {
                            initial
                        }
                        _ => 0.0,
                    })
                    .collect(),
                mode_t: vec![0.0; self.d.nodes.len()],
                held: vec![0.0; self.nout],
                xd,
                next_k: vec![0; ns],
                pending: (0..ns).map(|_| None).collect(),
                pid,
                hist,
            },
        ))
    }

    #[inline]
    fn input(&self, b: usize, port: usize, out: &[f64]) -> f64 {
        self.d.nodes[b].inputs[port]
            .iter()
            .map(|(g, o)| g * out[self.out_off[o.block.0] + o.port])
            .sum()
    }

    /// `f` of the values of all input ports of block `b` read from `out` (on the stack for up to 16
    /// inputs).
    #[inline]
    fn with_inputs<R>(&self, b: usize, out: &[f64], f: impl FnOnce(&[f64]) -> R) -> R {
        let m = self.d.nodes[b].inputs.len();
        let mut stack = [0.0; 16];
        let mut heap = Vec::new();
        let u: &mut [f64] = if m <= 16 {
            &mut stack[..m]
        } else {
            heap.resize(m, 0.0);
            &mut heap
        };
        for (k, v) in u.iter_mut().enumerate() {
            *v = self.input(b, k, out);
        }
        f(u)
    }

    /// Output `i` of block `b` from its inputs (already in `out`), the state and the discrete part.
    #[allow(clippy::too_many_arguments)]
    fn eval_port(
        &self,
        b: usize,
        i: usize,
        st: &Discrete,
        t: f64,
        x: &[f64],
        left: bool,
        out: &mut [f64],
    ) {
        let o = self.out_off[b] + i;
        let m = st.mode[b];
        out[o] = match &self.d.nodes[b].block {
            Block::Source(s) => s.at(t, left),
            Block::Gain(k) => k * self.input(b, 0, out),
            Block::Lti(l) => lti_output(l, i, &x[self.x_off[b]..], |k| self.input(b, k, out)),
            Block::Delay { tau, .. } => match self.hist_of[b] {
                Some(h) => st.hist[h].at(t - tau, left),
                None => 0.0,
            },
            Block::Saturation { lo, hi } => match m {
                1 => *hi,
                2 => *lo,
                _ => self.input(b, 0, out),
            },
            Block::DeadZone { lo, hi } => match m {
                1 => self.input(b, 0, out) - hi,
                2 => self.input(b, 0, out) - lo,
                _ => 0.0,
            },
            Block::DeadZoneInverse { lo, hi } => {
                self.input(b, 0, out) + if m == 2 { *lo } else { *hi }
            }
            Block::Relay { high, low, .. } => {
                if m == 1 {
                    *high
                } else {
                    *low
                }
            }
            Block::Quantizer { q } => m as f64 * q,
            Block::Backlash { width, .. } => match m {
                1 => self.input(b, 0, out) - 0.5 * width,
                2 => self.input(b, 0, out) + 0.5 * width,
                _ => st.mode_val[b],
            },
            Block::RateLimiter {
                rising, falling, ..
            } => match m {
                1 => st.mode_val[b] + rising * (t - st.mode_t[b]),
                2 => st.mode_val[b] - falling * (t - st.mode_t[b]),
                _ => self.input(b, 0, out),
            },
            Block::Discrete(_) | Block::Pid(_) => st.held[o],
            Block::Nonlinear(nb) => {
                let xs = &x[self.x_off[b]..self.x_off[b] + nb.x0.len()];
                self.with_inputs(b, out, |u| nb.model.output_one(i, t, xs, u))
            }
        };
    }

    /// The time derivatives of all outputs (`outd`), from the outputs `out` and the state derivative
    /// `xd` (forward-mode differentiation through the diagram, in evaluation order): what a guard on a
    /// signal's slope reads.
    #[allow(clippy::too_many_arguments)]
    fn eval_slope(
        &self,
        st: &Discrete,
        t: f64,
        (x, xd): (&[f64], &[f64]),
        left: bool,
        out: &[f64],
        outd: &mut [f64],
    ) {
        for &(b, i) in &self.order {
            let o = self.out_off[b] + i;
            let m = st.mode[b];
            let ud = |outd: &[f64]| self.input(b, 0, outd);
            outd[o] = match &self.d.nodes[b].block {
                Block::Source(s) => s.slope(t),
                Block::Gain(k) => k * ud(outd),
                // the slope: C x' + D u'
                Block::Lti(l) => lti_output(l, i, &xd[self.x_off[b]..], |k| self.input(b, k, outd)),
                Block::Delay { tau, .. } => match self.hist_of[b] {
                    Some(h) => st.hist[h].slope(t - tau, left),
                    None => 0.0,
                },
                Block::Saturation { .. } => {
                    if m == 0 {
                        ud(outd)
                    } else {
                        0.0
                    }
                }
                Block::DeadZone { .. } | Block::Backlash { .. } => {
                    if m == 0 {
                        0.0
                    } else {
                        ud(outd)
                    }
                }
                Block::DeadZoneInverse { .. } => ud(outd),
                Block::RateLimiter {
                    rising, falling, ..
                } => match m {
                    1 => *rising,
                    2 => -falling,
                    _ => ud(outd),
                },
                Block::Relay { .. }
                | Block::Quantizer { .. }
                | Block::Discrete(_)
                | Block::Pid(_) => 0.0,
                Block::Nonlinear(nb) => {
                    let (xo, n) = (self.x_off[b], nb.x0.len());
                    let (xs, xds) = (&x[xo..xo + n], &xd[xo..xo + n]);
                    self.with_inputs(b, out, |u| {
                        self.with_inputs(b, outd, |ud| {
                            nb.model.output_rate(i, t, (xs, xds), (u, ud))
                        })
                    })
                }
            };
        }
    }

    fn eval(&self, st: &Discrete, t: f64, x: &[f64], left: bool, out: &mut [f64]) {
        for &(b, i) in &self.order {
            self.eval_port(b, i, st, t, x, left, out);
        }
    }

    fn deriv(&self, t: f64, x: &[f64], out: &[f64], dx: &mut [f64]) {
        for (b, node) in self.d.nodes.iter().enumerate() {
            if let Block::Nonlinear(nb) = &node.block {
                let (xo, n) = (self.x_off[b], nb.x0.len());
                if n > 0 {
                    self.with_inputs(b, out, |u| {
                        nb.model.rhs(t, &x[xo..xo + n], u, &mut dx[xo..xo + n]);
                    });
                }
            }
            if let Block::Lti(l) = &node.block {
                let xo = self.x_off[b];
                for i in 0..l.n {
                    let mut v = 0.0;
                    for j in 0..l.n {
                        v += l.a[i * l.n + j] * x[xo + j];
                    }
                    for k in 0..l.m {
                        let bk = l.b[i * l.m + k];
                        if bk != 0.0 {
                            v += bk * self.input(b, k, out);
                        }
                    }
                    dx[xo + i] = v;
                }
            }
        }
    }

    /// The guards of moded block `b` in mode `m` (each must stay >= 0) and the mode each one's violation
    /// leads to.
    fn guards(
        &self,
        b: usize,
        st: &Discrete,
        out: &[f64],
        outd: &[f64],
    ) -> ([(f64, i64); 2], usize) {
        let m = st.mode[b];
        let u = self.input(b, 0, out);
        match &self.d.nodes[b].block {
            Block::RateLimiter {
                rising, falling, ..
            } => {
                let r = out[self.out_off[b]];
                match m {
                    // ramping: until the output meets the input
                    1 => ([(u - r, 0), (0.0, 0)], 1),
                    2 => ([(r - u, 0), (0.0, 0)], 1),
                    // tracking: until the input's slope leaves [-falling, rising]
                    _ => (
                        [
                            (rising - self.input(b, 0, outd), 1),
                            (self.input(b, 0, outd) + falling, 2),
                        ],
                        2,
                    ),
                }
            }
            Block::Backlash { width, .. } => {
                let (hw, last) = (0.5 * width, st.mode_val[b]);
                // Freed at an extreme of its input, the output is taken up again on the same side only
                // once the input has gone `delta` past it: without that margin an input at rest, whose
                // slope is integration noise, frees and engages it at every step (chattering). The
                // output then jumps by `delta` (1e-8 of its scale) in that case only: an input that
                // turns back at an extreme and crosses the gap is taken up exactly.
                let delta = 1e-6 * (last.abs() + hw) + 100.0 * self.atol;
                let (d_up, d_dn) = match st.mode_t[b] {
                    x if x > 0.0 => (delta, 0.0),
                    x if x < 0.0 => (0.0, delta),
                    _ => (0.0, 0.0),
                };
                match m {
                    // engaged: until the input turns back (its slope changes sign), or jumps back
                    // (each written as the switch writes the held value, so that it is exactly 0
                    // right after the switch)
                    1 => ([(self.input(b, 0, outd), 0), ((u - hw) - last, 0)], 2),
                    2 => ([(-self.input(b, 0, outd), 0), (last - (u + hw), 0)], 2),
                    // free: until the input takes up the play on either side
                    _ => (
                        [(last - (u - hw) + d_up, 1), ((u + hw) - last + d_dn, 2)],
                        2,
                    ),
                }
            }
            Block::Saturation { lo, hi } | Block::DeadZone { lo, hi } => match m {
                1 => ([(u - hi, 0), (0.0, 0)], 1),
                2 => ([(lo - u, 0), (0.0, 0)], 1),
                _ => ([(hi - u, 1), (u - lo, 2)], 2),
            },
            Block::DeadZoneInverse { .. } => match m {
                2 => ([(-u, 1), (0.0, 0)], 1),
                _ => ([(u, 2), (0.0, 0)], 1),
            },
            Block::Relay { on, off, .. } => match m {
                1 => ([(u - off, 0), (0.0, 0)], 1),
                _ => ([(on - u, 1), (0.0, 0)], 1),
            },
            Block::Quantizer { q } => {
                let k = m as f64;
                ([(u - (k - 0.5) * q, m - 1), ((k + 0.5) * q - u, m + 1)], 2)
            }
            _ => ([(0.0, 0); 2], 0),
        }
    }

    /// Evaluates the outputs with every moded block's mode made consistent with its input (guards >= 0),
    /// downstream first; switches are recorded. Guards on slopes (a backlash's) are checked on the whole
    /// evaluation, and the pass repeated after a switch.
    fn settle(
        &self,
        st: &mut Discrete,
        t: f64,
        x: &[f64],
        out: &mut [f64],
        log: &mut EventLog,
    ) -> Result<()> {
        let (mut xd, mut outd) = (vec![0.0; self.nx], vec![0.0; self.nout]);
        for _ in 0..MAX_EVENTS_AT_ONE_TIME {
            self.settle_pass(st, t, x, out, log)?;
            if !self.needs_slope {
                return Ok(());
            }
            self.deriv(t, x, out, &mut xd);
            self.eval_slope(st, t, (x, &xd), false, out, &mut outd);
            let mut switched = false;
            for &b in &self.moded {
                if !slope_guarded(&self.d.nodes[b].block) {
                    continue;
                }
                if let (Block::RateLimiter { .. }, 0) = (&self.d.nodes[b].block, st.mode[b]) {
                    // a jump of the input while tracking: ramp from the output before it
                    let (u, last) = (self.input(b, 0, out), st.mode_val[b]);
                    if (u - last).abs() > 1e-12 * (1.0 + u.abs() + last.abs()) {
                        self.switch(b, 2, if u > last { 1 } else { 2 }, st, t, out, log);
                        switched = true;
                        break;
                    }
                }
                let (g, ng) = self.guards(b, st, out, &outd);
                if let Some(k) = g[..ng].iter().position(|(v, _)| *v < 0.0) {
                    self.switch(b, k, g[k].1, st, t, out, log);
                    switched = true;
                    break;
                }
            }
            if !switched {
                return Ok(());
            }
        }
        Err(Error::Numerical(format!(
            "more than {MAX_EVENTS_AT_ONE_TIME} switches at t = {t} s (chattering)"
        )))
    }

    /// Mode `to` for block `b` (its guard `k` violated), with a backlash's held output set.
    #[allow(clippy::too_many_arguments)]
    fn switch(
        &self,
        b: usize,
        k: usize,
        to: i64,
        st: &mut Discrete,
        t: f64,
        out: &[f64],
        log: &mut EventLog,
    ) {
        let m = st.mode[b];
        if let Block::Backlash { width, .. } = &self.d.nodes[b].block {
            let u = self.input(b, 0, out);
            let hw = 0.5 * width;
            st.mode_val[b] = match (m, k, to) {
                (1, 0, _) => u - hw,
                (2, 0, _) => u + hw,
                (_, _, 1) => u - hw,
                (_, _, 2) => u + hw,
                _ => st.mode_val[b], // a jump back into the gap: the output stays where it was
            };
            // which side it was freed from (the guards' margin against chattering), 0 once engaged
            st.mode_t[b] = match (m, k, to) {
                (1, 0, 0) => 1.0,
                (2, 0, 0) => -1.0,
                _ => 0.0,
            };
        }
        if let Block::RateLimiter { .. } = &self.d.nodes[b].block {
            if to == 0 {
                // tracking again: the output is the input (what the jump check compares with)
                st.mode_val[b] = self.input(b, 0, out);
            } else if m == 0 {
                // the ramp starts from the output now (the input, or the output before a jump)
                if k < 2 {
                    st.mode_val[b] = self.input(b, 0, out);
                }
                st.mode_t[b] = t;
            }
        }
        log.push(t, &self.d.nodes[b].name, m, to);
        st.mode[b] = to;
    }

    /// One pass in evaluation order, the modes without slope guards made consistent as it goes.
    fn settle_pass(
        &self,
        st: &mut Discrete,
        t: f64,
        x: &[f64],
        out: &mut [f64],
        log: &mut EventLog,
    ) -> Result<()> {
        let no_slopes = vec![0.0; 0];
        for &(b, i) in &self.order {
            if self.moded.contains(&b) && !slope_guarded(&self.d.nodes[b].block) {
                let mut n = 0;
                loop {
                    let m = st.mode[b];
                    let (g, ng) = self.guards(b, st, out, &no_slopes);
                    let Some(k) = g[..ng].iter().position(|(v, _)| *v < 0.0) else {
                        break;
                    };
                    let to = g[k].1;
                    let to = if let Block::Quantizer { q } = &self.d.nodes[b].block {
                        // jump straight to the level (a quantizer's input may cross many at once)
                        let u = self.input(b, 0, out);
                        let lv = (u / q).round();
                        if lv.abs() > 1e15 {
                            return Err(Error::Numerical(format!(
                                "block '{}': quantizer input {u:e} out of range at t = {t}",
                                self.d.nodes[b].name
                            )));
                        }
                        if lv as i64 == m { to } else { lv as i64 }
                    } else {
                        to
                    };
                    self.switch(b, k, to, st, t, out, log);
                    n += 1;
                    if n > MAX_EVENTS_AT_ONE_TIME {
                        return Err(Error::Numerical(format!(
                            "block '{}' switches without end at t = {t} s (chattering: a relay or limit \
                             in a loop that cannot rest on either side)",
                            self.d.nodes[b].name
                        )));
                    }
                }
            }
            self.eval_port(b, i, st, t, x, false, out);
        }
        if log.at_time(t) > MAX_EVENTS_AT_ONE_TIME {
            return Err(Error::Numerical(format!(
                "more than {MAX_EVENTS_AT_ONE_TIME} switches at t = {t} s (chattering)"
            )));
        }
        Ok(())
    }

    /// The update of sampled block `k` at its instant `t` (inputs read from `out`).
    fn sample(&self, k: usize, st: &mut Discrete, t: f64, out: &[f64]) -> Result<()> {
        let (b, timing) = self.sampled[k];
        let o = self.out_off[b];
        let y: Vec<f64> = match &self.d.nodes[b].block {
            Block::Discrete(db) => {
                let l = &db.sys;
                let u: Vec<f64> = (0..l.m).map(|j| self.input(b, j, out)).collect();
                let xd = &st.xd[k];
                let y: Vec<f64> = (0..l.p)
                    .map(|i| {
                        (0..l.n).map(|j| l.c[i * l.n + j] * xd[j]).sum::<f64>()
                            + (0..l.m).map(|j| l.d[i * l.m + j] * u[j]).sum::<f64>()
                    })
                    .collect();
                let next: Vec<f64> = (0..l.n)
                    .map(|i| {
                        (0..l.n).map(|j| l.a[i * l.n + j] * xd[j]).sum::<f64>()
                            + (0..l.m).map(|j| l.b[i * l.m + j] * u[j]).sum::<f64>()
                    })
                    .collect();
                st.xd[k] = next;
                y
            }
            Block::Pid(_) => {
                let (r, ym) = (self.input(b, 0, out), self.input(b, 1, out));
                let u = match st.pid[k].as_mut() {
                    Some(PidRun::Position(p)) => p.update(r, ym, 0.0).0,
                    Some(PidRun::Velocity(p)) => p.update(r, ym, 0.0).0,
                    None => 0.0,
                };
                vec![u]
            }
            _ => return Ok(()),
        };
        if y.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "block '{}' produced a non-finite output at t = {t} s",
                self.d.nodes[b].name
            )));
        }
        if timing.delay > 0.0 {
            st.pending[k] = Some((t + timing.delay, y));
        } else {
            st.held[o..o + y.len()].copy_from_slice(&y);
        }
        Ok(())
    }
}

struct EventLog {
    kept: Vec<SimEvent>,
    count: usize,
    last_t: f64,
    at_last_t: usize,
}

impl EventLog {
    fn push(&mut self, t: f64, block: &str, from: i64, to: i64) {
        self.count += 1;
        if t == self.last_t {
            self.at_last_t += 1;
        } else {
            self.last_t = t;
            self.at_last_t = 1;
        }
        if self.kept.len() < MAX_EVENTS_KEPT {
            self.kept.push(SimEvent {
                t,
                block: block.to_string(),
                from,
                to,
            });
        }
    }

    fn at_time(&self, t: f64) -> usize {
        if t == self.last_t { self.at_last_t } else { 0 }
    }
}

/// The right-hand side within one step: the discrete part frozen.
struct Frozen<'s, 'a> {
    sys: &'s Sys<'a>,
    st: &'s Discrete,
    out: Vec<f64>,
    t_mid: f64,
    evals: usize,
}

impl Rhs for Frozen<'_, '_> {
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        self.evals += 1;
        self.sys.eval(self.st, t, y, t >= self.t_mid, &mut self.out);
        self.sys.deriv(t, y, &self.out, dy);
        if dy.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "the simulation diverged at t = {t:.6} s (a derivative is not finite)"
            )));
        }
        Ok(())
    }
}

/// Breakpoints: times with their echo depth, sorted, close times merged.
struct Breaks {
    v: Vec<(f64, u8)>,
}

impl Breaks {
    fn insert(&mut self, t: f64, depth: u8) {
        let eps = 1e-12 * t.abs().max(1e-300);
        let k = self.v.partition_point(|&(x, _)| x < t - eps);
        if let Some(e) = self.v.get_mut(k) {
            if (e.0 - t).abs() <= eps {
                e.1 = e.1.min(depth);
                return;
            }
        }
        self.v.insert(k, (t, depth));
    }
}

/// Simulates the diagram (see the module [`super`] for the method and its accuracy).
pub fn simulate(d: &Diagram, opts: &SimOptions) -> Result<SimResult> {
    opts.validate()?;
    let mut sys = Sys::compile(d)?;
    sys.atol = opts.atol;
    let sys = sys; // read-only from here on
    let horizon = opts.horizon_s;
    let (mut x, mut st) = sys.initial()?;
    let n = sys.nx;
    let tau_min = sys.taus.iter().copied().fold(f64::INFINITY, f64::min);
    let h_max = opts.h_max_s.unwrap_or(horizon / 50.0).min(tau_min);
    let mut log = EventLog {
        kept: Vec::new(),
        count: 0,
        last_t: f64::NAN,
        at_last_t: 0,
    };
    let mut stats = SimStats::default();
    let mut breaks = Breaks { v: Vec::new() };
    {
        let mut bp = Vec::new();
        for node in &d.nodes {
            if let Block::Source(s) = &node.block {
                s.breakpoints(horizon, &mut bp);
            }
        }
        // t = 0 too: the inputs of the delays leave their initial history there
        breaks.insert(0.0, 0);
        for t in bp {
            breaks.insert(t, 0);
        }
    }
    let t_grid: Vec<f64> = (0..opts.points)
        .map(|i| horizon * i as f64 / (opts.points - 1) as f64)
        .collect();
    let mut rec = vec![Vec::with_capacity(opts.points); sys.nout];
    let mut rec_mode = vec![Vec::with_capacity(opts.points); sys.moded.len()];
    let mut gi = 0; // next grid point to record
    let (mut cubic_nodes, mut cubic_raw) = (Vec::new(), vec![Vec::new(); sys.nout]);

    let mut out = vec![0.0; sys.nout];
    let mut t = 0.0f64;
    // t = 0: consistent modes, then the samples and breakpoints due at 0
    sys.settle(&mut st, t, &x, &mut out, &mut log)?;
    process_due(
        &sys,
        &mut st,
        &mut breaks,
        &mut stats,
        t,
        horizon,
        &x,
        &mut out,
        &mut log,
    )?;

    let mut work = Work::new(n);
    let mut h = h_max.min(horizon * 1e-4).max(horizon * 1e-12);
    let mut xs = vec![0.0; n];
    let mut out2 = vec![0.0; sys.nout];
    let mut fsal_valid = false;
    let h_floor = 64.0 * f64::EPSILON * horizon;
    let mut steps_taken = 0usize;
    while t < horizon {
        steps_taken += 1;
        if steps_taken % 1024 == 0 {
            crate::cancel::check()?;
        }
        let t_stop = next_stop(&sys, &st, &breaks, t, horizon);
        // stage 0
        if !fsal_valid {
            let mut f = Frozen {
                sys: &sys,
                st: &st,
                out: std::mem::take(&mut out2),
                t_mid: f64::INFINITY,
                evals: 0,
            };
            f.eval(t, &x, work.k0_mut())?;
            stats.rhs_evals += f.evals;
            out2 = f.out;
        }
        // one accepted step of length h (landing exactly on t_stop when it reaches it)
        let (hh, landing, err) = loop {
            let mut hh = h.min(h_max);
            // within rounding of the stop (0.2 + 0.1 is not 0.3): land on it
            let landing = t + hh >= t_stop - 1e-12 * t_stop.abs();
            if landing {
                hh = t_stop - t;
            }
            let mut f = Frozen {
                sys: &sys,
                st: &st,
                out: std::mem::take(&mut out2),
                t_mid: t + 0.5 * hh,
                evals: 0,
            };
            let res = work.step(&mut f, t, &x, hh, opts.rtol, opts.atol);
            stats.rhs_evals += f.evals;
            out2 = f.out;
            // A trial step whose stages overflow (a stiff mode far outside its stability region) is
            // rejected like one whose error is too large; only at the floor is it a divergence.
            let err = match res {
                Ok(e) if e.is_finite() => e,
                Ok(_) => f64::INFINITY,
                Err(e) if hh * 0.2 < h_floor => return Err(e),
                Err(_) => f64::INFINITY,
            };
            if err <= 1.0 {
                break (hh, landing, err);
            }
            stats.rejected += 1;
            h = hh * (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 1.0);
            if h < h_floor {
                return Err(Error::Numerical(format!(
                    "the step size fell below {h_floor:.1e} s at t = {t:.6} s: the model is stiff or \
                     singular there"
                )));
            }
        };
        stats.steps += 1;
        if stats.steps > opts.max_steps {
            return Err(Error::Numerical(format!(
                "more than {} steps by t = {t:.6} s (raise max_steps, loosen the tolerances, or check \
                 for chattering)",
                opts.max_steps
            )));
        }
        if work.y1.iter().any(|v| !v.is_finite() || v.abs() > 1e150) {
            return Err(Error::Numerical(format!(
                "the simulation diverged at t = {:.6} s (a state passed 1e150)",
                t + hh
            )));
        }
        {
            let mut f = Frozen {
                sys: &sys,
                st: &st,
                out: std::mem::take(&mut out2),
                t_mid: t + 0.5 * hh,
                evals: 0,
            };
            let res = work.dense(&mut f, t, &x, hh);
            stats.rhs_evals += f.evals;
            out2 = f.out;
            res?;
        }
        // events: the earliest guard violation on the step, located on the interpolant
        let sigma_end = if sys.moded.is_empty() {
            None
        } else {
            locate_event(&sys, &st, &work, &x, t, hh, &mut xs, &mut out2)
        };
        let event = sigma_end.map(|(_, i)| i);
        let (sig, t_new) = match sigma_end {
            Some((s, _)) if s < 1.0 => (s, t + s * hh),
            _ => (1.0, if landing { t_stop } else { t + hh }),
        };
        // history of the delays' inputs on [t, t_new]
        if !sys.taus.is_empty() {
            let mut vals = vec![[0.0f64; 8]; sys.taus.len()];
            for (j, &nd) in NODES.iter().enumerate() {
                let s = nd * sig;
                work.interpolate(&x, s, &mut xs);
                sys.eval(&st, t + s * hh, &xs, j == 7, &mut out2);
                for (b, hidx) in sys.hist_of.iter().enumerate() {
                    if let Some(k) = hidx {
                        vals[*k][j] = sys.input(b, 0, &out2);
                    }
                }
            }
            for (k, v) in vals.into_iter().enumerate() {
                st.hist[k].push(t, t_new, v);
            }
        }
        if opts.record_steps {
            let mut v = [[0.0f64; 4]; 0].to_vec();
            v.resize(sys.nout, [0.0; 4]);
            for (j, s3) in [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().enumerate() {
                let s = s3 * sig;
                work.interpolate(&x, s, &mut xs);
                sys.eval(&st, t + s * hh, &xs, j == 3, &mut out2);
                for (vi, o) in v.iter_mut().zip(&out2) {
                    vi[j] = *o;
                }
            }
            if cubic_nodes.is_empty() {
                cubic_nodes.push(t);
            }
            cubic_nodes.push(t_new);
            for (c, vi) in cubic_raw.iter_mut().zip(&v) {
                c.push(*vi);
            }
        }
        // output points in [t, t_new) (one within rounding of a stop is taken after it, as a right limit)
        let t_cut = if sig >= 1.0 && landing {
            t_new - 1e-12 * t_new.abs()
        } else {
            t_new
        };
        while gi < t_grid.len() && t_grid[gi] < t_cut {
            let s = ((t_grid[gi] - t) / hh).clamp(0.0, 1.0);
            work.interpolate(&x, s, &mut xs);
            sys.eval(&st, t_grid[gi], &xs, false, &mut out2);
            record(&sys, &st, &out2, &mut rec, &mut rec_mode);
            gi += 1;
        }
        // advance
        if sig < 1.0 {
            work.interpolate(&x, sig, &mut xs);
            x.copy_from_slice(&xs);
        } else {
            x.copy_from_slice(&work.y1);
        }
        t = t_new;
        if sys.needs_slope {
            // an engaged backlash's output at the step end: what its jump guard compares with
            sys.eval(&st, t, &x, true, &mut out2);
            for &b in &sys.moded {
                match (&d.nodes[b].block, st.mode[b]) {
                    (Block::Backlash { .. }, 1 | 2) | (Block::RateLimiter { .. }, 0) => {
                        st.mode_val[b] = out2[sys.out_off[b]];
                    }
                    _ => {}
                }
            }
        }
        let h_next = hh * (0.9 * err.max(1e-30).powf(-1.0 / 8.0)).clamp(0.333, 6.0);
        h = if landing && sig >= 1.0 {
            h.max(h_next)
        } else {
            h_next
        };
        fsal_valid = event.is_none() && !landing;
        if fsal_valid {
            work.carry_fsal();
        }
        if let Some(i) = event {
            // the located guard's switch is made, whatever rounding says at the new point (a guard at
            // rounding level of 0 there would otherwise be found again at the next step's start)
            sys.eval(&st, t, &x, false, &mut out);
            let b = sys.moded[i / 2];
            let outd = if sys.needs_slope {
                let mut xd = vec![0.0; n];
                let mut od = vec![0.0; sys.nout];
                sys.deriv(t, &x, &out, &mut xd);
                sys.eval_slope(&st, t, (&x, &xd), false, &out, &mut od);
                od
            } else {
                Vec::new()
            };
            let (g, ng) = sys.guards(b, &st, &out, &outd);
            if i % 2 < ng {
                sys.switch(b, i % 2, g[i % 2].1, &mut st, t, &out, &mut log);
            }
            sys.settle(&mut st, t, &x, &mut out, &mut log)?;
            stats.events = log.count;
            for &tau in &sys.echo_taus {
                if t + tau <= horizon {
                    breaks.insert(t + tau, 1.min(sys.echo_depth));
                }
            }
            fsal_valid = false;
        }
        if landing && sig >= 1.0 {
            process_due(
                &sys,
                &mut st,
                &mut breaks,
                &mut stats,
                t,
                horizon,
                &x,
                &mut out,
                &mut log,
            )?;
            fsal_valid = false;
        }
    }
    // the last point(s)
    sys.settle(&mut st, t, &x, &mut out, &mut log)?;
    while gi < t_grid.len() {
        record(&sys, &st, &out, &mut rec, &mut rec_mode);
        gi += 1;
    }
    stats.events = log.count;
    let mut signals = Vec::new();
    let mut cubics = Vec::new();
    for (b, node) in d.nodes.iter().enumerate() {
        if node.hidden {
            continue;
        }
        let p = node.user_outputs;
        for k in 0..p {
            let name = match &node.block {
                Block::Nonlinear(nb) if p > 1 => {
                    format!("{}.{}", node.name, nb.model().output_names()[k])
                }
                _ if p == 1 => node.name.clone(),
                _ => format!("{}.{k}", node.name),
            };
            signals.push(Trace {
                name,
                values: std::mem::take(&mut rec[sys.out_off[b] + k]),
            });
            if opts.record_steps {
                cubics.push(
                    cubic_raw[sys.out_off[b] + k]
                        .iter()
                        .map(|v: &[f64; 4]| crate::time::cubic_through_thirds(*v))
                        .collect(),
                );
            }
        }
    }
    let modes = sys
        .moded
        .iter()
        .zip(rec_mode)
        .map(|(&b, values)| ModeTrace {
            block: d.nodes[b].name.clone(),
            labels: match &d.nodes[b].block {
                Block::Saturation { .. } => vec!["linear", "upper", "lower"],
                Block::DeadZone { .. } => vec!["inside", "above", "below"],
                Block::DeadZoneInverse { .. } => vec!["positive", "positive", "negative"],
                Block::Relay { .. } => vec!["off", "on"],
                Block::Backlash { .. } => vec!["free", "pushed up", "pushed down"],
                Block::RateLimiter { .. } => vec!["tracking", "rising", "falling"],
                _ => vec![],
            },
            values,
        })
        .collect();
    Ok(SimResult {
        t: t_grid,
        signals,
        modes,
        events: log.kept,
        stats,
        options: opts.clone(),
        steps: opts.record_steps.then_some(StepCubics {
            nodes: cubic_nodes,
            cubics,
        }),
    })
}

/// Blocks whose guards read a slope (checked on a whole evaluation, after the others settle).
fn slope_guarded(b: &Block) -> bool {
    matches!(b, Block::Backlash { .. } | Block::RateLimiter { .. })
}

/// Whether a jump at a delay's output can come back to a delay's input at the same instant, around a
/// cycle among the delays (the graph: delay `i -> j` when output `i` reaches input `j` through blocks
/// with feedthrough only).
/// Per delay (in history order): whether its output reaches, through blocks that pass their input
/// straight through and through other delays, a continuous state's derivative (an LTI block's input with
/// a nonzero `B` column, a nonlinear plant with states) or a block with a mode.
fn echo_needed(d: &Diagram, hist_of: &[Option<usize>]) -> Vec<bool> {
    let mut readers: Vec<Vec<Vec<(usize, usize)>>> = d
        .nodes
        .iter()
        .map(|n| vec![Vec::new(); n.block.ports().1])
        .collect();
    for (b, node) in d.nodes.iter().enumerate() {
        for (k, w) in node.inputs.iter().enumerate() {
            for (_, o) in w {
                readers[o.block.0][o.port].push((b, k));
            }
        }
    }
    let drives_dynamics = |c: usize, k: usize| match &d.nodes[c].block {
        Block::Lti(l) => (0..l.n).any(|i| l.b[i * l.m + k] != 0.0),
        Block::Nonlinear(nb) => nb.model().nstates() > 0,
        b => b.is_moded(),
    };
    let mut need = Vec::new();
    for (from, h) in hist_of.iter().enumerate() {
        if h.is_none() {
            continue;
        }
        let mut seen: Vec<Vec<bool>> = d
            .nodes
            .iter()
            .map(|n| vec![false; n.block.ports().1])
            .collect();
        let mut stack = vec![(from, 0usize)];
        let mut found = false;
        while let Some((b, p)) = stack.pop() {
            for &(c, k) in &readers[b][p] {
                if drives_dynamics(c, k) {
                    found = true;
                    break;
                }
                for i in 0..d.nodes[c].block.ports().1 {
                    let passes = hist_of[c].is_some() || d.nodes[c].block.depends(i, k);
                    if passes && !seen[c][i] {
                        seen[c][i] = true;
                        stack.push((c, i));
                    }
                }
            }
            if found {
                break;
            }
        }
        need.push(found);
    }
    need
}

fn neutral(d: &Diagram, hist_of: &[Option<usize>]) -> bool {
    let nb = d.nodes.len();
    // readers of each output: (block, input port)
    let mut readers: Vec<Vec<Vec<(usize, usize)>>> = d
        .nodes
        .iter()
        .map(|n| vec![Vec::new(); n.block.ports().1])
        .collect();
    for (b, node) in d.nodes.iter().enumerate() {
        for (k, w) in node.inputs.iter().enumerate() {
            for (_, o) in w {
                readers[o.block.0][o.port].push((b, k));
            }
        }
    }
    // delays reached from delay `from`'s output through feedthrough outputs only
    let reach = |from: usize| -> Vec<usize> {
        let mut seen: Vec<Vec<bool>> = d
            .nodes
            .iter()
            .map(|n| vec![false; n.block.ports().1])
            .collect();
        let mut stack = vec![(from, 0usize)];
        let mut hits = Vec::new();
        while let Some((b, p)) = stack.pop() {
            for &(c, k) in &readers[b][p] {
                if hist_of[c].is_some() {
                    hits.push(c);
                    continue;
                }
                for i in 0..d.nodes[c].block.ports().1 {
                    if d.nodes[c].block.depends(i, k) && !seen[c][i] {
                        seen[c][i] = true;
                        stack.push((c, i));
                    }
                }
            }
        }
        hits
    };
    let edges: Vec<Vec<usize>> = (0..nb)
        .map(|b| {
            if hist_of[b].is_some() {
                reach(b)
            } else {
                Vec::new()
            }
        })
        .collect();
    // a cycle among the delays (depth-first, colours)
    fn dfs(b: usize, edges: &[Vec<usize>], colour: &mut [u8]) -> bool {
        colour[b] = 1;
        for &c in &edges[b] {
            if colour[c] == 1 || (colour[c] == 0 && dfs(c, edges, colour)) {
                return true;
            }
        }
        colour[b] = 2;
        false
    }
    let mut colour = vec![0u8; nb];
    (0..nb).any(|b| hist_of[b].is_some() && colour[b] == 0 && dfs(b, &edges, &mut colour))
}

fn record(
    sys: &Sys<'_>,
    st: &Discrete,
    out: &[f64],
    rec: &mut [Vec<f64>],
    rec_mode: &mut [Vec<i64>],
) {
    for (r, v) in rec.iter_mut().zip(out) {
        r.push(*v);
    }
    for (r, &b) in rec_mode.iter_mut().zip(&sys.moded) {
        r.push(st.mode[b]);
    }
}

/// The next time the integration must stop at: a breakpoint, a sample instant, a pending output, the end.
fn next_stop(sys: &Sys<'_>, st: &Discrete, breaks: &Breaks, t: f64, horizon: f64) -> f64 {
    let eps = 1e-12 * t.abs().max(1e-300);
    let mut s = horizon;
    if let Some(&(b, _)) = breaks.v.iter().find(|&&(b, _)| b > t + eps) {
        s = s.min(b);
    }
    for (k, &(_, tm)) in sys.sampled.iter().enumerate() {
        s = s.min(sample_time(tm, st.next_k[k]));
        if let Some((ta, _)) = &st.pending[k] {
            s = s.min(*ta);
        }
    }
    s
}

fn sample_time(tm: Timing, k: u64) -> f64 {
    tm.offset + k as f64 * tm.ts
}

/// Everything due at `t`: pending outputs, then samples (in evaluation order), then breakpoints; each
/// re-emitted through the delays; the modes settled after.
#[allow(clippy::too_many_arguments)]
fn process_due(
    sys: &Sys<'_>,
    st: &mut Discrete,
    breaks: &mut Breaks,
    stats: &mut SimStats,
    t: f64,
    horizon: f64,
    x: &[f64],
    out: &mut [f64],
    log: &mut EventLog,
) -> Result<()> {
    let eps = 1e-12 * t.abs().max(1e-300);
    let mut echo: Option<u8> = None;
    for k in 0..sys.sampled.len() {
        if let Some((ta, _)) = &st.pending[k] {
            if *ta <= t + eps {
                if let Some((_, y)) = st.pending[k].take() {
                    let o = sys.out_off[sys.sampled[k].0];
                    st.held[o..o + y.len()].copy_from_slice(&y);
                    echo = Some(0);
                }
            }
        }
    }
    let mut sampled_any = false;
    for k in 0..sys.sampled.len() {
        let tm = sys.sampled[k].1;
        if sample_time(tm, st.next_k[k]) <= t + eps {
            if !sampled_any {
                sys.settle(st, t, x, out, log)?;
            } else {
                sys.eval(st, t, x, false, out);
            }
            sampled_any = true;
            sys.sample(k, st, t, out)?;
            stats.samples += 1;
            st.next_k[k] += 1;
            echo = Some(0);
        }
    }
    while let Some(&(b, depth)) = breaks.v.first() {
        if b > t + eps {
            break;
        }
        breaks.v.remove(0);
        stats.breakpoints += 1;
        echo = Some(echo.map_or(depth, |e| e.min(depth)));
    }
    if let Some(depth) = echo {
        if depth < sys.echo_depth {
            for &tau in &sys.echo_taus {
                if t + tau <= horizon {
                    breaks.insert(t + tau, depth + 1);
                }
            }
        }
    }
    sys.settle(st, t, x, out, log)?;
    Ok(())
}

/// The earliest guard violation on the step `[t, t + h]` (as a fraction of the step), located on the
/// interpolant by the Illinois variant of regula falsi to a few rounding units; the returned point is on
/// the violated side so that the new mode starts consistent.
#[allow(clippy::too_many_arguments)]
fn locate_event(
    sys: &Sys<'_>,
    st: &Discrete,
    work: &Work,
    x0: &[f64],
    t: f64,
    h: f64,
    xs: &mut [f64],
    out: &mut [f64],
) -> Option<(f64, usize)> {
    let g_at = |s: f64, xs: &mut [f64], out: &mut [f64]| -> Vec<f64> {
        work.interpolate(x0, s, xs);
        sys.eval(st, t + s * h, xs, s >= 0.5, out);
        let mut outd = Vec::new();
        if sys.needs_slope {
            let mut xd = vec![0.0; sys.nx];
            outd = vec![0.0; sys.nout];
            sys.deriv(t + s * h, xs, out, &mut xd);
            sys.eval_slope(st, t + s * h, (xs, &xd), s >= 0.5, out, &mut outd);
        }
        let mut v = Vec::new();
        for &b in &sys.moded {
            let (g, ng) = sys.guards(b, st, out, &outd);
            v.extend(g[..ng].iter().map(|p| p.0));
            v.extend(std::iter::repeat_n(f64::INFINITY, 2 - ng));
        }
        v
    };
    let g1 = g_at(1.0, xs, out);
    let gm = g_at(0.5, xs, out);
    let mut best: Option<(f64, usize)> = None;
    for i in 0..g1.len() {
        let (lo, hi) = if gm[i] < 0.0 {
            (0.0, 0.5)
        } else if g1[i] < 0.0 {
            (0.5, 1.0)
        } else {
            continue;
        };
        let (mut a, mut b) = (lo, hi);
        let (mut ga, mut gb) = if lo == 0.0 {
            (g_at(0.0, xs, out)[i].max(0.0), gm[i])
        } else {
            (gm[i], g1[i])
        };
        if let Some((bs, _)) = best {
            if a >= bs {
                continue;
            }
        }
        let tol = 4.0 * f64::EPSILON * (t.abs() / h.abs()).max(1.0);
        let mut side = 0i8;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            let mut c = if ga == gb {
                0.5 * (a + b)
            } else {
                b - gb * (b - a) / (gb - ga)
            };
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let gc = g_at(c, xs, out)[i];
            if gc < 0.0 {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        if best.is_none_or(|(x, _)| b < x) {
            best = Some((b, i));
        }
    }
    best
}

/// Output `i` of a linear block, `sum_j C_ij x_j + sum_k D_ik u_k` (with `x'` and `u'`: its slope); `x`
/// starts at the block's states.
fn lti_output(l: &Lti, i: usize, x: &[f64], u: impl Fn(usize) -> f64) -> f64 {
    let mut y = 0.0;
    for j in 0..l.n {
        y += l.c[i * l.n + j] * x[j];
    }
    for k in 0..l.m {
        let dk = l.d[i * l.m + k];
        if dk != 0.0 {
            y += dk * u(k);
        }
    }
    y
}
