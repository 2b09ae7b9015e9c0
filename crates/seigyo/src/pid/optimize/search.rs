//! The search: COBYLA on the nominal plant subject to the specification on every plant, and the report
//! of the result from an independent analysis.

use super::*;

pub(super) fn optimize_positive(p: &Problem<'_>) -> Result<Tuning> {
    let nominal = &p.plants[0];
    let start = start_design(nominal, p.form)?;
    let horizon = match p.horizon {
        Some(h) => h,
        None => {
            let lp = loops(nominal, &start, p.structure)?;
            let a = crate::time::StepRequest::new(&lp.reference)
                .points(200)
                .options(p.step)
                .run()?;
            let mut h = a.response.horizon_s;
            if let Some(ts) = p.spec.settling_time {
                h = h.max(1.5 * ts);
            }
            h
        }
    };
    let t = time_grid(horizon, POINTS);
    pm_reachable(p, nominal, &start)?;
    let x0: Vec<f64> = if p.form == Form::Pid {
        vec![
            start.kp.max(1e-6).ln(),
            start.ki.max(1e-6).ln(),
            start.kd.max(1e-3 * start.kp.max(1e-6)).ln(),
        ]
    } else {
        vec![start.kp.max(1e-6).ln(), start.ki.max(1e-6).ln()]
    };
    let span = 1000f64.ln();
    let bounds: Vec<(f64, f64)> = x0.iter().map(|x| (x - span, x + span)).collect();
    let need_response = count_constraints(&p.spec) > 0;
    let evals = std::cell::Cell::new(0usize);
    // cancelled (crate::cancel): COBYLA cannot be stopped from its callbacks, so every point it still
    // asks for costs nothing, and the search returns the cancellation after it
    let stopped = std::cell::RefCell::new(None::<Error>);
    let failure = std::cell::RefCell::new(None::<Error>);
    // the objective and all constraints of one point, cached: COBYLA asks for them separately
    let cache = std::cell::RefCell::new((Vec::<f64>::new(), 0.0f64, Vec::<f64>::new()));
    let point = |x: &[f64]| -> (f64, Vec<f64>) {
        {
            let c = cache.borrow();
            if c.0.as_slice() == x {
                return (c.1, c.2.clone());
            }
        }
        let idle = || (0.0, vec![0.0; count_constraints(&p.spec) * p.plants.len()]);
        if stopped.borrow().is_some() {
            return idle();
        }
        if let Err(e) = crate::cancel::check() {
            *stopped.borrow_mut() = Some(e);
            return idle();
        }
        evals.set(evals.get() + 1);
        let pid = build(p.form, p.n, x);
        let mut cons = Vec::new();
        let mut obj = f64::INFINITY;
        for (i, g) in p.plants.iter().enumerate() {
            match evaluate(g, &pid, p, &t, need_response, true) {
                Ok(e) => {
                    if i == 0 {
                        obj = e.objective;
                    }
                    constraint_values(p, &e, &mut cons);
                }
                Err(err @ Error::Cancelled(_)) => {
                    *stopped.borrow_mut() = Some(err);
                    return idle();
                }
                Err(err) => {
                    if matches!(err, Error::Unsupported(_) | Error::InvalidInput(_)) {
                        failure.borrow_mut().get_or_insert(err);
                    }
                    for _ in 0..count_constraints(&p.spec) {
                        cons.push(-1.0);
                    }
                }
            }
        }
        // an unstable or failed design: a large objective that still points back (distance from the start)
        if !obj.is_finite() {
            obj = 1e6 * (1.0 + x.iter().zip(&x0).map(|(a, b)| (a - b).abs()).sum::<f64>());
        }
        *cache.borrow_mut() = (x.to_vec(), obj, cons.clone());
        (obj, cons)
    };
    let ncons = count_constraints(&p.spec) * p.plants.len();
    // Should the result still violate a constraint, the run restarts from it with the constraints tightened
    // by the violation found, up to four times.
    // The constraints are enforced with a relative margin of 1e-5 so that the result still meets them when
    // measured by the independent analysis (whose metrics agree to ~1e-7).
    let margin = std::cell::Cell::new(1e-5f64);
    // COBYLA's own merit function may stop at an infeasible point when a constraint is strongly curved
    // (seen on overshoot bounds); an exact (linear) penalty on the violation in the objective steers it
    // back, and the constraints are still passed to it.
    let weight = 10.0 * point(&x0).0.abs().max(1e-12);
    let objective = |x: &[f64], _: &mut ()| {
        let (f, c) = point(x);
        let viol: f64 = c.iter().map(|v| (margin.get() - v).max(0.0)).sum();
        f + weight * viol
    };
    let cons_fns: Vec<Box<dyn Fn(&[f64], &mut ()) -> f64 + '_>> = (0..ncons)
        .map(|k| {
            let point = &point;
            let margin = &margin;
            Box::new(move |x: &[f64], _: &mut ()| point(x).1[k] - margin.get())
                as Box<dyn Fn(&[f64], &mut ()) -> f64>
        })
        .collect();
    let cons_refs: Vec<&dyn Fn(&[f64], &mut ()) -> f64> =
        cons_fns.iter().map(|f| f.as_ref()).collect();
    let tol = cobyla::StopTols {
        xtol_rel: 1e-6,
        ..Default::default()
    };
    let mut x = x0.clone();
    let mut obj = f64::INFINITY;
    let mut rho = 0.5;
    let mut met_in_search = count_constraints(&p.spec) == 0;
    for _attempt in 0..5 {
        let res = cobyla::minimize(
            objective,
            &x,
            &bounds,
            &cons_refs,
            (),
            600,
            cobyla::RhoBeg::All(rho),
            Some(tol.clone()),
        );
        if let Some(e) = stopped.borrow_mut().take() {
            return Err(e);
        }
        if let Some(e) = failure.borrow_mut().take() {
            return Err(e);
        }
        x = match res {
            Ok((_, x, _)) | Err((_, x, _)) => x,
        };
        obj = point(&x).0;
        let worst = point(&x).1.iter().cloned().fold(f64::INFINITY, f64::min);
        met_in_search = worst >= 0.0;
        if worst >= 0.0 {
            break;
        }
        margin.set(margin.get() - 1.5 * worst);
        rho = 0.1;
    }
    let pid = build(p.form, p.n, &x);
    let report = report(p, &pid, obj, horizon, evals.get(), start).map_err(|e| {
        if met_in_search {
            e
        } else {
            // the analysis of a design that already misses the specification failed: say what failed first
            Error::Unsupported(format!(
                "specification cannot be met: the optimiser's best design ({pid:?}) violates it, and its analysis fails: {e}"
            ))
        }
    })?;
    let mut warnings = Vec::new();
    if !report.all_met {
        let failed: Vec<&'static str> = report
            .constraints
            .iter()
            .filter(|c| !c.met)
            .map(|c| c.name)
            .collect();
        warnings.push(TuningWarning::SpecNotMet { failed });
    }
    let mut tu = Tuning::new(
        pid,
        format!(
            "optimisation (COBYLA) of {:?} for a {:?} step, {:?}{}{}",
            p.criterion,
            p.input,
            p.form,
            if count_constraints(&p.spec) > 0 {
                " subject to the specification"
            } else {
                ""
            },
            if p.plants.len() > 1 {
                format!(" on {} plants", p.plants.len())
            } else {
                String::new()
            }
        ),
        warnings,
    );
    tu.structure = p.structure;
    tu.optimization = Some(report);
    Ok(tu)
}

/// The result's constraints from an independent analysis of each plant's loop (automatic horizon).
pub(super) fn report(
    p: &Problem<'_>,
    pid: &Pid,
    objective: f64,
    horizon: f64,
    evaluations: usize,
    start: Pid,
) -> Result<Optimization> {
    let bs = bounds(&p.spec);
    let mut rows: Vec<ConstraintReport> = Vec::new();
    // per row, the slack of its worst plant
    let mut worst = Vec::new();
    let mut final_objective = None;
    for (i, g) in p.plants.iter().enumerate() {
        let a = crate::pid::analyze(g, pid, p.structure, &p.step, 1000)?;
        let Some(resp) = &a.responses else {
            return Err(crate::error::Error::Numerical(
                "the loop's responses could not be simulated for the report".into(),
            ));
        };
        if i == 0 {
            // the nominal plant's reported step: its exact integral is the objective users see
            let info = match p.input {
                StepInput::Reference => &resp.reference.info,
                StepInput::Disturbance => &resp.disturbance.info,
            };
            final_objective = match p.criterion {
                Criterion::Iae => info.iae,
                Criterion::Ise => info.ise,
                Criterion::Itae => info.itae,
            };
        }
        let stable = a.margins.closed_loop_stable && a.characteristic.stable;
        let info = &resp.reference.info;
        let mut entries = vec![(("stable", 1.0, false, 1.0), Some(stable as u8 as f64))];
        for &b in &bs {
            let value = match b.0 {
                "overshoot_pct" => info.overshoot_pct,
                "rise_time" => info.rise_time,
                "settling_time" => info.settling_time,
                "pm_deg" => a.margins.phase_margin_deg.or(Some(f64::INFINITY)),
                "gm_db" => a.margins.gain_margin_db.or(Some(f64::INFINITY)),
                "ms" => {
                    Some(crate::freq::sensitivity(&loops(g, pid, p.structure)?.open_loop, None)?.ms)
                }
                _ => resp
                    .control
                    .as_ref()
                    .map(|u| u.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
            };
            entries.push((b, value));
        }
        for (k, (b, value)) in entries.into_iter().enumerate() {
            let sl = slack(b, value);
            let met = stable && sl >= -1e-9;
            let row = ConstraintReport {
                name: b.0,
                limit: b.1,
                value,
                met,
                active: b.0 != "stable" && sl.abs() < 0.02,
                worst_plant: i,
            };
            if i == 0 {
                rows.push(row);
                worst.push(sl);
            } else if sl < worst[k] {
                let all_met = rows[k].met && met;
                rows[k] = ConstraintReport {
                    met: all_met,
                    ..row
                };
                worst[k] = sl;
            } else if !met {
                rows[k].met = false;
            }
        }
    }
    let all_met = rows.iter().all(|r| r.met);
    Ok(Optimization {
        objective: final_objective.unwrap_or(objective),
        search_objective: objective,
        criterion: p.criterion,
        input: p.input,
        constraints: rows,
        all_met,
        evaluations,
        plants: p.plants.len(),
        horizon_s: horizon,
        start,
    })
}
