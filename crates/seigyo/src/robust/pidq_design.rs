//! A PID+Q design from a specification (seed 001 §6–§8, the whole chain of the crane-lifter case): the PID
//! (given, or the PD of an LQ state feedback), the static gain `K0` on the augmented outputs (eq. 75), the
//! free parameter `Q` by H∞ synthesis of the nominal-performance-recovery problem (92) or the model-matching
//! robust-stability problem (88), the assembled PID+Q controller on the plant's outputs (eq. 83), its
//! balanced reduction with the reduced loop's stability checked, and its discretization. Every step is the
//! core's own ([`PidQ`], [`hinfsyn`], [`balred`], [`c2d_ss`]); this module strings them together and
//! states what it found, so that the CLI (`seigyo pidq FILE.toml`) only reads and prints.

use serde::{Deserialize, Serialize};

use super::{
    BalredMethod, HinfOptions, Lqr, PidGains, PidQ, PidStructure, balred, hinfnorm, hinfsyn, lqr,
    reduction_error, sigma,
};
use crate::discrete::{BilinearScaling, Method, c2d_ss};
use crate::error::{Error, Result};
use crate::linalg::{C64, Matrix};
use crate::ss::{FeedbackSign, Sampling, StateSpace};

/// A state-space model as a design file gives it: `a`, `b`, `c` arrays of rows and `d` (default zero).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SsSpec {
    /// `A` (`n × n`).
    pub a: Matrix,
    /// `B` (`n × m`).
    pub b: Matrix,
    /// `C` (`p × n`).
    pub c: Matrix,
    /// `D` (`p × m`; default zero).
    #[serde(default)]
    pub d: Option<Matrix>,
}

impl SsSpec {
    /// The model, checked by [`StateSpace::new`] (sizes, finiteness).
    pub fn model(&self) -> Result<StateSpace> {
        let d = match &self.d {
            Some(d) => d.clone(),
            None => Matrix::zeros(self.c.nrows(), self.b.ncols()),
        };
        StateSpace::new(self.a.clone(), self.b.clone(), self.c.clone(), d)
    }
}

/// The plant of a PID+Q design.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidqPlantSpec {
    /// The model `G_s` (`D = 0`).
    #[serde(flatten)]
    pub model: SsSpec,
    /// The plant's outputs already are the augmented outputs `y_a` (§8: the manipulator measures
    /// `[q; q̇]`): then `[pid] k0` is required and no `G_p` is added.
    #[serde(default)]
    pub augmented: bool,
}

/// LQ weights of `[pid] lq`: the PD is `u = −K_y y − K_ẏ ẏ` from `K = lqr(A, B, Q, R)` on `x = [y; ẏ]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqWeights {
    /// `Q` (`n × n`).
    pub q: Matrix,
    /// `R` (`m × m`).
    pub r: Matrix,
}

/// The PID: exactly one of `lq` (a PD), the gains `kp`, `kd` (and `ki` for a PID), or `k0`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// `"pd"` or `"pid"` (default `"pd"` with `lq`, else from the gains; required with `k0`).
    #[serde(default)]
    pub structure: Option<String>,
    /// The derivative filter time constant `τ`, s (not with `augmented`).
    #[serde(default)]
    pub tau: Option<f64>,
    /// LQ weights: the PD of the LQ state feedback (the plant's states must be `[y; ẏ]`, §7).
    #[serde(default)]
    pub lq: Option<LqWeights>,
    /// `K_P` of eq. (74), `u = −(K_P + K_I/s + K_D s/(τs+1))(y − r)` (inputs × outputs).
    #[serde(default)]
    pub kp: Option<Matrix>,
    /// `K_I` (a PID).
    #[serde(default)]
    pub ki: Option<Matrix>,
    /// `K_D`.
    #[serde(default)]
    pub kd: Option<Matrix>,
    /// `K0` on `y_a` directly (eq. 75; with `augmented`, on the plant's outputs).
    #[serde(default)]
    pub k0: Option<Matrix>,
}

/// One weight for every channel (a transfer-function expression) or one per channel (a diagonal weight).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum WeightSpec {
    /// The same SISO weight on each of the `r` channels.
    One(String),
    /// A diagonal weight, one expression per channel.
    Diagonal(Vec<String>),
}

impl WeightSpec {
    /// The `r × r` diagonal weight; `what` names it in errors.
    pub fn model(&self, r: usize, what: &str) -> Result<StateSpace> {
        let exprs: Vec<&str> = match self {
            WeightSpec::One(e) => vec![e.as_str(); r],
            WeightSpec::Diagonal(v) => {
                if v.len() != r {
                    return Err(Error::InvalidInput(format!(
                        "{what}: {} expressions for {r} channels (one per plant input, or a single one for all)",
                        v.len()
                    )));
                }
                v.iter().map(String::as_str).collect()
            }
        };
        let mut out: Option<StateSpace> = None;
        for (i, e) in exprs.iter().enumerate() {
            let tf: crate::Tf = e
                .parse()
                .map_err(|err: Error| err.context(&format!("{what}[{i}] = {e:?}")))?;
            if tf.delays().iter().any(|&d| d != 0.0) {
                return Err(Error::InvalidInput(format!(
                    "{what}[{i}] = {e:?}: a weight must be rational (no exp(-T*s) factor)"
                )));
            }
            let w = StateSpace::from_tf(&tf)
                .map_err(|err| err.context(&format!("{what}[{i}] = {e:?}")))?;
            out = Some(match out {
                None => w,
                Some(acc) => acc.append(&w),
            });
        }
        out.ok_or_else(|| Error::InvalidInput(format!("{what}: no channel")))
    }
}

/// Which H∞ problem gives `Q`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PidqProblemKind {
    /// Eq. (92): `‖(I − V Q T3) W‖∞ < γ` (nominal performance recovery).
    Npr,
    /// Eq. (88)/(93): `‖(T1 − T2 Q T3) W‖∞ < γ` (robust stability against `Δ` at the plant input,
    /// `|Δ| ≤ |W|`; robustly stable when the optimum is below 1).
    ModelMatching,
}

/// The H∞ problem for `Q`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidqProblemSpec {
    /// `"npr"` or `"model-matching"`.
    pub kind: PidqProblemKind,
    /// The weight `W` (for (92) the seed's product `W W2`), `r × r` diagonal.
    pub w: WeightSpec,
    /// `V` of (92) (default 1 on every channel).
    #[serde(default)]
    pub v: Option<WeightSpec>,
    /// The regularizing measurement noise `eps I` on `y_Q` (the problems are singular, `D21 = 0`, without
    /// it); default 0, which [`hinfsyn`] refuses with the reason.
    #[serde(default)]
    pub eps: f64,
    /// A fixed γ (default: the γ-iteration to the optimum).
    #[serde(default)]
    pub gamma: Option<f64>,
    /// A given `Q` (in the problem's convention, acting on `ŷ − y`, as §8 prints it) to analyse instead
    /// of designing one.
    #[serde(default)]
    pub q: Option<SsSpec>,
    /// Relative tolerance of the γ-iteration (default 1e-4).
    #[serde(default)]
    pub rel_tol: Option<f64>,
}

/// Balanced reduction of the assembled controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReduceSpec {
    /// The reduced order.
    pub order: usize,
    /// `"truncate"` (default; keeps `D`, the seed's `balmr`) or `"residualize"` (keeps the DC gain).
    #[serde(default)]
    pub method: Option<String>,
    /// What is reduced: `"controller"` (default; the assembled `K_a`, §7) or `"q"` (the free parameter,
    /// §8: the reduced controller is then `F_l(K̃_p, Q_r) G_p`, the nominal loop stable for any stable
    /// `Q_r`).
    #[serde(default)]
    pub of: Option<String>,
}

/// Tustin discretization of the final controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscretizeSpec {
    /// The sample time, s.
    pub ts: f64,
    /// `"c2d"` (default: MATLAB `c2d`, `B_d = T M B`, `C_d = C M`) or `"bilin"` (the old `bilin.m`,
    /// `B_d = 2 M B`, `C_d = (T/2) C M`, as seed 001 prints it).
    #[serde(default)]
    pub scaling: Option<String>,
}

/// A PID+Q design file (`seigyo pidq FILE.toml`; `docs/design-files.md` has the keys and an example).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidqSpec {
    /// A title for the output.
    #[serde(default)]
    pub title: Option<String>,
    /// The plant.
    pub plant: PidqPlantSpec,
    /// The PID.
    pub pid: PidSpec,
    /// The H∞ problem for `Q` (absent: the PID alone is analysed).
    #[serde(default)]
    pub problem: Option<PidqProblemSpec>,
    /// Reduction of the PID+Q controller.
    #[serde(default)]
    pub reduce: Option<ReduceSpec>,
    /// Discretization of the final (reduced, if any) controller.
    #[serde(default)]
    pub discretize: Option<DiscretizeSpec>,
    /// The frequency range of the curves, rad/s (default `[1e-2, 1e4]`).
    #[serde(default)]
    pub w_range: Option<[f64; 2]>,
}

/// A state-space model in the output (arrays of rows).
#[derive(Clone, Debug, Serialize)]
pub struct SsOut {
    /// `A`.
    pub a: Matrix,
    /// `B`.
    pub b: Matrix,
    /// `C`.
    pub c: Matrix,
    /// `D`.
    pub d: Matrix,
}

impl From<&StateSpace> for SsOut {
    fn from(s: &StateSpace) -> Self {
        SsOut {
            a: s.a().clone(),
            b: s.b().clone(),
            c: s.c().clone(),
            d: s.d().clone(),
        }
    }
}

/// A controller closing the nominal loop `u = K y` (positive feedback, §5–§8's convention).
#[derive(Clone, Debug, Serialize)]
pub struct LoopOut {
    /// The controller's order.
    pub order: usize,
    /// The controller.
    pub controller: SsOut,
    /// The controller's poles.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub controller_poles: Vec<C64>,
    /// The closed loop's poles with the nominal plant.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub closed_loop_poles: Vec<C64>,
    /// The largest real part of those.
    pub max_real_pole: f64,
    /// All closed-loop poles in the open left half-plane.
    pub stable: bool,
}

/// The H∞ step.
#[derive(Clone, Debug, Serialize)]
pub struct ProblemOut {
    /// Which problem.
    pub kind: PidqProblemKind,
    /// `Q` was given (`problem.q`) and analysed, not designed: `gamma` is its norm.
    pub given_q: bool,
    /// The regularization.
    pub eps: f64,
    /// The generalized plant's order.
    pub plant_order: usize,
    /// The problem's norm with `Q = 0` (the PID alone), by [`hinfnorm`].
    pub norm_q_zero: f64,
    /// The γ of the controller `Q`.
    pub gamma: f64,
    /// The largest γ found infeasible (NaN with a fixed γ).
    pub gamma_lower: f64,
    /// The closed-loop norm with `Q`, recomputed independently (`<= gamma (1 + 1e-6)`).
    pub closed_loop_norm: f64,
    /// Its peak frequency, rad/s.
    pub peak_w_rad_s: f64,
    /// γ tests of the iteration.
    pub iterations: usize,
}

/// The reduction step.
#[derive(Clone, Debug, Serialize)]
pub struct ReducedOut {
    /// `"controller"` or `"q"`.
    pub of: &'static str,
    /// `"truncate"` or `"residualize"`.
    pub method: &'static str,
    /// The Hankel singular values of the full controller.
    pub hankel_singular_values: Vec<f64>,
    /// `2 Σ_{i>r} σ_i`.
    pub error_bound: f64,
    /// `‖K − K_r‖∞` (or `‖Q − Q_r‖∞`), computed (`<=` the bound).
    pub error: f64,
    /// With `of = "q"`: the problem's closed-loop norm with `Q_r`.
    pub problem_norm: Option<f64>,
    /// The reduced controller and its loop.
    #[serde(flatten)]
    pub closed: LoopOut,
}

/// The discretization step.
#[derive(Clone, Debug, Serialize)]
pub struct DiscreteOut {
    /// The sample time, s.
    pub ts: f64,
    /// `"c2d"` or `"bilin"`.
    pub scaling: &'static str,
    /// Which controller: `"reduced"` or `"full"` or `"pid"`.
    pub of: &'static str,
    /// The discrete controller (Tustin).
    pub controller: SsOut,
}

/// Curves for the figures: controller gains per input channel (`|K_j(jω)|`, Figs. 33–34) and the
/// problem's closed-loop largest singular value with `Q = 0` and with `Q` (against γ).
#[derive(Clone, Debug, Serialize)]
pub struct PidqCurves {
    /// Frequencies, rad/s (log-spaced).
    pub w_rad_s: Vec<f64>,
    /// `|K_PID(jω)|` per input channel `j` (the controller's `j`-th column; `r = 1` in the seed).
    pub pid_gain: Vec<Vec<f64>>,
    /// The full PID+Q controller's, when there is `Q`.
    pub pidq_gain: Option<Vec<Vec<f64>>>,
    /// The reduced controller's, when reduced.
    pub reduced_gain: Option<Vec<Vec<f64>>>,
    /// `σ̄` of the problem's loop with `Q = 0`.
    pub sigma_q_zero: Option<Vec<f64>>,
    /// `σ̄` with the designed `Q`.
    pub sigma_q: Option<Vec<f64>>,
}

/// The result of [`pidq_design`].
#[derive(Clone, Debug, Serialize)]
pub struct PidqDesign {
    /// The title.
    pub title: Option<String>,
    /// The LQ gain, when the PD came from `lq`.
    pub lq: Option<Lqr>,
    /// `K_P` (eq. 74), when known.
    pub kp: Option<Matrix>,
    /// `K_I`.
    pub ki: Option<Matrix>,
    /// `K_D`.
    pub kd: Option<Matrix>,
    /// `τ`, s.
    pub tau: Option<f64>,
    /// `K0` on `y_a` (eq. 75).
    pub k0: Matrix,
    /// `eig(A_K)`, `A_K = A_a + B_a K0 C_a` (stable, or the design is refused).
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub eig_a_k: Vec<C64>,
    /// The PID alone (`Q = 0`) on the plant's outputs.
    pub pid: LoopOut,
    /// The H∞ step.
    pub problem: Option<ProblemOut>,
    /// `Q` (eq. 70's convention, acting on `y_a − C_a x̂`).
    pub q: Option<SsOut>,
    /// The full PID+Q controller `K_a = F_l(K̃_p, Q) G_p` (eq. 83).
    pub pidq: Option<LoopOut>,
    /// Its reduction.
    pub reduced: Option<ReducedOut>,
    /// The discretization.
    pub discrete: Option<DiscreteOut>,
    /// The curves.
    pub curves: PidqCurves,
    /// What the design found that a user must know (a non-binding γ, an unstable reduced loop, ...).
    pub notes: Vec<String>,
}

/// The log-spaced frequencies of the curves (241 points, rad/s) over `range` (checked) or `default`.
pub(crate) fn curve_grid(range: Option<[f64; 2]>, default: (f64, f64)) -> Result<Vec<f64>> {
    let (lo, hi) = match range {
        Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo => (lo, hi),
        Some([lo, hi]) => {
            return Err(Error::InvalidInput(format!(
                "w_range: [{lo}, {hi}] must be two positive frequencies, low < high"
            )));
        }
        None => default,
    };
    Ok(crate::freq::logspace(lo, hi, 241))
}

fn structure_of(s: Option<&str>, default: PidStructure) -> Result<PidStructure> {
    match s {
        None => Ok(default),
        Some("pd") => Ok(PidStructure::Pd),
        Some("pid") => Ok(PidStructure::Pid),
        Some(o) => Err(Error::InvalidInput(format!(
            "pid.structure: {o:?} is not a structure (\"pd\" or \"pid\")"
        ))),
    }
}

fn loop_of(gs: &StateSpace, k: &StateSpace) -> Result<LoopOut> {
    let ny: Vec<usize> = (0..gs.noutputs()).collect();
    let nu: Vec<usize> = (0..gs.ninputs()).collect();
    let cl = gs.feedback_with(k, &nu, &ny, FeedbackSign::Positive)?;
    let poles = cl.poles()?;
    let max_real_pole = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    Ok(LoopOut {
        order: k.nstates(),
        controller: k.into(),
        controller_poles: k.poles()?,
        closed_loop_poles: poles,
        max_real_pole,
        stable: max_real_pole < 0.0,
    })
}

fn gains_per_input(k: &StateSpace, w: &[f64]) -> Vec<Vec<f64>> {
    (0..k.ninputs())
        .map(|j| {
            w.iter()
                .map(|&om| {
                    let g = k.eval_jw(om);
                    (0..g.nrows())
                        .map(|i| g[(i, j)].norm_sqr())
                        .sum::<f64>()
                        .sqrt()
                })
                .collect()
        })
        .collect()
}

/// The PID+Q design of a [`PidqSpec`] (module docs). Errors: [`Error::InvalidInput`] for an inconsistent
/// specification (which key), a PID that does not stabilize the plant, a fixed γ below the optimum; the
/// H∞ solver's errors for a problem it cannot solve (e.g. `eps = 0`: `D21` without full row rank).
pub fn pidq_design(spec: &PidqSpec) -> Result<PidqDesign> {
    let gs = spec.plant.model.model()?;
    let p = &spec.pid;
    let mut notes = Vec::new();
    let given = [
        p.lq.is_some(),
        p.kp.is_some() || p.kd.is_some(),
        p.k0.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(Error::InvalidInput(
            "pid: give exactly one of `lq` (a PD from an LQ state feedback), the gains `kp`, `kd` (and `ki`), or `k0`".into(),
        ));
    }
    let mut lq_out = None;
    let pq = if spec.plant.augmented {
        let Some(k0) = &p.k0 else {
            return Err(Error::InvalidInput(
                "pid: an augmented plant (plant.augmented = true) needs `k0`".into(),
            ));
        };
        if p.tau.is_some() || p.structure.is_some() {
            return Err(Error::InvalidInput(
                "pid: `tau` and `structure` have no meaning for an augmented plant (its outputs are y_a)"
                    .into(),
            ));
        }
        if k0.shape() != (gs.ninputs(), gs.noutputs()) {
            return Err(Error::InvalidInput(format!(
                "pid.k0 is {}x{}, the augmented plant has {} inputs and {} outputs",
                k0.nrows(),
                k0.ncols(),
                gs.ninputs(),
                gs.noutputs()
            )));
        }
        PidQ::from_augmented(&gs, k0)?
    } else {
        let Some(tau) = p.tau else {
            return Err(Error::InvalidInput(
                "pid.tau (the derivative filter time constant, s) is required".into(),
            ));
        };
        if let Some(w) = &p.lq {
            if structure_of(p.structure.as_deref(), PidStructure::Pd)? != PidStructure::Pd {
                return Err(Error::InvalidInput(
                    "pid: `lq` gives a PD (structure = \"pd\")".into(),
                ));
            }
            let l = lqr(gs.a(), gs.b(), &w.q, &w.r, None).map_err(|e| e.context("pid.lq"))?;
            let g = PidGains::pd_from_state_feedback(&l.k, tau).map_err(|e| e.context("pid.lq"))?;
            lq_out = Some(l);
            PidQ::new(&gs, &g)?
        } else if let Some(k0) = &p.k0 {
            let Some(s) = &p.structure else {
                return Err(Error::InvalidInput(
                    "pid: `k0` needs `structure` (\"pd\" or \"pid\")".into(),
                ));
            };
            PidQ::from_k0(&gs, k0, tau, structure_of(Some(s), PidStructure::Pd)?)?
        } else {
            let (Some(kp), Some(kd)) = (&p.kp, &p.kd) else {
                return Err(Error::InvalidInput(
                    "pid: the gains need both `kp` and `kd` (and `ki` for a PID)".into(),
                ));
            };
            let st = structure_of(
                p.structure.as_deref(),
                if p.ki.is_some() {
                    PidStructure::Pid
                } else {
                    PidStructure::Pd
                },
            )?;
            if (st == PidStructure::Pid) != p.ki.is_some() {
                return Err(Error::InvalidInput(
                    "pid: structure = \"pid\" needs `ki`, a \"pd\" has none".into(),
                ));
            }
            PidQ::new(
                &gs,
                &PidGains::new(kp.clone(), p.ki.clone(), kd.clone(), tau)?,
            )?
        }
    };
    let w = curve_grid(spec.w_range, (1e-2, 1e4))?;
    let kpid = pq.pid_controller()?;
    let pid = loop_of(&gs, &kpid)?;
    let mut curves = PidqCurves {
        pid_gain: gains_per_input(&kpid, &w),
        w_rad_s: w.clone(),
        pidq_gain: None,
        reduced_gain: None,
        sigma_q_zero: None,
        sigma_q: None,
    };
    let r = gs.ninputs();
    let (mut problem, mut q_out) = (None, None);
    // the assembled controller, its loop, the problem's plant and Q (eq. 70), for the reduction
    let mut full: Option<(StateSpace, LoopOut, crate::ss::GeneralizedPlant, StateSpace)> = None;
    let mut final_k = (kpid.clone(), "pid");
    if let Some(ps) = &spec.problem {
        let wm = ps.w.model(r, "problem.w")?;
        let gp = match ps.kind {
            PidqProblemKind::Npr => {
                let v = match &ps.v {
                    Some(v) => v.model(r, "problem.v")?,
                    None => StateSpace::gain(Matrix::identity(r))?,
                };
                pq.npr_plant(&wm, &v, ps.eps)?
            }
            PidqProblemKind::ModelMatching => {
                if ps.v.is_some() {
                    return Err(Error::InvalidInput(
                        "problem.v belongs to kind = \"npr\" (eq. 92)".into(),
                    ));
                }
                pq.model_matching_plant(&wm, ps.eps)?
            }
        };
        let opts = HinfOptions {
            gamma: ps.gamma,
            rel_tol: ps.rel_tol.unwrap_or(HinfOptions::default().rel_tol),
            ..HinfOptions::default()
        };
        let q0 = StateSpace::gain(Matrix::zeros(gp.nu(), gp.ny()))?;
        let loop0 = gp.close(&q0)?;
        let norm_q_zero = hinfnorm(&loop0, Sampling::Continuous)?.value;
        curves.sigma_q_zero = Some(sigma(&loop0, &w)?.into_iter().map(|s| s[0]).collect());
        // Q in the problem's convention (acting on ŷ − y, as (88) and (92) are written and §8 prints it)
        let (q_problem, got) = match &ps.q {
            Some(q) => {
                if ps.gamma.is_some() || ps.rel_tol.is_some() {
                    return Err(Error::InvalidInput(
                        "problem: a given `q` is analysed, not designed: `gamma` and `rel_tol` do not apply".into(),
                    ));
                }
                let q = q.model().map_err(|e| e.context("problem.q"))?;
                let ny = pq.augmented_plant().noutputs();
                if (q.noutputs(), q.ninputs()) != (r, ny) {
                    return Err(Error::InvalidInput(format!(
                        "problem.q is {}x{} (outputs x inputs), it must map the {ny} augmented outputs to the {r} plant inputs",
                        q.noutputs(),
                        q.ninputs()
                    )));
                }
                // with eps > 0 the loop also has the noise channel eps n as an input (its norm counts it)
                let cl = gp.close(&q)?;
                let n = hinfnorm(&cl, Sampling::Continuous)
                    .map_err(|e| e.context("problem.q (Q must be stable)"))?;
                curves.sigma_q = Some(sigma(&cl, &w)?.into_iter().map(|s| s[0]).collect());
                let got = ProblemOut {
                    kind: ps.kind,
                    given_q: true,
                    eps: ps.eps,
                    plant_order: gp.system().nstates(),
                    norm_q_zero,
                    gamma: n.value,
                    gamma_lower: f64::NAN,
                    closed_loop_norm: n.value,
                    peak_w_rad_s: n.peak_w_rad_s,
                    iterations: 0,
                };
                (q, got)
            }
            None => {
                if ps.kind == PidqProblemKind::ModelMatching {
                    let axis = pq
                        .augmented_plant()
                        .poles()?
                        .into_iter()
                        .find(|z| z.re.abs() <= 1e-9 * (1.0 + z.norm()));
                    if let Some(z) = axis {
                        return Err(Error::Unsupported(format!(
                            "problem (88): the plant has a pole on the imaginary axis (s = {:.6}{:+.6}j); T2 = (I − K0 G_a)^-1 vanishes there, so (88) has an invariant zero on the axis and no Riccati (DGKF) solution: its optimal Q would need a pole there (the seed's LMI robust stabilizer had a pole at s = 0 and was not used, L1371). Analyse a given Q with problem.q, or use kind = \"npr\"",
                            0.0, z.im
                        )));
                    }
                }
                let s = hinfsyn(gp.system(), gp.ny(), gp.nu(), &opts).map_err(|e| {
                    if ps.eps == 0.0 {
                        e.context("problem (set problem.eps > 0: with no measurement noise the problem is singular)")
                    } else {
                        e.context("problem")
                    }
                })?;
                curves.sigma_q = Some(
                    sigma(&s.closed_loop, &w)?
                        .into_iter()
                        .map(|s| s[0])
                        .collect(),
                );
                let got = ProblemOut {
                    kind: ps.kind,
                    given_q: false,
                    eps: ps.eps,
                    plant_order: gp.system().nstates(),
                    norm_q_zero,
                    gamma: s.gamma,
                    gamma_lower: s.gamma_lower,
                    closed_loop_norm: s.closed_loop_norm,
                    peak_w_rad_s: s.peak_w_rad_s,
                    iterations: s.iterations,
                };
                (s.controller, got)
            }
        };
        match ps.gamma {
            Some(g) if norm_q_zero < g => notes.push(format!(
                "γ = {g} does not bind: the PID alone (Q = 0) already gives {norm_q_zero:.6}"
            )),
            None if !got.given_q && got.gamma < norm_q_zero => notes.push(format!(
                "the optimal Q lowers the norm from {norm_q_zero:.6} (Q = 0, the PID alone) to {:.6}",
                got.gamma
            )),
            _ => {}
        }
        if ps.eps > 0.0 && !got.given_q {
            notes.push(format!(
                "regularized by measurement noise eps = {} on y_Q: the optimum depends on eps",
                ps.eps
            ));
        }
        // the problem's Q acts on ŷ − y: eq. (70)'s Q (on y_a − C_a x̂) is its negative
        let q70 = -&q_problem;
        let k = pq.controller(&q70)?;
        let lp = loop_of(&gs, &k)?;
        if !lp.stable {
            return Err(Error::Numerical(format!(
                "the assembled PID+Q loop is not stable (max Re = {:.3e}) although Q is stable: a defect, please report",
                lp.max_real_pole
            )));
        }
        curves.pidq_gain = Some(gains_per_input(&k, &w));
        problem = Some(got);
        q_out = Some((&q70).into());
        final_k = (k.clone(), "full");
        full = Some((k, lp, gp, q70));
    }
    let mut reduced = None;
    if let Some(rs) = &spec.reduce {
        let Some((k, _, gp, q70)) = &full else {
            return Err(Error::InvalidInput(
                "reduce: there is no PID+Q controller to reduce (add a [problem])".into(),
            ));
        };
        let of_q = match rs.of.as_deref() {
            None | Some("controller") => false,
            Some("q") => true,
            Some(o) => {
                return Err(Error::InvalidInput(format!(
                    "reduce.of: {o:?} is neither \"controller\" nor \"q\""
                )));
            }
        };
        let (method, name) = match rs.method.as_deref() {
            None | Some("truncate") => (BalredMethod::Truncate, "truncate"),
            Some("residualize") => (BalredMethod::Residualize, "residualize"),
            Some(o) => {
                return Err(Error::InvalidInput(format!(
                    "reduce.method: {o:?} is not a method (\"truncate\" or \"residualize\")"
                )));
            }
        };
        let target = if of_q { q70 } else { k };
        let red = balred(target, Sampling::Continuous, rs.order, method).map_err(|e| {
            if of_q {
                e.context("reduce")
            } else {
                e.context(
                    "reduce (the PID+Q controller must be stable to be balanced; try of = \"q\")",
                )
            }
        })?;
        let error = reduction_error(target, &red.sys, Sampling::Continuous)?;
        let (kr, problem_norm) = if of_q {
            let cl = gp.close(&-&red.sys)?;
            (
                pq.controller(&red.sys)?,
                Some(hinfnorm(&cl, Sampling::Continuous)?.value),
            )
        } else {
            (red.sys.clone(), None)
        };
        let lp = loop_of(&gs, &kr)?;
        if !lp.stable {
            notes.push(format!(
                "the reduced controller (order {}, {name}) DESTABILIZES the nominal loop (max Re = {:+.4}): choose another order or method (the error bound {:.4e} holds, but does not guarantee stability)",
                rs.order, lp.max_real_pole, red.error_bound
            ));
        }
        curves.reduced_gain = Some(gains_per_input(&kr, &w));
        final_k = (kr, "reduced");
        reduced = Some(ReducedOut {
            of: if of_q { "q" } else { "controller" },
            problem_norm,
            method: name,
            hankel_singular_values: red.hankel_singular_values,
            error_bound: red.error_bound,
            error,
            closed: lp,
        });
    }
    let discrete = match &spec.discretize {
        None => None,
        Some(d) => {
            let (scaling, name) = match d.scaling.as_deref() {
                None | Some("c2d") => (BilinearScaling::ScaledB, "c2d"),
                Some("bilin") => (BilinearScaling::Bilin, "bilin"),
                Some(o) => {
                    return Err(Error::InvalidInput(format!(
                        "discretize.scaling: {o:?} is not a convention (\"c2d\" or \"bilin\")"
                    )));
                }
            };
            let kd = c2d_ss(&final_k.0, d.ts, Method::Tustin, scaling)
                .map_err(|e| e.context("discretize"))?;
            Some(DiscreteOut {
                ts: d.ts,
                scaling: name,
                of: final_k.1,
                controller: (&kd).into(),
            })
        }
    };
    let (kp, ki, kd, tau) = match pq.gains() {
        Some(g) => (
            Some(g.kp.clone()),
            g.ki.clone(),
            Some(g.kd.clone()),
            Some(g.tau),
        ),
        None => (None, None, None, None),
    };
    Ok(PidqDesign {
        title: spec.title.clone(),
        lq: lq_out,
        kp,
        ki,
        kd,
        tau,
        k0: pq.k0().clone(),
        eig_a_k: pq.a_k().eigenvalues()?,
        pid,
        problem,
        q: q_out,
        pidq: full.map(|(_, l, _, _)| l),
        reduced,
        discrete,
        curves,
        notes,
    })
}
