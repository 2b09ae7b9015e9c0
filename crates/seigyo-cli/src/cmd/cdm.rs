//! `seigyo cdm analyze|design`: the coefficient diagram method.

use serde_json::{Value, json};

use seigyo::expr;
use seigyo_report::text::{fmt, rounded_poly};

use super::{cvec, finite, fmt_c, fmt_opt, margin_json, parse_model, responses};
use crate::args::CdmDesignArgs;
use crate::output::{Failure, Out, Output, internal, usage};

fn cdm_analysis_json(a: &seigyo::cdm::Analysis) -> Result<Value, Failure> {
    let mut v = serde_json::to_value(a).map_err(internal)?;
    v["roots"] = cvec(&a.roots);
    Ok(v)
}

fn cdm_analysis_text(a: &seigyo::cdm::Analysis) -> String {
    let list = |v: &[f64]| v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", ");
    format!(
        "P(s) = {}\ngamma_i   = [{}]\ngamma_i*  = [{}]\ntau       = {} s\n{}\nroots: {}",
        rounded_poly(&a.coeffs),
        list(&a.gamma),
        list(&a.gamma_limit),
        fmt(a.tau),
        a.verdict,
        a.roots.iter().map(fmt_c).collect::<Vec<_>>().join(", ")
    )
}

pub(super) fn cdm_analyze_cmd(poly: &str) -> Out {
    let p = expr::parse_poly(poly)?;
    let a = seigyo::cdm::analyze(&p)?;
    Ok(Output::new(cdm_analysis_json(&a)?, cdm_analysis_text(&a)))
}

fn parse_range(t: &str, what: &str) -> Result<[f64; 2], Failure> {
    let bad = || {
        usage(format!(
            "{what} expects a positive value or LO:HI, got \"{t}\""
        ))
    };
    let (lo, hi) = match t.split_once(':') {
        Some((a, b)) => (
            a.trim().parse::<f64>().map_err(|_| bad())?,
            b.trim().parse::<f64>().map_err(|_| bad())?,
        ),
        None => {
            let v = t.trim().parse::<f64>().map_err(|_| bad())?;
            (v, v)
        }
    };
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return Err(bad());
    }
    Ok([lo, hi])
}

pub(super) fn cdm_design_cmd(a: &CdmDesignArgs) -> Out {
    use seigyo::cdm::{Coef, DesignSpec, compare_with_lq, design_and_report, plant_polys};
    let (ap, bp, delay, note) = match (&a.plant, &a.ap, &a.bp) {
        (Some(e), None, None) => plant_polys(&parse_model(e)?, a.pade_order)?,
        (None, Some(ap), Some(bp)) => (expr::parse_poly(ap)?, expr::parse_poly(bp)?, 0.0, None),
        _ => {
            return Err(usage(
                "give the plant as --ap COEFFS --bp COEFFS, or as --plant EXPR".into(),
            ));
        }
    };
    let tau = match (a.tau, &a.tau_range) {
        (Some(t), None) => parse_range(&t.to_string(), "--tau")?,
        (None, Some(r)) => parse_range(r, "--tau-range")?,
        _ => {
            return Err(usage(
                "give --tau T or --tau-range LO:HI (one of them)".into(),
            ));
        }
    };
    let gamma = match &a.gamma {
        None => None,
        Some(g) => Some(
            g.split(',')
                .map(|t| parse_range(t, "--gamma"))
                .collect::<Result<Vec<_>, _>>()?,
        ),
    };
    let mut fixed = Vec::new();
    if let Some(f) = &a.fixed {
        for item in f.split(',') {
            let bad = || {
                usage(format!(
                    "--fixed expects items like ac1=1 or bc0=2.5, got \"{item}\""
                ))
            };
            let (name, v) = item.split_once('=').ok_or_else(bad)?;
            let name = name.trim();
            let v: f64 = v.trim().parse().map_err(|_| bad())?;
            let k: usize = name.get(2..).ok_or_else(bad)?.parse().map_err(|_| bad())?;
            let c = match name.get(..2) {
                Some("ac") => Coef::Ac(k),
                Some("bc") => Coef::Bc(k),
                _ => return Err(bad()),
            };
            fixed.push((c, v));
        }
    }
    let spec = DesignSpec {
        ac_deg: a.ac_deg,
        bc_deg: a.bc_deg,
        integral: a.integral,
        fixed,
        gamma,
        tau,
    };
    let (d, rep) = design_and_report(&ap, &bp, delay, note, &spec, 1000)?;
    let r = responses(&rep)?;
    let mut step = serde_json::to_value(&r.reference.info).map_err(internal)?;
    step["t"] = json!(r.reference.response.t);
    step["y"] = json!(r.reference.response.y);
    let comparison = if a.compare_lq {
        Some(compare_with_lq(&ap, &bp, &d, a.q, a.r)?)
    } else {
        None
    };
    let v = json!({
        "ac": d.ac, "bc": d.bc, "ba": d.ba, "char_poly": d.char_poly,
        "gamma": d.analysis.gamma.iter().map(|x| finite(*x)).collect::<Vec<_>>(),
        "gamma_limit": d.analysis.gamma_limit.iter().map(|x| finite(*x)).collect::<Vec<_>>(),
        "tau": finite(d.analysis.tau), "stable": d.analysis.stable,
        "sufficient_condition_met": d.analysis.sufficient_condition_met,
        "target_gamma": d.target_gamma, "target_tau": d.target_tau,
        "case": d.case, "method": d.method, "mismatch": d.mismatch,
        "unknowns": d.unknowns, "equations": d.equations,
        "margins": margin_json(&rep.margins), "step": step,
        "roots": cvec(&d.analysis.roots), "diagram": d.analysis.diagram,
        "comparison": comparison, "warnings": d.warnings,
    });
    let p = |c: &[f64]| rounded_poly(c);
    let mut s = format!(
        "CDM design ({}: {})\nAc(s) = {}\nBc(s) = {}\nBa(s) = {}\n{}\nmargins: GM {} dB, PM {} deg; step: rise {} s, settling {} s, overshoot {} %",
        d.case,
        d.method,
        p(&d.ac),
        p(&d.bc),
        p(&d.ba),
        cdm_analysis_text(&d.analysis),
        fmt_opt(rep.margins.gain_margin_db, "inf"),
        fmt_opt(rep.margins.phase_margin_deg, "inf"),
        fmt_opt(r.reference.info.rise_time, "never"),
        fmt_opt(r.reference.info.settling_time, "never"),
        fmt_opt(r.reference.info.overshoot_pct, "-"),
    );
    if let Some(rows) = &comparison {
        s += "\n\ndesign     deg(Ac,Bc)  GM (dB)   PM (deg)   rise (s)   settling (s)  overshoot (%)  roll-off";
        for r in rows {
            s += &format!(
                "\n{:<10} {:<11} {:<9} {:<10} {:<10} {:<13} {:<14} (1/s)^{} x {}",
                r.design,
                format!("{},{}", r.controller_degrees[0], r.controller_degrees[1]),
                fmt_opt(r.gm_db, "inf"),
                fmt_opt(r.pm_deg, "inf"),
                fmt_opt(r.step.rise_time, "never"),
                fmt_opt(r.step.settling_time, "never"),
                fmt_opt(r.step.overshoot_pct, "-"),
                r.rolloff_order,
                fmt(r.rolloff_rad_s)
            );
        }
    }
    for w in &d.warnings {
        s += &format!("\nwarning: {w}");
    }
    Ok(Output::new(v, s))
}
