//! The design methods' table: one [`Method`] variant per method, its parameters as a typed struct (the
//! keys of a design file's `[[design]]` table, serde-checked). Each method's controller and loop are made
//! in `make.rs`, what it reports beyond them is an [`Extras`](super::Extras) variant (`extras.rs`), the
//! tables of choices for front ends are in `schema.rs`.

use serde::{Deserialize, Serialize};

use super::AnalysisOptions;
use super::buffer::{Buf, from_map};
use super::names::{StructureKind, names, serialize_by_name};
#[cfg(test)]
use crate::error::Error;
use crate::fit::FitMethod;
use crate::pid::{Criterion, Form, Placement, StepInput};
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

        impl MethodKind {
            /// The JSON Schema of this method's parameters (what [`Method`]'s `Deserialize` reads beside
            /// `method`): types, choices and each key's doc comment.
            pub fn params_schema(self) -> schemars::Schema {
                match self {
                    $(MethodKind::$V => schemars::schema_for!($P)),+
                }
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

/// The names [`FitMethod::parse`] reads (the schema's list of them).
const FIT_NAMES: [&str; 3] = ["step", "frequency", "half-rule"];

impl schemars::JsonSchema for FitMethod {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "FitMethod".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({ "type": "string", "enum": FIT_NAMES, "title": "fit method" })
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
#[derive(Clone, Debug, Default, Deserialize, Serialize, schemars::JsonSchema)]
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
#[derive(Clone, Debug, Default, Deserialize, Serialize, schemars::JsonSchema)]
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
#[derive(Clone, Debug, Deserialize, Serialize, schemars::JsonSchema)]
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
#[derive(Clone, Debug, Default, Deserialize, Serialize, schemars::JsonSchema)]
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
#[derive(Clone, Debug, Default, Deserialize, Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SmithParams {
    /// The primary controller (an expression).
    #[serde(default, deserialize_with = "tf_expr", serialize_with = "tf_expr_out")]
    #[schemars(with = "Option<String>")]
    pub controller: Option<Tf>,
    /// The model (an expression; default the plant).
    #[serde(default, deserialize_with = "tf_expr", serialize_with = "tf_expr_out")]
    #[schemars(with = "Option<String>")]
    pub model: Option<Tf>,
    /// IMC instead of a primary controller: the closed-loop time constant (s).
    pub imc_lambda: Option<f64>,
}

/// Parameters of [`Method::LeadLag`].
#[derive(Clone, Debug, Default, Deserialize, Serialize, schemars::JsonSchema)]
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
    /// Stops the design and its analysis ([`crate::cancel`]): the optimisers, root searches and
    /// simulations underneath check it, and a cancelled design returns [`crate::Error::Cancelled`].
    /// [`Context::new`]: never cancelled ([`crate::cancel::NEVER`]).
    pub cancel: &'a crate::cancel::Cancel,
}

impl<'a> Context<'a> {
    /// A context with the plant alone and default analysis options.
    pub fn new(plant: &'a Tf) -> Context<'a> {
        Context {
            plant,
            family: std::slice::from_ref(plant),
            analysis: AnalysisOptions::default(),
            cancel: &crate::cancel::NEVER,
        }
    }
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

#[cfg(test)]
mod tests;
