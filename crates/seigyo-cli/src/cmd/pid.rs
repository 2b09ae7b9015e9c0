//! `seigyo pid`: a given PID around a plant, and the analysis every tuning rule ends with.

use serde_json::json;

use seigyo::C64;
use seigyo_report::text::fmt;

use super::{fmt_c, fmt_opt, margin_json, parse_model};
use crate::args::StructureArg;
use crate::output::{Failure, Out, Output, internal, usage};

/// The gains of `seigyo pid`: the parallel form (`kp`, `ki`, `kd`, `tf`) or the standard one (`kp` as K,
/// `ti`, `td`, `n`).
pub(super) struct PidArgs {
    pub(super) kp: f64,
    pub(super) ki: Option<f64>,
    pub(super) kd: Option<f64>,
    pub(super) tf: Option<f64>,
    pub(super) ti: Option<f64>,
    pub(super) td: Option<f64>,
    pub(super) n: Option<f64>,
}

pub(super) fn build_pid(a: &PidArgs) -> Result<seigyo::pid::Pid, Failure> {
    use seigyo::pid::{Pid, StandardForm};
    let parallel = a.ki.is_some() || a.kd.is_some() || a.tf.is_some();
    let standard = a.ti.is_some() || a.td.is_some() || a.n.is_some();
    if parallel && standard {
        return Err(usage("give the parallel form (--kp --ki --kd [--tf]) or the standard form (--kp --ti --td [--n]), not both".into()));
    }
    Ok(if standard {
        Pid::from_standard(StandardForm {
            k: a.kp,
            ti: a.ti,
            td: a.td.unwrap_or(0.0),
            n: a.n,
        })?
    } else {
        Pid::new(
            a.kp,
            a.ki.unwrap_or(0.0),
            a.kd.unwrap_or(0.0),
            a.tf.unwrap_or(0.0),
        )?
    })
}

pub(super) fn structure_of(
    s: StructureArg,
    b: f64,
    c: f64,
) -> Result<seigyo::pid::Structure, Failure> {
    use seigyo::pid::Structure;
    Ok(match s {
        StructureArg::Pid => Structure::Pid,
        StructureArg::PiD => Structure::PiD,
        StructureArg::IPd => Structure::IPd,
        StructureArg::TwoDof => {
            if !(b.is_finite() && c.is_finite()) {
                return Err(usage("--b and --c must be finite".into()));
            }
            Structure::TwoDof { b, c }
        }
    })
}

/// The analysis of a PID loop (computed by `seigyo::pid::analyze`): margins, reference and disturbance
/// steps, closed-loop roots, forms.
pub(super) fn pid_analysis(
    g: &seigyo::Tf,
    pid: &seigyo::pid::Pid,
    st: seigyo::pid::Structure,
    band: f64,
    rise: (f64, f64),
) -> Out {
    let opts = seigyo::time::StepOptions {
        settling_band: band,
        rise,
        ..Default::default()
    };
    let a = seigyo::pid::analyze(g, pid, st, &opts, 1000)?;
    let resp = super::responses(&a)?;
    let (m, r, d, roots) = (
        &a.margins,
        &resp.reference,
        &resp.disturbance,
        &a.characteristic,
    );
    let mut step = serde_json::to_value(&r.info).map_err(internal)?;
    step["t"] = json!(r.response.t);
    step["y"] = json!(r.response.y);
    if let Some(u) = &resp.control {
        step["u"] = json!(u);
    }
    let mut dist = serde_json::to_value(&d.info).map_err(internal)?;
    dist["t"] = json!(d.response.t);
    dist["y"] = json!(d.response.y);
    let v = json!({
        "controller": {"parallel": pid, "standard": pid.standard(), "series": pid.series()},
        "structure": st,
        "margins": margin_json(m),
        "step": step,
        "disturbance_step": dist,
        "roots": serde_json::to_value(roots).map_err(internal)?,
    });
    let sf = pid.standard();
    let mut s = format!(
        "controller: kp = {}, ki = {}, kd = {}, tf = {}  (K = {}, Ti = {}, Td = {})\n",
        fmt(pid.kp),
        fmt(pid.ki),
        fmt(pid.kd),
        fmt(pid.tf),
        fmt(sf.k),
        fmt_opt(sf.ti, "inf"),
        fmt(sf.td)
    );
    s += &format!(
        "margins:    GM {} dB at {} rad/s, PM {} deg at {} rad/s, DM {} s, closed loop {}\n",
        fmt_opt(m.gain_margin_db, "inf"),
        fmt_opt(m.phase_crossover_rad_s, "-"),
        fmt_opt(m.phase_margin_deg, "inf"),
        fmt_opt(m.gain_crossover_rad_s, "-"),
        fmt_opt(m.delay_margin_s, "inf"),
        if m.closed_loop_stable {
            "stable"
        } else {
            "NOT stable"
        }
    );
    s += &format!(
        "reference:  rise {} s, settling {} s, overshoot {} %\n",
        fmt_opt(r.info.rise_time, "never"),
        fmt_opt(r.info.settling_time, "never"),
        fmt_opt(r.info.overshoot_pct, "-")
    );
    s += &format!(
        "disturbance: peak {} at {} s, IAE {}\n",
        fmt_opt(d.info.peak, "-"),
        fmt_opt(d.info.peak_time, "-"),
        fmt_opt(d.info.iae, "-")
    );
    s += &format!(
        "rightmost closed-loop root: {}",
        roots
            .roots
            .first()
            .map(|z| fmt_c(&C64::new(z.re, z.im)))
            .unwrap_or_else(|| "-".into())
    );
    Ok(Output::new(v, s))
}

pub(super) fn pid_cmd(
    plant: &str,
    a: PidArgs,
    structure: StructureArg,
    b: f64,
    c: f64,
    band: f64,
) -> Out {
    if !(band > 0.0 && band < 1.0) {
        return Err(usage(format!(
            "--settling-band must be in (0, 1), got {band}"
        )));
    }
    let g = parse_model(plant)?;
    let pid = build_pid(&a)?;
    let st = structure_of(structure, b, c)?;
    pid_analysis(&g, &pid, st, band, (0.1, 0.9))
}
