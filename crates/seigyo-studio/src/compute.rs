//! What the design screen shows: a document becomes a design file's design (so the studio and
//! `seigyo design` compute the same thing, through `seigyo_report::design`), and its loops become the four
//! figures and the key figures. No control theory here: every number comes from the core.

use serde::Serialize;
use serde_json::{Value, json};

use seigyo::design::Extras;
use seigyo::{Poly, Tf};
use seigyo_report::design::{AnalysisSpec, DesignSpec, Designed, File, PlantSpec, PlotSpec};

use crate::model::{Doc, FieldError, MAX_DEGREE, validate};

/// Why a document could not be evaluated.
#[derive(Debug)]
pub enum Failure {
    /// Mistakes in fields (shown next to them).
    Fields(Vec<FieldError>),
    /// The computation is impossible for these values (an unstable fit, a degree too low, ...).
    Compute(String),
    /// The core refuses the values as input (the message names what).
    Input(String),
}

impl Failure {
    /// The design layer's failure, its kind kept.
    fn of(e: seigyo_report::design::DesignError, m: impl FnOnce(&str) -> String) -> Failure {
        if e.is_input() {
            Failure::Input(m(e.message()))
        } else {
            Failure::Compute(m(e.message()))
        }
    }
}

/// One adjustable parameter of the design screen.
#[derive(Clone, Debug, Serialize)]
pub struct Param {
    /// The document path it sets (`cdm.ac.0`, `pid.kp`, `cdm.gamma.1`, `cdm.tau`).
    pub key: String,
    /// Label, with its unit.
    pub label: String,
    /// Current value.
    pub value: f64,
    /// `coefficient` (changed and analysed as it is), `target` (changed, then the design is solved again)
    /// or `result` (what the design gives, not adjustable: a CDM `tau` that follows from the `gamma`
    /// targets of its structure).
    pub kind: &'static str,
    /// Why a `result` cannot be set, and what would let it be (from the core's design structure).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The figures as data: `seigyo-plot`'s figure model (panels of lines, markers, reference lines, ranges),
/// which the page draws itself at its own size (tick labels >= 11 px at every width), with hover
/// read-outs, zoom and a baseline; the same model `seigyo design` renders as SVG.
#[derive(Clone, Debug, Serialize)]
pub struct Figures {
    /// The coefficient diagram (`None` when the characteristic equation has a delay and no CDM model).
    pub diagram: Option<seigyo_plot::Figure>,
    /// Reference and disturbance steps, each panel over its own response's window (the data run on to
    /// the simulated horizon, sparser, for zooming out and overlays).
    pub step: seigyo_plot::Figure,
    /// Bode with margins (the phase of a dead time limited to its region of interest).
    pub bode: seigyo_plot::Figure,
    /// Closed-loop characteristic roots.
    pub roots: seigyo_plot::Figure,
}

/// A document evaluated.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// The document, with the controller the computation produced ("calculation optimize" fills it).
    pub doc: Doc,
    /// The controller, in words.
    pub controller: String,
    /// Adjustable parameters.
    pub parameters: Vec<Param>,
    /// Key figures: stability, margins, step metrics, `gamma`, `tau`.
    pub metrics: Value,
    /// The figures.
    pub figures: Figures,
    /// Notes and warnings (a Padé model used, an unstable controller, ...).
    pub notes: Vec<String>,
    /// The closed loop's characteristic (quasi-)polynomial and its rightmost roots: the verdict's
    /// (`metrics.stable`), the roots plot's and the roots table's.
    pub characteristic: Characteristic,
}

/// The characteristic equation the verdict is read from: for a CDM design `P(s) = Ac Ap + Bc Bp e^{-Ls}`,
/// for any other rational controller `Dc Dg + Nc Ng e^{-Ls}`, for a Smith predictor its loop's `X(s)` and
/// the plant modes it hides. All from the core's loop ([`seigyo::design::Loop::characteristic`]) and its
/// analysis.
#[derive(Clone, Debug, Serialize)]
pub struct Characteristic {
    /// What the polynomial is, in the method's names (`P(s) = Ac·Ap + Bc·Bp`).
    pub label: String,
    /// The (quasi-)polynomial.
    pub polynomial: String,
    /// Its rightmost roots (and a Smith predictor's hidden modes), rightmost first, `[re, im]`.
    pub roots: Vec<[f64; 2]>,
    /// True when the list is all of them (a polynomial of at most that degree, no delay).
    pub complete: bool,
    /// How many of `roots` are a Smith predictor's hidden plant modes (the last ones).
    pub hidden: usize,
}

/// The plant as an expression in the grammar of the conventions (checked, degree bounded).
pub fn plant_expr(d: &Doc) -> Result<String, Vec<FieldError>> {
    let one = |f: &str, m: String| vec![FieldError::new(f, m)];
    match d.plant.mode.as_str() {
        "expr" => {
            let g =
                seigyo::expr::parse(&d.plant.expr).map_err(|e| one("plant.expr", e.to_string()))?;
            if g.den().max_degree() > MAX_DEGREE || g.num().max_degree() > MAX_DEGREE {
                return Err(one(
                    "plant.expr",
                    format!("the studio takes plants up to degree {MAX_DEGREE}"),
                ));
            }
            Ok(d.plant.expr.trim().to_string())
        }
        _ => {
            let poly = |f: &str, t: &str| -> Result<Poly, Vec<FieldError>> {
                let p = seigyo::expr::parse_poly(t).map_err(|e| one(f, e.to_string()))?;
                if p.degree() > MAX_DEGREE {
                    return Err(one(f, format!("degree at most {MAX_DEGREE}")));
                }
                if p.is_zero() {
                    return Err(one(f, "the polynomial is zero".into()));
                }
                Ok(p)
            };
            let (ap, bp) = (poly("plant.ap", &d.plant.ap), poly("plant.bp", &d.plant.bp));
            let (ap, bp) = match (ap, bp) {
                (Ok(a), Ok(b)) => (a, b),
                (a, b) => {
                    return Err(a.err().into_iter().chain(b.err()).flatten().collect());
                }
            };
            if bp.degree() > ap.degree() {
                return Err(one(
                    "plant.bp",
                    format!(
                        "deg Bp = {} exceeds deg Ap = {}: the plant is improper",
                        bp.degree(),
                        ap.degree()
                    ),
                ));
            }
            let mut e = format!("({bp})/({ap})");
            if d.plant.delay > 0.0 {
                e += &format!("*exp(-{:e}*s)", d.plant.delay);
            }
            Ok(e)
        }
    }
}

/// The document as a design file with one design; `solve` runs the method's solver ("calculation
/// optimize"), otherwise the current controller is analysed as it is.
pub fn to_file(d: &Doc, solve: bool) -> Result<File, Vec<FieldError>> {
    let errs = validate(d);
    if !errs.is_empty() {
        return Err(errs);
    }
    let expr = plant_expr(d)?;
    let name = if d.name.trim().is_empty() {
        "design".to_string()
    } else {
        d.name.trim().to_string()
    };
    // the document's choices are names of the core's tables (validated): a typed method from them
    fn field(f: &'static str) -> impl Fn(seigyo::Error) -> Vec<FieldError> {
        move |e| vec![FieldError::new(f, e.to_string())]
    }
    use seigyo::design::{
        CdmParams, Method, MethodKind, PidParams, PolePlacementParams, SmithParams, StructureKind,
        TuneParams, TuneRule,
    };
    let method = match MethodKind::parse(&d.method).map_err(field("method"))? {
        MethodKind::Cdm => {
            let c = &d.cdm;
            let have = c.ac.len() == c.ac_deg + 1 && c.bc.len() == c.bc_deg + 1;
            let given = !solve && have;
            let single = c.tau_range[0] == c.tau_range[1];
            Method::Cdm(CdmParams {
                ac_deg: Some(c.ac_deg),
                bc_deg: Some(c.bc_deg),
                integral: Some(c.integral),
                pade_order: Some(c.pade_order),
                gamma: (!c.gamma.is_empty()).then(|| c.gamma.clone()),
                tau: single.then_some(c.tau_range[0]),
                tau_range: (!single).then_some(c.tau_range),
                ac: given.then(|| c.ac.clone()),
                bc: given.then(|| c.bc.clone()),
                compare_lq: None,
            })
        }
        MethodKind::Pid => {
            let p = &d.pid;
            let structure = StructureKind::parse(&p.structure).map_err(field("pid.structure"))?;
            let (b, c) = match structure {
                StructureKind::TwoDof => (Some(p.b), Some(p.c)),
                _ => (None, None),
            };
            if solve {
                let rule = TuneRule::parse(&p.rule).map_err(field("pid.rule"))?;
                let robust = matches!(rule, TuneRule::Optimal | TuneRule::Spec);
                Method::Tune(TuneParams {
                    rule,
                    form: Some(seigyo::pid::Form::parse(&p.form).map_err(field("pid.form"))?),
                    structure: Some(structure),
                    b,
                    c,
                    criterion: (rule == TuneRule::Optimal).then_some(seigyo::pid::Criterion::Iae),
                    n: robust.then_some(10.0),
                    ..TuneParams::new(rule)
                })
            } else {
                Method::Pid(PidParams {
                    kp: Some(p.kp),
                    ki: Some(p.ki),
                    kd: Some(p.kd),
                    tf: Some(p.tf),
                    structure: Some(structure),
                    b,
                    c,
                })
            }
        }
        MethodKind::PolePlacement => {
            let p = &d.pole_placement;
            Method::PolePlacement(PolePlacementParams {
                placement: Some(
                    seigyo::pid::Placement::parse(&p.placement)
                        .map_err(field("pole_placement.placement"))?,
                ),
                pole_hz: Some(p.pole_hz),
                pade_order: None,
                filter_hz: (p.filter_hz > 0.0).then_some(p.filter_hz),
            })
        }
        MethodKind::Smith => {
            let s = &d.smith;
            let model = if s.model.trim().is_empty() {
                None
            } else {
                Some(seigyo::expr::parse(&s.model).map_err(field("smith.model"))?)
            };
            // the PI primary controller (kp s + ki)/s, built as a transfer function (no text round trip)
            let controller = if solve {
                None
            } else {
                Some(
                    seigyo::Tf::rational(
                        seigyo::Poly::new([s.kp, s.ki]),
                        seigyo::Poly::new([1.0, 0.0]),
                    )
                    .map_err(field("smith.kp"))?,
                )
            };
            Method::Smith(SmithParams {
                controller,
                model,
                imc_lambda: solve.then_some(s.lambda),
            })
        }
        // a method without a card of its own: its parameters as the core reads them from a design file
        // (`method = NAME` beside the keys); the core names an unknown key or a wrong value
        other => {
            let mut m = d.params.clone();
            m.insert("method".into(), Value::String(other.name().into()));
            serde_json::from_value::<Method>(Value::Object(m))
                .map_err(|x| vec![param_error(&x.to_string())])?
        }
    };
    let ds = DesignSpec {
        name,
        plant: None,
        observed: None,
        uncertain: None,
        method,
    };
    Ok(File {
        title: Some(format!("seigyo studio: {}", d.name)),
        notes: None,
        plant: PlantSpec {
            expr,
            ..Default::default()
        },
        analysis: Some(AnalysisSpec {
            settling_band: Some(d.settling_band),
            rise: None,
            roots: Some(ROOTS),
        }),
        spec: (!d.spec.is_empty()).then(|| d.spec.clone()),
        design: vec![ds],
        plot: vec![],
        simulation: None,
        relay: None,
    })
}

/// What a value must be, in words, from the reader's `expected ...` (`f64`, `usize`, `a boolean`).
fn expected_words(exp: &str) -> Option<&'static str> {
    let e = exp.trim_end_matches(|c: char| c == '.' || c.is_whitespace());
    Some(match e {
        "f64" | "f32" => "a number (with a decimal point, e.g. 0.1)",
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number (0, 1, 2, ...)",
        "i64" | "i32" => "a whole number",
        "a boolean" => "true or false",
        "a string" => "text",
        _ if e.starts_with("a sequence") || e.starts_with("an array") => "a list",
        _ => return None,
    })
}

/// The error of a generic method card's parameters as the core's reader words it (``method NAME: `key`:
/// invalid type: string "abc", expected f64``) as the field of that key (`params.key`) and a sentence in
/// words: never the parser's `expected f64` or `invalid type`.
fn param_error(msg: &str) -> FieldError {
    let rest = match msg.strip_prefix("method ").and_then(|m| m.split_once(": ")) {
        Some((_, r)) => r,
        None => msg,
    };
    let (key, what) = match rest.strip_prefix('`').and_then(|r| r.split_once("`: ")) {
        Some((k, w)) => (Some(k), w),
        None => (None, rest),
    };
    let field = key.map_or("params".to_string(), |k| format!("params.{k}"));
    let words = if let Some(r) = what.strip_prefix("unknown field `") {
        let (name, known) = r.split_once('`').unwrap_or((r, ""));
        let known = known
            .split_once("expected one of ")
            .map(|(_, k)| k.replace('`', ""))
            .unwrap_or_default();
        return FieldError::new(
            "params",
            format!("unknown parameter \u{201c}{name}\u{201d} (this method takes {known})"),
        );
    } else if let Some(r) = what.strip_prefix("missing field `") {
        let name = r.split('`').next().unwrap_or(r);
        return FieldError::new(&format!("params.{name}"), "required");
    } else if let Some((got, exp)) = what
        .strip_prefix("invalid type: ")
        .or_else(|| what.strip_prefix("invalid value: "))
        .and_then(|r| r.split_once(", expected "))
    {
        let got = got
            .replace("floating point ", "")
            .replace("integer ", "")
            .replace("string ", "the text ")
            .replace('`', "");
        match expected_words(exp) {
            Some(w) => format!("{w} is required, not {got}"),
            None => format!("not {got}"),
        }
    } else {
        what.replace('`', "\"")
    };
    FieldError::new(&field, words)
}

/// How many characteristic roots the design screen lists (the rightmost).
const ROOTS: usize = 12;

/// The characteristic equation of a designed loop, from the core's loop and analysis.
fn characteristic(d: &Designed, method: &str) -> Characteristic {
    let q = &d.lp.characteristic;
    let delayed = q.as_poly().is_none();
    let label = match (method, d.lp.smith.is_some()) {
        (_, true) => "X(s) of the Smith predictor's loop, and the plant modes it hides".to_string(),
        ("cdm", _) if delayed => "P(s) = Ac·Ap + Bc·Bp·e^(−Ls)".to_string(),
        ("cdm", _) => "P(s) = Ac·Ap + Bc·Bp".to_string(),
        _ if delayed => "Dc·Dg + Nc·Ng·e^(−Ls) (1 + C G = 0)".to_string(),
        _ => "Dc·Dg + Nc·Ng (1 + C G = 0)".to_string(),
    };
    let polynomial = match q.as_poly() {
        Some(p) => seigyo::design::rounded_poly(p.coeffs()),
        None => q.to_string(),
    };
    let hidden = d
        .analysis
        .verdict
        .as_ref()
        .map_or(0, |v| v.hidden_poles.len());
    let roots: Vec<[f64; 2]> = d.analysis.roots.iter().map(|z| [z.re, z.im]).collect();
    let complete = q
        .as_poly()
        .is_some_and(|p| roots.len() - hidden == p.degree());
    Characteristic {
        label,
        polynomial,
        roots,
        complete,
        hidden,
    }
}

/// The document as a design file with its figures (for export).
pub fn design_file(d: &Doc) -> Result<File, Vec<FieldError>> {
    let mut f = to_file(d, false)?;
    let plot = |kind: &str, file: &str| PlotSpec {
        kind: kind.into(),
        file: file.into(),
        ..Default::default()
    };
    if d.method == "cdm" {
        f.plot.push(plot("cdm", "coefficient_diagram"));
    }
    f.plot.push(plot("step", "step"));
    f.plot.push(plot("disturbance", "disturbance"));
    f.plot.push(plot("bode", "bode"));
    f.plot.push(plot("pzmap", "roots"));
    Ok(f)
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default()
}

/// Evaluates a document (see [`to_file`] for `solve`). A CDM document without a controller yet is
/// solved.
pub fn evaluate(doc: &Doc, solve: bool) -> Result<Evaluation, Failure> {
    let solve = solve || (doc.method == "cdm" && (doc.cdm.ac.is_empty() || doc.cdm.bc.is_empty()));
    let file = to_file(doc, solve).map_err(Failure::Fields)?;
    // a CDM design's targets that cannot be as given, named beside their fields (the core's check, the
    // messages its design refuses with)
    if let Some(seigyo::design::Method::Cdm(p)) = file.design.first().map(|d| &d.method) {
        if p.ac.is_none() {
            if let Ok(g) = seigyo::expr::parse(&file.plant.expr) {
                if let Ok((_, problems)) = p.structure(&g) {
                    let errs: Vec<FieldError> = problems
                        .iter()
                        .map(|pr| {
                            let field = match pr.key {
                                "gamma" => "cdm.gamma",
                                _ => "cdm.tau_range",
                            };
                            FieldError::new(field, pr.message.clone())
                        })
                        .collect();
                    if !errs.is_empty() {
                        return Err(Failure::Fields(errs));
                    }
                }
            }
        }
    }
    let (_, designs, step) = seigyo_report::design::evaluate(&file, "design")
        .map_err(|e| Failure::of(e, |m| m.trim_start_matches("design: ").to_string()))?;
    let d = designs
        .into_iter()
        .next()
        .ok_or_else(|| Failure::Compute("no design".into()))?;
    let mut doc = doc.clone();
    // the method's notes (a tuning rule's, CDM's, a pole placement's), then the figures'
    let mut notes: Vec<String> = seigyo_report::design::design_warnings(&d);
    if !d.analysis.margins_meaningful() {
        notes.push(
            "the closed loop is unstable: its gain and phase margins are crossing figures of L(jw), not stability margins (shown greyed)"
                .into(),
        );
    }
    // read the controller back (typed: the design's extras, no text round trip)
    match (&d.design, doc.method.as_str()) {
        (Extras::Cdm { ac, bc, .. }, "cdm") => {
            doc.cdm.ac = ac.coeffs().to_vec();
            doc.cdm.bc = bc.coeffs().to_vec();
        }
        (
            Extras::Pid {
                kp,
                ki,
                kd,
                tf,
                structure,
            },
            "pid",
        ) if solve => {
            (doc.pid.kp, doc.pid.ki, doc.pid.kd, doc.pid.tf) = (*kp, *ki, *kd, *tf);
            doc.pid.structure = structure.to_string();
        }
        (
            Extras::Tune {
                kp,
                ki,
                kd,
                tf,
                structure,
                method,
                ..
            },
            "pid",
        ) if solve => {
            (doc.pid.kp, doc.pid.ki, doc.pid.kd, doc.pid.tf) = (*kp, *ki, *kd, *tf);
            doc.pid.structure = structure.to_string();
            notes.insert(0, method.clone());
        }
        (Extras::Smith { primary: t, .. }, "smith") if solve => {
            match (t.num().as_poly(), t.den().as_poly()) {
                (Some(n), Some(den))
                    if n.degree() <= 1 && den.degree() == 1 && den.coeff(0) == 0.0 =>
                {
                    let c1 = den.coeff(1);
                    doc.smith.kp = n.coeff(1) / c1;
                    doc.smith.ki = n.coeff(0) / c1;
                }
                _ => {
                    return Err(Failure::Compute(format!(
                        "the IMC primary controller {t} is not a PI: calculation optimize needs a first-order model"
                    )));
                }
            }
        }
        _ => {}
    }
    let figures = figures(&d, &step, &mut notes).map_err(|e| Failure::Compute(e.to_string()))?;
    let (gamma, tau) = match &d.design {
        Extras::Cdm { gamma, tau, .. } if doc.method == "cdm" => {
            // as the JSON list read before: non-finite entries (null) left out
            let g = gamma.iter().copied().filter(|x| x.is_finite()).collect();
            (g, Some(*tau).filter(|t| t.is_finite()))
        }
        _ => match d.lp.characteristic.as_poly() {
            Some(p) => match seigyo::cdm::analyze(&p) {
                Ok(a) => (a.gamma, Some(a.tau).filter(|t| t.is_finite())),
                Err(_) => (vec![], None),
            },
            None => (vec![], None),
        },
    };
    let a = &d.analysis;
    let st = |f: fn(&seigyo::time::StepInfo) -> Option<f64>| a.step.as_ref().and_then(f);
    let metrics = json!({
        "stable": a.closed_loop_stable,
        "gain_margin_db": a.gain_margin_db, "phase_margin_deg": a.phase_margin_deg,
        "delay_margin_s": a.delay_margin_s,
        "overshoot_pct": st(|s| s.overshoot_pct), "undershoot_pct": st(|s| s.undershoot_pct),
        "rise_time": st(|s| s.rise_time), "settling_time": st(|s| s.settling_time),
        "peak_time": st(|s| s.peak_time), "steady_state": st(|s| s.steady_state),
        "iae": st(|s| s.iae),
        "gamma": gamma, "tau": tau,
        "spectral_abscissa": a.spectral_abscissa,
        "spec": a.spec,
        "design": d.design,
        "margins_meaningful": a.margins_meaningful(),
    });
    // a CDM tau that follows from the gamma targets of its structure is a result, not a target
    let tau_fixed_by = match file.design.first().map(|x| &x.method) {
        Some(seigyo::design::Method::Cdm(p)) if doc.method == "cdm" => {
            match (p.tau_settable(&d.plant), p.structure(&d.plant)) {
                (Ok(false), Ok((st, _))) => Some(st),
                _ => None,
            }
        }
        _ => None,
    };
    let parameters = parameters(&doc, &metrics, tau_fixed_by);
    let characteristic = characteristic(&d, &doc.method);
    Ok(Evaluation {
        controller: d.controller.clone(),
        doc,
        parameters,
        metrics,
        figures,
        notes,
        characteristic,
    })
}

/// The key figures a results list shows.
pub fn summary(e: &Evaluation) -> Value {
    let m = &e.metrics;
    json!({
        "method": e.doc.method, "controller": e.controller, "stable": m["stable"],
        "gain_margin_db": m["gain_margin_db"], "phase_margin_deg": m["phase_margin_deg"],
        "margins_meaningful": m["margins_meaningful"],
        "overshoot_pct": m["overshoot_pct"], "settling_time": m["settling_time"],
        "gamma": m["gamma"], "tau": m["tau"],
    })
}

fn parameters(d: &Doc, m: &Value, tau_fixed_by: Option<seigyo::cdm::Structure>) -> Vec<Param> {
    let p = |key: String, label: String, value: f64, kind: &'static str| Param {
        key,
        label,
        value,
        kind,
        note: None,
    };
    let mut out = Vec::new();
    match d.method.as_str() {
        "cdm" => {
            // CDMTOOL's names: Ac = l_m s^m + ... + l_0, Bc = k_m s^m + ... + k_0
            let n = d.cdm.ac.len();
            for (i, v) in d.cdm.ac.iter().enumerate() {
                out.push(p(
                    format!("cdm.ac.{i}"),
                    format!("l{} (Ac, s^{})", n - 1 - i, n - 1 - i),
                    *v,
                    "coefficient",
                ));
            }
            let n = d.cdm.bc.len();
            for (i, v) in d.cdm.bc.iter().enumerate() {
                out.push(p(
                    format!("cdm.bc.{i}"),
                    format!("k{} (Bc, s^{})", n - 1 - i, n - 1 - i),
                    *v,
                    "coefficient",
                ));
            }
            let achieved = floats(&m["gamma"]);
            let targets = if d.cdm.gamma.len() == achieved.len() {
                d.cdm.gamma.clone()
            } else {
                achieved
            };
            for (i, g) in targets.iter().enumerate() {
                out.push(p(
                    format!("cdm.gamma.{i}"),
                    format!("gamma_{} target", i + 1),
                    *g,
                    "target",
                ));
            }
            if let Some(t) = num(&m["tau"]) {
                match tau_fixed_by {
                    // fewer unknowns than conditions, every gamma fixed: tau follows from them (setting
                    // it could only fail)
                    Some(st) => out.push(Param {
                        note: Some(format!(
                            "tau follows from the gamma targets here: {} unknowns (with the scale a_0) for {} coefficient conditions of P(s); raise deg Ac or deg Bc to set tau",
                            st.unknowns, st.equations
                        )),
                        ..p("cdm.tau".into(), "tau (s), from the gamma targets".into(), t, "result")
                    }),
                    None => out.push(p("cdm.tau".into(), "tau target (s)".into(), t, "target")),
                }
            }
        }
        "pid" => {
            for (k, l, v) in [
                ("pid.kp", "Kp", d.pid.kp),
                ("pid.ki", "Ki (1/s)", d.pid.ki),
                ("pid.kd", "Kd (s)", d.pid.kd),
                ("pid.tf", "Tf, D filter (s)", d.pid.tf),
            ] {
                out.push(p(k.into(), l.into(), v, "coefficient"));
            }
            if d.pid.structure == "2dof" {
                out.push(p(
                    "pid.b".into(),
                    "b (set-point weight on P)".into(),
                    d.pid.b,
                    "coefficient",
                ));
                out.push(p(
                    "pid.c".into(),
                    "c (set-point weight on D)".into(),
                    d.pid.c,
                    "coefficient",
                ));
            }
        }
        "pole-placement" => {
            out.push(p(
                "pole_placement.pole_hz".into(),
                "pole frequency (Hz)".into(),
                d.pole_placement.pole_hz,
                "coefficient",
            ));
            out.push(p(
                "pole_placement.filter_hz".into(),
                "low-pass filter (Hz, 0 = none)".into(),
                d.pole_placement.filter_hz,
                "coefficient",
            ));
        }
        "smith" => {
            out.push(p(
                "smith.kp".into(),
                "Kp (primary PI)".into(),
                d.smith.kp,
                "coefficient",
            ));
            out.push(p(
                "smith.ki".into(),
                "Ki (primary PI, 1/s)".into(),
                d.smith.ki,
                "coefficient",
            ));
            out.push(p(
                "smith.lambda".into(),
                "IMC lambda target (s)".into(),
                d.smith.lambda,
                "target",
            ));
        }
        // a method on the generic card: its numeric keys (their names are the core's parameter keys)
        _ => {
            for (k, v) in &d.params {
                if let Some(x) = v.as_f64() {
                    out.push(p(format!("params.{k}"), k.clone(), x, "target"));
                }
            }
        }
    }
    out
}

/// Sets the parameter `key` of a document to `value` (what the +/- buttons, the slider and the value box
/// do). `tau` and `gamma` targets fix the value (`lo = hi`).
pub fn set_param(d: &mut Doc, key: &str, value: f64) -> Result<(), FieldError> {
    if !value.is_finite() {
        return Err(FieldError::new(key, "not a finite number"));
    }
    let idx = |s: &str| s.parse::<usize>().ok();
    let parts: Vec<&str> = key.split('.').collect();
    match parts.as_slice() {
        ["cdm", "ac", i] => match idx(i).and_then(|i| d.cdm.ac.get_mut(i)) {
            Some(x) => *x = value,
            None => return Err(FieldError::new(key, "no such coefficient")),
        },
        ["cdm", "bc", i] => match idx(i).and_then(|i| d.cdm.bc.get_mut(i)) {
            Some(x) => *x = value,
            None => return Err(FieldError::new(key, "no such coefficient")),
        },
        ["cdm", "gamma", i] => {
            let i = idx(i).ok_or_else(|| FieldError::new(key, "no such index"))?;
            if i >= 2 * MAX_DEGREE {
                return Err(FieldError::new(key, "no such index"));
            }
            if d.cdm.gamma.len() <= i {
                return Err(FieldError::new(
                    key,
                    "set the gamma targets on the parameter screen first",
                ));
            }
            d.cdm.gamma[i] = value;
        }
        ["cdm", "tau"] => d.cdm.tau_range = [value, value],
        ["pid", "kp"] => d.pid.kp = value,
        ["pid", "ki"] => d.pid.ki = value,
        ["pid", "kd"] => d.pid.kd = value,
        ["pid", "tf"] => d.pid.tf = value,
        ["pid", "b"] => d.pid.b = value,
        ["pid", "c"] => d.pid.c = value,
        ["pole_placement", "pole_hz"] => d.pole_placement.pole_hz = value,
        ["pole_placement", "filter_hz"] => d.pole_placement.filter_hz = value,
        ["smith", "kp"] => d.smith.kp = value,
        ["smith", "ki"] => d.smith.ki = value,
        ["smith", "lambda"] => d.smith.lambda = value,
        ["params", k] => match d.params.get_mut(*k) {
            Some(x) if x.is_number() => {
                *x = serde_json::Number::from_f64(value)
                    .map(Value::Number)
                    .ok_or_else(|| FieldError::new(key, "not a finite number"))?;
            }
            _ => return Err(FieldError::new(key, "unknown parameter")),
        },
        _ => return Err(FieldError::new(key, "unknown parameter")),
    }
    Ok(())
}

/// SVG for a container: the width follows the page (the viewBox keeps the proportions).
fn responsive(svg: String) -> String {
    match (svg.find("<svg width=\""), svg.find(" viewBox=")) {
        (Some(i), Some(j)) if j > i => format!("{}<svg width=\"100%\"{}", &svg[..i], &svg[j..]),
        _ => svg,
    }
}

/// A step response as a plot line: dense over its window (`points`), then sparser to the simulated
/// horizon (for zooming out and for an overlay with a slower design), read from the simulation's dense
/// output.
fn step_line(a: &seigyo::time::StepAnalysis, window: f64, points: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut t, mut y) = a.view(window, points);
    let h = a.response.horizon_s;
    if h > window * (1.0 + 1e-9) {
        let n = 200;
        for k in 1..=n {
            let x = window + (h - window) * k as f64 / n as f64;
            t.push(x);
            y.push(a.response.eval(x));
        }
    }
    (t, y)
}

/// A step analysis of `tf` on the automatic horizon; an unstable loop's on a horizon where it has grown
/// e^5-fold past its longest delay (said in `notes` once).
fn step_analysis(
    tf: &Tf,
    opts: seigyo::time::StepOptions,
    sigma: f64,
    notes: &mut Vec<String>,
) -> Result<seigyo::time::StepAnalysis, seigyo::Error> {
    match seigyo::time::StepRequest::new(tf)
        .points(400)
        .options(opts)
        .run()
    {
        Ok(a) => Ok(a),
        Err(_) => {
            let sigma = Some(sigma)
                .filter(|x| x.is_finite())
                .unwrap_or(1.0)
                .max(1e-6);
            let delay = tf.delays().into_iter().fold(0.0f64, f64::max);
            let h = 5.0 / sigma + delay;
            let note = format!(
                "the closed loop is unstable (rightmost root {} 1/s): the steps are shown for {} s",
                seigyo_report::text::fmt(sigma),
                seigyo_report::text::fmt(h)
            );
            if !notes.contains(&note) {
                notes.push(note);
            }
            seigyo::time::StepRequest::new(tf)
                .horizon(h)
                .points(400)
                .options(opts)
                .run()
        }
    }
}

fn figures(
    d: &Designed,
    step: &seigyo::time::StepOptions,
    notes: &mut Vec<String>,
) -> Result<Figures, seigyo::Error> {
    // coefficient diagram: the CDM design's P, else the closed loop's characteristic polynomial; with a
    // dead time, that of the loop's Padé [2/2] model (said so)
    let (coeffs, title) = match &d.design {
        Extras::Cdm { diagram_coeffs, .. } => (
            Some(diagram_coeffs.coeffs().to_vec()),
            "Coefficient diagram",
        ),
        _ => match d.lp.characteristic.as_poly() {
            Some(p) => (Some(p.coeffs().to_vec()), "Coefficient diagram"),
            None => {
                let m = seigyo::approx::pade(&d.lp.reference, 2, None)
                    .ok()
                    .and_then(|m| m.model.den().as_poly());
                if m.is_some() {
                    notes.push(
                        "the characteristic equation has a dead time: the coefficient diagram is that of the loop's Padé [2/2] model (margins, steps and roots keep the delay exact)"
                            .into(),
                    );
                }
                (
                    m.map(|p| p.coeffs().to_vec()),
                    "Coefficient diagram (Padé [2/2] model of the loop)",
                )
            }
        },
    };
    let diagram = match coeffs {
        Some(c) if c.len() >= 3 && c.iter().all(|x| x.is_finite()) => {
            let mut f = seigyo_report::design::diagram_figure(&Poly::new(c), title)?;
            f.size = (640, 720);
            Some(f)
        }
        _ => None,
    };
    // steps: reference above, input disturbance below, each over the window its response needs (the
    // core's view horizon), marked with its own features
    let sigma = d.analysis.spectral_abscissa;
    let a = step_analysis(&d.lp.reference, *step, sigma, notes)?;
    let b = step_analysis(&d.lp.disturbance, step.for_disturbance(), sigma, notes)?;
    let (wa, wb) = (a.view_horizon(), b.view_horizon());
    let (ta, ya) = step_line(&a, wa, 400);
    let (tb, yb) = step_line(&b, wb, 400);
    let mut sf = seigyo_plot::step_figure(
        "Step responses",
        &[("reference step".into(), ta, ya)],
        a.info.steady_state.map(|y| (y, step.settling_band)),
        seigyo_report::design::step_markers(&a, false, wa),
    );
    sf.panels[0].title = "reference r -> y".into();
    sf.panels[0].x_range = Some((0.0, wa));
    sf.panels.push(seigyo_plot::Panel {
        title: "input disturbance d -> y".into(),
        x_label: "time (s)".into(),
        y_label: "output".into(),
        lines: vec![seigyo_plot::Line::new("disturbance step", tb, yb)],
        markers: seigyo_report::design::step_markers(&b, true, wb),
        hlines: vec![(0.0, String::new())],
        x_range: Some((0.0, wb)),
        legend: seigyo_plot::LegendAt::LowerRight,
        ..Default::default()
    });
    sf.size = (640, 720);
    // Bode with margins
    let (lo, hi) = seigyo::freq::plot_range(&d.lp.open_loop);
    let w = seigyo::freq::grid_between(&d.lp.open_loop, lo, hi);
    let bo = seigyo::freq::bode(&d.lp.open_loop, &w)?;
    let marks = seigyo_report::design::bode_marks(&d.lp.open_loop, 1.0)?;
    let mut bf = seigyo_plot::bode_figure(
        "Loop L = C G (Bode, margins marked)",
        &[seigyo_plot::BodeSeries {
            label: "L(jw)".into(),
            w,
            mag_db: bo.mag_db,
            phase_deg: bo.phase_deg,
        }],
        false,
        &marks,
    );
    bf.size = (640, 720);
    // roots: the core's verdict's, of the characteristic (quasi-)polynomial (and a Smith predictor's
    // hidden plant modes), never of a transfer function's denominator; every root whole, the imaginary
    // axis in view (seigyo-plot's root map)
    let poles: Vec<(f64, f64)> = d.analysis.roots.iter().map(|z| (z.re, z.im)).collect();
    let title = if d.method.name() == "cdm" {
        "Roots of P(s) = Ac·Ap + Bc·Bp (closed loop)"
    } else {
        "Closed-loop characteristic roots"
    };
    let mut rf = seigyo_plot::pzmap_figure(title, &poles, &[]);
    rf.panels[0].lines[0].label = "roots".into();
    rf.size = (640, 560);
    Ok(Figures {
        diagram,
        step: sf,
        bode: bf,
        roots: rf,
    })
}

/// The designed controller as runtime code (`seigyo-runtime`): a PID as the digital PID of the chosen
/// algorithm, any other rational controller as a state-space difference equation (Tustin at `ts`).
pub fn runtime_code(doc: &Doc, ts: f64, algorithm: &str) -> Result<String, Failure> {
    if !(ts > 0.0 && ts.is_finite()) {
        return Err(Failure::Fields(vec![FieldError::new(
            "ts",
            "a positive sample time (s)",
        )]));
    }
    let file = to_file(doc, false).map_err(Failure::Fields)?;
    let (_, designs, _) = seigyo_report::design::evaluate(&file, "design")
        .map_err(|e| Failure::of(e, str::to_string))?;
    let d = designs
        .into_iter()
        .next()
        .ok_or_else(|| Failure::Compute("no design".into()))?;
    if let Some((pid, _)) = &d.pid {
        if pid.kp == 0.0 {
            return Err(Failure::Compute(
                "the runtime's PID is in standard form K (1 + 1/(Ti s) + Td s): Kp must be nonzero"
                    .into(),
            ));
        }
        let sf = pid.standard();
        let ti = sf.ti.unwrap_or(f64::INFINITY);
        let out = seigyo_report::codegen::pid(sf.k, ti, sf.td, sf.n, ts, algorithm, None, "f32")
            .map_err(|e| Failure::Compute(e.to_string()))?;
        return Ok(out.snippet);
    }
    let c: Tf = d.lp.controller.ok_or_else(|| {
        Failure::Compute("a Smith predictor has no single rational controller to export".into())
    })?;
    let h = seigyo::discrete::c2d(&c, ts, seigyo::discrete::Method::Tustin, Default::default())
        .map_err(|e| Failure::Compute(e.to_string()))?
        .tf;
    let out = seigyo_report::codegen::state_space(&h, "f32")
        .map_err(|e| Failure::Compute(e.to_string()))?;
    Ok(out.snippet)
}

/// Two designs overlaid, as `seigyo design` draws several designs: reference steps, disturbance steps and
/// the loops' Bode plots, each design in its colour with its margins in the legend. Returns the three SVGs.
pub fn compare_figures(a: &Doc, b: &Doc) -> Result<Vec<(String, String)>, Failure> {
    let fa = to_file(a, false).map_err(Failure::Fields)?;
    let fb = to_file(b, false).map_err(Failure::Fields)?;
    let mut f = fa.clone();
    let mut da = fa.design[0].clone();
    let mut db = fb.design[0].clone();
    da.name = format!("A: {}", da.name);
    db.name = format!("B: {}", db.name);
    // each design on its own plant
    da.plant = Some(fa.plant.expr.clone());
    db.plant = Some(fb.plant.expr.clone());
    f.design = vec![da, db];
    f.title = Some("Comparison".into());
    let plot = |kind: &str| PlotSpec {
        kind: kind.into(),
        file: kind.into(),
        title: Some(
            match kind {
                "step" => "Reference steps",
                "disturbance" => "Input-disturbance steps",
                _ => "Loops (margins in the legend)",
            }
            .into(),
        ),
        size: Some(if kind == "bode" {
            [620, 680]
        } else {
            [620, 440]
        }),
        ..Default::default()
    };
    f.plot = vec![plot("step"), plot("disturbance"), plot("bode")];
    let text = toml::to_string(&f).map_err(|e| Failure::Compute(e.to_string()))?;
    let r = seigyo_report::design::build(&text, "comparison")
        .map_err(|e| Failure::of(e, str::to_string))?;
    Ok(r.figures
        .into_iter()
        .map(|(_, kind, svg)| (kind, responsive(svg)))
        .collect())
}
