//! The objective and the constraints of one design: the gains from the search coordinates, the start
//! design, the simulated quantities of a design on a plant ([`evaluate`]), and the specification's
//! bounds as COBYLA constraints.

use super::*;

pub(super) const POINTS: usize = 400;

pub(super) fn build(form: Form, n: Option<f64>, x: &[f64]) -> Pid {
    let kp = x[0].exp();
    let ki = x[1].exp();
    let kd = if form == Form::Pid { x[2].exp() } else { 0.0 };
    let tf = match n {
        Some(n) if kd > 0.0 => kd / kp / n,
        _ => 0.0,
    };
    Pid { kp, ki, kd, tf }
}

/// The start: AMIGO on the plant or its FOPTD fit, else Ziegler–Nichols ultimate sensitivity.
pub(super) fn start_design(g: &Tf, form: Form) -> Result<Pid> {
    let f = if form == Form::Pid {
        Form::Pid
    } else {
        Form::Pi
    };
    crate::pid::rule(g, crate::pid::Rule::Amigo, f, FitMethod::Step)
        .or_else(|e| {
            if e.is_cancelled() {
                Err(e)
            } else {
                crate::pid::zn_ultimate(g, f)
            }
        })
        .map(|t| t.pid)
        .map_err(|e| {
            if e.is_cancelled() {
                return e;
            }
            Error::Unsupported(format!(
                "no start design for the optimisation (AMIGO and Ziegler-Nichols both fail: {e})"
            ))
        })
}

/// The simulated quantities of one design on one plant.
pub(super) struct Eval {
    pub(super) stable: bool,
    pub(super) objective: f64,
    pub(super) overshoot_pct: f64,
    pub(super) rise_time: Option<f64>,
    /// Largest |y - 1| after the settling specification, relative to the band.
    pub(super) settle_excess: f64,
    pub(super) u_max: f64,
    pub(super) pm_deg: f64,
    pub(super) gm_db: f64,
    pub(super) ms: f64,
}

pub(super) fn integral(c: Criterion, t: &[f64], e: &[f64]) -> f64 {
    let f = |i: usize| match c {
        Criterion::Iae => e[i].abs(),
        Criterion::Ise => e[i] * e[i],
        Criterion::Itae => t[i] * e[i].abs(),
    };
    (1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (f(i) + f(i - 1)))
        .sum()
}

pub(super) fn evaluate(
    g: &Tf,
    pid: &Pid,
    p: &Problem<'_>,
    t: &[f64],
    need_response: bool,
    need_freq: bool,
) -> Result<Eval> {
    let lp = loops(g, pid, p.structure)?;
    let bad = Eval {
        stable: false,
        objective: f64::INFINITY,
        overshoot_pct: f64::INFINITY,
        rise_time: None,
        settle_excess: f64::INFINITY,
        u_max: f64::INFINITY,
        pm_deg: -180.0,
        gm_db: -100.0,
        ms: f64::INFINITY,
    };
    let (stable, pm, gm) = if need_freq && (p.spec.pm_deg.is_some() || p.spec.gm_db.is_some()) {
        let m = crate::freq::margins(&lp.open_loop)?;
        (
            m.closed_loop_stable,
            m.phase_margin_deg.unwrap_or(180.0),
            m.gain_margin_db.unwrap_or(100.0),
        )
    } else {
        (
            crate::freq::nyquist_stability(&lp.open_loop)?.stable,
            180.0,
            100.0,
        )
    };
    if !stable {
        return Ok(bad);
    }
    let ms = if need_freq && p.spec.ms.is_some() {
        crate::freq::sensitivity(&lp.open_loop, None)?.ms
    } else {
        1.0
    };
    let mut ev = Eval {
        stable,
        objective: 0.0,
        overshoot_pct: 0.0,
        rise_time: None,
        settle_excess: 0.0,
        u_max: 0.0,
        pm_deg: pm,
        gm_db: gm,
        ms,
    };
    let h_max = Some(t[t.len() - 1] / 500.0);
    let r = if need_response || p.input == StepInput::Reference {
        Some(simulate(&lp.reference, &Input::Step, t, h_max)?)
    } else {
        None
    };
    ev.objective = match p.input {
        StepInput::Reference => match &r {
            Some(r) => {
                let e: Vec<f64> = r.y.iter().map(|v| 1.0 - v).collect();
                integral(p.criterion, t, &e)
            }
            // simulated above for every reference-step criterion
            None => f64::INFINITY,
        },
        StepInput::Disturbance => {
            let d = simulate(&lp.disturbance, &Input::Step, t, h_max)?;
            integral(p.criterion, t, &d.y)
        }
    };
    if let Some(r) = &r {
        // the metrics of `step_info`: crossings interpolated and the peak refined on the dense solution,
        // so that the constraints see what the final report sees
        let info = crate::time::step_info(r, Some(1.0), true, &p.step);
        ev.overshoot_pct = info.overshoot_pct.unwrap_or(0.0);
        ev.rise_time = info.rise_time;
        if let Some(ts) = p.spec.settling_time {
            let band = p.step.settling_band;
            let mut worst = (r.eval(ts) - 1.0).abs();
            for (ti, yi) in t.iter().zip(&r.y) {
                if *ti >= ts {
                    worst = worst.max((yi - 1.0).abs());
                }
            }
            ev.settle_excess = worst / band;
        }
        if p.spec.u_max.is_some() {
            if !lp.control.is_proper() {
                return Err(Error::Unsupported(
                    "a control-effort limit needs a proper control signal: give a derivative filter (N)"
                        .into(),
                ));
            }
            let u = simulate(&lp.control, &Input::Step, t, h_max)?;
            ev.u_max = u.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        }
    }
    Ok(ev)
}

/// The specification as bounds `(name, limit, upper, scale)` in a fixed order (`upper`: the value must stay
/// below the limit).
pub(super) fn bounds(s: &Spec) -> Vec<(&'static str, f64, bool, f64)> {
    let mut v = Vec::new();
    let mut add = |name, x: Option<f64>, upper, scale: fn(f64) -> f64| {
        if let Some(x) = x {
            v.push((name, x, upper, scale(x)));
        }
    };
    add("overshoot_pct", s.overshoot_pct, true, |x| x.max(1.0));
    add("rise_time", s.rise_time, true, |x| x);
    add("settling_time", s.settling_time, true, |x| x);
    add("pm_deg", s.pm_deg, false, |x| x.abs().max(1.0));
    add("gm_db", s.gm_db, false, |x| x.abs().max(1.0));
    add("ms", s.ms, true, |x| x);
    add("u_max", s.u_max, true, |x| x);
    v
}

/// The slack of a bound relative to its scale: `>= 0` when met, `-1` when the value is undefined.
pub(super) fn slack(
    (_, limit, upper, scale): (&'static str, f64, bool, f64),
    value: Option<f64>,
) -> f64 {
    match value {
        Some(v) if upper => (limit - v) / scale,
        Some(v) => (v - limit) / scale,
        None => -1.0,
    }
}

/// Constraint values `c >= 0` when met, scaled to be comparable (relative to their bounds). The settling
/// time is enforced as an envelope (`|y - 1| <= band` after it), which is continuous in the gains.
pub(super) fn constraint_values(p: &Problem<'_>, e: &Eval, out: &mut Vec<f64>) {
    for b in bounds(&p.spec) {
        out.push(if !e.stable {
            -1.0
        } else {
            match b.0 {
                "overshoot_pct" => slack(b, Some(e.overshoot_pct)),
                "rise_time" => slack(b, e.rise_time),
                "settling_time" => 1.0 - e.settle_excess,
                "pm_deg" => slack(b, Some(e.pm_deg)),
                "gm_db" => slack(b, Some(e.gm_db)),
                "ms" => slack(b, Some(e.ms)),
                _ => slack(b, Some(e.u_max)),
            }
        });
    }
}

pub(super) fn count_constraints(s: &Spec) -> usize {
    bounds(s).len()
}
