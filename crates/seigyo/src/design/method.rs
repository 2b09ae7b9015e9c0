//! The design methods: one [`Method`] variant per method, its parameters as a typed struct (the keys of a
//! design file's `[[design]]` table, serde-checked), and one function that makes its controller and loop.

use serde::{Deserialize, Serialize};

use super::buffer::{Buf, from_map};
use super::names::{StructureKind, names, serialize_by_name};
use super::{AnalysisOptions, Designed, Loop};
use crate::error::{Error, Result};
use crate::fit::FitMethod;
use crate::linalg::C64;
use crate::pid::{Criterion, Form, Placement, StepInput};
use crate::poly::Poly;
use crate::tf::Tf;

/// Declares the methods once: the [`Method`] enum (serde-tagged by `method`), its [`MethodKind`] name
/// table and the dispatch to each method's parameters.
macro_rules! methods {
    ($($(#[$doc:meta])* $V:ident = $name:literal ($P:ty)),+ $(,)?) => {
        /// A design method with its parameters. In a design file: `method = "NAME"` and the method's keys
        /// (unknown keys are refused; errors name the key).
        #[derive(Clone, Debug, Serialize)]
        #[serde(tag = "method")]
        pub enum Method {
            $($(#[$doc])* #[serde(rename = $name)] $V($P)),+
        }

        /// The name of a design method (the [`Method`] without its parameters).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum MethodKind {
            $($(#[$doc])* $V),+
        }
        names!(MethodKind, "method", { $($V = $name),+ });
        serialize_by_name!(MethodKind);

        impl<'de> Deserialize<'de> for Method {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Method, D::Error> {
                use serde::de::Error as _;
                let Buf::Map(mut map) = Buf::deserialize(d)? else {
                    return Err(D::Error::custom("a design is a table of keys"));
                };
                let at = map
                    .iter()
                    .position(|(k, _)| k == "method")
                    .ok_or_else(|| D::Error::missing_field("method"))?;
                let kind = match map.remove(at).1 {
                    Buf::Str(s) => MethodKind::parse(&s).map_err(D::Error::custom)?,
                    other => return Err(D::Error::custom(format!("`method` must be a name, got {other:?}"))),
                };
                let why = |e: String| D::Error::custom(format!("method {}: {e}", kind.name()));
                Ok(match kind {
                    $(MethodKind::$V => Method::$V(from_map(map).map_err(why)?)),+
                })
            }
        }

        impl Method {
            /// The method's name.
            pub fn kind(&self) -> MethodKind {
                match self {
                    $(Method::$V(_) => MethodKind::$V),+
                }
            }
        }
    };
}

methods! {
    /// Pole placement on a Padé model of the delay (seed 000).
    PolePlacement = "pole-placement" (PolePlacementParams),
    /// A PID given by its gains.
    Pid = "pid" (PidParams),
    /// A PID tuned by a rule ([`TuneRule`]).
    Tune = "tune" (TuneParams),
    /// The coefficient diagram method (seed 003).
    Cdm = "cdm" (CdmParams),
    /// A Smith predictor around a primary controller, or IMC (seed 002).
    Smith = "smith" (SmithParams),
    /// A lead (or lead-lag) compensator placing the phase margin at a crossover (loop shaping with the
    /// exact delay, [`crate::leadlag`]).
    LeadLag = "lead-lag" (LeadLagParams),
}

/// The tuning rules of [`Method::Tune`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TuneRule {
    /// Ziegler–Nichols ultimate sensitivity.
    ZnUltimate,
    /// Ziegler–Nichols step response.
    ZnStep,
    /// Takahashi (seed 001 §3.1).
    Takahashi,
    /// Cohen–Coon.
    CohenCoon,
    /// Chien–Hrones–Reswick.
    Chr,
    /// AMIGO.
    Amigo,
    /// SIMC.
    Simc,
    /// IMC-PID.
    Imc,
    /// Kitamori's partial model matching (seed 001 §3.2).
    Kitamori,
    /// Loop shaping at a crossover with a phase margin.
    Loopshape,
    /// IAE/ISE/ITAE optimal.
    Optimal,
    /// Specification-driven optimisation (the `[spec]` table).
    Spec,
}
names!(TuneRule, "rule", {
    ZnUltimate = "zn-ultimate", ZnStep = "zn-step", Takahashi = "takahashi", CohenCoon = "cohen-coon",
    Chr = "chr", Amigo = "amigo", Simc = "simc", Imc = "imc", Kitamori = "kitamori",
    Loopshape = "loopshape", Optimal = "optimal", Spec = "spec",
});
serialize_by_name!(TuneRule);

impl<'de> Deserialize<'de> for FitMethod {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<FitMethod, D::Error> {
        let s = <std::borrow::Cow<'de, str> as Deserialize>::deserialize(d)?;
        FitMethod::parse(&s).map_err(serde::de::Error::custom)
    }
}

/// A transfer function from its expression (the grammar of [`crate::expr`]).
fn tf_expr<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<Tf>, D::Error> {
    Option::<std::borrow::Cow<'de, str>>::deserialize(d)?
        .map(|s| crate::expr::parse(&s).map_err(serde::de::Error::custom))
        .transpose()
}

fn tf_expr_out<S: serde::Serializer>(t: &Option<Tf>, s: S) -> std::result::Result<S::Ok, S::Error> {
    match t {
        Some(t) => s.collect_str(t),
        None => s.serialize_none(),
    }
}

/// Parameters of [`Method::PolePlacement`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PolePlacementParams {
    /// The pole pattern (default `multiple`).
    pub placement: Option<Placement>,
    /// The pole frequency (Hz).
    pub pole_hz: Option<f64>,
    /// Order of the delay's Padé model (1 to 20, default 2).
    pub pade_order: Option<usize>,
    /// A second-order low-pass filter (Hz) in series with the controller.
    pub filter_hz: Option<f64>,
}

/// Parameters of [`Method::Pid`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PidParams {
    /// Proportional gain.
    pub kp: Option<f64>,
    /// Integral gain (default 0).
    pub ki: Option<f64>,
    /// Derivative gain (default 0).
    pub kd: Option<f64>,
    /// Derivative filter time constant (s, default 0).
    pub tf: Option<f64>,
    /// Structure (default `pid`).
    pub structure: Option<StructureKind>,
    /// Set-point weight of P (2dof).
    pub b: Option<f64>,
    /// Set-point weight of D (2dof).
    pub c: Option<f64>,
}

/// Parameters of [`Method::Tune`]: the rule and the keys the rules read.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TuneParams {
    /// The rule.
    pub rule: TuneRule,
    /// Controller form (default `pid`).
    pub form: Option<Form>,
    /// How a low-order model is fitted (default `step`).
    pub fit: Option<FitMethod>,
    /// Structure (default: the rule's recommendation).
    pub structure: Option<StructureKind>,
    /// Set-point weight of P (2dof).
    pub b: Option<f64>,
    /// Set-point weight of D (2dof).
    pub c: Option<f64>,
    /// kitamori: the reference model's coefficients `alpha_2..alpha_5`.
    pub alpha: Option<Vec<f64>>,
    /// kitamori: the model's time scale `sigma` (s).
    pub tau: Option<f64>,
    /// optimal/spec: the criterion (default `iae`).
    pub criterion: Option<Criterion>,
    /// optimal/spec: the step measured (default `reference`).
    pub input: Option<StepInput>,
    /// loopshape: crossover (rad/s).
    pub wc_rad_s: Option<f64>,
    /// loopshape: phase margin (deg).
    pub pm_deg: Option<f64>,
    /// imc: closed-loop time constant (s).
    pub lambda: Option<f64>,
    /// simc: `tau_c` (s).
    pub tau_c: Option<f64>,
    /// Derivative filter divisor `N`.
    pub n: Option<f64>,
    /// chr: `setpoint` or `load`.
    pub chr_response: Option<String>,
    /// chr: 0 or 20 (% overshoot).
    pub chr_overshoot: Option<u32>,
}

impl TuneParams {
    /// The rule with every option at its default.
    pub fn new(rule: TuneRule) -> TuneParams {
        TuneParams {
            rule,
            form: None,
            fit: None,
            structure: None,
            b: None,
            c: None,
            alpha: None,
            tau: None,
            criterion: None,
            input: None,
            wc_rad_s: None,
            pm_deg: None,
            lambda: None,
            tau_c: None,
            n: None,
            chr_response: None,
            chr_overshoot: None,
        }
    }
}

/// Parameters of [`Method::Cdm`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CdmParams {
    /// Degree of `Ac` (default the given `ac`'s).
    pub ac_deg: Option<usize>,
    /// Degree of `Bc`.
    pub bc_deg: Option<usize>,
    /// Target `tau` (s).
    pub tau: Option<f64>,
    /// Target range of `tau` (s).
    pub tau_range: Option<[f64; 2]>,
    /// Integral action `Ac(0) = 0`.
    pub integral: Option<bool>,
    /// Order of the delay's Padé model (1 to 20, default 2).
    pub pade_order: Option<usize>,
    /// Compare with the LQ servo matched to the same `tau` (seed 003 Table 7).
    pub compare_lq: Option<bool>,
    /// Target stability indices `gamma_1..gamma_{n-1}` (default Manabe's standard form).
    pub gamma: Option<Vec<f64>>,
    /// A controller given by its coefficients (descending), analysed as it is instead of solved for.
    pub ac: Option<Vec<f64>>,
    /// See `ac`.
    pub bc: Option<Vec<f64>>,
}

/// Parameters of [`Method::Smith`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SmithParams {
    /// The primary controller (an expression).
    #[serde(default, deserialize_with = "tf_expr", serialize_with = "tf_expr_out")]
    pub controller: Option<Tf>,
    /// The model (an expression; default the plant).
    #[serde(default, deserialize_with = "tf_expr", serialize_with = "tf_expr_out")]
    pub model: Option<Tf>,
    /// IMC instead of a primary controller: the closed-loop time constant (s).
    pub imc_lambda: Option<f64>,
}

/// Parameters of [`Method::LeadLag`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LeadLagParams {
    /// The gain crossover (rad/s).
    pub wc_rad_s: Option<f64>,
    /// The phase margin there (deg).
    pub pm_deg: Option<f64>,
    /// Add a PI lag `(s + wc/10)/s` (zero steady-state error).
    pub integral: Option<bool>,
}

/// What a design needs besides its method: the plant, the plant family of a robust rule (nominal first),
/// and the analysis options.
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The plant.
    pub plant: &'a Tf,
    /// The plants a robust rule must hold on (`optimal`, `spec`): the nominal first.
    pub family: &'a [Tf],
    /// Step definitions, specification, roots listed.
    pub analysis: AnalysisOptions<'a>,
}

impl<'a> Context<'a> {
    /// A context with the plant alone and default analysis options.
    pub fn new(plant: &'a Tf) -> Context<'a> {
        Context {
            plant,
            family: std::slice::from_ref(plant),
            analysis: AnalysisOptions::default(),
        }
    }
}

/// What a method found besides the controller (the `design` object of `results.json`).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Extras {
    /// Pole placement.
    PolePlacement {
        /// `Kp`, for a second-order controller.
        kp: Option<f64>,
        /// `Ki`.
        ki: Option<f64>,
        /// `Kd`.
        kd: Option<f64>,
        /// `tau_d` (s).
        tau_d: Option<f64>,
        /// The pole frequency (Hz).
        pole_hz: f64,
        /// Real parts of controller poles right of the axis (they matter once an actuator saturates).
        controller_rhp_poles: Vec<f64>,
    },
    /// A PID given by its gains.
    Pid {
        /// Gains.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter (s).
        tf: f64,
        /// Structure.
        structure: &'static str,
    },
    /// A tuned PID.
    Tune {
        /// Gains.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter (s).
        tf: f64,
        /// The rule and its source.
        method: String,
        /// Structure.
        structure: &'static str,
        /// The fitted low-order model.
        model: Option<crate::fit::Fit>,
        /// The optimiser's report.
        optimization: Option<crate::pid::Optimization>,
        /// Notes.
        warnings: Vec<crate::pid::TuningWarning>,
    },
    /// CDM.
    Cdm {
        /// `Ac`, descending.
        ac: Vec<f64>,
        /// `Bc`, descending.
        bc: Vec<f64>,
        /// `Ba`, descending.
        ba: Vec<f64>,
        /// Achieved stability indices.
        gamma: Vec<f64>,
        /// Achieved equivalent time constant (s).
        tau: f64,
        /// `P = Ap Ac + Bp Bc` (the Padé model's), descending.
        diagram_coeffs: Vec<f64>,
        /// Notes.
        warnings: Vec<crate::cdm::CdmWarning>,
        /// The comparison with the LQ servo.
        comparison: Option<Vec<crate::cdm::ComparisonRow>>,
    },
    /// Smith predictor.
    Smith {
        /// The primary controller.
        primary: String,
        /// The model's delay (s).
        model_delay_s: f64,
        /// The plant's delay (s).
        plant_delay_s: f64,
        /// Plant minus model delay (s).
        current_mismatch_s: f64,
        /// The verdict in words.
        verdict: String,
        /// The hidden plant modes, `[re, im]`.
        #[serde(serialize_with = "crate::serde_util::complex_pairs")]
        hidden_poles: Vec<C64>,
        /// The stable interval of delay mismatch (s), ends `null` when unbounded.
        delay_mismatch_range_s: Option<[Option<f64>; 2]>,
        /// The robust-stability bound on the mismatch (s).
        mismatch_bound_s: Option<f64>,
    },
    /// Lead-lag.
    LeadLag(crate::leadlag::LeadLag),
}

/// An input error of design `name`.
fn bad(name: &str, msg: impl std::fmt::Display) -> Error {
    Error::InvalidInput(format!("design '{name}': {msg}"))
}

/// The core's error with the design's name in front, its kind kept.
fn within(name: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| e.context(&format!("design '{name}'"))
}

fn pade_order(name: &str, k: Option<usize>) -> Result<usize> {
    match k {
        // 0 would replace the delay by 1 (the [0/0] approximant): the design would ignore it
        Some(k) if !(1..=20).contains(&k) => Err(bad(
            name,
            format!("pade_order must be 1 to 20 (the order of the delay's Padé model), got {k}"),
        )),
        k => Ok(k.unwrap_or(2)),
    }
}

/// A polynomial for reading (coefficients to 12 significant digits: `3.124999999999999` shows as 3.125).
pub fn rounded_poly(desc: &[f64]) -> String {
    let r: Vec<f64> = desc
        .iter()
        .map(|&c| {
            if c == 0.0 || !c.is_finite() {
                c
            } else {
                let e = 11 - c.abs().log10().floor() as i32;
                let k = 10f64.powi(e.clamp(-300, 300));
                (c * k).round() / k
            }
        })
        .collect();
    Poly::new(r).to_string()
}

/// A method's result before the analysis: the loop, what to show, the extras.
struct Made {
    lp: Loop,
    shown: String,
    extras: Extras,
    pid: Option<(crate::pid::Pid, crate::pid::Structure)>,
}

impl Method {
    /// Designs the controller of this method for `cx.plant`, builds its loop and analyses it (delays
    /// exact). Errors carry the design's name and their kind: an input error ([`Error::is_input_error`])
    /// is a mistake in the parameters, any other a computation without an answer.
    pub fn design(&self, name: &str, cx: &Context<'_>) -> Result<Designed> {
        let g = cx.plant;
        let made = match self {
            Method::PolePlacement(p) => pole_placement(name, g, p),
            Method::Pid(p) => pid(name, g, p),
            Method::Tune(p) => tune(name, cx, p),
            Method::Cdm(p) => cdm(name, g, p),
            Method::Smith(p) => smith(name, g, p),
            Method::LeadLag(p) => lead_lag(name, g, p),
        }?;
        let analysis = made.lp.analyze(&cx.analysis).map_err(within(name))?;
        Ok(Designed {
            name: name.to_string(),
            method: self.kind(),
            controller: made.shown,
            plant: g.clone(),
            design: made.extras,
            analysis,
            observed: None,
            lp: made.lp,
            pid: made.pid,
        })
    }
}

fn need(name: &str, method: &str, x: Option<f64>, key: &str) -> Result<f64> {
    x.ok_or_else(|| bad(name, format!("method {method} needs `{key}`")))
}

fn pole_placement(name: &str, g: &Tf, p: &PolePlacementParams) -> Result<Made> {
    let e = within(name);
    let order = pade_order(name, p.pade_order)?;
    let hz = need(name, "pole-placement", p.pole_hz, "pole_hz")?;
    let pl = p.placement.unwrap_or(Placement::Multiple);
    let pp =
        crate::pid::pole_placement(g, pl, 2.0 * std::f64::consts::PI * hz, order).map_err(&e)?;
    let c0 = Tf::rational(Poly::new(pp.num.clone()), Poly::new(pp.den.clone())).map_err(&e)?;
    let mut c = c0.clone();
    if let Some(f) = p.filter_hz {
        c = c.mul(&crate::pid::lowpass2(f).map_err(&e)?).map_err(&e)?;
    }
    let lp = Loop::unity(g, &c).map_err(&e)?;
    let shown = match (pp.kp, pp.ki, pp.kd, pp.tau_d) {
        (Some(kp), Some(ki), Some(kd), Some(td)) => format!(
            "Kp {kp:.4}, Ki {ki:.4}, Kd {kd:.4e}, tau_d {td:.4e}{}",
            p.filter_hz
                .map(|f| format!(" + {f} Hz low-pass"))
                .unwrap_or_default()
        ),
        _ => c0.to_string(),
    };
    // a controller pole in the right half-plane (tau_d < 0) matters once an actuator saturates
    let rhp: Vec<f64> = match c0.den().as_poly() {
        Some(d) => d.roots().map_err(&e)?,
        None => vec![],
    }
    .iter()
    .filter(|z| z.re > 0.0)
    .map(|z| z.re)
    .collect();
    Ok(Made {
        lp,
        shown,
        extras: Extras::PolePlacement {
            kp: pp.kp,
            ki: pp.ki,
            kd: pp.kd,
            tau_d: pp.tau_d,
            pole_hz: hz,
            controller_rhp_poles: rhp,
        },
        pid: None,
    })
}

fn pid(name: &str, g: &Tf, p: &PidParams) -> Result<Made> {
    let e = within(name);
    let pid = crate::pid::Pid::new(
        need(name, "pid", p.kp, "kp")?,
        p.ki.unwrap_or(0.0),
        p.kd.unwrap_or(0.0),
        p.tf.unwrap_or(0.0),
    )
    .map_err(&e)?;
    let kind = p.structure.unwrap_or_default();
    let st = kind.with_weights(p.b, p.c);
    let lp = Loop::pid(g, &pid, st).map_err(&e)?;
    let sname = kind.name();
    Ok(Made {
        lp,
        shown: format!(
            "kp {:.4}, ki {:.4}, kd {:.4}, tf {:.4} ({sname})",
            pid.kp, pid.ki, pid.kd, pid.tf
        ),
        extras: Extras::Pid {
            kp: pid.kp,
            ki: pid.ki,
            kd: pid.kd,
            tf: pid.tf,
            structure: sname,
        },
        pid: Some((pid, st)),
    })
}

fn tune(name: &str, cx: &Context<'_>, p: &TuneParams) -> Result<Made> {
    use crate::pid::Rule;
    let e = within(name);
    let g = cx.plant;
    let form = p.form.unwrap_or(Form::Pid);
    let fit = p.fit.unwrap_or(FitMethod::Step);
    let structure = p.structure.map(|k| k.with_weights(p.b, p.c));
    let t = match p.rule {
        TuneRule::ZnUltimate => crate::pid::zn_ultimate(g, form),
        TuneRule::ZnStep => crate::pid::rule(g, Rule::ZnStep, form, fit),
        TuneRule::Takahashi => crate::pid::rule(g, Rule::Takahashi, form, fit),
        TuneRule::CohenCoon => crate::pid::rule(g, Rule::CohenCoon, form, fit),
        TuneRule::Amigo => crate::pid::rule(g, Rule::Amigo, form, fit),
        TuneRule::Simc => crate::pid::rule(g, Rule::Simc { tau_c: p.tau_c }, form, fit),
        TuneRule::Imc => crate::pid::rule(g, Rule::Imc { lambda: p.lambda }, form, fit),
        TuneRule::Chr => {
            let setpoint = match p.chr_response.as_deref().unwrap_or("setpoint") {
                "setpoint" => true,
                "load" => false,
                o => {
                    return Err(bad(
                        name,
                        format!("chr_response must be setpoint or load, got '{o}'"),
                    ));
                }
            };
            let overshoot_20 = match p.chr_overshoot.unwrap_or(0) {
                0 => false,
                20 => true,
                o => return Err(bad(name, format!("chr_overshoot must be 0 or 20, got {o}"))),
            };
            crate::pid::rule(
                g,
                Rule::Chr {
                    setpoint,
                    overshoot_20,
                },
                form,
                fit,
            )
        }
        TuneRule::Kitamori => {
            let alpha = match &p.alpha {
                None => None,
                Some(v) if v.len() == 4 && v.iter().all(|x| x.is_finite() && *x > 0.0) => {
                    Some([v[0], v[1], v[2], v[3]])
                }
                Some(v) => {
                    return Err(bad(
                        name,
                        format!("alpha needs four positive coefficients, got {v:?}"),
                    ));
                }
            };
            crate::pid::kitamori(
                g,
                structure.unwrap_or(crate::pid::Structure::Pid),
                p.tau,
                alpha,
            )
        }
        TuneRule::Loopshape => {
            let wc = need(name, "tune", p.wc_rad_s, "wc_rad_s")?;
            let pm = need(name, "tune", p.pm_deg, "pm_deg")?;
            crate::pid::loopshape(g, form, wc, pm, p.n)
        }
        TuneRule::Optimal | TuneRule::Spec => {
            let spec = if p.rule == TuneRule::Spec {
                let sp = cx.analysis.spec.cloned().unwrap_or_default();
                if sp.is_empty() {
                    return Err(bad(
                        name,
                        "rule spec needs a [spec] table with at least one bound",
                    ));
                }
                sp
            } else {
                crate::pid::Spec::default()
            };
            let prob = crate::pid::Problem {
                plants: cx.family,
                form,
                structure: structure.unwrap_or(crate::pid::Structure::Pid),
                n: p.n,
                criterion: p.criterion.unwrap_or(Criterion::Iae),
                input: p.input.unwrap_or(StepInput::Reference),
                spec,
                step: cx.analysis.step,
                horizon: None,
            };
            crate::pid::optimize(&prob)
        }
    }
    .map_err(&e)?;
    // an unstable result is an error, not a design
    let t = crate::pid::check_closed_loop(g, t).map_err(&e)?;
    let st = structure.unwrap_or(t.structure);
    let lp = Loop::pid(g, &t.pid, st).map_err(&e)?;
    Ok(Made {
        lp,
        shown: format!("kp {:.4}, ki {:.4}, kd {:.4}", t.pid.kp, t.pid.ki, t.pid.kd),
        extras: Extras::Tune {
            kp: t.pid.kp,
            ki: t.pid.ki,
            kd: t.pid.kd,
            tf: t.pid.tf,
            method: t.method,
            structure: st.name(),
            model: t.model,
            optimization: t.optimization,
            warnings: t.warnings,
        },
        pid: Some((t.pid, st)),
    })
}

fn cdm(name: &str, g: &Tf, p: &CdmParams) -> Result<Made> {
    let e = within(name);
    let order = pade_order(name, p.pade_order)?;
    let (ap, bp, delay, note) = crate::cdm::plant_polys(g, order).map_err(&e)?;
    let given = match (&p.ac, &p.bc) {
        (Some(a), Some(b)) => Some((a.clone(), b.clone())),
        (None, None) => None,
        _ => {
            return Err(bad(
                name,
                "give both `ac` and `bc` (a controller to analyse), or neither (to solve)",
            ));
        }
    };
    let tau = match (p.tau, p.tau_range) {
        (Some(t), None) => [t, t],
        (None, Some(r)) => r,
        // analysing given coefficients needs no target
        (None, None) if given.is_some() => [1.0, 1.0],
        _ => return Err(bad(name, "cdm needs `tau` or `tau_range`")),
    };
    let spec = crate::cdm::DesignSpec {
        ac_deg: match (p.ac_deg, &given) {
            (Some(k), _) => k,
            (None, Some((a, _))) => a.len().saturating_sub(1),
            (None, None) => return Err(bad(name, "cdm needs `ac_deg`")),
        },
        bc_deg: match (p.bc_deg, &given) {
            (Some(k), _) => k,
            (None, Some((_, b))) => b.len().saturating_sub(1),
            (None, None) => return Err(bad(name, "cdm needs `bc_deg`")),
        },
        integral: p.integral.unwrap_or(false),
        fixed: vec![],
        gamma: p
            .gamma
            .as_ref()
            .map(|v| v.iter().map(|x| [*x, *x]).collect()),
        tau,
    };
    let des = match given {
        None => {
            crate::cdm::design_and_report(&ap, &bp, delay, note, &spec, 300)
                .map_err(&e)?
                .0
        }
        Some((a, b)) => {
            if a.is_empty() || b.is_empty() || a.iter().chain(&b).any(|x| !x.is_finite()) {
                return Err(bad(
                    name,
                    "`ac` and `bc` must be nonempty lists of finite coefficients",
                ));
            }
            let screen = crate::cdm::Screen {
                ap: ap.clone(),
                bp: bp.clone(),
                delay,
                spec,
                ac: Poly::new(a),
                bc: Poly::new(b),
                points: 300,
            };
            let v = screen.view().map_err(&e)?;
            crate::cdm::Design {
                char_poly: v.analysis.coeffs.clone(),
                ac: v.ac,
                bc: v.bc,
                ba: v.ba,
                target_gamma: v.analysis.gamma.clone(),
                target_tau: v.analysis.tau,
                analysis: v.analysis,
                case: "given",
                method: "the given controller, analysed (not solved for)".into(),
                mismatch: 0.0,
                unknowns: 0,
                equations: 0,
                warnings: note.into_iter().collect(),
            }
        }
    };
    let comparison = if p.compare_lq.unwrap_or(false) {
        Some(crate::cdm::compare_with_lq(&ap, &bp, &des, None, 1.0).map_err(&e)?)
    } else {
        None
    };
    let (ac, bc, ba) = (
        Poly::new(des.ac.clone()),
        Poly::new(des.bc.clone()),
        Poly::new(des.ba.clone()),
    );
    let shown = format!(
        "Ac = {}, Bc = {}, Ba = {}",
        rounded_poly(ac.coeffs()),
        rounded_poly(bc.coeffs()),
        rounded_poly(ba.coeffs())
    );
    // the loop with the exact delay: Ac u = Ba r - Bc y, characteristic Ac Ap + Bc Bp e^{-Ls} (not
    // (Ba/Bc) T, whose denominator would hold Bc's zeros)
    let lp = Loop::two_dof(g, &ba, &bc, &ac).map_err(&e)?;
    Ok(Made {
        lp,
        shown,
        extras: Extras::Cdm {
            ac: des.ac,
            bc: des.bc,
            ba: des.ba,
            gamma: des.analysis.gamma,
            tau: des.analysis.tau,
            diagram_coeffs: des.char_poly,
            warnings: des.warnings,
            comparison,
        },
        pid: None,
    })
}

fn smith(name: &str, g: &Tf, p: &SmithParams) -> Result<Made> {
    let e = within(name);
    let m = p.model.clone().unwrap_or_else(|| g.clone());
    let sp = match (&p.controller, p.imc_lambda) {
        (Some(c), None) => crate::smith::SmithPredictor::new(c.clone(), &m).map_err(&e)?,
        (None, Some(l)) => crate::smith::imc(&m, l).map_err(&e)?,
        _ => return Err(bad(name, "smith needs `controller` or `imc_lambda`")),
    };
    let lp = Loop::smith(g, &sp).map_err(&e)?;
    let vd = crate::smith::verdict(g, &sp).map_err(&e)?;
    // the mismatch range exists only when the model's own loop is internally stable
    let mm = crate::smith::mismatch(&sp).ok();
    let fin = |x: f64| x.is_finite().then_some(x);
    Ok(Made {
        lp,
        shown: format!("Smith predictor, Gc = {}", sp.controller),
        extras: Extras::Smith {
            primary: sp.controller.to_string(),
            model_delay_s: sp.model_delay,
            plant_delay_s: vd.plant_delay_s,
            current_mismatch_s: vd.current_mismatch_s,
            verdict: vd.reason.clone(),
            hidden_poles: vd.hidden_poles.clone(),
            delay_mismatch_range_s: mm.as_ref().map(|m| m.delay_mismatch_range_s.map(fin)),
            mismatch_bound_s: mm
                .as_ref()
                .and_then(|m| m.mismatch_bound_s)
                .filter(|x| x.is_finite()),
        },
        pid: None,
    })
}

fn lead_lag(name: &str, g: &Tf, p: &LeadLagParams) -> Result<Made> {
    let e = within(name);
    let wc = need(name, "lead-lag", p.wc_rad_s, "wc_rad_s")?;
    let pm = need(name, "lead-lag", p.pm_deg, "pm_deg")?;
    let ll = crate::leadlag::lead_lag(g, wc, pm, p.integral.unwrap_or(false)).map_err(&e)?;
    let c = ll.tf().map_err(&e)?;
    let lp = Loop::unity(g, &c).map_err(&e)?;
    Ok(Made {
        lp,
        shown: format!("C = {}", c),
        extras: Extras::LeadLag(ll),
        pid: None,
    })
}

impl MethodKind {
    /// The label of the method.
    pub fn label(self) -> &'static str {
        match self {
            MethodKind::PolePlacement => "Pole placement (Padé model)",
            MethodKind::Pid => "PID — given gains or a tuning rule",
            MethodKind::Tune => "PID — tuning rule",
            MethodKind::Cdm => "Coefficient diagram method (CDM)",
            MethodKind::Smith => "Smith predictor",
            MethodKind::LeadLag => "Lead-lag (loop shaping)",
        }
    }
}

impl TuneRule {
    /// The label of the rule.
    pub fn label(self) -> &'static str {
        match self {
            TuneRule::ZnUltimate => "Ziegler–Nichols (ultimate)",
            TuneRule::ZnStep => "Ziegler–Nichols (step)",
            TuneRule::Takahashi => "Takahashi",
            TuneRule::CohenCoon => "Cohen–Coon",
            TuneRule::Chr => "CHR",
            TuneRule::Amigo => "AMIGO",
            TuneRule::Simc => "SIMC",
            TuneRule::Imc => "IMC",
            TuneRule::Kitamori => "Kitamori (partial model matching)",
            TuneRule::Loopshape => "Loop shaping (crossover and phase margin)",
            TuneRule::Optimal => "IAE/ISE/ITAE-optimal",
            TuneRule::Spec => "Specification (the bounds given)",
        }
    }
}

/// Every table of choices, for front ends that list them (the studio's `/api/schema`).
#[derive(Clone, Debug, Serialize)]
pub struct Schema {
    /// Design methods.
    pub methods: Vec<super::names::Choice>,
    /// Tuning rules.
    pub rules: Vec<super::names::Choice>,
    /// Controller forms.
    pub forms: Vec<super::names::Choice>,
    /// PID structures.
    pub structures: Vec<super::names::Choice>,
    /// Pole patterns.
    pub placements: Vec<super::names::Choice>,
    /// Integral criteria.
    pub criteria: Vec<super::names::Choice>,
}

/// The tables of choices.
pub fn schema() -> Schema {
    use super::names::choices;
    Schema {
        methods: choices(MethodKind::ALL, MethodKind::name, MethodKind::label),
        rules: choices(TuneRule::ALL, TuneRule::name, TuneRule::label),
        forms: choices(Form::ALL, Form::name, Form::label),
        structures: choices(
            StructureKind::ALL,
            StructureKind::name,
            StructureKind::label,
        ),
        placements: choices(Placement::ALL, Placement::name, Placement::label),
        criteria: choices(Criterion::ALL, Criterion::name, Criterion::label),
    }
}

#[cfg(test)]
mod tests;
