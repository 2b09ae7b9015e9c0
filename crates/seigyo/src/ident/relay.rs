//! Relay autotuning (Åström & Hägglund, "Automatic tuning of simple regulators with specifications on
//! phase and amplitude margins", Automatica 20, 1984): a relay in feedback with the plant, run in the
//! hybrid simulator of [`crate::sim`] with the plant's delays exact, until the limit cycle has settled;
//! from the cycle the ultimate gain and period, the point of `G(jω)` it identifies, and the tuning rules
//! that take `Ku`, `Tu`.
//!
//! # The loop
//! `u = b + d` while the relay is on, `u = b - d` while off (`b` the bias, `d` the amplitude); the relay
//! reads `e = r - y` and switches on when `e > ε`, off when `e < -ε` (`ε` the hysteresis; `r` the set
//! point). It starts off.
//!
//! # Closed forms (tested)
//! Ideal relay (`ε = 0`, `b = r = 0`) on `K e^{-Ls}/(Ts + 1)`, `K > 0`: after the first switch (at `t = L`)
//! the cycle is exact, with amplitude `a = K d (1 - e^{-L/T})` and half-period `L + T ln(2 - e^{-L/T})`.
//!
//! With hysteresis the switches happen at `y = ∓ε` (derived here). At a switch to `+d`, `y = -ε` and falls;
//! for `L` more the plant still sees `-d`: `y_min = -Kd + (Kd - ε) e^{-L/T}`; then `y` rises towards `Kd`
//! and meets `+ε` after `T ln((Kd - y_min)/(Kd - ε))`. So (for `Kd > ε`)
//!
//! `a = Kd (1 - e^{-L/T}) + ε e^{-L/T}`, half-period `L + T ln(2Kd/(Kd - ε) - e^{-L/T})`,
//!
//! both reducing to the ideal relay's at `ε = 0`.
//!
//! # Estimates
//! - **Describing function** (Gelb & Vander Velde 1968; Åström & Hägglund 1984): the relay's first
//!   harmonic gain for a sine of amplitude `a` is `N(a) = 4d/(π a) (sqrt(1 - ε²/a²) - j ε/a)`; the cycle is
//!   predicted where `G(jω) = -1/N(a) = -π/(4d) (sqrt(a² - ε²) + j ε)`. Its `Ku` is
//!   `4d/(π sqrt(a² - ε²))` (the reciprocal of the point's distance along the negative real axis; `4d/(π a)`
//!   for the ideal relay), `Tu` the measured period. The cycle is not a sine, so this is biased: on
//!   `e^{-s}/(s + 1)` by `-10.95 %` (`Ku = 4/(π (1 - e^{-1})) = 2.0142` vs the exact `2.2618`), on `e^{-Ls}`
//!   by `+27.3 %` (`4/π`).
//! - **Refined** (the fundamental of the measured cycle): with `X1 = (2/P) ∫_P x(t) e^{-jωt} dt` over
//!   exactly one period of the simulator's dense output (one cubic per step, integrated by 5-point
//!   Gauss–Legendre), the identified point is `G(jω) = Y1/U1` (exact for a linear plant in periodic steady
//!   state) and `Ku = |U1|/|Y1| = 1/|G(jω)|`. What remains is the relay's phase error (its switches are at
//!   zero crossings of the whole error, not of its fundamental): `arg G(jω) ≠ -180°`, so `ω` is off the
//!   phase crossover. Measured biases against [`crate::pid::ultimate_point`] (tested), DF / refined /
//!   `Tu`, in %: `e^{-s}` +27.32 / 0 / 0; `e^{-0.2s}/(s+1)` -17.39 / +1.48 / -1.47; `e^{-s}/(s+1)`
//!   -10.95 / +3.18 / -3.79; `e^{-5s}/(s+1)` +13.23 / +0.90 / -3.88; `e^{-0.5s}/((s+1)(0.5s+1))`
//!   -5.70 / -0.21 / +0.15; `1/(s+1)^3` -2.40 / -3.15 / +1.44 (a nearly sinusoidal cycle, where the
//!   describing function is good and a `1.4 %` frequency offset is `3.1 %` in `|G|`).
//! - **Static gain** (for AMIGO): with a bias `b ≠ 0` the cycle is asymmetric and its mean values give
//!   `K = Y0/U0` (exact for a linear plant in periodic steady state); without a bias, the model's `G(0)`.
//!
//! # Rules (standard form `K (1 + 1/(Ti s) + Td s)`, ideal derivative), from `Ku`, `Tu`
//! - Ziegler–Nichols (1942; seed 001 §3.1): P `0.5 Ku`; PI `0.45 Ku`, `Tu/1.2`; PID `0.6 Ku`, `Tu/2`,
//!   `Tu/8` (as [`crate::pid::zn_ultimate`]).
//! - Tyreus–Luyben (Tyreus & Luyben, Ind. Eng. Chem. Res. 31, 1992): PI `Ku/3.2`, `2.2 Tu`; PID `Ku/2.2`,
//!   `2.2 Tu`, `Tu/6.3`.
//! - AMIGO, frequency-response form (Åström & Hägglund, *Advanced PID Control*, ISA 2006, ch. 7), with
//!   `κ = 1/(K Ku)`: PI `0.16 Ku`, `Ti = Tu/(1 + 4.5 κ)`; PID `(0.3 - 0.1 κ⁴) Ku`, `Ti = 0.6 Tu/(1 + 2κ)`,
//!   `Td = 0.15 (1 - κ) Tu/(1 - 0.95 κ)`. (The formulas as several independent implementations print them;
//!   the book's equation numbers were not checked here.)

use num_complex::Complex64;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::ident::Record;
use crate::pid::{Form, Pid, StandardForm, Structure};
use crate::sim::{Block, BlockId, Diagram, Out, Signal, SimOptions, SimResult, simulate};
use crate::tf::Tf;

/// The relay's block name in the experiment's diagram.
const RELAY: &str = "autotune_relay";
/// The measured output's block name (a unit gain on the user's output).
const MEASURED: &str = "autotune_y";
/// The set point's block name.
const SETPOINT: &str = "autotune_r";
/// Largest step, in parts of the period, of the run the cycle is measured on.
const STEPS_PER_PERIOD: f64 = 256.0;

/// Options of [`relay_experiment`] and [`relay_experiment_diagram`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RelayOptions {
    /// The relay amplitude `d` (> 0): the output is `bias ± d`.
    pub amplitude: f64,
    /// The hysteresis `ε` (>= 0; 0 the ideal relay): on when `r - y > ε`, off when `r - y < -ε`.
    pub hysteresis: f64,
    /// The relay's offset `b`: with `b ≠ 0` the cycle is asymmetric and gives the static gain.
    pub bias: f64,
    /// The set point `r` the relay's error is taken from.
    pub setpoint: f64,
    /// Periods measured after the transient (>= 1): that many successive periods (and one before) must
    /// agree, in period and amplitude, to `settle_rtol`.
    pub periods: usize,
    /// Relative agreement of successive periods and amplitudes that counts as settled.
    pub settle_rtol: f64,
    /// The longest simulated time (s); `None`: 200 ultimate periods of the model (or 200 of its slowest
    /// time constant plus delays); required for [`relay_experiment_diagram`].
    pub max_time_s: Option<f64>,
    /// Output points of the experiment's record (2 to [`crate::sim::MAX_POINTS`]).
    pub record_points: usize,
}

impl Default for RelayOptions {
    /// `d = 1`, ideal, no bias, `r = 0`, 4 periods, `settle_rtol = 1e-6`, record of 4001 points.
    fn default() -> RelayOptions {
        RelayOptions {
            amplitude: 1.0,
            hysteresis: 0.0,
            bias: 0.0,
            setpoint: 0.0,
            periods: 4,
            settle_rtol: 1e-6,
            max_time_s: None,
            record_points: 4001,
        }
    }
}

impl RelayOptions {
    fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidInput(format!("relay experiment: {m}")));
        if !(self.amplitude > 0.0 && self.amplitude.is_finite()) {
            return bad(format!(
                "the relay amplitude must be positive and finite (got {})",
                self.amplitude
            ));
        }
        if !(self.hysteresis >= 0.0 && self.hysteresis.is_finite()) {
            return bad(format!(
                "the hysteresis must be >= 0 and finite (got {})",
                self.hysteresis
            ));
        }
        if !(self.bias.is_finite() && self.setpoint.is_finite()) {
            return bad("the bias and the set point must be finite".into());
        }
        if self.bias.abs() >= self.amplitude {
            return bad(format!(
                "the bias {} must be smaller in size than the amplitude {} (else the relay's output \
                 never changes sign about the bias)",
                self.bias, self.amplitude
            ));
        }
        if self.periods == 0 {
            return bad("periods must be at least 1".into());
        }
        if !(self.settle_rtol > 0.0 && self.settle_rtol < 1.0) {
            return bad(format!(
                "settle_rtol must be in (0, 1) (got {})",
                self.settle_rtol
            ));
        }
        if let Some(t) = self.max_time_s {
            if !(t > 0.0 && t.is_finite()) {
                return bad(format!("max_time_s must be positive and finite (got {t})"));
            }
        }
        if !(2..=crate::sim::MAX_POINTS).contains(&self.record_points) {
            return bad(format!(
                "record_points must be 2 to {} (got {})",
                crate::sim::MAX_POINTS,
                self.record_points
            ));
        }
        Ok(())
    }
}

/// A complex number as `{"re", "im"}` (the conventions' JSON form).
fn complex<S: serde::Serializer>(z: &Complex64, s: S) -> core::result::Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&crate::serde_util::ReIm(*z), s)
}

/// The exact ultimate point of the model ([`crate::pid::ultimate_point`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UltimatePoint {
    /// Ultimate gain.
    pub ku: f64,
    /// Ultimate period (s).
    pub tu_s: f64,
}

/// The estimates' errors against the exact ultimate point, in % (`100 (estimate/exact - 1)`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RelayBias {
    /// Of the describing-function `Ku`.
    pub ku_describing_function_pct: f64,
    /// Of the refined `Ku`.
    pub ku_pct: f64,
    /// Of the measured period as `Tu`.
    pub tu_pct: f64,
}

/// The closed loop of a rule's controller on the model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RuleCheck {
    /// Whether the closed loop is asymptotically stable (rightmost characteristic roots, delay exact).
    pub stable: bool,
    /// The rightmost characteristic root's real part (1/s).
    pub spectral_abscissa: f64,
    /// Gain margin of the loop `C G` (factor), when it has one.
    pub gain_margin: Option<f64>,
    /// Phase margin (deg).
    pub phase_margin_deg: Option<f64>,
    /// Delay margin (s).
    pub delay_margin_s: Option<f64>,
}

/// A rule's controller from `Ku`, `Tu` (standard form with its parallel gains).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RelayTuning {
    /// The rule and its source.
    pub rule: String,
    /// Its form.
    pub form: Form,
    /// Gain `K` of the standard form (= `kp`).
    pub kp: f64,
    /// Integral time (s); `None` without integral action.
    pub ti_s: Option<f64>,
    /// Derivative time (s).
    pub td_s: f64,
    /// The controller in parallel form (ideal derivative).
    pub pid: Pid,
    /// Its closed loop on the model, when the experiment ran on one.
    pub closed_loop: Option<RuleCheck>,
}

/// The result of a relay experiment.
#[derive(Clone, Debug, Serialize)]
pub struct RelayResult {
    /// The settled cycle's period (s): the mean of the measured periods.
    pub period_s: f64,
    /// Its amplitude `(max y - min y)/2` over the last period.
    pub amplitude: f64,
    /// The largest `y` over the last period.
    pub y_max: f64,
    /// The smallest `y` over the last period.
    pub y_min: f64,
    /// How long the relay was on during the last period (s): the half-period of a symmetric cycle.
    pub on_time_s: f64,
    /// The describing function's ultimate gain, `4d/(π sqrt(a² - ε²))`.
    pub ku_describing_function: f64,
    /// The describing function's point `-π/(4d) (sqrt(a² - ε²) + j ε)` (JSON `{re, im}`).
    #[serde(serialize_with = "complex")]
    pub point_describing_function: Complex64,
    /// The refined ultimate gain `|U1|/|Y1|` from the cycle's fundamentals.
    pub ku: f64,
    /// The ultimate period taken (s): the measured period.
    pub tu_s: f64,
    /// The cycle's angular frequency `2π/P` (rad/s).
    pub omega_rad_s: f64,
    /// The identified `G(jω) = Y1/U1` (JSON `{re, im}`).
    #[serde(serialize_with = "complex")]
    pub point: Complex64,
    /// The phase of `point` (deg): the relay's phase error is its distance from -180.
    pub point_phase_deg: f64,
    /// The static gain `Y0/U0` of an asymmetric (biased) cycle, else the model's `G(0)`, if known.
    pub static_gain: Option<f64>,
    /// The model's exact ultimate point, when the experiment ran on a model with a phase crossover.
    pub exact: Option<UltimatePoint>,
    /// The estimates' errors against `exact`.
    pub bias_pct: Option<RelayBias>,
    /// The rules' controllers from `ku`, `tu_s` (AMIGO only with a static gain).
    pub rules: Vec<RelayTuning>,
    /// The experiment: `t`, `u` (the relay's output), `y` (the measured output).
    pub record: Record,
    /// When the cycle settled (s): the start of the first measured period.
    pub settled_at_s: f64,
    /// How it was obtained, and what to watch for.
    pub notes: Vec<String>,
}

/// The relay experiment on the plant `g` (delays exact): the relay, the plant and the error `r - y` in
/// one [`Diagram`], simulated until the cycle settles ([`RelayOptions`]); the estimates and the rules (see
/// the module documentation), each rule's closed loop checked on `g`.
///
/// Refused: a plant with a negative low-frequency gain (a relay in negative feedback does not oscillate;
/// run on `-G` and negate the controller), a plant without a phase crossover under an ideal relay (no
/// finite-period cycle: `1/(s + 1)` chatters), and a loop whose cycle does not settle by the max time.
pub fn relay_experiment(g: &Tf, opts: &RelayOptions) -> Result<RelayResult> {
    opts.validate()?;
    if let Some(s) = crate::pid::low_frequency_sign(g) {
        if s < 0.0 {
            return Err(Error::InvalidInput(format!(
                "relay experiment: {g} has a negative low-frequency gain; a relay in negative feedback \
                 with it does not oscillate: run the experiment on -G and negate the controllers"
            )));
        }
    }
    let exact = crate::pid::ultimate_point(g)
        .ok()
        .map(|(ku, tu_s)| UltimatePoint { ku, tu_s });
    if exact.is_none() && opts.hysteresis == 0.0 {
        return Err(Error::Unsupported(format!(
            "relay experiment: {g} has no phase crossover (its phase never reaches -180 deg), so an \
             ideal relay finds no finite-period limit cycle (the loop chatters or the cycle shrinks to \
             zero); add hysteresis or dead time"
        )));
    }
    let scale = match exact {
        Some(e) => e.tu_s,
        None => model_time_scale(g)?,
    };
    let mut d = Diagram::new();
    let p = d.add_tf("plant", g)?;
    let max_time = opts.max_time_s.unwrap_or(200.0 * scale);
    run(
        d,
        (p, 0),
        p.out(0),
        Some(g),
        exact,
        Some(scale),
        max_time,
        opts,
    )
}

/// The relay experiment on a user-built loop: `diagram` holds the plant (linear or not, behind any
/// actuator nonlinearity); the relay's output is added to input `port` of block `input` and the relay
/// reads `r - y` with `y` the output `output`. `model`, when given, is used for the exact ultimate point,
/// the static gain and the rules' closed-loop checks. `opts.max_time_s` is required (the loop's time
/// scale is not known).
pub fn relay_experiment_diagram(
    diagram: &Diagram,
    input: BlockId,
    port: usize,
    output: Out,
    model: Option<&Tf>,
    opts: &RelayOptions,
) -> Result<RelayResult> {
    opts.validate()?;
    let max_time = opts.max_time_s.ok_or_else(|| {
        Error::InvalidInput(
            "relay experiment on a diagram: give max_time_s (the loop's time scale is not known)"
                .into(),
        )
    })?;
    for name in [RELAY, MEASURED, SETPOINT] {
        if diagram.find(name).is_some() {
            return Err(Error::InvalidInput(format!(
                "relay experiment: the diagram already has a block named '{name}' (the experiment's own \
                 blocks use that name): rename it"
            )));
        }
    }
    let exact = model.and_then(|g| {
        crate::pid::ultimate_point(g)
            .ok()
            .map(|(ku, tu_s)| UltimatePoint { ku, tu_s })
    });
    let scale = exact.map(|e| e.tu_s);
    run(
        diagram.clone(),
        (input, port),
        output,
        model,
        exact,
        scale,
        max_time,
        opts,
    )
}

/// `sum of delays + largest 1/|Re p|` over the poles (at least 1e-6 s): a time scale for a model without
/// a phase crossover.
fn model_time_scale(g: &Tf) -> Result<f64> {
    let poles = g.poles()?;
    let slow = poles
        .iter()
        .filter(|p| p.re.abs() > 0.0)
        .map(|p| 1.0 / p.re.abs())
        .fold(0.0, f64::max);
    let delays: f64 = g.delays().iter().sum();
    Ok((slow + delays).max(1e-6))
}

/// The settled cycle of one run.
struct Cycle {
    /// Start of the first measured period.
    start: f64,
    /// The measured period ends (`periods + 1` switch-on times).
    ends: Vec<f64>,
    period: f64,
    on_time: f64,
    y_max: f64,
    y_min: f64,
}

/// What a run says.
enum Outcome {
    Settled(Cycle),
    /// Not settled: why, in words, and how many times the relay switched on.
    NotSettled(String, usize),
}

#[allow(clippy::too_many_arguments)]
fn run(
    mut d: Diagram,
    (input, port): (BlockId, usize),
    output: Out,
    model: Option<&Tf>,
    exact: Option<UltimatePoint>,
    scale: Option<f64>,
    max_time: f64,
    opts: &RelayOptions,
) -> Result<RelayResult> {
    let (eps, dd, b) = (opts.hysteresis, opts.amplitude, opts.bias);
    let relay = d.add(
        RELAY,
        Block::Relay {
            on: eps,
            off: -eps,
            high: b + dd,
            low: b - dd,
        },
    )?;
    let ym = d.add(MEASURED, Block::Gain(1.0))?;
    d.connect(output, ym, 0, 1.0)?;
    d.connect(ym.out(0), relay, 0, -1.0)?;
    if opts.setpoint != 0.0 {
        let r = d.add(SETPOINT, Block::Source(Signal::step(opts.setpoint)))?;
        d.connect(r.out(0), relay, 0, 1.0)?;
    }
    d.connect(relay.out(0), input, port, 1.0)?;

    // First run: the expected period known (a model's Tu), else the whole max time at a fine step.
    let (mut horizon, mut h_max) = match scale {
        Some(s) => (
            max_time.min(s * (2.0 * opts.periods as f64 + 30.0)),
            s / STEPS_PER_PERIOD,
        ),
        None => (max_time, max_time / 20_000.0),
    };
    let mut notes = Vec::new();
    loop {
        crate::cancel::check()?;
        let sim = SimOptions::new(horizon)
            .points(opts.record_points)
            .h_max(h_max);
        // a loop that slides (an ideal relay on a plant of relative degree 1) is stopped after a few
        // times the steps the step bound implies, not the simulator's default 2e6
        let sim = SimOptions {
            record_steps: true,
            max_steps: (4.0 * horizon / h_max) as usize + 10_000,
            ..sim
        };
        let res = simulate(&d, &sim).map_err(|e| {
            e.context(&format!(
                "relay experiment (d = {dd}, hysteresis {eps}, bias {b}, {horizon} s simulated)"
            ))
        })?;
        match settled(&res, opts)? {
            Outcome::Settled(c) if h_max <= c.period / STEPS_PER_PERIOD * (1.0 + 1e-9) => {
                notes.push(format!(
                    "simulated {horizon} s with steps of at most {h_max:.4e} s (period/{:.0}); settled \
                     to {:e} in period and amplitude over {} periods",
                    c.period / h_max,
                    opts.settle_rtol,
                    opts.periods + 1
                ));
                return finish(&res, c, model, exact, opts, notes);
            }
            Outcome::Settled(c) => {
                // measure again with the step fixed by the period
                h_max = c.period / STEPS_PER_PERIOD;
                horizon = (c.ends[c.ends.len() - 1] + 0.5 * c.period).min(horizon);
            }
            Outcome::NotSettled(why, switches) => {
                // a relay that has not switched on twice in 30 expected periods does not oscillate
                let dead = switches < 2 && scale.is_some_and(|s| horizon >= 30.0 * s);
                if horizon >= max_time || dead {
                    let max_time = if dead { horizon } else { max_time };
                    return Err(Error::Unsupported(format!(
                        "relay experiment: no settled limit cycle within {max_time} s ({why}); a longer \
                         max_time_s, less hysteresis (the relay switches only if the output can \
                         swing past it), or a plant that oscillates under relay feedback"
                    )));
                }
                horizon = (2.0 * horizon).min(max_time);
            }
        }
    }
}

/// The relay's switch-on times after 0.
fn switch_on_times(res: &SimResult) -> Vec<f64> {
    res.events
        .iter()
        .filter(|e| e.block == RELAY && e.to == 1 && e.t > 0.0)
        .map(|e| e.t)
        .collect()
}

/// Indices of the measured signals in the run's traces.
fn trace_index(res: &SimResult, name: &str) -> Result<usize> {
    res.signals
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| Error::Numerical(format!("relay experiment: no trace '{name}'")))
}

/// Extremes of `y` over `[t0, t1]` from the step cubics (the cubics' stationary points included).
fn extremes(nodes: &[f64], cubics: &[[f64; 4]], t0: f64, t1: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let k0 = nodes.partition_point(|&x| x <= t0).saturating_sub(1);
    for k in k0..cubics.len() {
        let (a, bnd) = (nodes[k], nodes[k + 1]);
        if a >= t1 {
            break;
        }
        let h = bnd - a;
        if !(h > 0.0) {
            continue;
        }
        let s0 = ((t0 - a) / h).clamp(0.0, 1.0);
        let s1 = ((t1 - a) / h).clamp(0.0, 1.0);
        if s1 <= s0 {
            continue;
        }
        let c = &cubics[k];
        let p = |s: f64| c[0] + s * (c[1] + s * (c[2] + s * c[3]));
        let mut consider = |s: f64| {
            if s >= s0 && s <= s1 {
                let v = p(s);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        consider(s0);
        consider(s1);
        // p'(s) = c1 + 2 c2 s + 3 c3 s^2
        let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
        if qa.abs() > 1e-300 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let r = disc.sqrt();
                let q = -0.5 * (qb + qb.signum() * r);
                if q != 0.0 {
                    consider(q / qa);
                    consider(qc / q);
                }
            }
        } else if qb.abs() > 1e-300 {
            consider(-qc / qb);
        }
    }
    (lo, hi)
}

/// 5-point Gauss–Legendre on `[0, 1]`: nodes and weights.
const GL5: [(f64, f64); 5] = [
    (0.046_910_077_030_668_004, 0.118_463_442_528_094_54),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.5, 0.284_444_444_444_444_45),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

/// `(X0, X1)`: `(1/P) ∫ x dt` and `(2/P) ∫ x e^{-jω(t - t0)} dt` over `[t0, t0 + P]`, `ω = 2π/P`, from the
/// step cubics (each step's piece inside the period by 5-point Gauss–Legendre: the cubic exactly, the
/// exponential to `(ω h)^10/10!` with `ω h <= 2π/256`).
fn fourier(nodes: &[f64], cubics: &[[f64; 4]], t0: f64, t1: f64) -> (f64, Complex64) {
    let per = t1 - t0;
    let w = 2.0 * std::f64::consts::PI / per;
    let (mut x0, mut x1) = (0.0, Complex64::new(0.0, 0.0));
    let k0 = nodes.partition_point(|&x| x <= t0).saturating_sub(1);
    for k in k0..cubics.len() {
        let (a, bnd) = (nodes[k], nodes[k + 1]);
        if a >= t1 {
            break;
        }
        let h = bnd - a;
        if !(h > 0.0) {
            continue;
        }
        let (ta, tb) = (a.max(t0), bnd.min(t1));
        if tb <= ta {
            continue;
        }
        let c = &cubics[k];
        for (xg, wg) in GL5 {
            let t = ta + xg * (tb - ta);
            let s = (t - a) / h;
            let v = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
            let dw = wg * (tb - ta);
            x0 += v * dw;
            x1 += Complex64::from_polar(v * dw, -w * (t - t0));
        }
    }
    (x0 / per, x1 * (2.0 / per))
}

/// Whether the last `periods + 1` periods agree, in period and amplitude, to `settle_rtol`.
fn settled(res: &SimResult, opts: &RelayOptions) -> Result<Outcome> {
    if res.stats.events > res.events.len() {
        return Err(Error::Unsupported(format!(
            "relay experiment: {} switches, more than the simulator keeps ({}): the cycle is far faster \
             than the max time; give a shorter max_time_s",
            res.stats.events,
            res.events.len()
        )));
    }
    let on = switch_on_times(res);
    let need = opts.periods + 2; // periods + 1 periods
    if on.len() < need {
        return Ok(Outcome::NotSettled(
            format!(
                "the relay switched on {} times after t = 0, {need} needed for {} periods",
                on.len(),
                opts.periods + 1
            ),
            on.len(),
        ));
    }
    let steps = res
        .steps
        .as_ref()
        .ok_or_else(|| Error::Numerical("relay experiment: no dense output recorded".into()))?;
    let iy = trace_index(res, MEASURED)?;
    let ends = &on[on.len() - need..];
    let mut per = Vec::with_capacity(need - 1);
    let mut amp = Vec::with_capacity(need - 1);
    let mut last = (0.0, 0.0);
    for w in ends.windows(2) {
        per.push(w[1] - w[0]);
        let (lo, hi) = extremes(&steps.nodes, &steps.cubics[iy], w[0], w[1]);
        amp.push(0.5 * (hi - lo));
        last = (lo, hi);
    }
    let tol = opts.settle_rtol;
    for k in 1..per.len() {
        let dp = (per[k] - per[k - 1]).abs() / per[k];
        let da = (amp[k] - amp[k - 1]).abs() / amp[k].abs().max(f64::MIN_POSITIVE);
        if !(dp <= tol && da <= tol) {
            return Ok(Outcome::NotSettled(
                format!(
                    "successive periods differ by {dp:.2e} and amplitudes by {da:.2e} of themselves at \
                 t = {:.6} s, the tolerance is {tol:e}",
                    ends[k]
                ),
                on.len(),
            ));
        }
    }
    let (ta, tb) = (ends[need - 2], ends[need - 1]);
    let off = res
        .events
        .iter()
        .find(|e| e.block == RELAY && e.to == 0 && e.t > ta && e.t < tb)
        .map(|e| e.t)
        .ok_or_else(|| {
            Error::Numerical("relay experiment: no switch-off within the last period".into())
        })?;
    let measured = &per[1..];
    let period = measured.iter().sum::<f64>() / measured.len() as f64;
    Ok(Outcome::Settled(Cycle {
        start: ends[1],
        ends: ends[1..].to_vec(),
        period,
        on_time: off - ta,
        y_max: last.1,
        y_min: last.0,
    }))
}

fn finish(
    res: &SimResult,
    c: Cycle,
    model: Option<&Tf>,
    exact: Option<UltimatePoint>,
    opts: &RelayOptions,
    mut notes: Vec<String>,
) -> Result<RelayResult> {
    let steps = res
        .steps
        .as_ref()
        .ok_or_else(|| Error::Numerical("relay experiment: no dense output recorded".into()))?;
    let (iu, iy) = (trace_index(res, RELAY)?, trace_index(res, MEASURED)?);
    let n = c.ends.len();
    let (t0, t1) = (c.ends[n - 2], c.ends[n - 1]);
    let (u0, u1) = fourier(&steps.nodes, &steps.cubics[iu], t0, t1);
    let (y0, y1) = fourier(&steps.nodes, &steps.cubics[iy], t0, t1);
    if !(y1.norm() > 0.0 && u1.norm() > 0.0) {
        return Err(Error::Numerical(
            "relay experiment: the cycle's fundamental is zero".into(),
        ));
    }
    let point = y1 / u1;
    let ku = u1.norm() / y1.norm();
    let a = 0.5 * (c.y_max - c.y_min);
    let (eps, dd) = (opts.hysteresis, opts.amplitude);
    if !(a > eps * (1.0 + 1e-9)) {
        notes.push(format!(
            "the cycle's amplitude {a} is the hysteresis {eps}: the describing function's point is \
             on the imaginary axis and its Ku infinite (a plant without delay or phase crossover)"
        ));
    }
    let root = (a * a - eps * eps).max(0.0).sqrt();
    let pi = std::f64::consts::PI;
    let ku_df = 4.0 * dd / (pi * root);
    let point_df = Complex64::new(-pi * root / (4.0 * dd), -pi * eps / (4.0 * dd));
    let tu = c.period;
    // static gain: an asymmetric cycle's means, else the model's
    let static_gain = if opts.bias != 0.0 && u0.abs() > 1e-6 * dd {
        notes.push(format!(
            "static gain from the biased cycle's means: Y0/U0 = {y0:.6e}/{u0:.6e}"
        ));
        Some(y0 / u0)
    } else {
        model.and_then(|g| g.dc_gain()).filter(|k| k.is_finite())
    };
    let bias_pct = exact.map(|e| RelayBias {
        ku_describing_function_pct: 100.0 * (ku_df / e.ku - 1.0),
        ku_pct: 100.0 * (ku / e.ku - 1.0),
        tu_pct: 100.0 * (tu / e.tu_s - 1.0),
    });
    if opts.bias != 0.0 {
        notes.push(
            "the describing-function Ku assumes a symmetric cycle; with a bias it is approximate"
                .into(),
        );
    }
    let mut rules = relay_rules(ku, tu, static_gain)?;
    if let Some(g) = model {
        for r in &mut rules {
            match check_rule(g, &r.pid) {
                Ok(c) => r.closed_loop = Some(c),
                Err(e) => notes.push(format!(
                    "{} {:?}: closed loop not checked on the model: {e}",
                    r.rule, r.form
                )),
            }
        }
    }
    let iu_rec = res
        .signal(RELAY)
        .ok_or_else(|| Error::Numerical("relay experiment: no relay trace".into()))?;
    let iy_rec = res
        .signal(MEASURED)
        .ok_or_else(|| Error::Numerical("relay experiment: no output trace".into()))?;
    let mut record = Record::new(
        res.t.clone(),
        vec!["u".into(), "y".into()],
        vec![iu_rec.to_vec(), iy_rec.to_vec()],
    )?;
    record.notes.push(format!(
        "relay experiment: d = {dd}, hysteresis {eps}, bias {}, set point {}",
        opts.bias, opts.setpoint
    ));
    Ok(RelayResult {
        period_s: c.period,
        amplitude: a,
        y_max: c.y_max,
        y_min: c.y_min,
        on_time_s: c.on_time,
        ku_describing_function: ku_df,
        point_describing_function: point_df,
        ku,
        tu_s: tu,
        omega_rad_s: 2.0 * pi / tu,
        point,
        point_phase_deg: point.arg().to_degrees(),
        static_gain,
        exact,
        bias_pct,
        rules,
        record,
        settled_at_s: c.start,
        notes,
    })
}

/// The closed loop of `pid` on `g`: rightmost roots and margins of `C G`.
fn check_rule(g: &Tf, pid: &Pid) -> Result<RuleCheck> {
    let lp = crate::pid::loops(g, pid, Structure::Pid)?;
    let r = crate::stability::characteristic_roots(lp.reference.den(), 3)?;
    let l = pid.tf()?.mul(g)?;
    let m = crate::freq::margins(&l).ok();
    Ok(RuleCheck {
        stable: r.stable,
        spectral_abscissa: r.spectral_abscissa,
        gain_margin: m.as_ref().and_then(|m| m.gain_margin),
        phase_margin_deg: m.as_ref().and_then(|m| m.phase_margin_deg),
        delay_margin_s: m.as_ref().and_then(|m| m.delay_margin_s),
    })
}

/// The rules of the module documentation from `ku > 0`, `tu_s > 0`: Ziegler–Nichols P, PI, PID;
/// Tyreus–Luyben PI, PID; and, with the static gain `K > 0`, AMIGO's frequency-response PI and PID
/// (`κ = 1/(K Ku)`). No closed-loop checks (see [`relay_experiment`]).
pub fn relay_rules(ku: f64, tu_s: f64, static_gain: Option<f64>) -> Result<Vec<RelayTuning>> {
    if !(ku > 0.0 && ku.is_finite() && tu_s > 0.0 && tu_s.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "relay rules need Ku > 0 and Tu > 0, finite (got Ku = {ku}, Tu = {tu_s} s)"
        )));
    }
    let make = |rule: &str, form: Form, k: f64, ti: Option<f64>, td: f64| -> Result<RelayTuning> {
        let pid = Pid::from_standard(StandardForm { k, ti, td, n: None })?;
        Ok(RelayTuning {
            rule: rule.into(),
            form,
            kp: k,
            ti_s: ti,
            td_s: td,
            pid,
            closed_loop: None,
        })
    };
    const ZN: &str = "Ziegler-Nichols ultimate sensitivity (1942)";
    const TL: &str = "Tyreus-Luyben (1992)";
    let mut v = vec![
        make(ZN, Form::P, 0.5 * ku, None, 0.0)?,
        make(ZN, Form::Pi, 0.45 * ku, Some(tu_s / 1.2), 0.0)?,
        make(ZN, Form::Pid, 0.6 * ku, Some(0.5 * tu_s), 0.125 * tu_s)?,
        make(TL, Form::Pi, ku / 3.2, Some(2.2 * tu_s), 0.0)?,
        make(TL, Form::Pid, ku / 2.2, Some(2.2 * tu_s), tu_s / 6.3)?,
    ];
    if let Some(kg) = static_gain.filter(|k| *k > 0.0 && k.is_finite()) {
        const AM: &str = "AMIGO frequency response (Astrom & Hagglund 2006, ch. 7)";
        let kappa = 1.0 / (kg * ku);
        v.push(make(
            AM,
            Form::Pi,
            0.16 * ku,
            Some(tu_s / (1.0 + 4.5 * kappa)),
            0.0,
        )?);
        if kappa < 1.0 {
            v.push(make(
                AM,
                Form::Pid,
                (0.3 - 0.1 * kappa.powi(4)) * ku,
                Some(0.6 * tu_s / (1.0 + 2.0 * kappa)),
                0.15 * (1.0 - kappa) * tu_s / (1.0 - 0.95 * kappa),
            )?);
        }
    }
    Ok(v)
}
