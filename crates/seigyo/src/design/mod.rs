//! The design layer: a [`Method`] becomes a controller, its [`Loop`] and its [`LoopAnalysis`], returned
//! as one [`Designed`] whose serialised form is a design's entry of `results.json`.
//!
//! Every method builds its loop with one of two constructors: [`Loop::two_dof`] for a rational
//! controller `u = (Ncr r - Ncy y)/Dc` (PID in every structure, pole placement, CDM's `Ac u = Ba r - Bc y`,
//! loop shaping) and [`Loop::smith`] for a dead-time compensator. Both build the reference, disturbance and
//! control responses over the loop's one characteristic quasi-polynomial, with the delays exact, so that a
//! new method is one [`Method`] variant and one call of a constructor; the command line, design files,
//! reports and the studio pick it up from the name table ([`MethodKind`]).
//!
//! ```
//! use seigyo::design::{Context, Method, PidParams};
//! let g = seigyo::expr::parse("exp(-0.1*s)/(0.1*s+1)")?;
//! let m = Method::Pid(PidParams { kp: Some(1.0), ..Default::default() });
//! let d = m.design("P", &Context::new(&g))?;
//! // the ultimate gain of this plant is 2.2618 (x + atan x = pi at x = 0.1 w): kp = 1 is stable, and the
//! // closed loop's DC gain is kp G(0)/(1 + kp G(0)) = 1/2
//! assert!(d.analysis.closed_loop_stable);
//! let yss = d.analysis.step.as_ref().and_then(|s| s.steady_state).unwrap();
//! assert!((yss - 0.5).abs() < 1e-12);
//! assert_eq!(d.method.name(), "pid");
//! # Ok::<(), seigyo::Error>(())
//! ```

mod buffer;
mod extras;
mod make;
mod method;
pub(crate) mod names;
mod schema;

pub use extras::Extras;
pub use make::rounded_poly;
pub use method::{
    CdmParams, Context, LeadLagParams, Method, MethodKind, PidParams, PolePlacementParams,
    SmithParams, TuneParams, TuneRule,
};
pub use names::{Choice, Named, StructureKind};
pub use schema::{Schema, schema};

use serde::Serialize;

use crate::delay::QuasiPoly;
use crate::error::{Error, Result};
use crate::freq::Margins;
use crate::linalg::C64;
use crate::pid::Spec;
use crate::poly::Poly;
use crate::smith::{SmithPredictor, SmithVerdict};
use crate::stability::CharacteristicRoots;
use crate::tf::Tf;
use crate::time::{StepAnalysis, StepInfo, StepOptions};

/// A controller around a plant: the loops every analysis reads, built over one characteristic
/// quasi-polynomial (no cancelled factor hides a mode, except a Smith predictor's plant modes, which its verdict includes).
#[derive(Clone, Debug)]
pub struct Loop {
    /// The plant the loop is closed around (delays exact).
    pub plant: Tf,
    /// The loop transfer for margins and Bode/Nyquist plots (`C_y G`, or `C_eq H P` for a Smith predictor).
    pub open_loop: Tf,
    /// Reference to output.
    pub reference: Tf,
    /// Input disturbance to output.
    pub disturbance: Tf,
    /// Reference to control signal.
    pub control: Tf,
    /// The feedback controller `u = -C y` as one rational transfer function (runtime code, digital plots),
    /// when it is one.
    pub controller: Option<Tf>,
    /// The reference path `C_r = Ncr/Dc` of a two-degree-of-freedom controller `u = C_r r - C y` (equal to
    /// `controller` for unity feedback), when the controller is rational (not a Smith predictor).
    pub reference_controller: Option<Tf>,
    /// A Smith predictor's structure (its verdict includes the hidden plant modes).
    pub smith: Option<SmithPredictor>,
    /// The closed loop's characteristic quasi-polynomial, delays exact: `Dg Dc + Ng Ncy e^{-Ls}` of
    /// [`Loop::two_dof`] (for a CDM design `P(s) = Ac Ap + Bc Bp e^{-Ls}`), `X` of [`Loop::smith`] (the
    /// hidden plant modes are in its verdict). Its zeros are the closed-loop roots and decide the verdict
    /// ([`Loop::analyze`]); it is kept on its own, not read from a transfer function's denominator, which
    /// may hold other factors (`(Ba/Bc) T` would hold the zeros of `Bc`).
    pub characteristic: QuasiPoly,
}

impl Loop {
    /// The loop of the rational two-degree-of-freedom controller `u = (Ncr r - Ncy y)/Dc` around
    /// `G = Ng/Dg` (delays exact): with the characteristic quasi-polynomial `X = Dg Dc + Ng Ncy`, the
    /// reference is `Ng Ncr/X`, the input disturbance `Ng Dc/X`, the control signal `Ncr Dg/X` and the loop
    /// `Ng Ncy/(Dg Dc)` (Åström & Murray, *Feedback Systems*, 2nd ed., §12.1, the "gang of four" over one
    /// denominator). Unity feedback is `ncr = ncy`.
    pub fn two_dof(g: &Tf, ncr: &Poly, ncy: &Poly, dc: &Poly) -> Result<Loop> {
        let q = |p: &Poly| QuasiPoly::from_poly(p.clone());
        let (ng, dg) = (g.num(), g.den());
        let (dcq, ncyq, ncrq) = (q(dc), q(ncy), q(ncr));
        let chr = &(dg * &dcq) + &(ng * &ncyq);
        if chr.is_zero() {
            return Err(Error::InvalidInput(
                "1 + C G is identically zero: the loop is ill-posed".into(),
            ));
        }
        Ok(Loop {
            plant: g.clone(),
            open_loop: Tf::new(ng * &ncyq, dg * &dcq)?,
            reference: Tf::new(ng * &ncrq, chr.clone())?,
            disturbance: Tf::new(ng * &dcq, chr.clone())?,
            control: Tf::new(&ncrq * dg, chr.clone())?,
            controller: Tf::rational(ncy.clone(), dc.clone()).ok(),
            reference_controller: Tf::rational(ncr.clone(), dc.clone()).ok(),
            smith: None,
            characteristic: chr,
        })
    }

    /// The unity-feedback loop of the rational controller `c` (`u = c (r - y)`).
    pub fn unity(g: &Tf, c: &Tf) -> Result<Loop> {
        let (nc, dc) = rational(c, "controller")?;
        Loop::two_dof(g, &nc, &nc, &dc)
    }

    /// The loop of a PID of structure `s` (`u = C_r r - C_y y`, [`crate::pid::loops`]).
    pub fn pid(g: &Tf, pid: &crate::pid::Pid, s: crate::pid::Structure) -> Result<Loop> {
        crate::pid::loops(g, pid, s)
    }

    /// The loop of a Smith predictor around `p` ([`crate::smith::loops`]: the plant modes the predictor
    /// cancels are kept as hidden modes and enter its verdict).
    pub fn smith(p: &Tf, sp: &SmithPredictor) -> Result<Loop> {
        crate::smith::loops(p, sp)
    }

    /// Margins, closed-loop roots, the reference step and the specification check, with the delays exact;
    /// with [`AnalysisOptions::responses`], also the time series of the reference and disturbance steps and
    /// of the control signal ([`LoopResponses`]). This is the one analysis of every loop: a PID's, a Smith
    /// predictor's, a CDM design's and any method's.
    pub fn analyze(&self, opts: &AnalysisOptions<'_>) -> Result<LoopAnalysis> {
        let margins = crate::freq::margins(&self.open_loop)?;
        // the closed-loop roots: of the characteristic quasi-polynomial (both constructors keep it); a
        // Smith predictor adds its hidden plant modes and its own verdict
        let roots = crate::stability::characteristic_roots(&self.characteristic, opts.roots)?;
        let mut root_list: Vec<C64> = roots.roots.iter().map(|r| C64::new(r.re, r.im)).collect();
        let verdict = self
            .smith
            .as_ref()
            .map(|sp| crate::smith::verdict(&self.plant, sp))
            .transpose()?;
        let (stable, delay_margin, abscissa) = match &verdict {
            Some(vd) => {
                root_list.extend(vd.hidden_poles.iter().copied());
                (vd.stable, vd.delay_margin_s, vd.spectral_abscissa)
            }
            None => (
                roots.stable,
                margins.delay_margin_s,
                roots.spectral_abscissa,
            ),
        };
        // the time series: of a stable loop, or of an unstable one whose roots all show in its responses
        // (a Smith predictor's hidden modes do not: its unstable loop has none)
        let responses = match opts.responses {
            Some(points) if stable || verdict.is_none() => {
                let horizon_roots = verdict.as_ref().map_or(&roots, |v| &v.roots);
                Some(self.responses(points, &opts.step, horizon_roots))
            }
            _ => None,
        };
        let (step, step_error, responses) = if !stable {
            // an unstable loop has no settled step to report (a hidden mode does not show in the response)
            (
                None,
                Some(StepProblem::NotStable),
                responses.and_then(|r| r.ok()),
            )
        } else {
            match responses {
                Some(Ok(r)) => (Some(r.reference.info.clone()), None, Some(r)),
                Some(Err(e)) => (None, Some(StepProblem::Failed(e)), None),
                None => match crate::time::StepRequest::new(&self.reference)
                    .points(1000)
                    .options(opts.step)
                    .run()
                {
                    Ok(a) => (Some(a.info), None, None),
                    Err(e) => (None, Some(StepProblem::Failed(e)), None),
                },
            }
        };
        let mut a = LoopAnalysis {
            closed_loop_stable: stable,
            gain_margin_db: margins.gain_margin_db,
            phase_margin_deg: margins.phase_margin_deg,
            // no delay margin for a loop that is not stable
            delay_margin_s: if stable {
                delay_margin.filter(|x| x.is_finite())
            } else {
                None
            },
            roots: root_list,
            spectral_abscissa: abscissa,
            step,
            step_error,
            spec: None,
            margins,
            verdict,
            characteristic: roots,
            responses,
        };
        if let Some(sp) = opts.spec {
            a.spec = Some(a.check(sp, &self.open_loop)?);
        }
        Ok(a)
    }

    /// The reference and disturbance steps and the control signal from one joint simulation on the
    /// reference step's horizon ([`crate::time::StepRequest::also`]): the three share the characteristic
    /// equation, so one horizon (from `roots`) and one time grid serve them all. The disturbance step's
    /// error integrals are of `e = -y` (the output should stay at 0); an improper control signal (an ideal
    /// derivative acting on the reference puts an impulse into `u`) is left out.
    fn responses(
        &self,
        points: usize,
        step: &StepOptions,
        roots: &CharacteristicRoots,
    ) -> Result<LoopResponses> {
        let proper_u = self.control.is_proper();
        if self.smith.is_some() {
            // a Smith predictor's disturbance response has the hidden modes in its denominator too
            // (`Np Aeq Dh e^{-tau s}/(g X)`): no common denominator, three runs on one time grid
            let reference = crate::time::StepRequest::new(&self.reference)
                .points(points)
                .options(*step)
                .roots(roots)
                .run()?;
            let disturbance = crate::time::StepRequest::new(&self.disturbance)
                .horizon(reference.response.horizon_s)
                .points(points)
                .options(step.for_disturbance())
                .run()?;
            let control = if proper_u {
                let t = &reference.response.t;
                Some(crate::time::simulate(&self.control, &crate::time::Input::Step, t, None)?.y)
            } else {
                None
            };
            return Ok(LoopResponses {
                reference,
                disturbance,
                control,
            });
        }
        let mut req = crate::time::StepRequest::new(&self.reference)
            .points(points)
            .options(*step)
            .roots(roots)
            .coarse()
            .also(&self.disturbance, step.for_disturbance());
        if proper_u {
            req = req.also(&self.control, step.for_disturbance());
        }
        let mut v = req.run_all()?;
        let control = if proper_u {
            v.pop().map(|a| a.response.y)
        } else {
            None
        };
        let (Some(disturbance), Some(reference)) = (v.pop(), v.pop()) else {
            return Err(Error::Numerical(
                "the joint step analysis returned fewer responses than it was given".into(),
            ));
        };
        Ok(LoopResponses {
            reference,
            disturbance,
            control,
        })
    }
}

/// The time series of a loop's responses (what [`AnalysisOptions::responses`] asks for), on one time grid.
#[derive(Clone, Debug, Serialize)]
pub struct LoopResponses {
    /// Unit reference step: output and metrics.
    pub reference: StepAnalysis,
    /// Unit step disturbance at the plant input: output and metrics (peak = largest deviation; the error
    /// integrals are of `e = -y`).
    pub disturbance: StepAnalysis,
    /// The control signal of the reference step on the same times (`None` when it is improper).
    pub control: Option<Vec<f64>>,
}

/// The rational parts of a controller without delay.
fn rational(c: &Tf, what: &str) -> Result<(Poly, Poly)> {
    match (c.num().as_poly(), c.den().as_poly()) {
        (Some(n), Some(d)) => Ok((n, d)),
        _ => Err(Error::InvalidInput(format!(
            "the {what} {c} has a delay: a controller here is rational"
        ))),
    }
}

/// What every analysis of a design shares: the step metrics' definitions, the specification, how many
/// closed-loop roots are listed.
#[derive(Clone, Copy, Debug)]
pub struct AnalysisOptions<'a> {
    /// Step-metric definitions.
    pub step: StepOptions,
    /// The specification every design is checked against.
    pub spec: Option<&'a Spec>,
    /// Closed-loop roots listed (rightmost first).
    pub roots: usize,
    /// The time series of the responses on this many points ([`LoopAnalysis::responses`]); `None`: the
    /// step metrics only.
    pub responses: Option<usize>,
}

impl Default for AnalysisOptions<'_> {
    fn default() -> Self {
        AnalysisOptions {
            step: StepOptions::default(),
            spec: None,
            roots: 6,
            responses: None,
        }
    }
}

/// Why a design has no step metrics.
#[derive(Clone, Debug, PartialEq)]
pub enum StepProblem {
    /// The closed loop is not stable.
    NotStable,
    /// The step analysis refused or failed.
    Failed(Error),
}

impl std::fmt::Display for StepProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepProblem::NotStable => f.write_str("the closed loop is not stable: no step metrics"),
            StepProblem::Failed(e) => write!(f, "{e}"),
        }
    }
}

impl Serialize for StepProblem {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// One bound of the specification on a design's computed figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecRow {
    /// `overshoot_pct`, `rise_time`, `settling_time`, `pm_deg`, `gm_db` or `ms`.
    pub name: &'static str,
    /// The bound.
    pub limit: f64,
    /// The design's value (`None`: infinite margin, or no step metric).
    pub value: Option<f64>,
    /// Met (never for a loop that is not stable).
    pub met: bool,
}

/// A loop analysed with its delays exact (the design-independent fields of a `results.json` entry).
#[derive(Clone, Debug, Serialize)]
pub struct LoopAnalysis {
    /// The one stability verdict (a Smith predictor's includes its hidden modes).
    pub closed_loop_stable: bool,
    /// Gain margin (dB), `None` when infinite.
    pub gain_margin_db: Option<f64>,
    /// Phase margin (deg), `None` with no gain crossover.
    pub phase_margin_deg: Option<f64>,
    /// Delay margin (s) of a stable loop; `None` when infinite or not stable.
    pub delay_margin_s: Option<f64>,
    /// The rightmost closed-loop roots (and a Smith predictor's hidden modes), `[re, im]`.
    #[serde(serialize_with = "crate::serde_util::complex_pairs")]
    pub roots: Vec<C64>,
    /// Largest real part of the closed loop's roots (hidden modes included).
    pub spectral_abscissa: f64,
    /// Reference-step metrics of a stable loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<StepInfo>,
    /// Why there are no step metrics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_error: Option<StepProblem>,
    /// The specification's rows, when one was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spec: Option<Vec<SpecRow>>,
    /// The margins in full (crossings, Nyquist count, warnings).
    #[serde(skip)]
    pub margins: Margins,
    /// A Smith predictor's verdict.
    #[serde(skip)]
    pub verdict: Option<SmithVerdict>,
    /// The characteristic roots in full (the rightmost of `Dg Dc + Ng Ncy e^{-Ls} = 0`, with the
    /// argument-principle count that backs the verdict); a Smith predictor's hidden modes are in
    /// [`Self::verdict`].
    #[serde(skip)]
    pub characteristic: CharacteristicRoots,
    /// The responses' time series, when [`AnalysisOptions::responses`] asked for them (of a stable loop, or
    /// of an unstable one without hidden modes).
    #[serde(skip)]
    pub responses: Option<LoopResponses>,
}

impl LoopAnalysis {
    /// Whether the gain, phase and delay margins are stability margins: only of a stable closed loop.
    /// A margin says how much gain, phase or delay the loop takes before a characteristic root reaches the
    /// imaginary axis; a loop with a root already in the closed right half-plane (a Smith predictor's
    /// hidden mode included) has no such distance, and the crossing figures of its `L(jw)` (an unstable
    /// loop's "PM 65 deg") are not robustness. Front ends mark them so; [`Self::delay_margin_s`] is already
    /// `None` for such a loop.
    pub fn margins_meaningful(&self) -> bool {
        self.closed_loop_stable
    }

    /// The specification checked on the computed figures: a lower bound (margins) is met by an infinite
    /// value, an upper bound (step metrics, `Ms`) needs a value; nothing is met by a loop that is not stable.
    fn check(&self, sp: &Spec, open_loop: &Tf) -> Result<Vec<SpecRow>> {
        let stable = self.closed_loop_stable;
        let step = self.step.as_ref();
        let mut rows = Vec::new();
        let mut push = |name: &'static str, limit: Option<f64>, value: Option<f64>, upper: bool| {
            if let Some(limit) = limit {
                let met = stable
                    && match value {
                        Some(v) if upper => v <= limit,
                        Some(v) => v >= limit,
                        None => !upper,
                    };
                rows.push(SpecRow {
                    name,
                    limit,
                    value,
                    met,
                });
            }
        };
        // a non-finite metric is no value (as in the JSON, where it is null)
        let metric = |f: fn(&StepInfo) -> Option<f64>| step.and_then(f).filter(|x| x.is_finite());
        push(
            "overshoot_pct",
            sp.overshoot_pct,
            metric(|s| s.overshoot_pct),
            true,
        );
        push("rise_time", sp.rise_time, metric(|s| s.rise_time), true);
        push(
            "settling_time",
            sp.settling_time,
            metric(|s| s.settling_time),
            true,
        );
        let fin = |x: Option<f64>| x.filter(|v| v.is_finite());
        push("pm_deg", sp.pm_deg, fin(self.phase_margin_deg), false);
        push("gm_db", sp.gm_db, fin(self.gain_margin_db), false);
        if sp.ms.is_some() {
            let ms = crate::freq::sensitivity(open_loop, None)?.ms;
            push("ms", sp.ms, Some(ms), true);
        }
        Ok(rows)
    }
}

/// A designed controller, its loop and its analysis. Serialised, it is the design's entry of
/// `results.json` (`name`, `method`, `controller`, `plant`, the [`LoopAnalysis`] fields and the method's
/// [`Extras`] under `design`).
#[derive(Clone, Debug, Serialize)]
pub struct Designed {
    /// The design's name.
    pub name: String,
    /// The method.
    pub method: MethodKind,
    /// The controller for reading (`kp 1.2, ki 0.5, ...`, `Ac = 1, Bc = 2.125*s + 3.125, Ba = 3.125`).
    pub controller: String,
    /// The plant the design was made for and is analysed on.
    #[serde(serialize_with = "crate::serde_util::display")]
    pub plant: Tf,
    /// What the method found beyond the controller (gains, targets, warnings).
    pub design: Extras,
    /// The analysis.
    #[serde(flatten)]
    pub analysis: LoopAnalysis,
    /// What the source (or an experiment) observed with this design, printed beside the prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observed: Option<String>,
    /// The loop.
    #[serde(skip)]
    pub lp: Loop,
    /// A PID design's controller and structure (digital plots, runtime code).
    #[serde(skip)]
    pub pid: Option<(crate::pid::Pid, crate::pid::Structure)>,
}
