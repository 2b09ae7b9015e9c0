//! An H∞ design from a specification (`seigyo hinfsyn FILE.toml`): a generalized plant given as matrices,
//! or the mixed-sensitivity problem [`augw`] of a plant and its weights; the plant's assumptions checked and
//! reported ([`GeneralizedPlant::check`]), the central controller by [`hinfsyn`], and the closed loop's
//! singular values for the figures.

use serde::{Deserialize, Serialize};

use super::pidq_design::{SsOut, SsSpec, curve_grid};
use super::{HinfOptions, augw, hinfsyn, sigma};
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::ss::{GeneralizedPlant, StateSpace};

/// A generalized plant given by its matrices: the last `nmeas` outputs are the measurements, the last
/// `ncon` inputs the controls.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneralizedPlantSpec {
    /// `A`, `B = [B1 B2]`, `C = [C1; C2]`, `D`.
    #[serde(flatten)]
    pub model: SsSpec,
    /// Number of measurements `y` (the last outputs).
    pub nmeas: usize,
    /// Number of controls `u` (the last inputs).
    pub ncon: usize,
}

/// A model given as an expression (SISO) or as matrices.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ModelSpec {
    /// A transfer-function expression (no delay).
    Expr(String),
    /// `{ a, b, c, d }`.
    Matrices(SsSpec),
}

impl ModelSpec {
    /// The model; `what` names it in errors.
    pub fn model(&self, what: &str) -> Result<StateSpace> {
        match self {
            ModelSpec::Expr(e) => {
                let tf: crate::Tf = e
                    .parse()
                    .map_err(|err: Error| err.context(&format!("{what} = {e:?}")))?;
                if tf.delays().iter().any(|&d| d != 0.0) {
                    return Err(Error::InvalidInput(format!(
                        "{what} = {e:?}: H∞ synthesis needs a rational model (no exp(-T*s) factor; approximate the delay by pade first)"
                    )));
                }
                StateSpace::from_tf(&tf).map_err(|err| err.context(&format!("{what} = {e:?}")))
            }
            ModelSpec::Matrices(m) => m.model().map_err(|e| e.context(what)),
        }
    }
}

/// The mixed-sensitivity problem `‖[W1 S; W2 K S; W3 T]‖∞` ([`augw`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixsynSpec {
    /// The plant `G`.
    pub g: ModelSpec,
    /// The weight on `S`.
    #[serde(default)]
    pub w1: Option<ModelSpec>,
    /// The weight on `K S`.
    #[serde(default)]
    pub w2: Option<ModelSpec>,
    /// The weight on `T`.
    #[serde(default)]
    pub w3: Option<ModelSpec>,
}

/// Options of the γ-iteration ([`HinfOptions`]).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HinfOptionsSpec {
    /// A fixed γ.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Lower end of the search.
    #[serde(default)]
    pub gamma_min: Option<f64>,
    /// Upper end of the search.
    #[serde(default)]
    pub gamma_max: Option<f64>,
    /// Relative tolerance (default 1e-4).
    #[serde(default)]
    pub rel_tol: Option<f64>,
}

/// An H∞ design file: exactly one of `[plant]` and `[mixsyn]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HinfSpec {
    /// A title for the output.
    #[serde(default)]
    pub title: Option<String>,
    /// A generalized plant.
    #[serde(default)]
    pub plant: Option<GeneralizedPlantSpec>,
    /// A mixed-sensitivity problem.
    #[serde(default)]
    pub mixsyn: Option<MixsynSpec>,
    /// The γ-iteration.
    #[serde(default)]
    pub options: HinfOptionsSpec,
    /// The frequency range of the curves, rad/s (default `[1e-3, 1e4]`).
    #[serde(default)]
    pub w_range: Option<[f64; 2]>,
}

/// One checked assumption of the plant.
#[derive(Clone, Debug, Serialize)]
pub struct CheckOut {
    /// Its name.
    pub name: &'static str,
    /// Whether it holds.
    pub passed: bool,
    /// What was found.
    pub detail: String,
}

/// The result of [`hinf_design`].
#[derive(Clone, Debug, Serialize)]
pub struct HinfDesign {
    /// The title.
    pub title: Option<String>,
    /// The generalized plant's order, `nw`, `nu`, `nz`, `ny`.
    pub plant_order: usize,
    /// Sizes `[nw, nu, nz, ny]`.
    pub sizes: [usize; 4],
    /// The plant's assumptions ([`GeneralizedPlant::check`]).
    pub checks: Vec<CheckOut>,
    /// The γ achieved.
    pub gamma: f64,
    /// The largest γ found infeasible (NaN with a fixed γ).
    pub gamma_lower: f64,
    /// The closed-loop H∞ norm recomputed by [`hinfnorm`](super::hinfnorm).
    pub closed_loop_norm: f64,
    /// Its peak frequency, rad/s (`null` for infinity).
    pub peak_w_rad_s: f64,
    /// The closed loop is stable.
    pub stable: bool,
    /// γ tests.
    pub iterations: usize,
    /// The central controller (`u = K y`).
    pub controller: SsOut,
    /// Its poles.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub controller_poles: Vec<C64>,
    /// The closed loop's poles.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub closed_loop_poles: Vec<C64>,
    /// Frequencies of the curves, rad/s.
    pub w_rad_s: Vec<f64>,
    /// `σ̄(T_zw(jω))` of the closed loop.
    pub sigma_closed_loop: Vec<f64>,
    /// `σ̄(K(jω))` of the controller.
    pub sigma_controller: Vec<f64>,
}

/// The H∞ design of an [`HinfSpec`] (module docs). Errors: [`Error::InvalidInput`] for an inconsistent
/// specification or a fixed γ below the optimum (the message names the failed condition); the synthesis'
/// errors otherwise (an unstabilizable plant, a rank or axis-zero assumption that fails).
pub fn hinf_design(spec: &HinfSpec) -> Result<HinfDesign> {
    let (plant, nmeas, ncon): (GeneralizedPlant, usize, usize) = match (&spec.plant, &spec.mixsyn) {
        (Some(p), None) => {
            let sys = p.model.model().map_err(|e| e.context("plant"))?;
            let (nm, nc) = (p.nmeas, p.ncon);
            if nm == 0 || nc == 0 || nm >= sys.noutputs() || nc >= sys.ninputs() {
                return Err(Error::InvalidInput(format!(
                    "plant: nmeas = {nm} and ncon = {nc} must be at least 1 and leave at least one output z and one input w (the plant is {}x{})",
                    sys.noutputs(),
                    sys.ninputs()
                )));
            }
            let (nw, nz) = (sys.ninputs() - nc, sys.noutputs() - nm);
            (GeneralizedPlant::new(sys, nw, nc, nz, nm)?, nm, nc)
        }
        (None, Some(m)) => {
            let g = m.g.model("mixsyn.g")?;
            let w = |x: &Option<ModelSpec>, what: &str| -> Result<Option<StateSpace>> {
                x.as_ref().map(|x| x.model(what)).transpose()
            };
            let (w1, w2, w3) = (
                w(&m.w1, "mixsyn.w1")?,
                w(&m.w2, "mixsyn.w2")?,
                w(&m.w3, "mixsyn.w3")?,
            );
            let p = augw(&g, w1.as_ref(), w2.as_ref(), w3.as_ref())?;
            let (ny, nu) = (p.ny(), p.nu());
            (p, ny, nu)
        }
        _ => {
            return Err(Error::InvalidInput(
                "give exactly one of [plant] (a generalized plant's matrices) and [mixsyn] (a plant and its weights)".into(),
            ));
        }
    };
    let report = plant.check()?;
    let checks = report
        .checks()
        .iter()
        .map(|c| CheckOut {
            name: c.name,
            passed: c.passed,
            detail: c.detail.clone(),
        })
        .collect();
    let o = &spec.options;
    let opts = HinfOptions {
        gamma: o.gamma,
        gamma_min: o.gamma_min,
        gamma_max: o.gamma_max,
        rel_tol: o.rel_tol.unwrap_or(HinfOptions::default().rel_tol),
        ..HinfOptions::default()
    };
    let s = hinfsyn(plant.system(), nmeas, ncon, &opts)?;
    let w = curve_grid(spec.w_range, (1e-3, 1e4))?;
    let first = |v: Vec<Vec<f64>>| v.into_iter().map(|s| s[0]).collect::<Vec<_>>();
    Ok(HinfDesign {
        title: spec.title.clone(),
        plant_order: plant.system().nstates(),
        sizes: [plant.nw(), plant.nu(), plant.nz(), plant.ny()],
        checks,
        gamma: s.gamma,
        gamma_lower: s.gamma_lower,
        closed_loop_norm: s.closed_loop_norm,
        peak_w_rad_s: s.peak_w_rad_s,
        stable: s.stable,
        iterations: s.iterations,
        controller: (&s.controller).into(),
        controller_poles: s.controller.poles()?,
        closed_loop_poles: s.closed_loop_poles.clone(),
        sigma_closed_loop: first(sigma(&s.closed_loop, &w)?),
        sigma_controller: first(sigma(&s.controller, &w)?),
        w_rad_s: w,
    })
}
