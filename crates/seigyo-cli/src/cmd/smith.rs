//! `seigyo smith`: Smith predictor or IMC loops with the exact delay, and their robustness to a delay mismatch.

use serde_json::{Value, json};

use seigyo_report::text::fmt;

use super::{cvec, finite, fmt_opt, margin_json, parse_model};
use crate::output::{Failure, Out, Output, internal, usage};

pub(super) fn smith_cmd(
    plant: &str,
    controller: Option<&str>,
    imc_lambda: Option<f64>,
    model: Option<&str>,
    filter: Option<&str>,
    band: f64,
) -> Out {
    use seigyo::smith::{SmithPredictor, analyze, imc};
    if !(band > 0.0 && band < 1.0) {
        return Err(usage(format!(
            "--settling-band must be in (0, 1), got {band}"
        )));
    }
    let p = parse_model(plant)?;
    let m = match model {
        Some(e) => parse_model(e)?,
        None => p.clone(),
    };
    let mut sp = match (controller, imc_lambda) {
        (Some(c), None) => SmithPredictor::new(parse_model(c)?, &m)?,
        (None, Some(l)) => imc(&m, l)?,
        _ => {
            return Err(usage(
                "give the primary controller (--controller EXPR) or an IMC design (--imc-lambda L), one of them"
                    .into(),
            ));
        }
    };
    if let Some(h) = filter {
        sp = sp.with_filter(parse_model(h)?)?;
    }
    let opts = seigyo::time::StepOptions {
        settling_band: band,
        rise: (0.1, 0.9),
        ..Default::default()
    };
    let a = analyze(&p, &sp, &opts, 1000)?;
    let vd = a.verdict()?;
    let resp = a.analysis.responses.as_ref();
    let mm = a.mismatch.as_ref();
    let step_json =
        |st: &seigyo::time::StepAnalysis, u: Option<&Vec<f64>>| -> Result<Value, Failure> {
            let mut v = serde_json::to_value(&st.info).map_err(internal)?;
            v["t"] = json!(st.response.t);
            v["y"] = json!(st.response.y);
            if let Some(u) = u {
                v["u"] = json!(u);
            }
            Ok(v)
        };
    let step = resp
        .map(|r| step_json(&r.reference, r.control.as_ref()))
        .transpose()?;
    let dist = resp.map(|r| step_json(&r.disturbance, None)).transpose()?;
    let v = json!({
        "delay_mismatch_range_s": mm.map(|m| m.delay_mismatch_range_s.map(finite)),
        "mismatch_bound_s": mm.and_then(|m| m.mismatch_bound_s).map(finite),
        "delay_margin_s": vd.delay_margin_s.map(finite),
        "plant_delay_s": vd.plant_delay_s,
        "model_delay_s": vd.model_delay_s,
        "current_mismatch_s": vd.current_mismatch_s,
        "mismatch": mm,
        "closed_loop_stable": vd.stable,
        "verdict": vd.reason,
        "controller": sp.controller.to_string(),
        "equivalent_controller": sp.equivalent_controller()?.to_string(),
        "margins": margin_json(&a.analysis.margins),
        "step": step,
        "disturbance_step": dist,
        "roots": serde_json::to_value(&vd.roots).map_err(internal)?,
        "hidden_poles": cvec(&vd.hidden_poles),
        "notes": a.notes,
    });
    let range = |x: f64| if x.is_finite() { fmt(x) } else { "inf".into() };
    let mut s = format!(
        "Smith predictor: Gc = {}, model delay {} s, plant delay {} s (current mismatch {} s)\nclosed loop: {}\n",
        sp.controller,
        fmt(sp.model_delay),
        fmt(vd.plant_delay_s),
        fmt(vd.current_mismatch_s),
        vd.reason
    );
    if let Some(mm) = mm {
        let [lo, hi] = mm.delay_mismatch_range_s;
        let inside = vd.current_mismatch_s > lo && vd.current_mismatch_s < hi;
        s += &format!(
            "stable delay mismatch dL in ({}, {}) s for the model's rational part (exact, from the crossing delays); the current mismatch is {}\n",
            range(lo),
            range(hi),
            if inside { "inside" } else { "OUTSIDE" }
        );
        s += &format!(
            "sufficient bound |dL| < {} s (seed 002 eqs. 22-24 on T0 = GcG/(1+GcG))\n",
            mm.mismatch_bound_s.map(range).unwrap_or_else(|| "-".into()),
        );
    }
    match (vd.delay_margin_s, resp) {
        (Some(dm), Some(r)) => {
            let (st, ds) = (&r.reference, &r.disturbance);
            s += &format!(
                "delay margin {} s (extra plant delay beyond {} s that destabilises this loop)\n",
                range(dm),
                fmt(vd.plant_delay_s)
            );
            s += &format!(
                "reference: rise {} s, settling {} s, overshoot {} %\ndisturbance: peak {} at {} s",
                fmt_opt(st.info.rise_time, "never"),
                fmt_opt(st.info.settling_time, "never"),
                fmt_opt(st.info.overshoot_pct, "-"),
                fmt_opt(ds.info.peak, "-"),
                fmt_opt(ds.info.peak_time, "-")
            );
        }
        _ => s += "delay margin: none (the closed loop is not stable)",
    }
    for n in &a.notes {
        s += &format!("\nnote: {n}");
    }
    for w in mm.iter().flat_map(|m| &m.warnings).chain(&vd.warnings) {
        s += &format!("\nwarning: {w}");
    }
    Ok(Output::new(v, s))
}
