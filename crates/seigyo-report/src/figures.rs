//! The figures of a design file's `[[plot]]` tables (step, disturbance, bode, nyquist, pzmap, sweep,
//! delays, cdm, smith, pade, roots, gain-limits, digital), read from the typed designs
//! ([`seigyo::design::Designed`]: their loops and extras), and the figure helpers the command line's
//! `seigyo plot` shares.

use serde_json::{Value, json};

use seigyo::design::{Designed, Extras};
use seigyo::{Poly, Tf};

use crate::design::{Ctx, PlotSpec};

/// The grid of a parameter study: `points` values over `range` (both required).
pub(crate) fn param_grid(p: &PlotSpec) -> Result<(String, Vec<f64>), String> {
    let name = p
        .parameter
        .clone()
        .ok_or_else(|| format!("plot kind {} needs `parameter`", p.kind))?;
    let [lo, hi] = p
        .range
        .ok_or_else(|| format!("plot kind {} needs `range = [lo, hi]`", p.kind))?;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(format!(
            "range must be [lo, hi] with lo < hi, got [{lo}, {hi}]"
        ));
    }
    let n = p.points.unwrap_or(60);
    if !(2..=400).contains(&n) {
        return Err(format!("points must be 2 to 400, got {n}"));
    }
    Ok((
        name,
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect(),
    ))
}

/// A parameter name substituted into an expression must occur in it as a name.
pub(crate) fn check_param(expr: &str, name: &str) -> Result<(), String> {
    if crate::text::substitute(expr, name, 1.0) == expr {
        return Err(format!(
            "the parameter '{name}' does not appear in \"{expr}\""
        ));
    }
    Ok(())
}

/// The figure of one `[[plot]]` table over the chosen designs, and its data for `results.json` (the
/// `sweeps` list) when the kind has some.
pub(crate) fn figure(
    g: &Tf,
    plant_expr: &str,
    ctx: &Ctx<'_>,
    p: &PlotSpec,
    ds: &[&Designed],
    // whether the returned message is a mistake in the plot's table (true) or a figure without an answer
    code: &std::cell::Cell<bool>,
) -> Result<(seigyo_plot::Figure, Option<Value>), String> {
    let e = |x: seigyo::Error| {
        if !x.is_input_error() {
            code.set(false);
        }
        x.to_string()
    };
    let kind = p.kind.as_str();
    let title = |default: String| p.title.clone().unwrap_or(default);
    if let Some(h) = p.horizon {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("horizon must be positive, got {h}"));
        }
    }
    let (fig, data) = match kind {
        "sweep" => {
            // the sweep's limits go into the results too (seed 000 §3.2: the admissible interval)
            let placement = p.placement.as_deref().unwrap_or("multiple");
            let (fig, sw) = sweep_figure(g, placement).map_err(e)?;
            let mut data = serde_json::to_value(&sw.limits).map_err(|x| x.to_string())?;
            data["kind"] = json!("sweep");
            data["placement"] = json!(placement);
            (fig, Some(data))
        }
        "step" | "disturbance" => {
            let cls: Vec<(String, &Tf)> = ds
                .iter()
                .map(|d| {
                    (
                        d.name.clone(),
                        if kind == "step" {
                            &d.lp.reference
                        } else {
                            &d.lp.disturbance
                        },
                    )
                })
                .collect();
            let mut analyses = Vec::new();
            let mut horizon: f64 = 0.0;
            // a disturbance step's error integrals are of e = -y (reference 0)
            let step_opts = if kind == "step" {
                ctx.step
            } else {
                ctx.step.for_disturbance()
            };
            for (_, cl) in &cls {
                let a = seigyo::time::StepRequest::new(cl)
                    .horizon(p.horizon)
                    .points(200)
                    .options(step_opts)
                    .run()
                    .ok();
                // the window that shows each response (not the slowest root's horizon: a nearly
                // cancelled pole made it 14 s for a loop that settles in 1 s)
                if let Some(a) = &a {
                    horizon = horizon.max(a.view_horizon());
                }
                analyses.push(a);
            }
            if let Some(h) = p.horizon {
                horizon = h;
            }
            if horizon.is_nan() || horizon <= 0.0 {
                horizon = 1.0;
            }
            let mut series = Vec::new();
            for (name, cl) in &cls {
                let r = seigyo::time::step(cl, horizon, 1000).map_err(e)?;
                series.push((name.clone(), r.t, r.y));
            }
            // one design: its metrics marked; the band when every design settles to the same value
            let finals: Vec<Option<f64>> = analyses
                .iter()
                .map(|a| a.as_ref().and_then(|a| a.info.steady_state))
                .collect();
            let band = match finals.first() {
                Some(Some(y0))
                    if kind == "step"
                        && finals.iter().all(|y| {
                            y.is_some_and(|y| (y - y0).abs() <= 1e-6 * y0.abs().max(1.0))
                        }) =>
                {
                    Some((*y0, ctx.step.settling_band))
                }
                _ => None,
            };
            let mut markers = Vec::new();
            if let [Some(a)] = analyses.as_slice() {
                markers = step_markers(a, kind == "disturbance", horizon);
            }
            let default = if kind == "step" {
                format!("Reference steps on {g}")
            } else {
                format!("Unit step disturbances at the input of {g}")
            };
            (
                seigyo_plot::step_figure(&title(default), &series, band, markers),
                None,
            )
        }
        "bode" | "nyquist" => {
            let mut bs = Vec::new();
            let mut ns = Vec::new();
            // one frequency range for all loops: the widest of their picture ranges
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for d in ds {
                let (a, b) = seigyo::freq::plot_range(&d.lp.open_loop);
                lo = lo.min(a);
                hi = hi.max(b);
            }
            let mut marks = seigyo_plot::BodeMarks::default();
            for d in ds {
                let l = d.lp.open_loop.clone();
                let w = seigyo::freq::grid_between(&l, lo, hi);
                let mut label = d.name.clone();
                if kind == "bode" {
                    // several loops: the margins go into the legend, the crossovers are marked unlabelled
                    if let Ok(mut mk) = bode_marks(&l, 1.0) {
                        if ds.len() > 1 {
                            let texts: Vec<String> = mk
                                .gain_crossovers
                                .iter()
                                .take(1)
                                .chain(mk.phase_crossovers.iter())
                                .map(|m| m.2.clone())
                                .collect();
                            if !texts.is_empty() {
                                label = format!("{} ({})", d.name, texts.join(", "));
                            }
                            for m in mk
                                .gain_crossovers
                                .iter_mut()
                                .chain(mk.phase_crossovers.iter_mut())
                            {
                                m.2.clear();
                            }
                        }
                        marks.gain_crossovers.extend(mk.gain_crossovers);
                        marks.phase_crossovers.extend(mk.phase_crossovers);
                    }
                    let b = seigyo::freq::bode(&l, &w).map_err(e)?;
                    bs.push(seigyo_plot::BodeSeries {
                        label,
                        w,
                        mag_db: b.mag_db,
                        phase_deg: b.phase_deg,
                    });
                } else {
                    let n = seigyo::freq::nyquist(&l, &w);
                    ns.push((d.name.clone(), n.re, n.im));
                }
            }
            let t = title(format!("Loops on {g}"));
            (
                if kind == "bode" {
                    seigyo_plot::bode_figure(&t, &bs, false, &marks)
                } else {
                    seigyo_plot::nyquist_figure(&t, &ns)
                },
                None,
            )
        }
        "delays" => {
            let placement = p.placement.as_deref().unwrap_or("multiple");
            let pl = seigyo::pid::Placement::parse(placement).map_err(e)?;
            // the seed's 5..50 ms range
            let taus: Vec<f64> = (1..=10).map(|k| 0.005 * k as f64).collect();
            (delays_figure(g, pl, placement, &taus).map_err(e)?, None)
        }
        "pzmap" => {
            // the rightmost closed-loop characteristic roots of each design, one colour each
            let mut lines = Vec::new();
            for d in ds {
                let r =
                    seigyo::stability::characteristic_roots(&d.lp.characteristic, 12).map_err(e)?;
                lines.push(
                    seigyo_plot::Line::new(
                        d.name.clone(),
                        r.roots.iter().map(|z| z.re).collect(),
                        r.roots.iter().map(|z| z.im).collect(),
                    )
                    .points(seigyo_plot::Glyph::Cross),
                );
            }
            let mut f =
                seigyo_plot::pzmap_figure(&title(format!("Closed-loop roots on {g}")), &[], &[]);
            f.panels[0].lines = lines;
            // every root whole, the imaginary axis in view, the legend off the roots
            seigyo_plot::fit_root_map(&mut f.panels[0]);
            (f, None)
        }
        "cdm" => {
            let (d, p_cdm) = ds
                .iter()
                .find_map(|d| match &d.design {
                    Extras::Cdm { diagram_coeffs, .. } => Some((d, diagram_coeffs)),
                    _ => None,
                })
                .ok_or_else(|| "a cdm plot needs a cdm design".to_string())?;
            (
                diagram_figure(
                    p_cdm,
                    &title(format!("Coefficient diagram of '{}'", d.name)),
                )
                .map_err(e)?,
                None,
            )
        }
        "smith" => {
            let d = ds
                .iter()
                .find(|d| d.lp.smith.is_some())
                .ok_or_else(|| "a smith plot needs a smith design".to_string())?;
            let sp = d.lp.smith.as_ref().ok_or("no smith design")?;
            let mut f = smith_figure(&d.plant, sp).map_err(e)?;
            if let Some(t) = &p.title {
                f.title = t.clone();
            }
            (f, None)
        }
        "pade" => {
            let mut f = pade_figure(g, p.horizon).map_err(e)?;
            if let Some(t) = &p.title {
                f.title = t.clone();
            }
            (f, None)
        }
        "roots" => {
            // seed 002 §2: the rightmost roots of a characteristic equation against a parameter
            let q = p.characteristic.as_deref().ok_or(
                "plot kind roots needs `characteristic` (an expression in s and the parameter)",
            )?;
            let (name, values) = param_grid(p)?;
            check_param(q, &name)?;
            let count = p.count.unwrap_or(3);
            if !(1..=20).contains(&count) {
                return Err(format!("count must be 1 to 20, got {count}"));
            }
            let family = |v: f64| -> seigyo::Result<seigyo::delay::QuasiPoly> {
                let t = seigyo::expr::parse(&crate::text::substitute(q, &name, v))?;
                if t.den().as_poly().is_none_or(|d| d.degree() > 0) {
                    return Err(seigyo::Error::InvalidInput(format!(
                        "the characteristic \"{q}\" must be a quasi-polynomial (no denominator)"
                    )));
                }
                let d0 = t.den().as_poly().map(|d| d.coeffs()[0]).unwrap_or(1.0);
                Ok(t.num().scale(1.0 / d0))
            };
            let st = seigyo::stability::root_study(&family, &values, 2 * count).map_err(e)?;
            let mut lines = Vec::new();
            // one point per real root or conjugate pair (a pair shares its real part)
            let upper: Vec<Vec<f64>> = st
                .roots
                .iter()
                .map(|rs| {
                    rs.iter()
                        .filter(|r| r.im >= -1e-9 * r.re.abs().max(1.0))
                        .map(|r| r.re)
                        .collect()
                })
                .collect();
            for k in 0..count {
                let (mut x, mut y) = (Vec::new(), Vec::new());
                for (i, v) in values.iter().enumerate() {
                    if let Some(re) = upper[i].get(k) {
                        x.push(*v);
                        y.push(*re);
                    }
                }
                if x.is_empty() {
                    continue;
                }
                let label = match k {
                    0 => "rightmost root (or pair)".to_string(),
                    1 => "second".to_string(),
                    2 => "third".to_string(),
                    _ => format!("{}th", k + 1),
                };
                lines.push(seigyo_plot::Line::new(label, x, y).points(seigyo_plot::Glyph::Dot));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!("Roots of {q} = 0 against {name}")),
                &[],
                None,
                vec![],
            );
            let pa = &mut f.panels[0];
            pa.lines = lines;
            pa.x_label = name.clone();
            pa.y_label = "real part of the root (1/s)".into();
            pa.hlines = vec![(0.0, String::new())];
            pa.legend = seigyo_plot::LegendAt::LowerRight;
            for b in &st.boundaries {
                pa.vlines.push((*b, format!("{name} = {b:.6}")));
            }
            let data = json!({
                "kind": "roots", "characteristic": q, "parameter": name,
                "stability_boundaries": st.boundaries,
                "values": st.values, "spectral_abscissa": st.abscissa, "stable": st.stable,
            });
            (f, Some(data))
        }
        "gain-limits" => {
            // seed 002 eq. 12-16: the stabilising P gains of a plant against a parameter
            let expr = p.expr.as_deref().unwrap_or(plant_expr);
            let (name, values) = param_grid(p)?;
            check_param(expr, &name)?;
            let (mut lo, mut hi) = (Vec::new(), Vec::new());
            let mut rows = Vec::new();
            for &v in &values {
                let t = seigyo::expr::parse(&crate::text::substitute(expr, &name, v)).map_err(e)?;
                let sg = seigyo::freq::stable_gains(&t).map_err(e)?;
                // the interval containing small positive gains (or the first)
                let iv = sg
                    .intervals
                    .iter()
                    .find(|iv| iv[1] > 0.0)
                    .or(sg.intervals.first())
                    .copied();
                lo.push(iv.map_or(f64::NAN, |iv| iv[0]));
                hi.push(iv.map_or(f64::NAN, |iv| iv[1]));
                rows.push(json!({"value": v, "intervals": sg.intervals.iter().map(|iv| iv.iter().map(|x| if x.is_finite() { json!(x) } else { Value::Null }).collect::<Vec<_>>()).collect::<Vec<_>>()}));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!("Stabilising P gains of {expr} against {name}")),
                &[
                    ("upper limit".to_string(), values.clone(), hi),
                    ("lower limit".to_string(), values.clone(), lo),
                ],
                None,
                vec![],
            );
            let pa = &mut f.panels[0];
            pa.x_label = name.clone();
            pa.y_label = "proportional gain K".into();
            pa.hlines = vec![(0.0, String::new())];
            pa.legend = seigyo_plot::LegendAt::UpperLeft;
            let data =
                json!({"kind": "gain-limits", "plant": expr, "parameter": name, "gains": rows});
            (f, Some(data))
        }
        "digital" => {
            // seed 001 §3.2: the position and velocity algorithms on the sampled loop
            let ts =
                p.ts.ok_or("plot kind digital needs `ts` (the sample time, s)")?;
            let d = ds
                .iter()
                .find(|d| d.pid.is_some())
                .ok_or("a digital plot needs a pid or tune design")?;
            let (pid, st) = d.pid.ok_or("no pid design")?;
            if pid.kp == 0.0 {
                return Err("a digital plot needs a PID with Kp != 0 (the standard form)".into());
            }
            let sf = pid.standard();
            let (b, c) = st.weights();
            let mut cfg =
                seigyo_runtime::PidConfig::new(sf.k, sf.ti.filter(|t| t.is_finite()), sf.td, ts);
            cfg.b = b;
            cfg.c = c;
            cfg.n = sf.n;
            if let Some([l, h]) = p.limits {
                if l.is_nan() || h.is_nan() || l >= h {
                    return Err(format!(
                        "limits must be [lo, hi] with lo < hi, got [{l}, {h}]"
                    ));
                }
                cfg.limits = (l, h);
            }
            let horizon = match p.horizon {
                Some(h) => h,
                None => seigyo::time::StepRequest::new(&d.lp.reference)
                    .points(200)
                    .options(ctx.step)
                    .run()
                    .map(|a| a.response.horizon_s)
                    .unwrap_or(10.0),
            };
            let dist = p.disturbance_at.map(|t| (t, 1.0));
            let mut ys = Vec::new();
            let mut us = Vec::new();
            let mut rows = Vec::new();
            for alg in [
                seigyo::pid::digital::Algorithm::Position,
                seigyo::pid::digital::Algorithm::Velocity,
            ] {
                let r = seigyo::pid::digital::sampled_step(&d.plant, &cfg, alg, horizon, 1.0, dist)
                    .map_err(e)?;
                let label = format!("{alg:?} algorithm").to_lowercase();
                let peak = r.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                rows.push(json!({"algorithm": alg, "peak": peak, "saturated_samples": r.saturated_samples, "note": r.plant_note}));
                let (tx, uy) = seigyo_plot::stairs(&r.t, &r.u);
                ys.push(seigyo_plot::Line::new(
                    label.clone(),
                    r.t.clone(),
                    r.y.clone(),
                ));
                us.push(seigyo_plot::Line::new(label, tx, uy));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!(
                    "Digital PID '{}' at T = {ts} s: position against velocity algorithm",
                    d.name
                )),
                &[],
                None,
                vec![],
            );
            f.panels[0].lines = ys;
            f.panels[0].y_label = "output y (at the samples)".into();
            let mut up = f.panels[0].clone();
            up.lines = us;
            up.y_label = "controller output u".into();
            up.hlines = p
                .limits
                .map(|[l, h]| vec![(l, "limit".to_string()), (h, "limit".to_string())])
                .unwrap_or_default();
            up.legend = seigyo_plot::LegendAt::UpperRight;
            f.panels.push(up);
            f.size = (900, 800);
            let data = json!({"kind": "digital", "design": d.name, "ts": ts, "limits": p.limits, "algorithms": rows});
            (f, Some(data))
        }
        other => {
            return Err(format!(
                "unknown plot kind '{other}' (step, disturbance, bode, nyquist, pzmap, sweep, delays, cdm, smith, pade, roots, gain-limits, digital, simulation, identification, relay)"
            ));
        }
    };
    Ok((fig, data))
}

/// The marked points of one step response within `horizon`: of a reference step its peak and settling
/// time; of a disturbance step its largest deviation and, for a response that returns to 0 (integral
/// action), when it has recovered, else the deviation it keeps (the reference step's "peak" and "settled"
/// do not read as such on a disturbance).
pub fn step_markers(
    a: &seigyo::time::StepAnalysis,
    disturbance: bool,
    horizon: f64,
) -> Vec<seigyo_plot::Marker> {
    let i = &a.info;
    let mut markers = Vec::new();
    let returns = i
        .notes
        .iter()
        .any(|n| matches!(n, seigyo::time::StepNote::ReturnsToInitialValue));
    if let (Some(pk), Some(tp)) = (i.peak, i.peak_time.filter(|t| *t <= horizon)) {
        markers.push(seigyo_plot::Marker {
            label: if disturbance {
                format!("largest deviation {pk:.4} at {tp:.3} s")
            } else {
                format!("peak {pk:.4} at {tp:.3} s")
            },
            x: tp,
            y: pk,
        });
    }
    if let Some(ts) = i.settling_time.filter(|t| *t <= horizon) {
        let y = a.response.eval(ts);
        markers.push(seigyo_plot::Marker {
            label: match (disturbance, returns, i.steady_state) {
                (false, _, _) => format!("settled {ts:.3} s"),
                (true, true, _) => format!("recovered {ts:.3} s"),
                (true, false, Some(yss)) => format!("stays at {yss:.4} from {ts:.3} s"),
                (true, false, None) => format!("settled {ts:.3} s"),
            },
            x: ts,
            y,
        });
    }
    markers
}

/// The pole-placement sweep figure (seed 000 Fig. 7) of `g` (shared by `seigyo plot sweep`).
pub fn sweep_figure(
    g: &Tf,
    placement: &str,
) -> Result<(seigyo_plot::Figure, seigyo::pid::PoleSweep), seigyo::Error> {
    let pl = seigyo::pid::Placement::parse(placement)?;
    let sw = seigyo::pid::pole_placement_sweep(g, pl, (1.0, 200.0, 0.1), 2, None)?;
    let sc = &sw.limits.sign_changes_hz;
    let fig = seigyo_plot::sweep_figure(
        &format!("Pole placement ({placement}) on {g}: gains against the pole frequency"),
        &sw.f_hz,
        [&sw.kp, &sw.ki, &sw.kd, &sw.tau_d],
        [&sc[0], &sc[1], &sc[2], &sc[3]],
        &sw.limits.asymptote_hz,
    );
    Ok((fig, sw))
}

/// The coefficient diagram of `P(s)` (shared by `seigyo plot cdm`).
pub fn diagram_figure(p: &Poly, title: &str) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let a = seigyo::cdm::analyze(p)?;
    let mut asc = a.coeffs.clone();
    asc.reverse();
    Ok(seigyo_plot::coefficient_diagram_figure(
        title,
        &asc,
        &a.gamma,
        &a.gamma_limit,
    ))
}

/// The admissible pole frequencies against the delay (seed 000 Fig. 8), shared by `seigyo plot delays` and
/// design files.
pub fn delays_figure(
    g: &Tf,
    pl: seigyo::pid::Placement,
    placement: &str,
    taus: &[f64],
) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let ls = seigyo::pid::pole_placement_delay_sweep(g, pl, 1.0, 400.0, 0.1, 2, taus)?;
    let pick = |f: &dyn Fn(&seigyo::pid::DelayLimits) -> Option<f64>| -> Vec<f64> {
        ls.iter().map(|l| f(l).unwrap_or(f64::NAN)).collect()
    };
    let lines = vec![
        (
            "asymptote (Ki, Kd, tau_d change sign)".to_string(),
            pick(&|l| l.limits.asymptote_hz.first().copied()),
        ),
        (
            "lower limit (Kp > 0)".to_string(),
            pick(&|l| l.limits.admissible_hz.first().map(|a| a[0])),
        ),
        (
            "upper limit (tau_d > 0)".to_string(),
            pick(&|l| l.limits.admissible_hz.first().map(|a| a[1])),
        ),
    ];
    Ok(seigyo_plot::limits_figure(
        &format!("Pole placement ({placement}): admissible pole frequencies against the delay"),
        taus,
        &lines,
    ))
}

/// The rightmost characteristic root of a Smith predictor loop against the delay mismatch, with the exact
/// stable range and the seed 002 bound marked (shared by `seigyo plot smith` and design files).
pub fn smith_figure(
    g: &Tf,
    sp: &seigyo::smith::SmithPredictor,
) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let mm = seigyo::smith::mismatch(sp)?;
    let [lo, hi] = mm.delay_mismatch_range_s;
    let span = if hi.is_finite() {
        hi.max(-lo)
    } else {
        sp.model_delay.max(1e-3)
    };
    let (a, b) = (
        (-sp.model_delay).max(lo - 0.5 * span),
        if hi.is_finite() {
            hi + 0.5 * span
        } else {
            2.0 * span
        },
    );
    let dl: Vec<f64> = (0..=160).map(|k| a + (b - a) * k as f64 / 160.0).collect();
    let re = seigyo::smith::rightmost_root_against_mismatch(sp, &dl)?;
    let mut fig = seigyo_plot::step_figure(
        &format!("Smith predictor on {g}: stability against the delay mismatch"),
        &[("rightmost root (1/s)".into(), dl, re)],
        None,
        vec![],
    );
    let p = &mut fig.panels[0];
    p.x_label = "delay mismatch dL (s)".into();
    p.y_label = "Re of the rightmost root (1/s)".into();
    p.hlines = vec![(0.0, String::new())];
    for x in [lo, hi] {
        if x.is_finite() && x > -sp.model_delay {
            p.vlines.push((x, format!("range {x:.4} s")));
        }
    }
    if let Some(bd) = mm.mismatch_bound_s.filter(|x| x.is_finite()) {
        p.vlines.push((bd, format!("bound {bd:.4} s")));
        p.vlines.push((-bd, format!("bound -{bd:.4} s")));
    }
    Ok(fig)
}

/// The exact step response of `g` against those of its Padé models of orders 1, 2 and 4 (shared by
/// `seigyo plot pade` and design files).
pub fn pade_figure(g: &Tf, horizon: Option<f64>) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let roots = seigyo::stability::characteristic_roots(g.den(), 3)?;
    let h = horizon.unwrap_or_else(|| seigyo::time::auto_horizon(g, roots.spectral_abscissa));
    let exact = seigyo::time::step(g, h, 1000)?;
    let mut series = vec![("exact delay".to_string(), exact.t.clone(), exact.y)];
    for n in [1usize, 2, 4] {
        let m = seigyo::approx::pade(g, n, None)?.model;
        let r = seigyo::time::step(&m, h, 1000)?;
        series.push((format!("Padé [{n}/{n}]"), r.t, r.y));
    }
    Ok(seigyo_plot::step_figure(
        &format!("Exact delay against Padé models: {g}"),
        &series,
        None,
        vec![],
    ))
}

/// The margins of the loop `l` as Bode marks (frequencies scaled by `k`: 1 for rad/s, `1/(2 pi)` for Hz):
/// every gain crossover with its phase margin, the limiting phase crossover with the gain margin.
pub fn bode_marks(l: &Tf, k: f64) -> Result<seigyo_plot::BodeMarks, seigyo::Error> {
    let m = seigyo::freq::margins(l)?;
    let mut marks = seigyo_plot::BodeMarks::default();
    for c in &m.crossings.gain {
        // the marker sits on the plotted (unwrapped) phase: read it there
        let ph = seigyo::freq::bode(l, &[c.w_rad_s])
            .map(|b| b.phase_deg[0])
            .unwrap_or(c.phase_margin_deg - 180.0);
        marks.gain_crossovers.push((
            c.w_rad_s * k,
            ph,
            format!("PM {:.1} deg", c.phase_margin_deg),
        ));
    }
    if let (Some(wp), Some(gm)) = (m.phase_crossover_rad_s, m.gain_margin_db) {
        marks
            .phase_crossovers
            .push((wp * k, -gm, format!("GM {gm:.1} dB")));
    }
    Ok(marks)
}
