//! Identification commands: `ident frd`, `ident fit`, `ident rls`, `excite`, `relay`. The core
//! (`seigyo::ident`) parses the records, estimates, fits and runs the experiments; this module reads and
//! writes the files and formats the answers.

use std::path::Path;

use serde_json::{Value, json};

use seigyo::ident::data::ReadOptions;
use seigyo::ident::excite::{self, Excitation, MultisineSpec, Phases, Sweep};
use seigyo::ident::frd::{PeriodicOptions, WelchOptions, periodic_frd, welch_frd};
use seigyo::ident::{Frd, Record};
use seigyo_report::text::fmt;

use crate::args::{
    ExciteChirpArgs, ExciteCmd, ExciteMultisineArgs, ExcitePrbsArgs, FreqUnit, IdentFrdArgs,
    PhaseKind,
};
use crate::output::{Failure, Out, Output, internal, usage};

const TAU: f64 = 2.0 * std::f64::consts::PI;

/// Reads a measured record (the core parses it; every problem named with its line and column).
pub(super) fn read_record(path: &Path, time_column: Option<&str>) -> Result<Record, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let opts = ReadOptions {
        time_column: time_column.map(str::to_owned),
        ..Default::default()
    };
    Record::parse(&text, &opts).map_err(|e| Failure::from(e.context(&path.display().to_string())))
}

fn write_text(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text).map_err(|e| usage(format!("cannot write {}: {e}", path.display())))
}

/// `A:B`, `A:STEP:B` or `a,b,c` (numbers in the given unit).
fn parse_line_list(s: &str, default_step: Option<f64>) -> Result<Vec<f64>, Failure> {
    let bad = || {
        usage(format!(
            "--lines '{s}': write A:B (every line from A to B), A:STEP:B, or a list 1,2,5"
        ))
    };
    let num = |x: &str| -> Result<f64, Failure> {
        let v: f64 = x.trim().parse().map_err(|_| bad())?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(usage(format!(
                "--lines '{s}': {v} is not a positive frequency"
            )))
        }
    };
    let parts: Vec<&str> = s.split(':').collect();
    match parts.len() {
        1 => s.split(',').map(num).collect(),
        2 | 3 => {
            let (a, b) = (num(parts[0])?, num(parts[parts.len() - 1])?);
            let step = if parts.len() == 3 {
                num(parts[1])?
            } else {
                default_step.ok_or_else(bad)?
            };
            if b < a {
                return Err(usage(format!("--lines '{s}': the end is below the start")));
            }
            let n = ((b - a) / step * (1.0 + 1e-12)).floor() as usize;
            if n > 1_000_000 {
                return Err(usage(format!("--lines '{s}': more than a million lines")));
            }
            Ok((0..=n).map(|i| a + i as f64 * step).collect())
        }
        _ => Err(bad()),
    }
}

/// Frequencies (in `unit`) as harmonic indices of `f0 = fs / n`; each must be a whole multiple.
fn harmonics(freqs: &[f64], unit: FreqUnit, fs_hz: f64, n: usize) -> Result<Vec<usize>, Failure> {
    let f0 = fs_hz / n as f64;
    freqs
        .iter()
        .map(|&f| {
            let f_hz = match unit {
                FreqUnit::Hz => f,
                FreqUnit::RadS => f / TAU,
            };
            let k = f_hz / f0;
            let kr = k.round();
            if (k - kr).abs() > 1e-6 * k.max(1.0) || kr < 1.0 {
                Err(usage(format!(
                    "--lines: {f} {} is not a multiple of the resolution fs/N = {} Hz",
                    unit.name(),
                    fmt(f0)
                )))
            } else {
                Ok(kr as usize)
            }
        })
        .collect()
}

/// An FRD as JSON: the FRD document format of the core (`"kind": "frd"`, `"format_version": 1`,
/// frequencies in rad/s, response as `{re, im}`, `std_dev`, `coherence`, `notes`), with `f_hz`, the
/// magnitude and the phase added for reading (a reader ignores them).
fn frd_json(frd: &Frd) -> Result<Value, Failure> {
    let mut v = serde_json::to_value(frd).map_err(internal)?;
    let mag: Vec<f64> = frd.response.iter().map(|g| g.norm()).collect();
    let phase: Vec<f64> = frd.response.iter().map(|g| g.arg().to_degrees()).collect();
    v["f_hz"] = json!(frd.freq_rad_s.iter().map(|w| w / TAU).collect::<Vec<_>>());
    v["magnitude"] = json!(mag);
    v["phase_deg"] = json!(phase);
    Ok(v)
}

/// Largest FRD file read (bytes): about a million lines.
const MAX_FRD_BYTES: u64 = 64 << 20;

/// Reads an FRD file: the FRD document format that `ident frd -o` writes (`"kind": "frd"`,
/// `freq_rad_s`, `response` as `[{re, im}]`, optional `std_dev`, `coherence`; other keys ignored). The
/// core parses and validates it (`Frd::read`), naming the field and entry of any problem; this reads
/// the file, at most 64 MiB.
pub(super) fn read_frd(path: &Path) -> Result<Frd, Failure> {
    let bad = |m: String| usage(format!("{}: {m}", path.display()));
    let size = std::fs::metadata(path)
        .map_err(|e| usage(format!("cannot read the FRD file {}: {e}", path.display())))?
        .len();
    if size > MAX_FRD_BYTES {
        return Err(bad(format!(
            "{size} bytes: an FRD file is read up to {MAX_FRD_BYTES} bytes (64 MiB)"
        )));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("cannot read the FRD file {}: {e}", path.display())))?;
    let mut de = serde_json::Deserializer::from_str(&text);
    let frd = Frd::read(&mut de).map_err(|e| {
        Failure::from(e.context(&format!("{}: not a valid FRD file", path.display())))
    })?;
    de.end()
        .map_err(|e| bad(format!("not a valid FRD file: {e}")))?;
    Ok(frd)
}

pub(super) fn frd_cmd(a: &IdentFrdArgs) -> Out {
    let rec = read_record(&a.data, a.columns.time_column.as_deref())?;
    let quality: Vec<String> = rec.quality().iter().map(|q| q.to_string()).collect();
    let ts = rec.sample_time().ok_or_else(|| {
        usage(format!(
            "{}: the samples are not uniform; the frequency response needs a uniform record",
            a.data.display()
        ))
    })?;
    let fs = 1.0 / ts;
    let (u, y) = (&a.columns.input, &a.columns.output);
    let (frd, extra) = if let Some(seg) = a.welch_segment {
        if a.period_samples.is_some() || a.periods.is_some() || a.lines.is_some() {
            return Err(usage(
                "--welch-segment (non-periodic data) does not take --period-samples, --periods or --lines"
                    .into(),
            ));
        }
        let opts = WelchOptions {
            segment_samples: seg,
            ..Default::default()
        };
        (welch_frd(&rec, u, y, &opts)?, json!({"method": "welch_h1"}))
    } else {
        let n = match (a.period_samples, a.periods) {
            (Some(n), _) => n,
            (None, Some(p)) if p > 0 => {
                if rec.t.len() % p != 0 {
                    return Err(usage(format!(
                        "{} samples do not split into {p} equal periods: give --period-samples",
                        rec.t.len()
                    )));
                }
                rec.t.len() / p
            }
            _ => {
                return Err(usage(
                    "a periodic estimate needs --period-samples N or --periods P (or --welch-segment for non-periodic data)"
                        .into(),
                ));
            }
        };
        let lines = match &a.lines {
            Some(l) => {
                let f0 = match a.f_unit {
                    FreqUnit::Hz => fs / n as f64,
                    FreqUnit::RadS => TAU * fs / n as f64,
                };
                Some(harmonics(&parse_line_list(l, Some(f0))?, a.f_unit, fs, n)?)
            }
            None => None,
        };
        let opts = PeriodicOptions {
            period_samples: n,
            lines,
            skip_periods: a.skip_periods,
        };
        let p = periodic_frd(&rec, u, y, &opts)?;
        let extra = json!({
            "method": "periodic",
            "period_samples": n,
            "periods_used": p.periods_used,
            "lines": p.lines,
            "noise_std": p.noise_std,
            "distortion": p.distortion,
            "notes": p.notes,
        });
        (p.frd, extra)
    };
    let mut v = frd_json(&frd)?;
    if let (Some(o), Some(x)) = (v.as_object_mut(), extra.as_object()) {
        for (k, val) in x {
            if k != "notes" {
                o.insert(k.clone(), val.clone());
            }
        }
    }
    v["quality"] = json!(quality);
    v["fs_hz"] = json!(fs);
    let margins = frd.margins().ok();
    v["margins_as_loop"] = serde_json::to_value(&margins).map_err(internal)?;
    if let Some(path) = &a.out {
        write_text(
            path,
            &(serde_json::to_string_pretty(&v).map_err(internal)? + "\n"),
        )?;
        v["file"] = json!(path.display().to_string());
    }
    let mut text = format!(
        "FRD of '{y}' over '{u}': {} frequencies from {} to {} Hz ({})\n",
        frd.freq_rad_s.len(),
        fmt(frd.freq_rad_s[0] / TAU),
        fmt(frd.freq_rad_s[frd.freq_rad_s.len() - 1] / TAU),
        v["method"].as_str().unwrap_or("")
    );
    let show = frd.freq_rad_s.len().min(12);
    let stride = (frd.freq_rad_s.len() / show).max(1);
    text.push_str("  f (Hz)        |G|           phase (deg)   std\n");
    for i in (0..frd.freq_rad_s.len()).step_by(stride) {
        let g = frd.response[i];
        text.push_str(&format!(
            "  {:<13} {:<13} {:<13} {}\n",
            fmt(frd.freq_rad_s[i] / TAU),
            fmt(g.norm()),
            fmt(g.arg().to_degrees()),
            frd.std_dev
                .as_ref()
                .map(|s| fmt(s[i]))
                .unwrap_or_else(|| "-".into())
        ));
    }
    for q in &quality {
        text.push_str(&format!("warning: {q}\n"));
    }
    for n in v["notes"].as_array().into_iter().flatten() {
        if let Some(n) = n.as_str() {
            text.push_str(&format!("note: {n}\n"));
        }
    }
    if let Some(path) = &a.out {
        text.push_str(&format!("wrote {}\n", path.display()));
    }
    Ok(Output::new(v, text.trim_end().to_owned()))
}

fn excitation_output(kind: &str, e: &Excitation, out: Option<&Path>, spec: Value) -> Out {
    let mut v = json!({
        "kind": kind,
        "samples": e.record.t.len(),
        "crest_factor": e.crest_factor,
        "lines": e.lines,
        "period_samples": e.period_samples,
        "notes": e.notes,
        "spec": spec,
    });
    let mut text = format!(
        "{kind}: {} samples, crest factor {}{}",
        e.record.t.len(),
        fmt(e.crest_factor),
        e.period_samples
            .map(|n| format!(", period {n} samples, {} lines", e.lines.len()))
            .unwrap_or_default()
    );
    if let Some(path) = out {
        write_text(path, &e.record.to_csv())?;
        v["file"] = json!(path.display().to_string());
        text.push_str(&format!("\nwrote {}", path.display()));
    }
    Ok(Output::new(v, text))
}

pub(super) fn excite_cmd(cmd: &ExciteCmd) -> Out {
    match cmd {
        ExciteCmd::Multisine(a) => multisine_cmd(a),
        ExciteCmd::Prbs(a) => prbs_cmd(a),
        ExciteCmd::Chirp(a) => chirp_cmd(a),
    }
}

fn multisine_cmd(a: &ExciteMultisineArgs) -> Out {
    let freqs = parse_line_list(&a.lines, Some(a.f_res))?;
    let (n, _) = excite::lines_every(a.f_res, a.f_res, a.f_res, a.fs)?;
    let lines = harmonics(&freqs, FreqUnit::Hz, a.fs, n)?;
    let phases = match a.phases {
        PhaseKind::Schroeder => Phases::Schroeder,
        PhaseKind::MinCrest => Phases::MinCrest { iterations: 300 },
        PhaseKind::Random => Phases::Random { seed: a.seed },
    };
    let spec = MultisineSpec {
        lines,
        fs_hz: a.fs,
        period_samples: n,
        periods: a.periods,
        amplitude: a.amplitude,
        phases,
    };
    let e = excite::multisine(&spec)?;
    let sv = serde_json::to_value(&spec).map_err(internal)?;
    excitation_output("multisine", &e, a.out.as_deref(), sv)
}

fn prbs_cmd(a: &ExcitePrbsArgs) -> Out {
    let e = excite::prbs(a.order, a.clock_divider, a.amplitude, a.fs, a.periods)?;
    let sv = json!({"order": a.order, "clock_divider": a.clock_divider, "amplitude": a.amplitude, "fs_hz": a.fs, "periods": a.periods});
    excitation_output("prbs", &e, a.out.as_deref(), sv)
}

fn chirp_cmd(a: &ExciteChirpArgs) -> Out {
    let sweep = if a.log { Sweep::Log } else { Sweep::Linear };
    let e = excite::chirp(a.f0, a.f1, a.duration, a.fs, a.amplitude, sweep)?;
    let sv = json!({"f0_hz": a.f0, "f1_hz": a.f1, "duration_s": a.duration, "fs_hz": a.fs, "amplitude": a.amplitude, "sweep": if a.log { "log" } else { "linear" }});
    excitation_output("chirp", &e, a.out.as_deref(), sv)
}

pub(super) fn fit_cmd(a: &crate::args::IdentFitArgs) -> Out {
    use seigyo::ident::fit::{
        FitOptions, Form, ParamExpr, Weighting, fit_frd, fit_frd_expr, fit_time, fit_time_expr,
    };
    let form = Form::parse(a.form.as_deref().unwrap_or("fopdt"))?;
    let expr = match &a.model {
        Some(m) => {
            let mut e = ParamExpr::parse(m)?;
            for item in a.start.iter().flat_map(|s| s.split(',')) {
                let (name, value) = item.split_once('=').ok_or_else(|| {
                    usage(format!(
                        "--start '{item}': write NAME=VALUE (e.g. tau=0.01)"
                    ))
                })?;
                let v: f64 = value.trim().parse().map_err(|_| {
                    usage(format!(
                        "--start '{item}': '{}' is not a number",
                        value.trim()
                    ))
                })?;
                e.set_start(name.trim(), v)?;
            }
            Some(e)
        }
        None => None,
    };
    let delay_bounds_s = match &a.delay_bounds {
        Some(b) => {
            let v = super::parse_numbers(b, 2, "--delay-bounds")?;
            if !(v[0] >= 0.0 && v[1] > v[0]) {
                return Err(usage(format!("--delay-bounds needs 0 <= LO < HI, got {b}")));
            }
            Some((v[0], v[1]))
        }
        None => None,
    };
    use crate::args::FitWeighting;
    let opts = FitOptions {
        delay_bounds_s,
        confidence: a.confidence,
        weighting: match a.weighting {
            FitWeighting::Auto => Weighting::Auto,
            FitWeighting::Relative => Weighting::Relative,
            FitWeighting::Uniform => Weighting::Uniform,
        },
        input_hold: a.hold.into(),
        ..Default::default()
    };
    let is_json = a
        .source
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let (fit, source) = if is_json {
        if a.input.is_some()
            || a.output.is_some()
            || a.time_column.is_some()
            || a.hold != crate::args::InputHoldArg::Linear
        {
            return Err(usage(
                "an FRD (JSON) has no columns: --input, --output, --time-column and --hold are for a CSV record"
                    .into(),
            ));
        }
        let frd = read_frd(&a.source)?;
        match &expr {
            Some(e) => (fit_frd_expr(&frd, e, &opts)?, "frd"),
            None => (fit_frd(&frd, form, &opts)?, "frd"),
        }
    } else {
        let (Some(u), Some(y)) = (&a.input, &a.output) else {
            return Err(usage(
                "fitting a CSV record needs --input and --output (the columns); an FRD is read from a .json file"
                    .into(),
            ));
        };
        let rec = read_record(&a.source, a.time_column.as_deref())?;
        match &expr {
            Some(e) => (fit_time_expr(&rec, u, y, e, &opts)?, "time"),
            None => (fit_time(&rec, u, y, form, &opts)?, "time"),
        }
    };
    let mut v = serde_json::to_value(&fit).map_err(internal)?;
    v["model_expr"] = json!(fit.model.to_string());
    v["source"] = json!(source);
    let mut text = format!(
        "{} fit ({}): {}\n  {} data, rms residual {}, AIC {}",
        fit.form,
        if source == "frd" {
            "frequency response"
        } else {
            "output error, exact delay"
        },
        fit.model,
        fit.n_data,
        fmt(fit.rms_residual),
        fmt(fit.aic)
    );
    for p in &fit.parameters {
        text.push_str(&format!(
            "\n  {:<8} = {:<14} std {:<12} {} % interval [{}, {}]",
            p.name,
            fmt(p.value),
            fmt(p.std_err),
            fmt(100.0 * fit.confidence),
            fmt(p.ci.0),
            fmt(p.ci.1)
        ));
    }
    for n in &fit.notes {
        text.push_str(&format!("\nnote: {n}"));
    }
    Ok(Output::new(v, text))
}

pub(super) fn rls_cmd(a: &crate::args::IdentRlsArgs) -> Out {
    use seigyo::ident::rls::{Arx, Forgetting, fit_arx_rls};
    let rec = read_record(&a.data, a.columns.time_column.as_deref())?;
    let ts = rec.sample_time().ok_or_else(|| {
        usage(format!(
            "{}: the samples are not uniform; an ARX model needs a uniform record",
            a.data.display()
        ))
    })?;
    let get = |name: &str| {
        rec.signal(name).ok_or_else(|| {
            usage(format!(
                "{}: no column '{name}' (it has {})",
                a.data.display(),
                rec.names.join(", ")
            ))
        })
    };
    let (u, y) = (get(&a.columns.input)?, get(&a.columns.output)?);
    let orders: Vec<usize> = a
        .arx
        .split(',')
        .map(|x| x.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| usage(format!("--arx '{}': write NA,NB,NK (whole numbers)", a.arx)))?;
    let [na, nb, nk] = orders[..] else {
        return Err(usage(format!("--arx '{}': write NA,NB,NK", a.arx)));
    };
    let forgetting = if a.lambda == 1.0 {
        Forgetting::None
    } else {
        Forgetting::Constant(a.lambda)
    };
    let arx = Arx { na, nb, nk };
    let fit = fit_arx_rls(u, y, arx, forgetting)?;
    let h = fit.discrete_tf(ts)?;
    let np = fit.theta.len();
    // sigma^2 P estimates the parameter covariance (lambda = 1; with forgetting, of the recent window)
    let std: Vec<f64> = (0..np)
        .map(|i| fit.residual_rms * fit.covariance[i * np + i].max(0.0).sqrt())
        .collect();
    let mut v = json!({
        "arx": {"na": na, "nb": nb, "nk": nk},
        "forgetting": forgetting,
        "ts": ts,
        "theta": fit.theta,
        "std_err": std,
        "num": h.num().coeffs(),
        "den": h.den().coeffs(),
        "residual_rms": fit.residual_rms,
        "samples": u.len(),
    });
    let mut text = format!(
        "ARX({na},{nb},{nk}) by RLS ({}), Ts = {} s, {} samples\n  theta = [{}]\n  H(z) = ({}) / ({})\n  residual rms {}",
        match forgetting {
            Forgetting::Constant(l) => format!("lambda = {l}"),
            _ => "no forgetting".into(),
        },
        fmt(ts),
        u.len(),
        fit.theta
            .iter()
            .map(|x| fmt(*x))
            .collect::<Vec<_>>()
            .join(", "),
        h.num()
            .coeffs()
            .iter()
            .map(|x| fmt(*x))
            .collect::<Vec<_>>()
            .join(" "),
        h.den()
            .coeffs()
            .iter()
            .map(|x| fmt(*x))
            .collect::<Vec<_>>()
            .join(" "),
        fmt(fit.residual_rms)
    );
    if let Some(path) = &a.out {
        let names: Vec<String> = (0..np).map(|i| format!("theta{}", i + 1)).collect();
        let t: Vec<f64> = rec.t[rec.t.len() - fit.theta_track.len()..].to_vec();
        let cols: Vec<Vec<f64>> = (0..np)
            .map(|i| fit.theta_track.iter().map(|th| th[i]).collect())
            .collect();
        let track = Record::new(t, names, cols)?;
        write_text(path, &track.to_csv())?;
        v["file"] = json!(path.display().to_string());
        text.push_str(&format!(
            "\nwrote the parameter track to {}",
            path.display()
        ));
    }
    Ok(Output::new(v, text))
}

pub(super) fn relay_cmd(a: &crate::args::RelayArgs) -> Out {
    use seigyo::ident::relay::{RelayOptions, relay_experiment};
    let g = super::parse_model(&a.plant)?;
    let opts = RelayOptions {
        amplitude: a.amplitude,
        hysteresis: a.hysteresis,
        ..Default::default()
    };
    let r = relay_experiment(&g, &opts)?;
    let mut v = serde_json::to_value(&r).map_err(internal)?;
    if let Some(o) = v.as_object_mut() {
        // the experiment's samples go to the CSV (-o), not into the summary
        o.remove("record");
    }
    let mut text = format!(
        "relay d = {}{} on {g}\n  limit cycle: period {} s, amplitude {} (settled at {} s)\n  Ku = {} (describing function {}), Tu = {} s",
        fmt(a.amplitude),
        if a.hysteresis > 0.0 {
            format!(", hysteresis {}", fmt(a.hysteresis))
        } else {
            String::new()
        },
        fmt(r.period_s),
        fmt(r.amplitude),
        fmt(r.settled_at_s),
        fmt(r.ku),
        fmt(r.ku_describing_function),
        fmt(r.tu_s)
    );
    if let Some(e) = &r.exact {
        text.push_str(&format!(
            "\n  exact ultimate point (margins): Ku = {}, Tu = {} s",
            fmt(e.ku),
            fmt(e.tu_s)
        ));
    }
    for t in &r.rules {
        text.push_str(&format!(
            "\n  {:<28} Kp = {:<10} Ti = {:<10} Td = {}{}",
            t.rule,
            fmt(t.kp),
            t.ti_s.map(fmt).unwrap_or_else(|| "-".into()),
            fmt(t.td_s),
            match &t.closed_loop {
                Some(c) if !c.stable => "  (closed loop UNSTABLE on the model)".to_string(),
                _ => String::new(),
            }
        ));
    }
    for n in &r.notes {
        text.push_str(&format!("\nnote: {n}"));
    }
    if let Some(path) = &a.out {
        write_text(path, &r.record.to_csv())?;
        v["file"] = json!(path.display().to_string());
        text.push_str(&format!(
            "\nwrote the experiment (t, u, y) to {}",
            path.display()
        ));
    }
    Ok(Output::new(v, text))
}
