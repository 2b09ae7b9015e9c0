//! Frequency-response data (FRD files) where a command takes a model: `margin FRD.json` and
//! `plot bode|nyquist FRD.json`. An argument that ends in `.json` (any case) names an FRD file, anything
//! else is an expression (the grammar has no `.` after a name, so no expression ends so); the core reads and
//! validates the document (`seigyo::ident::Frd::read`), this module reads the file and formats the answers.

use std::path::Path;

use serde_json::{Value, json};

use seigyo::ident::Frd;
use seigyo::{Tf, freq};
use seigyo_report::text::fmt;

use super::{finite, fmt_opt, ident::read_frd, parse_model};
use crate::args::{PlotKind, Range};
use crate::output::{Failure, Out, Output, internal, usage};

/// Does this argument name an FRD file (it ends in `.json`, in any case)?
pub(super) fn is_frd_arg(arg: &str) -> bool {
    arg.to_ascii_lowercase().ends_with(".json")
}

/// `margin FRD.json [--controller C] [--open-loop-stable]`: the margins read from the data (interpolated
/// between the measured lines), of the loop `C(jw) FRD(jw)` with a controller, and the closed-loop
/// verdict the data allow.
pub(super) fn margin(path: &str, controller: Option<&str>, open_loop_stable: bool) -> Out {
    let data = read_frd(Path::new(path))?;
    let (l, c) = match controller {
        Some(c) => {
            let c = parse_model(c)?;
            (data.series(&c)?, Some(c))
        }
        None => (data, None),
    };
    let m = l.margins()?;
    let st = l.closed_loop_stability(open_loop_stable)?;
    let n = l.freq_rad_s.len();
    let (w0, w1) = m.freq_range_rad_s;
    let mut v = serde_json::to_value(&m).map_err(internal)?;
    let mut notes = m.notes.clone();
    notes.extend(st.notes.iter().cloned());
    v["source"] = json!("frd");
    v["file"] = json!(path);
    v["controller"] = json!(c.as_ref().map(Tf::to_string));
    v["method"] = json!("interpolated");
    v["points"] = json!(n);
    v["closed_loop_stable"] = json!(st.closed_loop_stable);
    v["stability"] = json!(st.stability);
    v["encirclements_cw"] = json!(st.encirclements_cw);
    v["open_loop_stable_declared"] = json!(open_loop_stable);
    if st.closed_loop_stable == Some(false) {
        // as for a model: no delay margin when the closed loop is unstable
        v["delay_margin_s"] = json!(0.0);
        notes.push("the closed loop is unstable: the delay margin is 0".into());
    }
    v["notes"] = json!(notes);
    v["warnings"] = json!([]);
    let mut s = String::new();
    s += &format!(
        "loop:            {}FRD {path} ({n} lines, {} .. {} rad/s)\n",
        c.as_ref().map(|c| format!("({c}) * ")).unwrap_or_default(),
        fmt(w0),
        fmt(w1)
    );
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
    s += &format!(
        "delay margin:    {} s{}\n",
        fmt_opt(v["delay_margin_s"].as_f64(), "inf"),
        match st.closed_loop_stable {
            None => " (if the closed loop is stable)",
            _ => "",
        }
    );
    s += &format!(
        "closed loop:     {}{}\n",
        st.stability,
        if open_loop_stable {
            " (open loop declared stable)"
        } else {
            " (no verdict from data: --open-loop-stable declares the open loop stable)"
        }
    );
    s += "gain crossovers (|L| = 1), within the data:\n";
    if m.crossings.gain.is_empty() {
        s += "  none\n";
    }
    for g in &m.crossings.gain {
        s += &format!(
            "  w = {:>12} rad/s   PM = {:>10} deg   DM = {} s\n",
            fmt(g.w_rad_s),
            fmt(g.phase_margin_deg),
            fmt(g.delay_margin_s)
        );
    }
    s += "phase crossovers (arg L = -180 deg), within the data:\n";
    if m.crossings.phase.is_empty() {
        s += "  none\n";
    }
    for p in &m.crossings.phase {
        s += &format!(
            "  w = {:>12} rad/s   GM = {:>12} ({} dB)\n",
            fmt(p.w_rad_s),
            fmt(p.gain_margin),
            fmt(20.0 * p.gain_margin.log10())
        );
    }
    for note in &notes {
        s += &format!("note: {note}\n");
    }
    Ok(Output::new(v, s.trim_end().to_owned()))
}

/// `x` at `w`, interpolated linearly in `ln w` between the lines (clamped at the ends).
fn at(w: &[f64], x: &[f64], w_at: f64) -> f64 {
    let i = w.partition_point(|v| *v < w_at);
    if i == 0 {
        return x[0];
    }
    if i >= w.len() {
        return x[x.len() - 1];
    }
    let t = (w_at.ln() - w[i - 1].ln()) / (w[i].ln() - w[i - 1].ln());
    x[i - 1] + t * (x[i] - x[i - 1])
}

/// The frequencies a model is drawn at over the data: 500 log-spaced over the data's range, with the
/// measured lines themselves.
fn model_grid(frd: &Frd) -> Vec<f64> {
    let (w0, w1) = (frd.freq_rad_s[0], frd.freq_rad_s[frd.freq_rad_s.len() - 1]);
    let mut w = if w1 > w0 {
        freq::logspace(w0, w1, 500)
    } else {
        Vec::new()
    };
    w.extend_from_slice(&frd.freq_rad_s);
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// `plot bode|nyquist FRD.json [--compare MODEL ...]`: the figure and the JSON fields it adds (the data's
/// size and, for each model compared, its errors at the measured lines).
pub(super) fn figure(
    kind: PlotKind,
    path: &str,
    compare: &[String],
    r: &Range,
) -> Result<(seigyo_plot::Figure, Value), Failure> {
    if r.w_min.is_some() || r.w_max.is_some() || r.points.is_some() {
        return Err(usage(
            "--w-min, --w-max and --points do not apply to an FRD: it is plotted at its measured lines"
                .into(),
        ));
    }
    let frd = read_frd(Path::new(path))?;
    let models: Vec<Tf> = compare
        .iter()
        .map(|c| parse_model(c))
        .collect::<Result<_, _>>()?;
    let name = Path::new(path)
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.to_owned());
    let mut comparison = Vec::new();
    for g in &models {
        let c = frd.compare(g);
        comparison.push(json!({
            "model": g.to_string(),
            "max_rel_error": finite(c.max_rel_error),
            "max_normalized_error": c.normalized_error.as_ref().map(|v| v.iter().copied().fold(0.0, f64::max)),
            "fraction_within_3_std": c.fraction_within_3_std,
        }));
    }
    let wm = model_grid(&frd);
    let fig = match kind {
        PlotKind::Bode => {
            let k = if r.hz {
                1.0 / (2.0 * std::f64::consts::PI)
            } else {
                1.0
            };
            let w: Vec<f64> = frd.freq_rad_s.iter().map(|w| w * k).collect();
            let mag_db: Vec<f64> = frd
                .response
                .iter()
                .map(|z| 20.0 * z.norm().log10())
                .collect();
            let phase_deg: Vec<f64> = freq::unwrap_phase(&frd.response)
                .iter()
                .map(|p| p.to_degrees())
                .collect();
            let mag_band_db = frd.std_dev.as_ref().map(|sd| {
                let edge = |sign: f64| -> Vec<f64> {
                    frd.response
                        .iter()
                        .zip(sd)
                        .map(|(z, s)| {
                            let m = z.norm() + sign * s;
                            if m > 0.0 { 20.0 * m.log10() } else { f64::NAN }
                        })
                        .collect()
                };
                (edge(-1.0), edge(1.0))
            });
            let mut series = Vec::new();
            for g in &models {
                let b = freq::bode(g, &wm)?;
                // the model's phase on the data's branch (within 180 degrees at the first line)
                let shift = 360.0 * ((phase_deg[0] - at(&wm, &b.phase_deg, wm[0])) / 360.0).round();
                series.push(seigyo_plot::BodeSeries {
                    label: format!("model {g}"),
                    w: wm.iter().map(|w| w * k).collect(),
                    mag_db: b.mag_db,
                    phase_deg: b.phase_deg.iter().map(|p| p + shift).collect(),
                });
            }
            let mut marks = seigyo_plot::BodeMarks::default();
            if let Ok(m) = frd.margins() {
                for c in &m.crossings.gain {
                    marks.gain_crossovers.push((
                        c.w_rad_s * k,
                        at(&frd.freq_rad_s, &phase_deg, c.w_rad_s),
                        format!("PM {:.1} deg", c.phase_margin_deg),
                    ));
                }
                if let (Some(wp), Some(gm)) = (m.phase_crossover_rad_s, m.gain_margin_db) {
                    marks
                        .phase_crossovers
                        .push((wp * k, -gm, format!("GM {gm:.1} dB")));
                }
            }
            seigyo_plot::bode_data_figure(
                &format!("Bode: FRD {name}"),
                &seigyo_plot::BodeData {
                    label: format!("FRD {name}"),
                    w,
                    mag_db,
                    phase_deg,
                    mag_band_db,
                },
                &series,
                r.hz,
                &marks,
            )
        }
        PlotKind::Nyquist => {
            let re = frd.response.iter().map(|z| z.re).collect();
            let im = frd.response.iter().map(|z| z.im).collect();
            let series: Vec<(String, Vec<f64>, Vec<f64>)> = models
                .iter()
                .map(|g| {
                    let n = freq::nyquist(g, &wm);
                    (format!("model {g}"), n.re, n.im)
                })
                .collect();
            seigyo_plot::nyquist_data_figure(
                &format!("Nyquist: FRD {name}"),
                &(format!("FRD {name}"), re, im),
                &series,
            )
        }
        _ => {
            return Err(usage(format!(
                "plot {}: an FRD file is plotted by `plot bode` and `plot nyquist` only; this plot needs a \
                 model expression",
                kind.name()
            )));
        }
    };
    let extra = json!({
        "source": "frd",
        "points": frd.freq_rad_s.len(),
        "freq_range_rad_s": [frd.freq_rad_s[0], frd.freq_rad_s[frd.freq_rad_s.len() - 1]],
        "std_band": frd.std_dev.is_some() && kind == PlotKind::Bode,
        "comparison": comparison,
    });
    Ok((fig, extra))
}
