//! Checks made before the search: the problem's inputs, the plants' span of time scales, and whether a
//! phase-margin bound is reachable at all.

use super::*;

/// The largest span `slow/fast` of time scales (s) the optimiser's simulations accept: a simulation
/// resolves the fastest scale over a horizon set by the slowest, so its cost grows with the ratio.
pub const MAX_TIME_SCALE_RATIO: f64 = 1e4;

/// The fastest and slowest time scales (s) of a plant: `1/|r|` over its nonzero poles and zeros and its
/// positive delays; `None` when it has none.
pub(super) fn time_scales(g: &Tf) -> Result<Option<(f64, f64)>> {
    let mut v = Vec::new();
    for q in [g.num(), g.den()] {
        for (tau, poly) in q.terms() {
            if *tau > 0.0 {
                v.push(*tau);
            }
            if poly.degree() > 0 {
                v.extend(
                    poly.roots()?
                        .iter()
                        .filter(|z| z.norm() > 0.0)
                        .map(|z| 1.0 / z.norm()),
                );
            }
        }
    }
    Ok(v.iter().cloned().fold(None, |acc: Option<(f64, f64)>, x| {
        Some(acc.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))))
    }))
}

/// Refuses plant sets whose simulations would cost without bound (see [`MAX_TIME_SCALE_RATIO`]).
pub(super) fn check_cost(plants: &[Tf]) -> Result<()> {
    let mut span: Option<(f64, f64)> = None;
    for g in plants {
        if let Some((lo, hi)) = time_scales(g)? {
            span = Some(span.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
    }
    if let Some((fast, slow)) = span {
        if !(slow / fast <= MAX_TIME_SCALE_RATIO) {
            return Err(Error::InvalidInput(format!(
                "the plants' time scales (time constants and delays) span {fast:.3e} s to {slow:.3e} s, a ratio {:.1e} above the {MAX_TIME_SCALE_RATIO:.0e} the tuning simulations accept (each would resolve the fastest scale over a horizon set by the slowest: the cost is unbounded); narrow the uncertainty range",
                slow / fast
            )));
        }
    }
    Ok(())
}

pub(super) fn check_problem(p: &Problem<'_>) -> Result<()> {
    if p.plants.is_empty() {
        return Err(Error::InvalidInput("no plant to tune for".into()));
    }
    check_cost(p.plants)?;
    if !matches!(p.form, Form::Pi | Form::Pid) {
        return Err(Error::InvalidInput(
            "optimisation tuning designs PI or PID controllers".into(),
        ));
    }
    if let Some(n) = p.n {
        if !(n > 0.0 && n.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "the filter divisor N must be positive, got {n}"
            )));
        }
    }
    let s = &p.spec;
    for (name, v, strictly_positive) in [
        ("overshoot", s.overshoot_pct, false),
        ("rise time", s.rise_time, true),
        ("settling time", s.settling_time, true),
        ("Ms", s.ms, true),
        ("u_max", s.u_max, true),
    ] {
        if let Some(x) = v {
            if !(x.is_finite() && (x > 0.0 || (!strictly_positive && x >= 0.0))) {
                return Err(Error::InvalidInput(format!(
                    "the {name} bound must be {}, got {x}",
                    if strictly_positive {
                        "positive"
                    } else {
                        "non-negative"
                    }
                )));
            }
        }
    }
    if let Some(ms) = s.ms {
        if ms <= 1.0 {
            return Err(Error::InvalidInput(format!(
                "Ms >= 1 for every loop: a bound of {ms} cannot be met"
            )));
        }
    }
    for (name, v) in [("phase margin", s.pm_deg), ("gain margin", s.gm_db)] {
        if let Some(x) = v {
            if !x.is_finite() {
                return Err(Error::InvalidInput(format!(
                    "the {name} bound must be finite"
                )));
            }
        }
    }
    if let Some(h) = p.horizon {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "the horizon must be positive, got {h}"
            )));
        }
    }
    Ok(())
}

/// An early, necessary test of a phase-margin bound on the nominal plant, inside the optimiser's search
/// box (each gain within 1000x of the start design's). At a crossover `wc` with the margin `PM` the
/// controller must equal `T = e^{j(PM - 180 deg)}/G(j wc)`: `kp = Re T`, and
/// `kd wc - ki/wc = Im T`, i.e. `ki = wc (kd wc - Im T)` (`kd = 0` for PI). With the ideal derivative on a
/// plant of relative degree 1 the loop is neutral and needs `kd |lim jw G(jw)| < 1` (else infinitely many
/// right-half-plane roots). If no `wc` on a dense grid admits gains inside the box, the specification
/// cannot be met and the optimisation is not started (it would only find designs ever slower).
pub(super) fn pm_reachable(p: &Problem<'_>, g: &Tf, start: &Pid) -> Result<()> {
    let Some(pm) = p.spec.pm_deg else {
        return Ok(());
    };
    let span = 1000.0;
    let inside = |x: f64, x0: f64| x0 > 0.0 && x >= x0 / span && x <= x0 * span;
    let kd0 = start.kd.max(1e-3 * start.kp.max(1e-6));
    // the neutral bound on kd (ideal derivative, relative degree 1)
    let kd_max = match (p.form, p.n, g.as_rational_delay()) {
        (Form::Pid, None, Some((n, d, _))) if d.degree() == n.degree() + 1 => {
            1.0 / (n.leading() / d.leading()).abs()
        }
        _ => f64::INFINITY,
    };
    let (lo, hi) = crate::freq::default_range(g);
    let grid = crate::freq::logspace(lo * 1e-3, hi * 1e3, 4000);
    let rot = crate::linalg::C64::from_polar(1.0, (pm - 180.0).to_radians());
    let mut witnesses: Vec<Pid> = Vec::new();
    for &w in &grid {
        let gw = g.eval_jw(w);
        if !(gw.norm() > 0.0 && gw.norm().is_finite()) {
            continue;
        }
        let t = rot / gw;
        let (kp, im) = (t.re, t.im);
        if !(kp > 0.0 && inside(kp, start.kp)) {
            continue;
        }
        match p.form {
            Form::Pid => {
                // kd over its admissible interval; ki = w (kd w - im) grows with kd
                let kd_lo = (kd0 / span).max(if im > 0.0 { im / w } else { 0.0 });
                let kd_hi = (kd0 * span).min(kd_max);
                if kd_lo.partial_cmp(&kd_hi) != Some(std::cmp::Ordering::Less) {
                    continue;
                }
                let (ki_lo, ki_hi) = (w * (kd_lo * w - im), w * (kd_hi * w - im));
                let ok =
                    ki_hi > 0.0 && ki_hi >= start.ki / span && ki_lo.max(0.0) <= start.ki * span;
                if ok {
                    // the least derivative that keeps ki inside the box
                    let kd = kd_lo.max((start.ki / span / w + im) / w).min(kd_hi);
                    let tf = p.n.map_or(0.0, |n| kd / kp / n);
                    witnesses.push(Pid {
                        kp,
                        ki: w * (kd * w - im),
                        kd,
                        tf,
                    });
                }
            }
            _ => {
                if im < 0.0 && inside(-w * im, start.ki) {
                    witnesses.push(Pid {
                        kp,
                        ki: -w * im,
                        kd: 0.0,
                        tf: 0.0,
                    });
                }
            }
        }
    }
    // the candidates cross over with the margin at one frequency; the loop's margin is the least over
    // its crossovers and it must be stable: probe up to 40 of them (spread over the band)
    let step = witnesses.len().div_ceil(40).max(1);
    let probed = witnesses.iter().step_by(step).count();
    let reached = witnesses.iter().step_by(step).any(|c| {
        let Ok(lp) = loops(g, c, p.structure) else {
            return false;
        };
        let stable = crate::stability::characteristic_roots(lp.reference.den(), 3)
            .map(|r| r.stable)
            .unwrap_or(false);
        stable
            && crate::freq::margins(&lp.open_loop)
                .map(|m| m.phase_margin_deg.is_none_or(|x| x >= pm - 0.5))
                .unwrap_or(false)
    });
    if reached {
        Ok(())
    } else if !witnesses.is_empty() {
        Err(Error::Unsupported(format!(
            "specification cannot be met: PM {pm} deg — of the {:?} controllers (gains within 1000x of the start design) that cross over with that phase margin on the nominal plant {g}, none of the {probed} probed is stable with that margin at every crossover (checked before optimising)",
            p.form
        )))
    } else {
        Err(Error::Unsupported(format!(
            "specification cannot be met: PM {pm} deg — no {:?} with gains within 1000x of the start design ({start:?}) crosses over with that phase margin on the nominal plant {g} (checked before optimising)",
            p.form
        )))
    }
}
