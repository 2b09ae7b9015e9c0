//! The `[relay]` section of a design file: relay autotuning (Åström & Hägglund 1984) on the file's plant.
//! The core's [`seigyo::ident::relay::relay_experiment`] runs the relay in feedback with the plant, its
//! delays exact (a plant from data: the fitted model), until the limit cycle settles; this module reads the
//! section's keys, keeps the rules asked for, makes one rule's controller a design of the file when `use`
//! names it, draws the limit cycle, and writes the report's "Relay autotuning" section and the `relay`
//! entry of `results.json` (the CLI's `seigyo relay --json` fields, from the same core types, with the
//! options it ran with), and the experiment's record as `relay.csv` (as the CLI's `-o`).
//!
//! ```toml
//! [relay]
//! amplitude = 1.0          # d: the relay's output is bias ± d (default 1)
//! hysteresis = 0.0         # ε: on when r - y > ε, off when r - y < -ε (default 0, the ideal relay)
//! rules = ["zn", "amigo"]  # zn, tyreus-luyben, amigo (default all)
//! use = "amigo-pid"        # that rule's controller is also a design of the file, named "relay amigo-pid"
//! ```

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use seigyo::Tf;
use seigyo::design::{Method, PidParams};
use seigyo::ident::relay::{RelayOptions, RelayResult, RelayTuning, relay_experiment};
use seigyo::pid::Form;

use crate::design::{DesignError, DesignSpec};
use crate::page::Block;
use crate::text::fmt;

/// The file the experiment's record is written to, beside `results.json`.
pub const RECORD_FILE: &str = "relay.csv";

/// A family of tuning rules of [`seigyo::ident::relay::relay_rules`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RelayRule {
    /// Ziegler–Nichols ultimate sensitivity: P, PI, PID.
    Zn,
    /// Tyreus–Luyben: PI, PID.
    TyreusLuyben,
    /// AMIGO, frequency-response form: PI, PID (needs the static gain; PID only for `κ < 1`).
    Amigo,
}

impl RelayRule {
    /// Every family, in the core's order.
    pub const ALL: [RelayRule; 3] = [RelayRule::Zn, RelayRule::TyreusLuyben, RelayRule::Amigo];

    /// The name in a design file.
    pub fn name(self) -> &'static str {
        match self {
            RelayRule::Zn => "zn",
            RelayRule::TyreusLuyben => "tyreus-luyben",
            RelayRule::Amigo => "amigo",
        }
    }

    /// Whether the core's rule (its [`RelayTuning::rule`] text) is of this family.
    pub fn matches(self, rule: &str) -> bool {
        rule.starts_with(match self {
            RelayRule::Zn => "Ziegler-Nichols",
            RelayRule::TyreusLuyben => "Tyreus-Luyben",
            RelayRule::Amigo => "AMIGO",
        })
    }

    /// The family of the core's rule text.
    pub fn of(rule: &str) -> Option<RelayRule> {
        RelayRule::ALL.into_iter().find(|f| f.matches(rule))
    }
}

/// A rule and form whose controller `use` makes a design of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum RelayController {
    /// Ziegler–Nichols P.
    #[serde(rename = "zn-p")]
    ZnP,
    /// Ziegler–Nichols PI.
    #[serde(rename = "zn-pi")]
    ZnPi,
    /// Ziegler–Nichols PID.
    #[serde(rename = "zn-pid")]
    ZnPid,
    /// Tyreus–Luyben PI.
    #[serde(rename = "tyreus-luyben-pi")]
    TyreusLuybenPi,
    /// Tyreus–Luyben PID.
    #[serde(rename = "tyreus-luyben-pid")]
    TyreusLuybenPid,
    /// AMIGO PI.
    #[serde(rename = "amigo-pi")]
    AmigoPi,
    /// AMIGO PID.
    #[serde(rename = "amigo-pid")]
    AmigoPid,
}

impl RelayController {
    /// The rule's family.
    pub fn rule(self) -> RelayRule {
        match self {
            RelayController::ZnP | RelayController::ZnPi | RelayController::ZnPid => RelayRule::Zn,
            RelayController::TyreusLuybenPi | RelayController::TyreusLuybenPid => {
                RelayRule::TyreusLuyben
            }
            RelayController::AmigoPi | RelayController::AmigoPid => RelayRule::Amigo,
        }
    }

    /// The controller's form.
    pub fn form(self) -> Form {
        match self {
            RelayController::ZnP => Form::P,
            RelayController::ZnPi | RelayController::TyreusLuybenPi | RelayController::AmigoPi => {
                Form::Pi
            }
            RelayController::ZnPid
            | RelayController::TyreusLuybenPid
            | RelayController::AmigoPid => Form::Pid,
        }
    }

    /// The name in a design file (`amigo-pid`).
    pub fn name(self) -> String {
        format!("{}-{}", self.rule().name(), form_name(self.form()))
    }

    /// The name of the design it makes (`relay amigo-pid`).
    pub fn design_name(self) -> String {
        format!("relay {}", self.name())
    }
}

fn form_name(f: Form) -> &'static str {
    match f {
        Form::P => "p",
        Form::Pi => "pi",
        Form::Pd => "pd",
        Form::Pid => "pid",
    }
}

fn form_label(f: Form) -> &'static str {
    match f {
        Form::P => "P",
        Form::Pi => "PI",
        Form::Pd => "PD",
        Form::Pid => "PID",
    }
}

/// The `[relay]` table: the experiment's options (the core's [`RelayOptions`], by the same names; the
/// CLI's `--amplitude`, `--hysteresis`), the rules kept, and the controller made a design.
#[derive(Debug, Deserialize, Serialize, Default, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RelaySpec {
    /// The relay amplitude `d` (> 0; default 1): the relay's output is `bias ± d`.
    pub amplitude: Option<f64>,
    /// The hysteresis `ε` (>= 0; default 0, the ideal relay): on when `r - y > ε`, off when `r - y < -ε`.
    pub hysteresis: Option<f64>,
    /// The relay's offset `b` (`|b| < d`; default 0): an asymmetric cycle, whose means give the static gain.
    pub bias: Option<f64>,
    /// The set point `r` the relay's error is taken from (default 0).
    pub setpoint: Option<f64>,
    /// Periods measured after the transient (>= 1; default 4): that many successive periods, and one
    /// before, agree in period and amplitude to `settle_rtol`.
    pub periods: Option<usize>,
    /// Relative agreement of successive periods that counts as settled (in (0, 1); default 1e-6).
    pub settle_rtol: Option<f64>,
    /// The longest simulated time (s; default 200 ultimate periods of the plant): the experiment stops
    /// when the cycle has settled, and fails if it has not by then.
    pub max_time_s: Option<f64>,
    /// Output samples of the experiment's record (2 to 1 000 000; default 4001): the figure's and
    /// `relay.csv`'s (the estimates come from the simulator's dense output, not from these samples).
    pub record_points: Option<usize>,
    /// The rule families reported (default all): `zn`, `tyreus-luyben`, `amigo`.
    pub rules: Option<Vec<RelayRule>>,
    /// One rule's controller made a design of the file (`zn-p`, `zn-pi`, `zn-pid`, `tyreus-luyben-pi`,
    /// `tyreus-luyben-pid`, `amigo-pi`, `amigo-pid`), named `relay NAME`.
    #[serde(rename = "use")]
    pub use_controller: Option<RelayController>,
}

impl RelaySpec {
    /// The core's options: the keys given, the core's defaults for the others.
    pub fn options(&self) -> RelayOptions {
        let d = RelayOptions::default();
        RelayOptions {
            amplitude: self.amplitude.unwrap_or(d.amplitude),
            hysteresis: self.hysteresis.unwrap_or(d.hysteresis),
            bias: self.bias.unwrap_or(d.bias),
            setpoint: self.setpoint.unwrap_or(d.setpoint),
            periods: self.periods.unwrap_or(d.periods),
            settle_rtol: self.settle_rtol.unwrap_or(d.settle_rtol),
            max_time_s: self.max_time_s.or(d.max_time_s),
            record_points: self.record_points.unwrap_or(d.record_points),
        }
    }

    /// The families kept (default all), each once, in the core's order.
    fn families(&self) -> Result<Vec<RelayRule>, DesignError> {
        match &self.rules {
            None => Ok(RelayRule::ALL.to_vec()),
            Some(r) if r.is_empty() => Err(DesignError::Input(
                "[relay] rules: name at least one of zn, tyreus-luyben, amigo (or leave the key out \
                 for all)"
                    .into(),
            )),
            Some(r) => Ok(RelayRule::ALL
                .into_iter()
                .filter(|f| r.contains(f))
                .collect()),
        }
    }
}

/// A relay experiment run for a design file.
#[derive(Debug, Clone)]
pub struct RelayRun {
    /// The options it ran with.
    pub options: RelayOptions,
    /// The core's result, its rules reduced to the families asked for.
    pub result: RelayResult,
    /// The design made of `use`'s controller, by name.
    pub design: Option<String>,
}

/// Runs the experiment on `g` (the file's plant, delays exact). Keys out of range are refused by the core
/// with the key named (`[relay]: ... amplitude must be positive ...`); a loop without a settled cycle is a
/// computation without an answer.
pub fn run(spec: &RelaySpec, g: &Tf) -> Result<RelayRun, DesignError> {
    let families = spec.families()?;
    if let Some(c) = spec.use_controller {
        if !families.contains(&c.rule()) {
            return Err(DesignError::Input(format!(
                "[relay] use = \"{}\": the rule {} is not among rules = [{}]",
                c.name(),
                c.rule().name(),
                families
                    .iter()
                    .map(|f| format!("\"{}\"", f.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    let options = spec.options();
    let mut result =
        relay_experiment(g, &options).map_err(|e| DesignError::of(&e, format!("[relay]: {e}")))?;
    result
        .rules
        .retain(|t| RelayRule::of(&t.rule).is_some_and(|f| families.contains(&f)));
    Ok(RelayRun {
        options,
        result,
        design: spec.use_controller.map(RelayController::design_name),
    })
}

/// The rule's controller that `use` names, from the run.
fn chosen(run: &RelayRun, c: RelayController) -> Result<&RelayTuning, DesignError> {
    run.result
        .rules
        .iter()
        .find(|t| c.rule().matches(&t.rule) && t.form == c.form())
        .ok_or_else(|| {
            let why = match (c.rule(), run.result.static_gain) {
                (RelayRule::Amigo, None) => {
                    " (AMIGO needs the plant's static gain: a finite G(0), or a bias)".to_string()
                }
                (RelayRule::Amigo, Some(k)) => format!(
                    " (AMIGO's PID needs kappa = 1/(K Ku) < 1; here K = {}, Ku = {})",
                    fmt(k),
                    fmt(run.result.ku)
                ),
                _ => String::new(),
            };
            DesignError::Compute(format!(
                "[relay] use = \"{}\": the experiment gives no such controller{why}",
                c.name()
            ))
        })
}

/// The design `use` asks for: the rule's controller as a `method = "pid"` design (its parallel gains,
/// the ideal derivative), named `relay NAME`; `None` without `use`.
pub fn design(spec: &RelaySpec, run: &RelayRun) -> Result<Option<DesignSpec>, DesignError> {
    let Some(c) = spec.use_controller else {
        return Ok(None);
    };
    let t = chosen(run, c)?;
    Ok(Some(DesignSpec {
        name: c.design_name(),
        plant: None,
        observed: None,
        uncertain: None,
        method: Method::Pid(PidParams {
            kp: Some(t.pid.kp),
            ki: Some(t.pid.ki),
            kd: Some(t.pid.kd),
            ..Default::default()
        }),
    }))
}

/// The experiment's record as CSV (`t`, `u` the relay's output, `y` the plant's), for [`RECORD_FILE`].
pub fn record_csv(run: &RelayRun) -> String {
    run.result.record.to_csv()
}

/// The `relay` entry of `results.json`: the core's [`RelayResult`] as `seigyo relay --json` prints it
/// (`period_s`, `amplitude`, `ku_describing_function`, `ku` (refined from the fundamental), `tu_s`,
/// `exact` with `ku` and `tu_s` from the plant's margins, `bias_pct`, `rules`, ...; the record not
/// inline but in `file`, [`RECORD_FILE`], as the CLI's `-o`), with the `options` it ran with and the
/// `design` made of `use`.
pub fn results(run: &RelayRun) -> Value {
    let mut v = serde_json::to_value(&run.result).unwrap_or(Value::Null);
    if let Some(o) = v.as_object_mut() {
        o.remove("record");
        o.insert("file".into(), json!(RECORD_FILE));
        o.insert(
            "options".into(),
            serde_json::to_value(&run.options).unwrap_or(Value::Null),
        );
        o.insert("design".into(), json!(run.design));
    }
    v
}

/// The last measured period `(start, end)`: the cycle's measured periods run from `settled_at_s`, each
/// `period_s` on average.
fn last_period(r: &RelayResult, periods: usize) -> (f64, f64) {
    let end = r.settled_at_s + periods as f64 * r.period_s;
    (end - r.period_s, end)
}

/// The figure: the relay's output and the plant's output against time over the measured periods (and
/// one before), the last period marked (its start and end, `P`), the output's extremes over it (`a` the
/// amplitude) and the hysteresis band; the whole run is in [`RECORD_FILE`].
pub fn figure(run: &RelayRun, title: &str) -> Result<seigyo_plot::Figure, String> {
    let r = &run.result;
    let rec = &r.record;
    let (Some(u), Some(y)) = (rec.signal("u"), rec.signal("y")) else {
        return Err("the relay experiment's record has no u or y".into());
    };
    let (t0, t1) = last_period(r, run.options.periods);
    let t_last = rec.t.last().copied().unwrap_or(t1);
    let (xa, xb) = ((r.settled_at_s - r.period_s).max(0.0), t_last.max(t1));
    let x_range = Some((xa, xb));
    // the samples drawn: those in the window, and one on either side
    let k0 = rec.t.partition_point(|&t| t < xa).saturating_sub(1);
    let k1 = (rec.t.partition_point(|&t| t <= xb) + 1).min(rec.t.len());
    let (tw, uw, yw) = (&rec.t[k0..k1], &u[k0..k1], &y[k0..k1]);
    let mut f = seigyo_plot::step_figure(title, &[], None, vec![]);
    let template = f.panels[0].clone();
    f.panels.clear();
    let vlines = vec![(t0, "last period".to_string()), (t1, String::new())];
    let o = &run.options;
    let mut pu = template.clone();
    pu.lines = vec![seigyo_plot::Line::new(
        format!("relay output u (d = {})", fmt(o.amplitude)),
        tw.to_vec(),
        uw.to_vec(),
    )];
    pu.y_label = "relay output u".into();
    pu.title = format!(
        "relay output u = bias ± d, on for {} s of each period",
        fmt(r.on_time_s)
    );
    pu.legend = seigyo_plot::LegendAt::UpperLeft;
    pu.vlines = vlines.clone();
    pu.x_range = x_range;
    let span = 2.0 * o.amplitude;
    pu.y_range = Some((
        o.bias - o.amplitude - 0.2 * span,
        o.bias + o.amplitude + 0.35 * span,
    ));
    let mut py = template;
    py.lines = vec![seigyo_plot::Line::new(
        "plant output y",
        tw.to_vec(),
        yw.to_vec(),
    )];
    py.y_label = "plant output y".into();
    py.title = format!(
        "plant output y: period P = {} s, amplitude a = {}",
        fmt(r.period_s),
        fmt(r.amplitude)
    );
    py.legend = seigyo_plot::LegendAt::UpperLeft;
    py.vlines = vlines;
    py.x_range = x_range;
    // the extremes (their values at the markers) and the switching levels of a relay with hysteresis
    py.hlines = vec![(r.y_max, String::new()), (r.y_min, String::new())];
    if o.hysteresis > 0.0 {
        py.hlines.push((
            o.setpoint + o.hysteresis,
            format!("r ± hysteresis {}", fmt(o.hysteresis)),
        ));
        py.hlines.push((o.setpoint - o.hysteresis, String::new()));
    }
    // the extremes over the last period, at the samples nearest to them
    let within = |k: &usize| tw[*k] >= t0 && tw[*k] <= t1;
    let cmp = |a: &usize, b: &usize| yw[*a].total_cmp(&yw[*b]);
    let ks: Vec<usize> = (0..tw.len()).filter(within).collect();
    if let (Some(&hi), Some(&lo)) = (
        ks.iter().max_by(|a, b| cmp(a, b)),
        ks.iter().min_by(|a, b| cmp(a, b)),
    ) {
        py.markers = vec![
            seigyo_plot::Marker {
                label: format!("y max {}", fmt(r.y_max)),
                x: tw[hi],
                y: r.y_max,
            },
            seigyo_plot::Marker {
                label: format!("y min {}", fmt(r.y_min)),
                x: tw[lo],
                y: r.y_min,
            },
        ];
    }
    let pad = 0.35 * (r.y_max - r.y_min).max(f64::MIN_POSITIVE);
    py.y_range = Some((r.y_min - 0.5 * pad, r.y_max + pad));
    f.panels = vec![pu, py];
    f.size = (900, 700);
    Ok(f)
}

fn opt(x: Option<f64>) -> String {
    x.map(fmt).unwrap_or_else(|| "-".into())
}

/// A margin of a checked loop: `inf` when it has none (no crossing), as the summary table; `-` unchecked.
fn margin(x: Option<Option<f64>>) -> String {
    match x {
        Some(Some(v)) => fmt(v),
        Some(None) => "inf".into(),
        None => "-".into(),
    }
}

/// The report's section: what ran, the estimates against the exact ultimate point, the rules'
/// controllers with their closed loops on the plant, and the experiment's notes.
pub(crate) fn blocks(run: &RelayRun) -> Vec<Block> {
    let r = &run.result;
    let o = &run.options;
    let mut out = vec![Block::Heading("Relay autotuning".into())];
    let mut relay = format!("amplitude d = {}", fmt(o.amplitude));
    if o.hysteresis > 0.0 {
        relay += &format!(", hysteresis {}", fmt(o.hysteresis));
    }
    if o.bias != 0.0 {
        relay += &format!(", bias {}", fmt(o.bias));
    }
    if o.setpoint != 0.0 {
        relay += &format!(", set point {}", fmt(o.setpoint));
    }
    out.push(Block::Para(format!(
        "A relay ({relay}) in feedback with the plant (delays exact), simulated until the limit cycle \
         settled ({} periods from t = {} s agreeing to {:e}; the run is in `{RECORD_FILE}`): period P = {} s, amplitude a = {} (y from {} \
         to {}), relay on for {} s of each period. Ku by the describing function is 4d/(pi sqrt(a^2 - \
         hysteresis^2)); the refined Ku is |U1|/|Y1| from the cycle's fundamentals, the identified point \
         G(j omega) = {} at {} deg. The exact ultimate point is the plant's gain margin (a ratio) and its \
         phase crossover omega180, Tu = 2 pi/omega180.",
        o.periods,
        fmt(r.settled_at_s),
        o.settle_rtol,
        fmt(r.period_s),
        fmt(r.amplitude),
        fmt(r.y_min),
        fmt(r.y_max),
        fmt(r.on_time_s),
        complex(r.point.re, r.point.im),
        fmt(r.point_phase_deg),
    )));
    let (ku_x, tu_x) = match &r.exact {
        Some(e) => (Some(e.ku), Some(e.tu_s)),
        None => (None, None),
    };
    let b = r.bias_pct.as_ref();
    let w180 = tu_x.map(|t| std::f64::consts::TAU / t);
    out.push(Block::Table(
        ["quantity", "relay", "exact (margins)", "error (%)"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        vec![
            vec![
                "period P = Tu (s)".into(),
                fmt(r.tu_s),
                opt(tu_x),
                opt(b.map(|b| b.tu_pct)),
            ],
            vec![
                "omega = 2 pi/P (rad/s)".into(),
                fmt(r.omega_rad_s),
                opt(w180),
                "-".into(),
            ],
            vec![
                "amplitude a".into(),
                fmt(r.amplitude),
                "-".into(),
                "-".into(),
            ],
            vec![
                "Ku, describing function".into(),
                fmt(r.ku_describing_function),
                opt(ku_x),
                opt(b.map(|b| b.ku_describing_function_pct)),
            ],
            vec![
                "Ku, refined (fundamental)".into(),
                fmt(r.ku),
                opt(ku_x),
                opt(b.map(|b| b.ku_pct)),
            ],
            vec![
                "static gain K".into(),
                opt(r.static_gain),
                "-".into(),
                "-".into(),
            ],
        ],
    ));
    if r.exact.is_none() {
        out.push(Block::Para(
            "The plant has no phase crossover the margins find (or is not stable): no exact ultimate \
             point to compare with."
                .into(),
        ));
    }
    let rows = r
        .rules
        .iter()
        .map(|t| {
            let cl = t.closed_loop.as_ref();
            let name = match (RelayRule::of(&t.rule), t.form) {
                (Some(f), form) => format!("{}-{}", f.name(), form_name(form)),
                (None, _) => "-".into(),
            };
            vec![
                t.rule.clone(),
                form_label(t.form).into(),
                name,
                fmt(t.kp),
                opt(t.ti_s),
                fmt(t.td_s),
                fmt(t.pid.ki),
                fmt(t.pid.kd),
                match cl {
                    Some(c) if c.stable => "yes".into(),
                    Some(_) => "NO".into(),
                    None => "-".into(),
                },
                margin(cl.map(|c| c.gain_margin)),
                margin(cl.map(|c| c.phase_margin_deg)),
            ]
        })
        .collect();
    out.push(Block::Table(
        [
            "rule",
            "form",
            "use",
            "K",
            "Ti (s)",
            "Td (s)",
            "ki",
            "kd",
            "stable",
            "GM (ratio)",
            "PM (deg)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    ));
    let mut tail = String::from(
        "Rules from the refined Ku and the measured Tu; standard form K (1 + 1/(Ti s) + Td s), ideal \
         derivative; each closed loop checked on the plant with its delay exact.",
    );
    if let Some(d) = &run.design {
        tail += &format!(" The design '{d}' above is the `use`d controller.");
    }
    for n in &r.notes {
        tail += &format!(" Note: {n}.");
    }
    out.push(Block::Para(tail));
    out
}

/// A complex number in words, `re ± j im`.
fn complex(re: f64, im: f64) -> String {
    if im < 0.0 {
        format!("{} - j{}", fmt(re), fmt(-im))
    } else {
        format!("{} + j{}", fmt(re), fmt(im))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    /// Every rule the core makes is of exactly one family, and every family and form of `use` is one of
    /// the core's rules.
    #[test]
    fn families_cover_the_core_rules() {
        let rules = seigyo::ident::relay::relay_rules(2.0, 1.0, Some(1.0)).unwrap();
        for t in &rules {
            let n = RelayRule::ALL.iter().filter(|f| f.matches(&t.rule)).count();
            assert_eq!(n, 1, "{}", t.rule);
        }
        for c in [
            RelayController::ZnP,
            RelayController::ZnPi,
            RelayController::ZnPid,
            RelayController::TyreusLuybenPi,
            RelayController::TyreusLuybenPid,
            RelayController::AmigoPi,
            RelayController::AmigoPid,
        ] {
            assert!(
                rules
                    .iter()
                    .any(|t| c.rule().matches(&t.rule) && t.form == c.form()),
                "{}",
                c.name()
            );
        }
    }
}
