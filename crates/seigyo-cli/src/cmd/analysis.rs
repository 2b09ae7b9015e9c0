//! Loop and response analysis: margins, sensitivity, Routh, step/impulse/lsim responses, characteristic roots.

use serde_json::{Value, json};

use seigyo::{expr, freq, routh};
use seigyo_report::text::fmt;

use seigyo::sim::Actuator;

use super::{
    check_points, check_samples, check_t_final, check_ts, finite, fmt_c, fmt_opt, grid,
    margin_json, parse_model, parse_rise, samples_text, stability_text,
};
use crate::args::{Algorithm, Range};
use crate::output::{Failure, Out, Output, internal, unstable, usage};

pub(super) fn margin(e: &str, controller: Option<&str>) -> Out {
    let g = parse_model(e)?;
    let g = match controller {
        Some(c) => parse_model(c)?.mul(&g)?,
        None => g,
    };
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

/// The command line of `seigyo step`.
pub(super) struct StepArgs {
    pub(super) expr: String,
    pub(super) t_final: Option<f64>,
    pub(super) points: usize,
    pub(super) band: f64,
    pub(super) rise: String,
    pub(super) controller: Option<String>,
    pub(super) disturbance: bool,
    /// With a controller: the sample time of the digital PID (the discrete model in z is dispatched
    /// before).
    pub(super) ts: Option<f64>,
    pub(super) algorithm: Option<Algorithm>,
    pub(super) actuator: ActuatorArgs,
}

/// The actuator flags of `seigyo step`, as given.
pub(super) struct ActuatorArgs {
    pub(super) saturation: Option<String>,
    pub(super) dead_zone: Option<String>,
    pub(super) rate_limit: Option<f64>,
    pub(super) backlash: Option<f64>,
    pub(super) quantizer: Option<f64>,
}

impl ActuatorArgs {
    /// The flags given.
    fn given(&self) -> Vec<&'static str> {
        [
            ("--saturation", self.saturation.is_some()),
            ("--dead-zone", self.dead_zone.is_some()),
            ("--rate-limit", self.rate_limit.is_some()),
            ("--backlash", self.backlash.is_some()),
            ("--quantizer", self.quantizer.is_some()),
        ]
        .into_iter()
        .filter_map(|(f, on)| on.then_some(f))
        .collect()
    }

    /// The core's actuator, every value checked (exit 2 naming the flag).
    fn parse(&self) -> Result<Actuator, Failure> {
        let positive = |flag: &str, what: &str, v: Option<f64>| -> Result<Option<f64>, Failure> {
            match v {
                Some(x) if !(x.is_finite() && x > 0.0) => Err(usage(format!(
                    "{flag} must be a positive finite {what}, got {x}"
                ))),
                v => Ok(v),
            }
        };
        Ok(Actuator {
            rate_limit: positive("--rate-limit", "rate (per s)", self.rate_limit)?,
            saturation: self
                .saturation
                .as_deref()
                .map(|t| parse_interval("--saturation", t, false))
                .transpose()?,
            dead_zone: self
                .dead_zone
                .as_deref()
                .map(|t| parse_interval("--dead-zone", t, true))
                .transpose()?,
            backlash: positive("--backlash", "width", self.backlash)?,
            quantizer: positive("--quantizer", "step", self.quantizer)?,
        })
    }
}

/// `LO,HI` with finite `LO < HI`; with `width`, also one `W > 0` for `[-W/2, W/2]`.
fn parse_interval(flag: &str, text: &str, width: bool) -> Result<(f64, f64), Failure> {
    let bad = || {
        usage(if width {
            format!(
                "{flag} expects LO,HI (two finite numbers, LO < HI) or one width W > 0 for the zone [-W/2, W/2], got \"{text}\""
            )
        } else {
            format!("{flag} expects LO,HI (two finite numbers, LO < HI), got \"{text}\"")
        })
    };
    let v: Vec<f64> = text
        .trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(bad());
    }
    match v[..] {
        [w] if width && w > 0.0 => Ok((-0.5 * w, 0.5 * w)),
        [lo, hi] if lo < hi => Ok((lo, hi)),
        _ => Err(bad()),
    }
}

pub(super) fn step_cmd(a: StepArgs) -> Out {
    use seigyo::time::{LoopInput, StepOptions, StepRequest, loop_step};
    let StepArgs {
        expr: e,
        t_final,
        points,
        band,
        ref rise,
        ref controller,
        disturbance,
        ts,
        algorithm,
        ref actuator,
    } = a;
    let (e, controller) = (e.as_str(), controller.as_deref());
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
    let flags = actuator.given();
    if !flags.is_empty() && controller.is_none() {
        return Err(usage(format!(
            "{} need(s) --controller C: the actuator acts on the control signal of the loop u = C (r - y) \
             (EXPR is then the plant)",
            flags.join(", ")
        )));
    }
    if algorithm.is_some() && ts.is_none() {
        return Err(usage(
            "--algorithm needs --ts T and --controller C: it chooses how the PID C runs as a digital controller"
                .into(),
        ));
    }
    let act = actuator.parse()?;
    if let Some(ts) = ts {
        check_ts(ts)?;
    }
    let g = match parse_model(e) {
        // `--ts` with `--controller` is a digital PID around a plant in s, not a discrete model in z
        Err(_) if ts.is_some() && seigyo::expr::parse_z(e).is_ok() => {
            return Err(usage(format!(
                "step --ts T --controller C runs the PID C as a digital controller around a continuous plant \
                 in s; \"{e}\" is a model in z, and a discrete model in z does not take --controller"
            )));
        }
        g => g?,
    };
    let opts = StepOptions {
        settling_band: band,
        rise,
        ..StepOptions::default()
    };
    let which = if disturbance {
        LoopInput::InputDisturbance
    } else {
        LoopInput::Reference
    };
    if let Some(c) = controller {
        if ts.is_some() || !act.is_linear() {
            let c = parse_model(c)?;
            return step_sim(&g, &c, ts, algorithm, &act, which, t_final, points, &opts);
        }
    }
    let (a, u) = match controller {
        Some(c) => {
            let c = parse_model(c)?;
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
    let mut s = step_text(&g, &a.info, a.horizon_auto, &opts);
    for n in &a.info.notes {
        s += &format!("\nnote: {n}");
    }
    if !a.info.stable {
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

/// The metric lines of a step (without the notes).
fn step_text(
    g: &seigyo::Tf,
    i: &seigyo::time::StepInfo,
    horizon_auto: bool,
    opts: &seigyo::time::StepOptions,
) -> String {
    let (rise, band) = (opts.rise, opts.settling_band);
    let never = |x: Option<f64>| fmt_opt(x, "never");
    let mut s = format!("model:              {g}\n");
    s += &format!(
        "horizon:            {} s{}\n",
        fmt(i.horizon_s),
        if horizon_auto {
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
    s
}

/// The loop with actuator nonlinearities or a digital PID: simulated by the core
/// ([`seigyo::sim::nonlinear_loop_step`]); the JSON of the linear loop plus the simulation's traces.
#[allow(clippy::too_many_arguments)]
fn step_sim(
    g: &seigyo::Tf,
    c: &seigyo::Tf,
    ts: Option<f64>,
    algorithm: Option<Algorithm>,
    act: &Actuator,
    which: seigyo::time::LoopInput,
    t_final: Option<f64>,
    points: usize,
    opts: &seigyo::time::StepOptions,
) -> Out {
    use seigyo::sim::{LoopController, PidAlgorithm, nonlinear_loop_step};
    let alg = match algorithm.unwrap_or(Algorithm::Position) {
        Algorithm::Position => PidAlgorithm::Position,
        Algorithm::Velocity => PidAlgorithm::Velocity,
    };
    let controller = match ts {
        Some(ts) => LoopController::Digital {
            c,
            ts,
            algorithm: alg,
        },
        None => LoopController::Continuous(c),
    };
    let r = nonlinear_loop_step(g, controller, act, which, t_final, points, opts)?;
    check_samples(&r.t, &r.y)?;
    let disturbance = which == seigyo::time::LoopInput::InputDisturbance;
    let mut v = serde_json::to_value(&r.info).map_err(internal)?;
    let nums = |x: &[f64]| Value::Array(x.iter().map(|v| finite(*v)).collect());
    v["t"] = json!(r.t);
    v["y"] = nums(&r.y);
    v["u"] = nums(&r.u);
    v["input"] = json!(if disturbance {
        "input_disturbance"
    } else {
        "reference"
    });
    v["horizon_auto"] = json!(r.horizon_auto);
    v["spectral_abscissa"] = finite(r.spectral_abscissa);
    v["u_plant"] = nums(&r.u_plant);
    v["modes"] = serde_json::to_value(&r.modes).map_err(internal)?;
    v["events"] = json!(r.events);
    v["simulator"] = json!({
        "stats": serde_json::to_value(&r.stats).map_err(internal)?,
        "options": serde_json::to_value(&r.options).map_err(internal)?,
    });
    v["linear_stable"] = json!(r.linear_stable);
    v["actuator"] = serde_json::to_value(act).map_err(internal)?;
    v["digital"] = match ts {
        Some(ts) => json!({"ts": ts, "algorithm": algorithm.unwrap_or(Algorithm::Position).name()}),
        None => Value::Null,
    };
    v["simulated"] = json!(true);

    let mut s = step_text(g, &r.info, r.horizon_auto, opts);
    s += &format!(
        "\ncontroller:         {}",
        match ts {
            Some(ts) => format!(
                "{c}, a digital PID ({} algorithm) at Ts = {} s",
                algorithm.unwrap_or(Algorithm::Position).name(),
                fmt(ts)
            ),
            None => format!("{c}"),
        }
    );
    s += &format!("\nactuator:           {}", actuator_text(act));
    s += &format!(
        "\nsimulator:          {} steps ({} rejected), {} events, {} samples",
        r.stats.steps, r.stats.rejected, r.stats.events, r.stats.samples
    );
    for m in &r.modes {
        s += &format!("\n{:<20}{}", format!("{}:", m.block), mode_text(m, act));
    }
    for n in &r.info.notes {
        s += &format!("\nnote: {n}");
    }
    if !r.linear_stable {
        // as for the linear step: the data are shown, and the exit code says it
        return Err(unstable(
            format!(
                "the linear loop is unstable (spectral abscissa {}): its step response does not settle",
                fmt(r.spectral_abscissa)
            ),
            Output::new(v, s),
        ));
    }
    Ok(Output::new(v, s))
}

/// The actuator in words, in the order its blocks act.
fn actuator_text(a: &Actuator) -> String {
    let mut parts = Vec::new();
    if let Some(r) = a.rate_limit {
        parts.push(format!("rate limit {} /s", fmt(r)));
    }
    if let Some((lo, hi)) = a.saturation {
        parts.push(format!("saturation [{}, {}]", fmt(lo), fmt(hi)));
    }
    if let Some((lo, hi)) = a.dead_zone {
        parts.push(format!("dead zone [{}, {}]", fmt(lo), fmt(hi)));
    }
    if let Some(w) = a.backlash {
        parts.push(format!("backlash {}", fmt(w)));
    }
    if let Some(q) = a.quantizer {
        parts.push(format!("quantizer {}", fmt(q)));
    }
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join(" -> ")
    }
}

/// The share of the output samples spent in each mode of a block (a quantizer: the levels reached).
fn mode_text(m: &seigyo::sim::ModeTrace, act: &Actuator) -> String {
    let n = m.values.len().max(1) as f64;
    if m.labels.is_empty() {
        let mut distinct = m.values.clone();
        distinct.sort_unstable();
        distinct.dedup();
        let q = act.quantizer.unwrap_or(1.0);
        return match (distinct.first(), distinct.last()) {
            (Some(lo), Some(hi)) => format!(
                "{} levels visited, from {} to {}",
                distinct.len(),
                fmt(*lo as f64 * q),
                fmt(*hi as f64 * q)
            ),
            _ => "no samples".into(),
        };
    }
    let parts: Vec<String> = m
        .labels
        .iter()
        .enumerate()
        .map(|(k, label)| {
            let count = m.values.iter().filter(|&&v| v == k as i64).count();
            format!("{label} {:.1} %", 100.0 * count as f64 / n)
        })
        .collect();
    format!("{} of the time", parts.join(", "))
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
