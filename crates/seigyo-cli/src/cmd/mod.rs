//! The commands, by topic. Each returns one [`Output`] (its JSON and its text) or a [`Failure`]; `main`
//! prints it and `output` decides the exit code. No control theory is computed here: the commands call the
//! core (`seigyo`) and the report crate, check the command line's values, and format the results.

mod analysis;
mod cdm;
mod design;
mod discrete;
mod export;
mod frd;
mod ident;
mod method;
mod model;
mod pid;
mod plot;
mod robust;
mod smith;
pub mod studio;
mod tune;

use serde_json::{Value, json};

use seigyo::freq::{self, Margins};
use seigyo::serde_util::ReIm;
use seigyo::{C64, Tf, expr};
use seigyo_report::text::fmt;

use crate::args::{CdmCmd, Cmd, IdentCmd, Range};
use crate::output::{Failure, Kind, Out, usage};

/// Runs one command (all but `studio`, which serves until stopped: see [`studio::run`]).
pub fn run(cmd: Cmd) -> Out {
    match cmd {
        Cmd::Model { expr, ts: Some(ts) } => discrete::discrete_model(&expr, ts),
        Cmd::Model { expr, ts: None } => model::model(&expr),
        Cmd::Bode {
            expr,
            range,
            ts: Some(ts),
        } => discrete::discrete_bode(&expr, &range, ts),
        Cmd::Bode {
            expr,
            range,
            ts: None,
        } => model::bode(&expr, &range),
        Cmd::Nyquist { expr, range } => model::nyquist(&expr, &range),
        Cmd::Margin {
            expr,
            ts,
            controller,
            open_loop_stable,
        } => match (frd::is_frd_arg(&expr), ts) {
            (true, Some(_)) => Err(usage(
                "--ts: an FRD file is continuous-time data (rad/s); margins of sampled data are not supported"
                    .into(),
            )),
            (true, None) => frd::margin(&expr, controller.as_deref(), open_loop_stable),
            (false, _) if open_loop_stable => Err(usage(
                "--open-loop-stable is for an FRD file: a model's open-loop poles are known".into(),
            )),
            (false, Some(_)) if controller.is_some() => Err(usage(
                "--controller is not supported with --ts: write the discrete loop C*G as one expression".into(),
            )),
            (false, Some(ts)) => discrete::discrete_margin(&expr, ts),
            (false, None) => analysis::margin(&expr, controller.as_deref()),
        },
        Cmd::Sensitivity { expr, range } => analysis::sensitivity(&expr, &range),
        Cmd::Routh { poly } => analysis::routh_cmd(&poly),
        Cmd::Step {
            expr,
            points,
            ts: Some(ts),
            t_final,
            settling_band,
            rise,
            controller: None,
            disturbance,
            algorithm,
            saturation,
            dead_zone,
            rate_limit,
            backlash,
            quantizer,
        } => {
            // The discrete step has no horizon, band, rise, loop, disturbance or actuator options: refuse
            // them rather than ignore them (issue 13 item 11).
            let mut given = Vec::new();
            if t_final.is_some() {
                given.push("--t-final");
            }
            if settling_band != 0.02 {
                given.push("--settling-band");
            }
            if rise != "0.1,0.9" {
                given.push("--rise");
            }
            if disturbance {
                given.push("--disturbance");
            }
            for (flag, on) in [
                ("--algorithm", algorithm.is_some()),
                ("--saturation", saturation.is_some()),
                ("--dead-zone", dead_zone.is_some()),
                ("--rate-limit", rate_limit.is_some()),
                ("--backlash", backlash.is_some()),
                ("--quantizer", quantizer.is_some()),
            ] {
                if on {
                    given.push(flag);
                }
            }
            if !given.is_empty() {
                return Err(usage(format!(
                    "step --ts without --controller (a discrete model in z) does not take {}: use --points \
                     for the number of samples; with --controller C, --ts T runs the PID C as a digital controller",
                    given.join(", ")
                )));
            }
            discrete::discrete_step(&expr, ts, points)
        }
        Cmd::Step {
            expr,
            t_final,
            points,
            settling_band,
            rise,
            controller,
            disturbance,
            ts,
            algorithm,
            saturation,
            dead_zone,
            rate_limit,
            backlash,
            quantizer,
        } => analysis::step_cmd(analysis::StepArgs {
            expr,
            t_final,
            points,
            band: settling_band,
            rise,
            controller,
            disturbance,
            ts,
            algorithm,
            actuator: analysis::ActuatorArgs {
                saturation,
                dead_zone,
                rate_limit,
                backlash,
                quantizer,
            },
        }),
        Cmd::Impulse {
            expr,
            t_final,
            points,
        } => analysis::impulse_cmd(&expr, t_final, points),
        Cmd::Lsim { expr, input } => analysis::lsim_cmd(&expr, &input),
        Cmd::Pade {
            expr,
            delay,
            num,
            den,
            order,
        } => model::pade_cmd(expr.as_deref(), delay, num, den, order),
        Cmd::Series { expr, terms } => model::series_cmd(&expr, terms),
        Cmd::Lyap { a, q, discrete } => robust::lyap_cmd(&a, &q, discrete),
        Cmd::Sylvester { a, b, c } => robust::sylvester_cmd(&a, &b, &c),
        Cmd::Care { a, b, q, r } => robust::care_cmd(&a, &b, &q, r.as_deref()),
        Cmd::Dare { a, b, q, r } => robust::dare_cmd(&a, &b, &q, r.as_deref()),
        Cmd::Lqr { a, b, q, r, n, ts } => {
            robust::lqr_cmd(&a, &b, &q, r.as_deref(), n.as_deref(), ts)
        }
        Cmd::Norm { model, kind } => robust::norm_cmd(&model, kind),
        Cmd::Balred {
            model,
            order,
            method,
        } => robust::balred_cmd(&model, order, method),
        Cmd::Hinfsyn { file, out } => robust::hinfsyn_cmd(&file, out.as_deref()),
        Cmd::Pidq { file, out } => robust::pidq_cmd(&file, out.as_deref()),
        Cmd::Sweep {
            what,
            plant,
            placement,
            from_hz,
            to_hz,
            step_hz,
            delays,
            filter_hz,
        } => tune::sweep_cmd(
            what,
            &plant,
            placement,
            (from_hz, to_hz, step_hz),
            delays.as_deref(),
            filter_hz,
        ),
        Cmd::Pid {
            plant,
            kp,
            ki,
            kd,
            tf,
            ti,
            td,
            n,
            structure,
            b,
            c,
            settling_band,
        } => pid::pid_cmd(
            &plant,
            pid::PidArgs {
                kp,
                ki,
                kd,
                tf,
                ti,
                td,
                n,
            },
            structure,
            b,
            c,
            settling_band,
        ),
        Cmd::Smith {
            plant,
            controller,
            imc_lambda,
            model,
            filter,
            settling_band,
        } => smith::smith_cmd(
            &plant,
            controller.as_deref(),
            imc_lambda,
            model.as_deref(),
            filter.as_deref(),
            settling_band,
        ),
        Cmd::Cdm {
            action: CdmCmd::Analyze { poly },
        } => cdm::cdm_analyze_cmd(&poly),
        Cmd::Cdm {
            action: CdmCmd::Design(a),
        } => cdm::cdm_design_cmd(&a),
        Cmd::Plot {
            kind,
            expr,
            out,
            range,
            t_final,
            settling_band,
            size,
            placement,
            delays,
            controller,
            compare,
        } => plot::plot_cmd(
            kind,
            &expr,
            &out,
            &range,
            (t_final, settling_band),
            size.as_deref(),
            (placement, &delays, controller.as_deref()),
            &compare,
        ),
        Cmd::Studio { .. } => Err(usage("studio runs from main".into())),
        Cmd::Design { file, out } => design::run(&file, &out),
        Cmd::Sim { file, out } => design::run_sim(&file, &out),
        Cmd::Ident {
            cmd: IdentCmd::Frd(a),
        } => ident::frd_cmd(&a),
        Cmd::Ident {
            cmd: IdentCmd::Fit(a),
        } => ident::fit_cmd(&a),
        Cmd::Ident {
            cmd: IdentCmd::Rls(a),
        } => ident::rls_cmd(&a),
        Cmd::Excite { cmd } => ident::excite_cmd(&cmd),
        Cmd::Relay(a) => ident::relay_cmd(&a),
        Cmd::Method {
            method,
            plant,
            params,
            settling_band,
            rise,
        } => method::run(method, &plant, &params, settling_band, &rise),
        Cmd::Tune { rule } => tune::tune_cmd(rule),
        Cmd::Export {
            expr,
            pid,
            ts,
            method,
            prewarp_rad_s,
            discrete,
            algorithm,
            limits,
            scalar,
            out,
        } => export::export_cmd(export::ExportArgs {
            expr,
            pid,
            ts,
            method,
            prewarp_rad_s,
            discrete,
            algorithm,
            limits,
            scalar,
            out,
        }),
        Cmd::C2d {
            expr,
            a,
            b,
            c,
            d,
            scaling,
            ts,
            method,
            prewarp_rad_s,
            fractional,
        } => match (expr, a) {
            (Some(e), None) => discrete::c2d_cmd(&e, ts, method, prewarp_rad_s, fractional),
            (None, Some(a)) => discrete::c2d_ss_cmd(
                &a,
                b.as_deref(),
                c.as_deref(),
                d.as_deref(),
                ts,
                method,
                prewarp_rad_s,
                scaling,
            ),
            (Some(_), Some(_)) => Err(usage(
                "give either EXPR or --a/--b/--c/--d, not both".into(),
            )),
            (None, None) => Err(usage(
                "give a model EXPR or a state-space model --a A --b B --c C [--d D]".into(),
            )),
        },
        Cmd::D2c {
            expr,
            ts,
            method,
            prewarp_rad_s,
        } => discrete::d2c_cmd(&expr, ts, method, prewarp_rad_s),
        Cmd::Roots { expr, count } => analysis::roots_cmd(&expr, count),
    }
}

/// A model expression. An argument ending in `.json` names an FRD file, which only `margin` and `plot
/// bode|nyquist` read: elsewhere it is refused with that said; an argument that is not an expression but
/// names an existing file says that FRD files end in `.json`.
fn parse_model(e: &str) -> Result<Tf, Failure> {
    if frd::is_frd_arg(e) {
        return Err(usage(format!(
            "\"{e}\" names an FRD file (it ends in .json): frequency-response data are read by `margin`, \
             `plot bode`, `plot nyquist` and `ident fit`; here a model expression is needed"
        )));
    }
    expr::parse(e).map_err(|err| {
        if std::path::Path::new(e).is_file() {
            Failure::from(err.context(&format!(
                "\"{e}\" is a file but neither an FRD file (those are named *.json) nor an expression"
            )))
        } else {
            Failure::from(err)
        }
    })
}

fn grid(g: &Tf, r: &Range) -> Result<Vec<f64>, Failure> {
    let k = if r.hz {
        2.0 * std::f64::consts::PI
    } else {
        1.0
    };
    for (name, v) in [("--w-min", r.w_min), ("--w-max", r.w_max)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(usage(format!(
                    "{name} must be a positive finite frequency, got {v}"
                )));
            }
        }
    }
    if let Some(n) = r.points {
        if !(2..=1_000_000).contains(&n) {
            return Err(usage(format!(
                "--points must be between 2 and 1000000, got {n}"
            )));
        }
    }
    let (dlo, dhi) = freq::default_range(g);
    let lo = r.w_min.map(|v| v * k).unwrap_or(dlo);
    let hi = r.w_max.map(|v| v * k).unwrap_or(dhi.max(lo * 10.0));
    if hi <= lo {
        return Err(usage(format!(
            "--w-max ({}) must exceed --w-min ({})",
            hi / k,
            lo / k
        )));
    }
    Ok(match r.points {
        Some(n) => freq::logspace(lo, hi, n),
        None => freq::grid_between(g, lo, hi),
    })
}

fn fmt_opt(x: Option<f64>, none: &str) -> String {
    x.map(fmt).unwrap_or_else(|| none.into())
}

fn fmt_c(z: &C64) -> String {
    if z.im == 0.0 {
        fmt(z.re)
    } else {
        format!(
            "{} {} {}j",
            fmt(z.re),
            if z.im < 0.0 { '-' } else { '+' },
            fmt(z.im.abs())
        )
    }
}

fn cvec(v: &[C64]) -> Value {
    Value::Array(
        v.iter()
            .map(|z| serde_json::to_value(ReIm(*z)).unwrap_or(Value::Null))
            .collect(),
    )
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn stability_text(st: &freq::NyquistStability) -> String {
    let mut s = format!(
        "Nyquist: P = {} open-loop RHP poles, N = {} clockwise encirclements of -1, Z = {} -> closed loop {}",
        st.open_loop_rhp_poles,
        st.encirclements_cw,
        st.closed_loop_rhp_poles
            .map(|z| z.to_string())
            .unwrap_or_else(|| "undefined".into()),
        if st.stable { "stable" } else { "NOT stable" }
    );
    if let Some(r) = &st.reason {
        s += &format!("\n  ({r})");
    }
    s
}

fn margin_json(m: &Margins) -> Value {
    serde_json::to_value(m).unwrap_or(Value::Null)
}

fn parse_rise(r: &str) -> Result<(f64, f64), Failure> {
    let parts: Vec<&str> = r.split(',').map(str::trim).collect();
    let bad = || {
        usage(format!(
            "--rise expects LO,HI as two fractions such as 0.1,0.9, got \"{r}\""
        ))
    };
    if parts.len() != 2 {
        return Err(bad());
    }
    let lo: f64 = parts[0].parse().map_err(|_| bad())?;
    let hi: f64 = parts[1].parse().map_err(|_| bad())?;
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(bad());
    }
    Ok((lo, hi))
}

fn check_points(points: usize) -> Result<(), Failure> {
    if !(2..=1_000_000).contains(&points) {
        return Err(usage(format!(
            "--points must be between 2 and 1000000, got {points}"
        )));
    }
    Ok(())
}

fn check_t_final(t: Option<f64>) -> Result<(), Failure> {
    if let Some(t) = t {
        if !(t.is_finite() && t > 0.0) {
            return Err(usage(format!(
                "--t-final must be a positive time in seconds, got {t}"
            )));
        }
    }
    Ok(())
}

fn samples_text(t: &[f64], y: &[f64]) -> String {
    let mut s = format!("{:>14} {:>16}\n", "t [s]", "y");
    for (a, b) in t.iter().zip(y.iter()) {
        s += &format!("{:>14} {:>16}\n", fmt(*a), fmt(*b));
    }
    s.trim_end().to_string()
}

/// A response with a non-finite sample is no answer (exit 1): it is refused, never printed as `nan`.
fn check_samples(t: &[f64], y: &[f64]) -> Result<(), Failure> {
    match t.iter().zip(y).find(|(_, y)| !y.is_finite()) {
        None => Ok(()),
        Some((t, _)) => Err(Failure::new(
            Kind::Numerical,
            format!(
                "the response is not finite from t = {} s on (an intermediate value left the range of f64): \
                 scale the model's gain or time unit",
                fmt(*t)
            ),
        )),
    }
}

fn check_ts(ts: f64) -> Result<(), Failure> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(usage(format!(
            "--ts must be a positive sample time in seconds, got {ts}"
        )));
    }
    Ok(())
}

fn parse_numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>, Failure> {
    let v: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            usage(format!(
                "{what} expects {n} comma-separated numbers, got \"{text}\""
            ))
        })?;
    if v.len() != n || v.iter().any(|x| x.is_nan()) {
        return Err(usage(format!(
            "{what} expects {n} comma-separated numbers, got \"{text}\""
        )));
    }
    Ok(v)
}

/// `--delays LO:HI:STEP` (s): the delays `LO, LO + STEP, ...` up to `HI`, at most `max` of them.
fn parse_delays(text: &str, max: usize) -> Result<Vec<f64>, Failure> {
    let bad = || {
        usage(format!(
            "--delays expects LO:HI:STEP in seconds with 0 < LO <= HI and STEP > 0 (at most {max} delays), got \"{text}\""
        ))
    };
    let v: Vec<f64> = text
        .split(':')
        .map(|t| t.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if v.len() != 3
        || !(v[0] > 0.0 && v[1] >= v[0] && v[2] > 0.0 && (v[1] - v[0]) / v[2] <= max as f64)
    {
        return Err(bad());
    }
    let n = ((v[1] - v[0]) / v[2] + 1e-9).floor() as usize + 1;
    Ok((0..n).map(|k| v[0] + k as f64 * v[2]).collect())
}

fn parse_discrete(e: &str, ts: f64) -> Result<seigyo::discrete::DiscreteTf, Failure> {
    check_ts(ts)?;
    let (n, d) = seigyo::expr::parse_z(e)?;
    if !n.is_zero() && n.degree() > d.degree() {
        return Err(usage(format!(
            "\"{e}\" is not causal: the numerator's degree in z exceeds the denominator's"
        )));
    }
    Ok(seigyo::discrete::DiscreteTf::new(n, d, ts)?)
}

/// The time series of an analysis that asked for them ([`seigyo::design::AnalysisOptions::responses`]);
/// their absence is the analysis's step problem (a loop whose responses could not be simulated).
pub(super) fn responses(
    a: &seigyo::design::LoopAnalysis,
) -> Result<&seigyo::design::LoopResponses, crate::output::Failure> {
    a.responses.as_ref().ok_or_else(|| {
        crate::output::Failure::from(match &a.step_error {
            Some(seigyo::design::StepProblem::Failed(e)) => e.clone(),
            _ => seigyo::Error::Numerical(
                "the loop's responses could not be simulated (it is not stable)".into(),
            ),
        })
    })
}
