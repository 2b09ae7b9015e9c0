//! The studio's design document: what the parameter screen edits, what the design screen adjusts, what the
//! database keeps. Every field has a default, so a document from an older studio still opens.

use serde::{Deserialize, Serialize};

/// A design as the studio edits it.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Doc {
    /// The design's name (the results list shows it).
    pub name: String,
    /// The plant.
    pub plant: PlantDoc,
    /// The design method: `cdm`, `pid`, `pole-placement` and `smith` have their own cards (and the
    /// sections below); any other name of the core's method table (`lead-lag`, ...) is edited on a card
    /// the page builds from the method's parameter schema, its values in [`Doc::params`].
    pub method: String,
    /// The parameters of a method without its own card: the keys of the core's parameter struct (what a
    /// design file's `[[design]]` table holds beside `method`), read by the core's `Deserialize` (unknown
    /// keys and wrong types are refused, naming the key).
    pub params: serde_json::Map<String, serde_json::Value>,
    /// Coefficient diagram method.
    pub cdm: CdmDoc,
    /// PID (a rule or given gains).
    pub pid: PidDoc,
    /// Pole placement on a Padé model (seed 000).
    pub pole_placement: PoleDoc,
    /// Smith predictor with a PI primary controller (seed 002).
    pub smith: SmithDoc,
    /// Settling band of the step metrics (fraction), 0.02 by default.
    pub settling_band: f64,
    /// Specifications: checked on every design (met or not, on the design screen), and the constraints of
    /// the PID rule `spec`.
    pub spec: seigyo::pid::Spec,
}

impl Default for Doc {
    /// Seed 003's DC motor: `Ap = 0.25 s^3 + 1.25 s^2 + s`, `Bp = 1`, CDM with `Ac` of degree 0, `Bc` of
    /// degree 1, `gamma = (2.5, 2)`, `tau` in `[1, 10]` s.
    fn default() -> Self {
        Doc {
            name: "DC motor (seed 003)".into(),
            plant: PlantDoc::default(),
            method: "cdm".into(),
            cdm: CdmDoc::default(),
            pid: PidDoc::default(),
            pole_placement: PoleDoc::default(),
            smith: SmithDoc::default(),
            params: serde_json::Map::new(),
            settling_band: 0.02,
            spec: seigyo::pid::Spec::default(),
        }
    }
}

/// The plant: an expression, or `Bp/Ap` with a dead time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PlantDoc {
    /// `expr` or `coeffs`.
    pub mode: String,
    /// The expression (mode `expr`), e.g. `exp(-0.1*s)/(0.1*s+1)`.
    pub expr: String,
    /// `Ap`, descending coefficients or a polynomial in `s` (mode `coeffs`).
    pub ap: String,
    /// `Bp`, the same.
    pub bp: String,
    /// Dead time (s), mode `coeffs`.
    pub delay: f64,
}

impl Default for PlantDoc {
    fn default() -> Self {
        PlantDoc {
            mode: "coeffs".into(),
            expr: "exp(-0.1*s)/(0.1*s+1)".into(),
            ap: "0.25 1.25 1 0".into(),
            bp: "1".into(),
            delay: 0.0,
        }
    }
}

/// CDM inputs and the current controller.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CdmDoc {
    /// Degree of `Ac`.
    pub ac_deg: usize,
    /// Degree of `Bc`.
    pub bc_deg: usize,
    /// Integral action (`Ac(0) = 0`).
    pub integral: bool,
    /// Target `gamma_1 .. gamma_{n-1}` (empty: Manabe's standard form).
    pub gamma: Vec<f64>,
    /// The range searched for `tau` (s); `lo = hi` fixes it.
    pub tau_range: [f64; 2],
    /// The current `Ac` (descending); empty until "calculation optimize" has run.
    pub ac: Vec<f64>,
    /// The current `Bc`.
    pub bc: Vec<f64>,
    /// Padé order for a plant with dead time.
    pub pade_order: usize,
}

impl Default for CdmDoc {
    fn default() -> Self {
        CdmDoc {
            ac_deg: 0,
            bc_deg: 1,
            integral: false,
            gamma: vec![2.5, 2.0],
            tau_range: [1.0, 10.0],
            ac: vec![],
            bc: vec![],
            pade_order: 2,
        }
    }
}

/// PID: a tuning rule (run by "calculation optimize") and the current gains.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PidDoc {
    /// `zn-ultimate`, `zn-step`, `takahashi`, `cohen-coon`, `chr`, `imc`, `simc`, `amigo`, `kitamori`,
    /// `optimal` (IAE).
    pub rule: String,
    /// `p`, `pi` or `pid`.
    pub form: String,
    /// `pid`, `pi-d`, `i-pd`, `2dof`.
    pub structure: String,
    /// Gains of `kp + ki/s + kd s/(tf s + 1)`.
    pub kp: f64,
    /// Integral gain (1/s).
    pub ki: f64,
    /// Derivative gain (s).
    pub kd: f64,
    /// Derivative filter time constant (s).
    pub tf: f64,
    /// Set-point weights of the 2-DOF structure.
    pub b: f64,
    /// See `b`.
    pub c: f64,
}

impl Default for PidDoc {
    fn default() -> Self {
        PidDoc {
            rule: "amigo".into(),
            form: "pid".into(),
            structure: "pid".into(),
            kp: 0.8,
            ki: 0.8,
            kd: 0.08,
            tf: 0.02,
            b: 1.0,
            c: 1.0,
        }
    }
}

/// Pole placement: the placement pattern and pole frequency, an optional series low-pass.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PoleDoc {
    /// `multiple`, `butterworth`, `bessel`, `itae`.
    pub placement: String,
    /// Pole frequency (Hz).
    pub pole_hz: f64,
    /// Series second-order low-pass (Hz), 0 for none.
    pub filter_hz: f64,
}

impl Default for PoleDoc {
    fn default() -> Self {
        PoleDoc {
            placement: "multiple".into(),
            pole_hz: 40.0,
            filter_hz: 0.0,
        }
    }
}

/// Smith predictor: the model (empty: the plant) and the PI primary controller.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SmithDoc {
    /// The model, an expression (empty: the plant itself, a perfect model).
    pub model: String,
    /// Primary PI `kp + ki/s`.
    pub kp: f64,
    /// See `kp`.
    pub ki: f64,
    /// IMC filter time constant used by "calculation optimize" (s).
    pub lambda: f64,
}

impl Default for SmithDoc {
    fn default() -> Self {
        SmithDoc {
            model: String::new(),
            kp: 1.0,
            ki: 1.0,
            lambda: 0.5,
        }
    }
}

/// The reader's sentences that name no type in words (`invalid length 1, expected an array of length 2`,
/// ``missing field `value` ``, ``unknown field `x`, expected one of `a`, `b` ``, `... expected struct Doc`)
/// in words, without backticks; `None` for any other (those are worded where they are read).
pub(crate) fn serde_words(msg: &str) -> Option<String> {
    if let Some(r) = msg.strip_prefix("invalid length ") {
        let (got, exp) = r.split_once(", expected ")?;
        let want = exp
            .strip_prefix("an array of length ")
            .or_else(|| exp.strip_prefix("a tuple of size "))
            .map_or(exp.replace('`', ""), |n| format!("{n} entries"));
        return Some(format!("{want} are required, not {got}"));
    }
    if let Some(r) = msg.strip_prefix("missing field `") {
        return Some(format!(
            "\u{201c}{}\u{201d} is required",
            r.split('`').next()?
        ));
    }
    if let Some(r) = msg.strip_prefix("unknown field `") {
        let (name, rest) = r.split_once('`')?;
        let known = rest
            .split_once("expected one of ")
            .map_or_else(String::new, |(_, k)| {
                format!(" (known: {})", k.replace('`', ""))
            });
        return Some(format!("unknown field \u{201c}{name}\u{201d}{known}"));
    }
    if let Some((got, what)) = msg
        .strip_prefix("invalid type: ")
        .and_then(|r| r.split_once(", expected struct "))
    {
        let got = got
            .replace("integer ", "")
            .replace("floating point ", "")
            .replace('`', "");
        let what = match what.trim() {
            "Doc" => "a design document (an object)".to_string(),
            w => format!("an object ({w})"),
        };
        return Some(format!("{what} is required, not {got}"));
    }
    None
}

/// A mistake in one field, shown next to it.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FieldError {
    /// The field's path, as the parameter screen names its inputs (`plant.ap`, `cdm.tau_range`).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl FieldError {
    pub(crate) fn new(field: &str, message: impl Into<String>) -> FieldError {
        FieldError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Limits that keep every computation small (a request is answered in milliseconds).
pub(crate) const MAX_EXPR: usize = 400;
pub(crate) const MAX_DEGREE: usize = 12;

/// Checks the document's values (not what they mean for the plant: that is the core's).
pub fn validate(d: &Doc) -> Vec<FieldError> {
    let mut e = Vec::new();
    let finite = |x: f64| x.is_finite();
    if d.name.chars().count() > 120 {
        e.push(FieldError::new("name", "at most 120 characters"));
    }
    match d.plant.mode.as_str() {
        "expr" => {
            if d.plant.expr.trim().is_empty() {
                e.push(FieldError::new(
                    "plant.expr",
                    "enter the plant, e.g. exp(-0.1*s)/(0.1*s+1)",
                ));
            } else if d.plant.expr.len() > MAX_EXPR {
                e.push(FieldError::new(
                    "plant.expr",
                    format!("at most {MAX_EXPR} characters"),
                ));
            }
        }
        "coeffs" => {
            for (f, v) in [("plant.ap", &d.plant.ap), ("plant.bp", &d.plant.bp)] {
                if v.trim().is_empty() {
                    e.push(FieldError::new(
                        f,
                        "enter coefficients, highest power first",
                    ));
                } else if v.len() > MAX_EXPR {
                    e.push(FieldError::new(f, format!("at most {MAX_EXPR} characters")));
                }
            }
            // the core's one limit, with its message: an expression's exp(-T*s) is refused the same way
            if let Err(x) = seigyo::delay::check_dead_time(d.plant.delay) {
                e.push(FieldError::new("plant.delay", x.to_string()));
            }
        }
        other => e.push(FieldError::new(
            "plant.mode",
            format!("expr or coeffs, not '{other}'"),
        )),
    }
    let sp = &d.spec;
    for (f, v) in [
        ("spec.overshoot_pct", sp.overshoot_pct),
        ("spec.rise_time", sp.rise_time),
        ("spec.settling_time", sp.settling_time),
        ("spec.pm_deg", sp.pm_deg),
        ("spec.gm_db", sp.gm_db),
        ("spec.ms", sp.ms),
        ("spec.u_max", sp.u_max),
    ] {
        if let Some(v) = v {
            if !(finite(v) && v >= 0.0) {
                e.push(FieldError::new(f, "a bound >= 0 (empty for none)"));
            }
        }
    }
    if sp.ms.is_some_and(|m| m <= 1.0) {
        e.push(FieldError::new(
            "spec.ms",
            "Ms is at least 1: a bound must exceed 1",
        ));
    }
    if d.method == "pid" && d.pid.rule == "spec" && sp.is_empty() {
        e.push(FieldError::new(
            "spec.overshoot_pct",
            "the rule 'specification' needs at least one bound",
        ));
    }
    let step = seigyo::time::StepOptions {
        settling_band: d.settling_band,
        ..Default::default()
    };
    if let Err(x) = step.validate() {
        e.push(FieldError::new("settling_band", x.to_string()));
    }
    match d.method.as_str() {
        "cdm" => {
            let c = &d.cdm;
            if c.ac_deg > 6 {
                e.push(FieldError::new("cdm.ac_deg", "at most 6"));
            }
            if c.bc_deg > 6 {
                e.push(FieldError::new("cdm.bc_deg", "at most 6"));
            }
            if c.gamma.len() > 2 * MAX_DEGREE || c.gamma.iter().any(|g| !(finite(*g) && *g > 0.0)) {
                e.push(FieldError::new(
                    "cdm.gamma",
                    "positive numbers (gamma_1, gamma_2, ...)",
                ));
            }
            let [lo, hi] = c.tau_range;
            if !(finite(lo) && finite(hi) && lo > 0.0 && hi >= lo) {
                e.push(FieldError::new("cdm.tau_range", "0 < lo <= hi (s)"));
            }
            if c.ac.len() > 8 || c.bc.len() > 8 || c.ac.iter().chain(&c.bc).any(|x| !finite(*x)) {
                e.push(FieldError::new(
                    "cdm.ac",
                    "finite coefficients, at most 8 each",
                ));
            }
            if !(1..=8).contains(&c.pade_order) {
                e.push(FieldError::new("cdm.pade_order", "1 to 8"));
            }
        }
        "pid" => {
            let p = &d.pid;
            for (f, v) in [
                ("pid.kp", p.kp),
                ("pid.ki", p.ki),
                ("pid.kd", p.kd),
                ("pid.b", p.b),
                ("pid.c", p.c),
            ] {
                if !(finite(v) && v.abs() <= 1e9) {
                    e.push(FieldError::new(f, "a finite number"));
                }
            }
            if !(finite(p.tf) && p.tf >= 0.0) {
                e.push(FieldError::new("pid.tf", "a filter time constant >= 0 (s)"));
            }
            // the names are the core's tables (the same as in design files and on the command line)
            if let Err(x) = seigyo::pid::Form::parse(&p.form) {
                e.push(FieldError::new("pid.form", x.to_string()));
            }
            if let Err(x) = seigyo::design::StructureKind::parse(&p.structure) {
                e.push(FieldError::new("pid.structure", x.to_string()));
            }
            if !rules().iter().any(|r| r.name() == p.rule) {
                e.push(FieldError::new(
                    "pid.rule",
                    format!(
                        "one of {}",
                        rules()
                            .iter()
                            .map(|r| r.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
        "pole-placement" => {
            let p = &d.pole_placement;
            if !(finite(p.pole_hz) && p.pole_hz > 0.0 && p.pole_hz <= 1e5) {
                e.push(FieldError::new(
                    "pole_placement.pole_hz",
                    "a frequency in (0, 1e5] Hz",
                ));
            }
            if !(finite(p.filter_hz) && p.filter_hz >= 0.0 && p.filter_hz <= 1e6) {
                e.push(FieldError::new(
                    "pole_placement.filter_hz",
                    "0 (none) or a frequency in Hz",
                ));
            }
            if let Err(x) = seigyo::pid::Placement::parse(&p.placement) {
                e.push(FieldError::new("pole_placement.placement", x.to_string()));
            }
        }
        "smith" => {
            let s = &d.smith;
            if s.model.len() > MAX_EXPR {
                e.push(FieldError::new(
                    "smith.model",
                    format!("at most {MAX_EXPR} characters"),
                ));
            }
            for (f, v) in [("smith.kp", s.kp), ("smith.ki", s.ki)] {
                if !(finite(v) && v.abs() <= 1e9) {
                    e.push(FieldError::new(f, "a finite number"));
                }
            }
            if !(finite(s.lambda) && s.lambda > 0.0) {
                e.push(FieldError::new(
                    "smith.lambda",
                    "a positive time constant (s)",
                ));
            }
        }
        // the method's own keys are checked by the core when the design is built (`to_file`)
        other
            if seigyo::design::MethodKind::parse(other).is_ok() && !DEDICATED.contains(&other) => {}
        other => e.push(FieldError::new(
            "method",
            match seigyo::design::MethodKind::parse(other) {
                Ok(_) => format!("'{other}' is edited as 'pid' in the studio"),
                Err(x) => x.to_string(),
            },
        )),
    }
    e
}

/// The core's methods that have a card of their own (and a section of [`Doc`]); `tune` is the `pid` card's
/// "calculation optimize". Every other core method gets the generic card.
pub const DEDICATED: [&str; 5] = ["cdm", "pid", "tune", "pole-placement", "smith"];

/// The PID rules "calculation optimize" can run: the core's table without `loopshape` (it needs a
/// crossover and a phase margin the screen does not ask for).
pub fn rules() -> Vec<seigyo::design::TuneRule> {
    seigyo::design::TuneRule::ALL
        .iter()
        .copied()
        .filter(|r| *r != seigyo::design::TuneRule::Loopshape)
        .collect()
}
