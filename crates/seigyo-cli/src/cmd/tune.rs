//! `seigyo tune RULE` and `seigyo sweep pole-placement`.

use serde_json::json;

use seigyo::pid::Tuning;
use seigyo::{C64, Tf, freq};
use seigyo_report::text::fmt;

use super::pid::{pid_analysis, structure_of};
use super::{fmt_opt, margin_json, parse_delays, parse_model, parse_numbers, parse_rise};
use crate::args::{
    ChrOvershoot, ChrResponse, OptimalArgs, PlacementArg, PolePlacementArgs, SpecArgs, SweepWhat,
    TableRule, TuneCmd, TuneStep,
};
use crate::output::{Failure, Out, Output, internal, usage};

/// `seigyo tune RULE`: the rule's design, refused if its closed loop is unstable, then the analysis of
/// [`pid_analysis`] with the rule's own lines first.
pub(super) fn tune_cmd(cmd: TuneCmd) -> Out {
    use seigyo::pid::{Rule, kitamori, zn_ultimate};
    let (g, step, t) = match cmd {
        TuneCmd::PolePlacement(a) => return pole_placement_cmd(&a),
        TuneCmd::ZnUltimate { plant, form, step } => {
            let g = nominal(&plant.plant, &[])?;
            let t = zn_ultimate(&g, form.form)?;
            (g, step, t)
        }
        TuneCmd::ZnStep(a) => table(a, Rule::ZnStep)?,
        TuneCmd::Takahashi(a) => table(a, Rule::Takahashi)?,
        TuneCmd::CohenCoon(a) => table(a, Rule::CohenCoon)?,
        TuneCmd::Chr {
            rule,
            chr_response,
            chr_overshoot,
        } => table(
            rule,
            Rule::Chr {
                setpoint: chr_response == ChrResponse::Setpoint,
                overshoot_20: chr_overshoot == ChrOvershoot::Twenty,
            },
        )?,
        TuneCmd::Imc { rule, lambda } => table(rule, Rule::Imc { lambda })?,
        TuneCmd::Simc { rule, tau_c } => table(rule, Rule::Simc { tau_c })?,
        TuneCmd::Amigo(a) => table(a, Rule::Amigo)?,
        TuneCmd::Kitamori {
            plant,
            structure,
            tau,
            alpha,
            step,
        } => {
            let g = nominal(&plant.plant, &[])?;
            let alpha = match &alpha {
                None => None,
                Some(t) => {
                    let v = parse_numbers(t, 4, "--alpha")?;
                    if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                        return Err(usage(format!(
                            "--alpha needs four positive coefficients, got \"{t}\""
                        )));
                    }
                    Some([v[0], v[1], v[2], v[3]])
                }
            };
            let t = kitamori(&g, structure_of(structure, 1.0, 1.0)?, tau, alpha)?;
            (g, step, t)
        }
        TuneCmd::Optimal(a) => {
            // the nominal plant (midpoints of any --uncertain ranges)
            let g = nominal(&a.plant.plant, &a.uncertain)?;
            let t = optimize_cmd(&a, None)?;
            (g, a.step, t)
        }
        TuneCmd::Spec { opt, spec } => {
            let g = nominal(&opt.plant.plant, &opt.uncertain)?;
            let t = optimize_cmd(&opt, Some(&spec))?;
            (g, opt.step, t)
        }
        TuneCmd::Loopshape {
            plant,
            form,
            wc_rad_s,
            pm_deg,
            n,
            step,
        } => {
            let g = nominal(&plant.plant, &[])?;
            let wc = wc_rad_s.ok_or_else(|| {
                usage("loopshape needs --wc-rad-s (the crossover frequency)".into())
            })?;
            let pm = pm_deg
                .ok_or_else(|| usage("loopshape needs --pm-deg (the phase margin)".into()))?;
            let t = seigyo::pid::loopshape(&g, form.form, wc, pm, n)?;
            (g, step, t)
        }
    };
    // every rule's result: an unstable closed loop is an error (exit 1), never a design
    let t = seigyo::pid::check_closed_loop(&g, t)?;
    let st = t.structure;
    if !(step.settling_band > 0.0 && step.settling_band < 1.0) {
        return Err(usage(format!(
            "--settling-band must be in (0, 1), got {}",
            step.settling_band
        )));
    }
    let Output {
        json: analysis,
        text,
    } = pid_analysis(&g, &t.pid, st, step.settling_band, parse_rise(&step.rise)?)?;
    let sf = t.standard;
    let mut v = json!({
        "kp": t.pid.kp, "ki": (t.pid.ki != 0.0).then_some(t.pid.ki), "kd": (t.pid.kd != 0.0).then_some(t.pid.kd),
        "ti": sf.ti, "td": (sf.td != 0.0).then_some(sf.td), "tf": (t.pid.tf != 0.0).then_some(t.pid.tf),
        "structure": st.name(), "method": t.method, "warnings": t.warnings,
        "ultimate_gain": t.ultimate_gain, "ultimate_period_s": t.ultimate_period_s,
        "model": t.model, "optimization": t.optimization,
    });
    if let (Some(o), Some(an)) = (v.as_object_mut(), analysis.as_object()) {
        for (k, x) in an {
            o.entry(k.clone()).or_insert_with(|| x.clone());
        }
    }
    let mut s = format!("{}\n", t.method);
    if let Some(m) = &t.model {
        s += &format!(
            "model: {} ({:?} fit, step RMS error {:.2} %)\n",
            serde_json::to_string(&m.model).map_err(internal)?,
            m.method,
            100.0 * m.step_rms_error
        );
    }
    if let Some(o) = &t.optimization {
        s += &format!(
            "{:?} of the {:?} step = {} after {} evaluations on {} plant(s); all constraints met: {}\n",
            o.criterion,
            o.input,
            fmt(o.objective),
            o.evaluations,
            o.plants,
            if o.all_met { "yes" } else { "NO" }
        );
        for c in &o.constraints {
            s += &format!(
                "  {:<14} limit {:>10}  value {:>10}  {}{}\n",
                c.name,
                fmt(c.limit),
                fmt_opt(c.value, "-"),
                if c.met { "met" } else { "VIOLATED" },
                if c.active { ", active" } else { "" }
            );
        }
    }
    for w in &t.warnings {
        s += &format!("warning: {w}\n");
    }
    if let (Some(ku), Some(tu)) = (t.ultimate_gain, t.ultimate_period_s) {
        s += &format!(
            "ultimate gain {} , ultimate period {} s\n",
            fmt(ku),
            fmt(tu)
        );
    }
    s += &text;
    Ok(Output::new(v, s))
}

/// A table rule on the plant reduced to the rule's model form.
fn table(a: TableRule, r: seigyo::pid::Rule) -> Result<(Tf, TuneStep, Tuning), Failure> {
    let g = nominal(&a.plant.plant, &[])?;
    let t = seigyo::pid::rule(&g, r, a.form.form, a.fit.fit.into())?;
    Ok((g, a.step, t))
}

/// The plants of `--uncertain NAME=LO:HI ...` (see [`seigyo_report::text::uncertain_plants`]).
fn uncertain_plants(expr: &str, specs: &[String]) -> Result<Vec<Tf>, Failure> {
    Ok(seigyo_report::text::uncertain_plants(expr, specs)?)
}

/// The nominal plant: the midpoints of any `--uncertain` ranges.
fn nominal(expr: &str, specs: &[String]) -> Result<Tf, Failure> {
    Ok(uncertain_plants(expr, specs)?.swap_remove(0))
}

/// `tune optimal` (`spec` = `None`) and `tune spec`: the optimised PID over the plants of `--uncertain`.
fn optimize_cmd(a: &OptimalArgs, spec: Option<&SpecArgs>) -> Result<Tuning, Failure> {
    use seigyo::pid::{Problem, Spec};
    let plants = uncertain_plants(&a.plant.plant, &a.uncertain)?;
    let input = a.input;
    let spec = if let Some(sp) = spec {
        let s = Spec {
            overshoot_pct: sp.overshoot_pct,
            rise_time: sp.rise_time,
            settling_time: sp.settling_time,
            pm_deg: sp.pm_deg,
            gm_db: sp.gm_db,
            ms: sp.ms,
            u_max: sp.u_max,
        };
        if s.is_empty() {
            return Err(usage("spec needs at least one of --overshoot-pct, --rise-time, --settling-time, --pm-deg, --gm-db, --ms, --u-max".into()));
        }
        s
    } else {
        Spec::default()
    };
    let structure = structure_of(a.structure, 1.0, 1.0)?;
    let p = Problem {
        plants: &plants,
        form: a.form.form,
        structure,
        n: a.n,
        criterion: a.criterion,
        input,
        spec,
        step: seigyo::time::StepOptions {
            settling_band: a.step.settling_band,
            rise: parse_rise(&a.step.rise)?,
            ..Default::default()
        },
        horizon: None,
        cancel: Default::default(),
    };
    Ok(seigyo::pid::optimize(&p)?)
}

/// One pole of `--poles`: `re`, `re+imj` or `re-imj` (num-complex's `Complex::from_str`, which also takes
/// `i` for `j` and a pure `imj`; it does not trim, and the comma-separated items may have spaces around).
fn parse_pole(t: &str) -> Option<C64> {
    t.trim().parse::<C64>().ok()
}

#[allow(clippy::format_in_format_args)] // the parts are chosen by match arms
fn pole_placement_cmd(a: &PolePlacementArgs) -> Out {
    use seigyo::pid::{pole_placement, pole_placement_at};
    let (plant, placement, pole_hz, pade_order) = (
        a.plant.plant.as_str(),
        a.placement.name(),
        a.pole_hz,
        a.pade_order,
    );
    if !(1..=20).contains(&pade_order) {
        return Err(usage(format!(
            "--pade-order must be between 1 and 20, got {pade_order}"
        )));
    }
    let g = parse_model(plant)?;
    let (d, hz) = match (&a.poles, pole_hz) {
        (Some(list), None) => {
            let poles = list
                .split(',')
                .map(|t| {
                    parse_pole(t).ok_or_else(|| {
                        usage(format!(
                            "--poles expects comma-separated numbers such as -300,-200+150j,-200-150j (rad/s), got \"{t}\""
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            (pole_placement_at(&g, &poles, pade_order)?, None)
        }
        (None, Some(hz)) => {
            if !(hz > 0.0 && hz.is_finite()) {
                return Err(usage(format!(
                    "--pole-hz must be a positive frequency, got {hz}"
                )));
            }
            (
                pole_placement(&g, a.placement, 2.0 * std::f64::consts::PI * hz, pade_order)?,
                Some(hz),
            )
        }
        _ => {
            return Err(usage(
                "give the pole frequency (--pole-hz F with --placement) or the poles (--poles LIST), one of them".into(),
            ));
        }
    };
    let c = seigyo::Tf::rational(
        seigyo::Poly::new(d.num.clone()),
        seigyo::Poly::new(d.den.clone()),
    )?;
    // controller stability: its poles other than the integrator
    let cpoles = seigyo::Poly::new(d.den.clone()).roots()?;
    let controller_stable = cpoles.iter().all(|z| z.re < 0.0 || z.norm() == 0.0);
    let l = match a.filter_hz {
        Some(f) => c.mul(&seigyo::pid::lowpass2(f)?)?.mul(&g)?,
        None => c.mul(&g)?,
    };
    let m = freq::margins(&l)?;
    // the verdict: the roots of the characteristic quasi-polynomial den L + num L (exact delay)
    let chr = seigyo::stability::characteristic_roots(&(l.den() + l.num()), 3)?;
    if !chr.stable {
        return Err(Failure::from(seigyo::Error::Unsupported(format!(
            "no controller: the pole placement on the Padé({pade_order}) model gives C(s) = {c}, whose closed loop with the exact delay is UNSTABLE (rightmost characteristic root at Re s = {} 1/s)",
            fmt(chr.spectral_abscissa)
        ))));
    }
    let v = json!({
        "kp": d.kp, "ki": d.ki, "kd": d.kd, "tau_d": d.tau_d,
        "controller": {"num": d.num, "den": d.den}, "controller_stable": controller_stable,
        "closed_loop_stable": chr.stable, "spectral_abscissa": chr.spectral_abscissa,
        "margins": margin_json(&m), "pade_order": pade_order,
        "pole_hz": hz, "placement": if hz.is_some() { placement } else { "poles" },
        "filter_hz": a.filter_hz,
    });
    let s = format!(
        "pole placement ({}) on a Padé({pade_order}) model{}\n{}\ncontroller stable: {}; closed loop with the exact delay: {} (PM {} deg, GM {} dB)",
        match hz {
            Some(h) => format!("{placement} at {} Hz", fmt(h)),
            None => "given poles".into(),
        },
        match a.filter_hz {
            Some(f) => format!(
                ", analysed with a {} Hz 2nd-order low-pass in series",
                fmt(f)
            ),
            None => String::new(),
        },
        match (d.kp, d.ki, d.kd, d.tau_d) {
            (Some(kp), Some(ki), Some(kd), Some(td)) => format!(
                "Kp = {}, Ki = {}, Kd = {}, tau_d = {}",
                fmt(kp),
                fmt(ki),
                fmt(kd),
                fmt(td)
            ),
            // a model of order other than 2: the controller has no PID form
            _ => format!(
                "C(s) = {c} (order {}: no PID form, the Padé({pade_order}) model has order {})",
                d.den.len() - 1,
                d.den.len() - 1
            ),
        },
        if controller_stable { "yes" } else { "NO" },
        format!(
            "stable, rightmost characteristic root at Re s = {}",
            fmt(chr.spectral_abscissa)
        ),
        fmt_opt(m.phase_margin_deg, "inf"),
        fmt_opt(m.gain_margin_db, "inf")
    );
    Ok(Output::new(v, s))
}

pub(super) fn sweep_cmd(
    what: SweepWhat,
    plant: &str,
    placement: PlacementArg,
    (from, to, step): (f64, f64, f64),
    delays: Option<&str>,
    filter_hz: Option<f64>,
) -> Out {
    use seigyo::pid::{Placement, pole_placement_delay_sweep, pole_placement_sweep};
    let SweepWhat::PolePlacement = what;
    let pl: Placement = placement;
    let placement = placement.name();
    if !(from > 0.0 && to > from && step > 0.0 && (to - from) / step <= 1e6) {
        return Err(usage(format!(
            "need 0 < --from-hz < --to-hz and 0 < --step-hz (at most 1e6 points), got {from}, {to}, {step}"
        )));
    }
    // Bounded work: the designs are frequencies x (1 + delays); the product is limited, not each factor.
    // 2e4 designs take about 4 s in a debug build here (0.2 ms each): the limit is about a minute's work.
    const MAX_DESIGNS: f64 = 2e5;
    let taus = delays.map(|d| parse_delays(d, 1000)).transpose()?;
    let freqs = ((to - from) / step).floor() + 1.0;
    let designs = freqs * (1 + taus.as_ref().map_or(0, Vec::len)) as f64;
    if designs > MAX_DESIGNS {
        return Err(usage(format!(
            "the sweep would make {} designs ({} frequencies x (1 + {} delays)); at most {} are made: use a \
             larger --step-hz or fewer delays",
            fmt(designs),
            fmt(freqs),
            taus.as_ref().map_or(0, Vec::len),
            fmt(MAX_DESIGNS)
        )));
    }
    let g = parse_model(plant)?;
    let filter = filter_hz.map(seigyo::pid::lowpass2).transpose()?;
    let sw = pole_placement_sweep(&g, pl, (from, to, step), 2, filter.as_ref())?;
    let per_delay = match &taus {
        None => None,
        Some(taus) => Some(pole_placement_delay_sweep(&g, pl, from, to, step, 2, taus)?),
    };
    let mut v = serde_json::to_value(&sw).map_err(internal)?;
    v["filter_hz"] = json!(filter_hz);
    v["delays"] = serde_json::to_value(&per_delay).map_err(internal)?;
    let list = |v: &[f64]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", ")
        }
    };
    let mut s = format!(
        "pole-placement sweep ({placement}), {} to {} Hz in {} Hz steps\n",
        fmt(from),
        fmt(to),
        fmt(step)
    );
    s += &format!("asymptote (d1 = 0): {} Hz\n", list(&sw.limits.asymptote_hz));
    for (name, k) in ["Kp", "Ki", "Kd", "tau_d"].iter().zip(0..4) {
        s += &format!(
            "{name} = 0 at: {} Hz\n",
            list(&sw.limits.sign_changes_hz[k])
        );
    }
    let intervals = |iv: &[[f64; 2]]| {
        if iv.is_empty() {
            "nowhere".to_string()
        } else {
            iv.iter()
                .map(|[a, b]| format!("{} to {} Hz", fmt(*a), fmt(*b)))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    s += &format!("all four positive: {}", intervals(&sw.limits.admissible_hz));
    if let Some(ls) = &per_delay {
        s += "\ndelay (s)   asymptote (Hz)   admissible (Hz)";
        for l in ls {
            s += &format!(
                "\n{:<11} {:<16} {}",
                fmt(l.delay_s),
                list(&l.limits.asymptote_hz),
                intervals(&l.limits.admissible_hz)
            );
        }
    }
    Ok(Output::new(v, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The forms `--poles` documents and the tests use, with the values written out by hand; and what is
    /// refused (a real part with a sign but no imaginary unit, words, nothing).
    #[test]
    fn poles_parse_as_written() {
        for (t, re, im) in [
            ("-300", -300.0, 0.0),
            (" -200+150j", -200.0, 150.0),
            ("-200-150j ", -200.0, -150.0),
            ("-1.5e2+2.5e-1j", -150.0, 0.25),
            ("-1e+2-3E-1i", -100.0, -0.3),
            ("4", 4.0, 0.0),
        ] {
            assert_eq!(parse_pole(t), Some(C64::new(re, im)), "{t}");
        }
        for t in ["x", "1+2", "", "-1--2j", "1+j2"] {
            assert_eq!(parse_pole(t), None, "{t}");
        }
    }
}
