//! `seigyo plot KIND EXPR -o FILE`: figures as SVG or PNG.

use serde_json::json;

use seigyo::{Error, Tf, expr, freq};
use seigyo_report::design;

use super::{check_t_final, grid, parse_delays, parse_model};
use crate::args::{PlacementArg, PlotKind, Range};
use crate::output::{Failure, Out, Output, usage};

#[allow(clippy::too_many_arguments)]
pub(super) fn plot_cmd(
    kind: PlotKind,
    e: &str,
    out: &std::path::Path,
    r: &Range,
    (t_final, band): (Option<f64>, f64),
    size: Option<&str>,
    (placement, delays, controller): (PlacementArg, &str, Option<&str>),
    compare: &[String],
) -> Out {
    use seigyo_plot::{BodeSeries, Marker};
    let ext = out
        .extension()
        .and_then(|x| x.to_str())
        .map(|x| x.to_ascii_lowercase());
    let png = match ext.as_deref() {
        Some("svg") => false,
        Some("png") => true,
        _ => {
            return Err(usage(format!(
                "-o must name a .svg or .png file, got {}",
                out.display()
            )));
        }
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    // A loop with dead time: show the phase roll-off without a useless tail (up to ten times the highest
    // crossover, unless --w-max is given).
    let plot_grid = |g: &Tf| -> Result<Vec<f64>, Failure> {
        if r.w_min.is_some() || r.w_max.is_some() || r.points.is_some() {
            return grid(g, r);
        }
        let (lo, hi) = freq::plot_range(g);
        Ok(freq::grid_between(g, lo, hi))
    };
    if !compare.is_empty() && !matches!(kind, PlotKind::Bode | PlotKind::Nyquist) {
        return Err(usage(format!(
            "--compare draws models on a bode or nyquist plot, not on plot {}",
            kind.name()
        )));
    }
    let frd_data = matches!(kind, PlotKind::Bode | PlotKind::Nyquist) && super::frd::is_frd_arg(e);
    let mut extra = None;
    let mut fig = match kind {
        _ if frd_data => {
            let (fig, x) = super::frd::figure(kind, e, compare, r)?;
            extra = Some(x);
            fig
        }
        PlotKind::Bode => {
            let g = parse_model(e)?;
            let w = plot_grid(&g)?;
            let b = freq::bode(&g, &w)?;
            let k = if r.hz { 1.0 / two_pi } else { 1.0 };
            let marks = design::bode_marks(&g, k)?;
            let mut series = vec![BodeSeries {
                label: if compare.is_empty() {
                    String::new()
                } else {
                    g.to_string()
                },
                w: w.iter().map(|x| x * k).collect(),
                mag_db: b.mag_db,
                phase_deg: b.phase_deg,
            }];
            for c in compare {
                let h = parse_model(c)?;
                let b = freq::bode(&h, &w)?;
                series.push(BodeSeries {
                    label: h.to_string(),
                    w: w.iter().map(|x| x * k).collect(),
                    mag_db: b.mag_db,
                    phase_deg: b.phase_deg,
                });
            }
            seigyo_plot::bode_figure(&format!("Bode: {g}"), &series, r.hz, &marks)
        }
        PlotKind::Nyquist => {
            let g = parse_model(e)?;
            let w = plot_grid(&g)?;
            let n = freq::nyquist(&g, &w);
            let label = if compare.is_empty() {
                "L(jw)".to_string()
            } else {
                g.to_string()
            };
            let mut series = vec![(label, n.re, n.im)];
            for c in compare {
                let h = parse_model(c)?;
                let n = freq::nyquist(&h, &w);
                series.push((h.to_string(), n.re, n.im));
            }
            seigyo_plot::nyquist_figure(&format!("Nyquist: {g}"), &series)
        }
        PlotKind::Step => {
            let g = parse_model(e)?;
            check_t_final(t_final)?;
            if !(band > 0.0 && band < 1.0) {
                return Err(usage(format!(
                    "--settling-band must be in (0, 1), got {band}"
                )));
            }
            let opts = seigyo::time::StepOptions {
                settling_band: band,
                rise: (0.1, 0.9),
                ..Default::default()
            };
            let a = seigyo::time::StepRequest::new(&g)
                .horizon(t_final)
                .points(1000)
                .options(opts)
                .run()?;
            let mut markers = Vec::new();
            if let (Some(p), Some(tp)) = (a.info.peak, a.info.peak_time) {
                markers.push(Marker {
                    label: format!("peak {p:.4}"),
                    x: tp,
                    y: p,
                });
            }
            if let (Some(ts), Some(yss)) = (a.info.settling_time, a.info.steady_state) {
                markers.push(Marker {
                    label: format!("settled {ts:.3} s"),
                    x: ts,
                    y: a.response.eval(ts),
                });
                let _ = yss;
            }
            seigyo_plot::step_figure(
                &format!("Step response: {g}"),
                &[("y(t)".into(), a.response.t.clone(), a.response.y.clone())],
                a.info.steady_state.map(|y| (y, band)),
                markers,
            )
        }
        PlotKind::Pzmap => {
            let g = parse_model(e)?;
            let roots = seigyo::stability::characteristic_roots(g.den(), 20)?;
            let poles: Vec<(f64, f64)> = roots.roots.iter().map(|z| (z.re, z.im)).collect();
            let zeros: Vec<(f64, f64)> = match g.num().as_poly() {
                Some(p) if p.degree() > 0 => p.roots()?.iter().map(|z| (z.re, z.im)).collect(),
                _ => Vec::new(),
            };
            seigyo_plot::pzmap_figure(&format!("Poles and zeros: {g}"), &poles, &zeros)
        }
        PlotKind::Cdm => {
            let p = expr::parse_poly(e)?;
            design::diagram_figure(&p, &format!("Coefficient diagram: {p}"))?
        }
        PlotKind::Sweep => design::sweep_figure(&parse_model(e)?, placement.name())?.0,
        PlotKind::Smith => {
            // the rightmost characteristic root against the delay mismatch, the exact range and the bound
            let g = parse_model(e)?;
            let c = controller.ok_or_else(|| usage("plot smith needs --controller GC".into()))?;
            let sp = seigyo::smith::SmithPredictor::new(parse_model(c)?, &g)?;
            design::smith_figure(&g, &sp)?
        }
        PlotKind::Impulse => {
            let g = parse_model(e)?;
            check_t_final(t_final)?;
            let roots = seigyo::stability::characteristic_roots(g.den(), 3)?;
            let h =
                t_final.unwrap_or_else(|| seigyo::time::auto_horizon(&g, roots.spectral_abscissa));
            let r = seigyo::time::impulse(&g, h, 1000)?;
            seigyo_plot::step_figure(
                &format!("Impulse response: {g}"),
                &[("g(t)".into(), r.t, r.y)],
                None,
                vec![],
            )
        }
        PlotKind::Pade => {
            // the exact step response against those of Padé models of orders 1, 2 and 4
            let g = parse_model(e)?;
            check_t_final(t_final)?;
            design::pade_figure(&g, t_final)?
        }
        PlotKind::Delays => {
            let g = parse_model(e)?;
            let pl = placement;
            let taus = parse_delays(delays, 200)?;
            design::delays_figure(&g, pl, placement.name(), &taus)?
        }
    };
    if let Some(sz) = size {
        let bad = || {
            usage(format!(
                "--size expects WIDTHxHEIGHT such as 900x600, got \"{sz}\""
            ))
        };
        let (w, h) = sz.split_once('x').ok_or_else(bad)?;
        fig.size = (
            w.trim().parse().map_err(|_| bad())?,
            h.trim().parse().map_err(|_| bad())?,
        );
    }
    let bytes = if png {
        seigyo_plot::render_png(&fig)
    } else {
        seigyo_plot::render_svg(&fig).map(String::into_bytes)
    }
    .map_err(|e| Failure::from(Error::InvalidInput(e.to_string())))?;
    std::fs::write(out, &bytes)
        .map_err(|e| usage(format!("cannot write {}: {e}", out.display())))?;
    let mut v = json!({"file": out.display().to_string(), "kind": kind.name(), "format": if png { "png" } else { "svg" }, "bytes": bytes.len(), "size": [fig.size.0, fig.size.1]});
    if let (Some(o), Some(x)) = (
        v.as_object_mut(),
        extra.as_ref().and_then(|x| x.as_object()),
    ) {
        o.extend(x.clone());
    }
    let mut text = format!("wrote {} ({} bytes)", out.display(), bytes.len());
    if let Some(x) = &extra {
        text += &format!(
            "\nFRD: {} measured lines from {} to {} rad/s{}",
            x["points"],
            x["freq_range_rad_s"][0],
            x["freq_range_rad_s"][1],
            if x["std_band"] == true {
                ", magnitude band |G| -+ std"
            } else {
                ""
            }
        );
        for c in x["comparison"].as_array().into_iter().flatten() {
            text += &format!(
                "\ncompared with {}: largest relative error {}{}",
                c["model"].as_str().unwrap_or(""),
                c["max_rel_error"],
                c["fraction_within_3_std"]
                    .as_f64()
                    .map(|f| format!(", {:.1} % of the lines within 3 std", 100.0 * f))
                    .unwrap_or_default()
            );
        }
    }
    Ok(Output::new(v, text))
}
