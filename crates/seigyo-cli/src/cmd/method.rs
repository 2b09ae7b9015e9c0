//! `seigyo method NAME --plant EXPR [KEY=VALUE ...]`: any design method of the core by its name, with the
//! parameters of a design file's `[[design]]` table. The method list, the parameter names and their checks
//! all come from `seigyo::design::Method`, so a method added to the core is a command here at once.

use serde_json::{Map, Value};

use seigyo::design::{AnalysisOptions, Context, Method, MethodKind};
use seigyo::time::StepOptions;
use seigyo_report::text::fmt;

use super::{parse_model, parse_rise};
use crate::output::{Failure, Out, Output, usage};

/// One `KEY=VALUE`: the value as JSON (`2`, `-1.5e-3`, `[1, 2]`, `true`, `"text"`), else as a bare string
/// (`form=pid`).
fn param(kv: &str) -> Result<(String, Value), Failure> {
    let (k, v) = kv.split_once('=').ok_or_else(|| {
        usage(format!(
            "a method parameter is KEY=VALUE (as in a design file, e.g. pm_deg=50), got \"{kv}\""
        ))
    })?;
    let k = k.trim();
    if k.is_empty() || k == "method" {
        return Err(usage(format!(
            "\"{kv}\": the parameter needs a name other than `method`"
        )));
    }
    let v = v.trim();
    let value = serde_json::from_str(v).unwrap_or_else(|_| Value::String(v.to_string()));
    Ok((k.to_string(), value))
}

/// The design: the core reads the parameters (its errors name the key), designs, builds the loop and
/// analyses it; this prints what it found.
pub(super) fn run(
    kind: MethodKind,
    plant: &str,
    params: &[String],
    settling_band: f64,
    rise: &str,
) -> Out {
    let g = parse_model(plant)?;
    let mut table = Map::new();
    table.insert("method".into(), Value::String(kind.to_string()));
    for kv in params {
        let (k, v) = param(kv)?;
        if table.insert(k.clone(), v).is_some() {
            return Err(usage(format!("the parameter `{k}` is given twice")));
        }
    }
    let method: Method =
        serde_json::from_value(Value::Object(table)).map_err(|e| usage(e.to_string()))?;
    let step = StepOptions {
        settling_band,
        rise: parse_rise(rise)?,
        ..StepOptions::default()
    };
    step.validate()?;
    let mut cx = Context::new(&g);
    cx.analysis = AnalysisOptions {
        step,
        ..AnalysisOptions::default()
    };
    let d = method.design(kind.name(), &cx)?;
    let json = serde_json::to_value(&d)
        .map_err(|e| Failure::from(seigyo::Error::InvalidInput(e.to_string())))?;
    let a = &d.analysis;
    let opt = |x: Option<f64>, unit: &str| match x {
        Some(v) => format!("{} {unit}", fmt(v)),
        None => "inf".to_string(),
    };
    let mut text = format!(
        "{} ({}) for {}\ncontroller: {}\nclosed loop: {} (spectral abscissa {} 1/s)\n\
         gain margin {}, phase margin {}, delay margin {}",
        kind,
        kind.label(),
        g,
        d.controller,
        if a.closed_loop_stable {
            "stable"
        } else {
            "NOT stable"
        },
        fmt(a.spectral_abscissa),
        opt(a.gain_margin_db, "dB"),
        a.phase_margin_deg
            .map(|v| format!("{} deg", fmt(v)))
            .unwrap_or_else(|| "none (no gain crossover)".into()),
        opt(a.delay_margin_s, "s"),
    );
    if let Some(s) = &a.step {
        let o = |x: Option<f64>| x.map(fmt).unwrap_or_else(|| "-".into());
        text += &format!(
            "\nreference step: overshoot {} %, rise {} s, settling {} s, IAE {}",
            o(s.overshoot_pct),
            o(s.rise_time),
            o(s.settling_time),
            o(s.iae)
        );
    }
    if let Some(p) = &a.step_error {
        text += &format!("\nreference step: {p}");
    }
    // the method's own findings, `key value` in the order of its extras
    if let Ok(Value::Object(extras)) = serde_json::to_value(&d.design) {
        let shown: Vec<String> = extras
            .iter()
            .filter(|(_, v)| !v.is_null())
            .map(|(k, v)| match v.as_f64() {
                Some(x) => format!("{k} {}", fmt(x)),
                None => format!("{k} {v}"),
            })
            .collect();
        if !shown.is_empty() {
            text += &format!("\ndesign: {}", shown.join(", "));
        }
    }
    Ok(Output::new(json, text))
}
