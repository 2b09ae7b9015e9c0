//! Loop and response analysis: margins, sensitivity, Routh, step/impulse/lsim responses, characteristic roots.

use serde_json::{Value, json};

use seigyo::{expr, freq, routh};
use seigyo_report::text::fmt;

use super::{
    check_points, check_samples, check_t_final, finite, fmt_c, fmt_opt, grid, margin_json,
    parse_model, parse_rise, samples_text, stability_text,
};
use crate::args::Range;
use crate::output::{Failure, Out, Output, internal, unstable, usage};

pub(super) fn margin(e: &str) -> Out {
    let g = parse_model(e)?;
    let m = freq::margins(&g)?;
    let v = margin_json(&m);
    let mut s = String::new();
    s += &format!("loop:            {g}\n");
    s += &format!(
        "gain margin:     {} ({} dB) at {} rad/s\n",
        fmt_opt(m.gain_margin, "inf"),
        fmt_opt(m.gain_margin_db, "inf"),
        fmt_opt(m.phase_crossover_rad_s, "-")
    );
    s += &format!(
        "phase margin:    {} deg at {} rad/s\n",
        fmt_opt(m.phase_margin_deg, "inf"),
        fmt_opt(m.gain_crossover_rad_s, "-")
    );
    s += &format!("delay margin:    {} s\n", fmt_opt(m.delay_margin_s, "inf"));
    s += &format!(
        "closed loop:     {}\n",
        if m.closed_loop_stable {
            "stable"
        } else {
            "NOT stable"
        }
    );
    s += "gain crossovers (|L| = 1):\n";
    if m.crossings.gain.is_empty() {
        s += "  none\n";
    }
    for c in &m.crossings.gain {
        s += &format!(
            "  w = {:>12} rad/s   PM = {:>10} deg   DM = {} s\n",
            fmt(c.w_rad_s),
            fmt(c.phase_margin_deg),
            fmt(c.delay_margin_s)
        );
    }
    match m.phase_crossover_bound_rad_s {
        Some(b) => {
            s += &format!(
                "phase crossovers (arg L = -180 deg), up to {} rad/s:\n",
                fmt(b)
            )
        }
        None => s += "phase crossovers (arg L = -180 deg):\n",
    }
    if m.crossings.phase.is_empty() {
        s += "  none\n";
    }
    for c in &m.crossings.phase {
        s += &format!(
            "  w = {:>12} rad/s   GM = {:>12} ({} dB)\n",
            fmt(c.w_rad_s),
            fmt(c.gain_margin),
            fmt(20.0 * c.gain_margin.log10())
        );
    }
    if let Some(x) = m.max_gain_beyond_bound {
        s += &format!(
            "  beyond the bound |L| <= {} (sampled): GM >= {}\n",
            fmt(x),
            fmt(1.0 / x)
        );
    }
    s += &stability_text(&m.nyquist);
    for w in &m.warnings {
        s += &format!("\nwarning: {w}");
    }
    Ok(Output::new(v, s))
}

pub(super) fn sensitivity(e: &str, r: &Range) -> Out {
    let g = parse_model(e)?;
    let w = if r.points.is_some() || r.w_min.is_some() || r.w_max.is_some() {
        Some(grid(&g, r)?)
    } else {
        None
    };
    let sres = freq::sensitivity(&g, w.as_deref())?;
    let v = serde_json::to_value(&sres).map_err(internal)?;
    let mut s = format!(
        "Ms = {} ({} dB) at {} rad/s\nMt = {} ({} dB) at {} rad/s",
        fmt(sres.ms),
        fmt(sres.ms_db),
        fmt(sres.ms_w_rad_s),
        fmt(sres.mt),
        fmt(sres.mt_db),
        fmt(sres.mt_w_rad_s)
    );
    for w in &sres.warnings {
        s += &format!("\nwarning: {w}");
    }
    Ok(Output::new(v, s))
}

pub(super) fn routh_cmd(p: &str) -> Out {
    let poly = expr::parse_poly(p)?;
    let t = routh::routh(&poly)?;
    let v = serde_json::to_value(&t).map_err(internal)?;
    let mut s = format!("polynomial: {poly}\n");
    let width = t
        .rows_text
        .iter()
        .flatten()
        .map(|x| x.len())
        .max()
        .unwrap_or(4)
        .max(6);
    for (row, pw) in t.rows_text.iter().zip(t.row_powers.iter()) {
        s += &format!("s^{pw:<3}|");
        for x in row {
            s += &format!(" {x:>width$}");
        }
        s += "\n";
    }
    for (pw, a) in &t.auxiliary_polynomials {
        s += &format!(
            "all-zero row below s^{pw}: auxiliary polynomial {}\n",
            seigyo::Poly::new(a.clone())
        );
    }
    if !t.eps_rows.is_empty() {
        s += &format!(
            "zero first element replaced by eps in row(s) s^{:?}\n",
            t.eps_rows
        );
    }
    s += &format!("right-half-plane roots: {}\n", t.rhp_roots);
    s += &format!(
        "imaginary-axis roots:   {}\n",
        if t.imaginary_axis_roots.is_empty() {
            "none".into()
        } else {
            t.imaginary_axis_roots
                .iter()
                .map(fmt_c)
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    s += &format!(
        "stable:                 {}",
        if t.stable { "yes" } else { "no" }
    );
    Ok(Output::new(v, s))
}

pub(super) fn step_cmd(
    e: &str,
    t_final: Option<f64>,
    points: usize,
    band: f64,
    rise: &str,
    controller: Option<&str>,
    disturbance: bool,
) -> Out {
    use seigyo::time::{LoopInput, StepOptions, StepRequest, loop_step};
    check_points(points)?;
    check_t_final(t_final)?;
    let rise = parse_rise(rise)?;
    if !(band > 0.0 && band < 1.0) {
        return Err(usage(format!(
            "--settling-band must be a fraction in (0, 1), got {band}"
        )));
    }
    if disturbance && controller.is_none() {
        return Err(usage("--disturbance needs --controller C: the plant input must be known (EXPR is then the plant)".into()));
    }
    let g = parse_model(e)?;
    let opts = StepOptions {
        settling_band: band,
        rise,
        ..StepOptions::default()
    };
    let (a, u) = match controller {
        Some(c) => {
            let c = parse_model(c)?;
            let which = if disturbance {
                LoopInput::InputDisturbance
            } else {
                LoopInput::Reference
            };
            let r = loop_step(&g, &c, which, t_final, points, &opts)?;
            (r.output, Some(r.u))
        }
        None => (
            StepRequest::new(&g)
                .horizon(t_final)
                .points(points)
                .options(opts)
                .run()?,
            None,
        ),
    };
    let mut v = serde_json::to_value(&a.info).map_err(internal)?;
    v["t"] = json!(a.response.t);
    v["y"] = Value::Array(a.response.y.iter().map(|y| finite(*y)).collect());
    if let Some(u) = &u {
        v["u"] = Value::Array(u.iter().map(|x| finite(*x)).collect());
        v["input"] = json!(if disturbance {
            "input_disturbance"
        } else {
            "reference"
        });
    }
    v["horizon_auto"] = json!(a.horizon_auto);
    v["spectral_abscissa"] = finite(a.spectral_abscissa);
    let i = &a.info;
    let never = |x: Option<f64>| fmt_opt(x, "never");
    let mut s = format!("model:              {g}\n");
    s += &format!(
        "horizon:            {} s{}\n",
        fmt(i.horizon_s),
        if a.horizon_auto {
            " (chosen from the dynamics)"
        } else {
            ""
        }
    );
    s += &format!(
        "stable:             {}\n",
        if i.stable { "yes" } else { "NO" }
    );
    s += &format!(
        "rise time ({}-{} %): {} s\n",
        rise.0 * 100.0,
        rise.1 * 100.0,
        never(i.rise_time)
    );
    s += &format!(
        "settling time ({} %): {} s\n",
        band * 100.0,
        never(i.settling_time)
    );
    s += &format!("overshoot:          {} %\n", fmt_opt(i.overshoot_pct, "-"));
    s += &format!("undershoot:         {} %\n", fmt_opt(i.undershoot_pct, "-"));
    s += &format!(
        "peak:               {} at {} s\n",
        fmt_opt(i.peak, "-"),
        fmt_opt(i.peak_time, "-")
    );
    s += &format!(
        "steady state:       {} (error {})\n",
        fmt_opt(i.steady_state, "none"),
        fmt_opt(i.steady_state_error, "-")
    );
    s += &format!(
        "IAE / ISE / ITAE:   {} / {} / {}",
        fmt_opt(i.iae, "-"),
        fmt_opt(i.ise, "-"),
        fmt_opt(i.itae, "-")
    );
    for n in &i.notes {
        s += &format!("\nnote: {n}");
    }
    if !i.stable {
        // Bad input for a step analysis: the data are shown, and the exit code says it.
        return Err(unstable(
            format!(
                "the model is unstable (spectral abscissa {}): its step response does not settle",
                fmt(a.spectral_abscissa)
            ),
            Output::new(v, s),
        ));
    }
    Ok(Output::new(v, s))
}

pub(super) fn impulse_cmd(e: &str, t_final: Option<f64>, points: usize) -> Out {
    check_points(points)?;
    check_t_final(t_final)?;
    let g = parse_model(e)?;
    let roots = seigyo::stability::characteristic_roots(g.den(), 3)?;
    let horizon =
        t_final.unwrap_or_else(|| seigyo::time::auto_horizon(&g, roots.spectral_abscissa));
    let r = seigyo::time::impulse(&g, horizon, points)?;
    check_samples(&r.t, &r.y)?;
    let v = json!({"t": r.t, "y": r.y.iter().map(|y| finite(*y)).collect::<Vec<_>>(), "horizon_s": r.horizon_s, "stable": roots.stable});
    Ok(Output::new(v, samples_text(&r.t, &r.y)))
}

/// Reads `t,u` rows; every error names its line.
fn read_csv(path: &std::path::Path) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    use std::io::Read;
    // Bounded work: at most 64 MiB are read (a pipe or /dev/zero has no length to check beforehand) and
    // at most 1e6 samples are simulated.
    const MAX_BYTES: u64 = 64 * 1024 * 1024;
    const MAX_SAMPLES: usize = 1_000_000;
    let file = std::fs::File::open(path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let mut bytes = Vec::new();
    file.take(MAX_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    if bytes.len() as u64 > MAX_BYTES {
        return Err(usage(format!(
            "{} is larger than 64 MiB (the most --input reads)",
            path.display()
        )));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| usage(format!("cannot read {}: not UTF-8 text", path.display())))?;
    let (mut t, mut u) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let ln = i + 1;
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = l.split([',', ';', '\t']).map(str::trim).collect();
        if t.is_empty()
            && ln == 1
            && cells.iter().any(|c| c.parse::<f64>().is_err())
            && cells.len() == 2
            && cells[0].eq_ignore_ascii_case("t")
            && cells[1].eq_ignore_ascii_case("u")
        {
            continue; // header
        }
        if cells.len() != 2 {
            return Err(usage(format!(
                "{} line {ln}: expected two columns t,u, found {}",
                path.display(),
                cells.len()
            )));
        }
        let num = |c: &str, what: &str| -> Result<f64, Failure> {
            let v: f64 = c.parse().map_err(|_| {
                usage(format!(
                    "{} line {ln}: {what} \"{c}\" is not a number",
                    path.display()
                ))
            })?;
            if !v.is_finite() {
                return Err(usage(format!(
                    "{} line {ln}: {what} \"{c}\" is not finite",
                    path.display()
                )));
            }
            Ok(v)
        };
        let tv = num(cells[0], "t")?;
        let uv = num(cells[1], "u")?;
        if let Some(&last) = t.last() {
            if tv <= last {
                return Err(usage(format!(
                    "{} line {ln}: time {tv} does not increase (previous {last})",
                    path.display()
                )));
            }
        } else if tv < 0.0 {
            return Err(usage(format!(
                "{} line {ln}: time {tv} is negative",
                path.display()
            )));
        }
        if t.len() == MAX_SAMPLES {
            return Err(usage(format!(
                "{} line {ln}: more than {MAX_SAMPLES} samples (the most --input takes)",
                path.display()
            )));
        }
        t.push(tv);
        u.push(uv);
    }
    if t.len() < 2 {
        return Err(usage(format!(
            "{}: needs at least two rows t,u",
            path.display()
        )));
    }
    Ok((t, u))
}

pub(super) fn lsim_cmd(e: &str, input: &std::path::Path) -> Out {
    let g = parse_model(e)?;
    let (t, u) = read_csv(input)?;
    let mut out = t.clone();
    if out[0] > 0.0 {
        out.insert(0, 0.0);
    }
    let r = seigyo::time::simulate(
        &g,
        &seigyo::time::Input::Samples { t: &t, u: &u },
        &out,
        None,
    )?;
    check_samples(&r.t, &r.y)?;
    let v = json!({"t": r.t, "y": r.y.iter().map(|y| finite(*y)).collect::<Vec<_>>(), "horizon_s": r.horizon_s});
    Ok(Output::new(v, samples_text(&r.t, &r.y)))
}

pub(super) fn roots_cmd(e: &str, count: usize) -> Out {
    if !(1..=500).contains(&count) {
        return Err(usage(format!(
            "--count must be between 1 and 500, got {count}"
        )));
    }
    let g = parse_model(e)?;
    let r = seigyo::stability::characteristic_roots(g.den(), count)?;
    let v = serde_json::to_value(&r).map_err(internal)?;
    let mut s = format!("characteristic equation ({:?}): {} = 0\n", r.kind, g.den());
    s += &format!("{:>22} {:>22} {:>12}\n", "re", "im", "rel. resid.");
    for x in &r.roots {
        s += &format!(
            "{:>22} {:>22} {:>12.1e}\n",
            fmt(x.re),
            fmt(x.im),
            x.relative_residual
        );
    }
    s += &format!("spectral abscissa: {}\n", fmt(r.spectral_abscissa));
    if let Some(rho) = r.neutral_radius {
        s += &format!(
            "neutral: difference-operator spectral radius {}\n",
            fmt(rho)
        );
    }
    s += &format!("stable: {}", if r.stable { "yes" } else { "NO" });
    for n in &r.notes {
        s += &format!("\nnote: {n}");
    }
    Ok(Output::new(v, s))
}
