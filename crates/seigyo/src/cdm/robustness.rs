//! The loop of a CDM design (delay exact), robustness over plant variations (seed 003 §2.5) and the
//! comparison with the LQ optimal servo (seed 003 Table 7, §5).

use serde::Serialize;

use super::analysis::{Analysis, analyze};
use super::design::Design;
use crate::error::{Error, Result};
use crate::poly::Poly;

// ---------------------------------------------------------------------------------------------------------
// The loop of a design, "screen optimize", robustness
// ---------------------------------------------------------------------------------------------------------

/// The loop of `Ac u = Ba r - Bc y` around `Bp/Ap e^{-delay s}` (delay exact): the design layer's
/// [`Loop::two_dof`](crate::design::Loop::two_dof), characteristic quasi-polynomial `Ap Ac + Bp Bc e^{-Ls}`.
pub fn control_loop(
    ap: &Poly,
    bp: &Poly,
    delay: f64,
    ac: &Poly,
    bc: &Poly,
    ba: &Poly,
) -> Result<crate::design::Loop> {
    use crate::delay::QuasiPoly;
    let g = crate::tf::Tf::new(
        QuasiPoly::delayed(bp.clone(), delay),
        QuasiPoly::from_poly(ap.clone()),
    )?;
    crate::design::Loop::two_dof(&g, ba, bc, ac)
}

/// The [`LoopAnalysis`](crate::design::LoopAnalysis) of [`control_loop`] with its responses on `points`
/// points: margins of `Bc Bp e^{-Ls}/(Ac Ap)`, the roots, the reference step
/// `Ba Bp e^{-Ls}/(Ap Ac + Bp Bc e^{-Ls})`, the disturbance step and the control signal.
pub fn loop_analysis(
    ap: &Poly,
    bp: &Poly,
    delay: f64,
    controller: (&Poly, &Poly, &Poly),
    points: usize,
) -> Result<crate::design::LoopAnalysis> {
    let (ac, bc, ba) = controller;
    control_loop(ap, bp, delay, ac, bc, ba)?.analyze(&crate::design::AnalysisOptions {
        responses: Some(points),
        ..Default::default()
    })
}

/// Robustness (seed 003 §2.5): the analysis of `P` for each perturbed plant `(Ap, Bp)` with the controller
/// kept, and whether every one is stable.
#[derive(Clone, Debug, Serialize)]
pub struct Robustness {
    /// One analysis per plant.
    pub cases: Vec<Analysis>,
    /// All stable.
    pub stable_over_all: bool,
    /// The range of `tau` over the plants.
    pub tau_range: [f64; 2],
    /// The range of each `gamma_i` over the plants.
    pub gamma_ranges: Vec<[f64; 2]>,
}

/// [`Robustness`] of the controller `Ac`, `Bc` over the plants.
pub fn robustness(plants: &[(Poly, Poly)], ac: &Poly, bc: &Poly) -> Result<Robustness> {
    if plants.is_empty() {
        return Err(Error::InvalidInput("no plant to check".into()));
    }
    let cases: Vec<Analysis> = plants
        .iter()
        .map(|(ap, bp)| analyze(&(&(ap * ac) + &(bp * bc))))
        .collect::<Result<_>>()?;
    let m = cases.iter().map(|c| c.gamma.len()).min().unwrap_or(0);
    let gamma_ranges = (0..m)
        .map(|k| {
            let v = cases.iter().map(|c| c.gamma[k]);
            [
                v.clone().fold(f64::INFINITY, f64::min),
                v.fold(f64::NEG_INFINITY, f64::max),
            ]
        })
        .collect();
    let taus = cases.iter().map(|c| c.tau);
    Ok(Robustness {
        stable_over_all: cases.iter().all(|c| c.stable),
        tau_range: [
            taus.clone().fold(f64::INFINITY, f64::min),
            taus.fold(f64::NEG_INFINITY, f64::max),
        ],
        gamma_ranges,
        cases,
    })
}

/// One row of the CDM / LQ comparison (seed 003 Table 7 and §5).
#[derive(Clone, Debug, Serialize)]
pub struct ComparisonRow {
    /// `cdm` or `lq_servo`.
    pub design: &'static str,
    /// The controller's order: `deg Ac` and `deg Bc` (the LQ servo feeds back all plant states: `deg Bc =
    /// n - 1`).
    pub controller_degrees: [usize; 2],
    /// Gain margin (dB), `None` = infinite.
    pub gm_db: Option<f64>,
    /// Phase margin (deg).
    pub pm_deg: Option<f64>,
    /// Step metrics of the reference response.
    pub step: crate::time::StepInfo,
    /// High-frequency roll-off `L ~ c/s^k`: `k`.
    pub rolloff_order: usize,
    /// `c^(1/k)` (rad/s): the seed writes the CDM loop as `(2.915/s)^2`.
    pub rolloff_rad_s: f64,
    /// `tau` of the characteristic polynomial.
    pub tau: f64,
}

/// CDM against the LQ optimal servo on the same plant (constant `Bp`, so that the servo has a CDM form):
/// with `q = None` the servo's output weight is chosen for the same `tau` as the CDM design (`r = 1`).
pub fn compare_with_lq(
    ap: &Poly,
    bp: &Poly,
    design: &Design,
    q: Option<f64>,
    r: f64,
) -> Result<Vec<ComparisonRow>> {
    if bp.degree() != 0 {
        return Err(Error::Unsupported(
            "the comparison puts the LQ servo into the CDM form, which needs a constant Bp".into(),
        ));
    }
    let lq = match q {
        Some(q) => crate::robust::lq_servo(ap, bp, q, r, false)?,
        None => crate::robust::speed_matched(ap, bp, design.analysis.tau, false)?,
    };
    let row = |name: &'static str, ac: Poly, bc: Poly, ba: Poly| -> Result<ComparisonRow> {
        // the loop's metrics (reference step on 1000 points, as every design's in results.json)
        let rep = control_loop(ap, bp, 0.0, &ac, &bc, &ba)?.analyze(&Default::default())?;
        let step = match (rep.step, rep.step_error) {
            (Some(s), _) => s,
            (None, Some(crate::design::StepProblem::Failed(e))) => return Err(e),
            (None, _) => {
                return Err(Error::Unsupported(format!(
                    "the {name} loop is not stable: no step to compare"
                )));
            }
        };
        let (k, c) = crate::robust::rolloff(&(&bc * bp), &(&ac * ap));
        let p = &(ap * &ac) + &(bp * &bc);
        Ok(ComparisonRow {
            design: name,
            controller_degrees: [ac.degree(), bc.degree()],
            gm_db: rep.margins.gain_margin_db,
            pm_deg: rep.margins.phase_margin_deg,
            step,
            rolloff_order: k,
            rolloff_rad_s: if k > 0 {
                c.abs().powf(1.0 / k as f64)
            } else {
                c.abs()
            },
            tau: p.coeff(1) / p.coeff(0),
        })
    };
    let cdm = row(
        "cdm",
        Poly::new(design.ac.clone()),
        Poly::new(design.bc.clone()),
        Poly::new(design.ba.clone()),
    )?;
    let (Some(ac), Some(bc), Some(ba)) = (lq.ac, lq.bc, lq.ba) else {
        return Err(Error::Numerical("the LQ servo has no CDM form".into()));
    };
    let lqr = row("lq_servo", Poly::new(ac), Poly::new(bc), Poly::new(ba))?;
    Ok(vec![cdm, lqr])
}

/// [`robustness`] over a parameter range: the plant `plant(p)` at `n >= 2` evenly spaced `p` in `[lo, hi]`
/// (both ends included); the parameter values are returned with the result.
pub fn robustness_range(
    plant: &dyn Fn(f64) -> Result<(Poly, Poly)>,
    lo: f64,
    hi: f64,
    n: usize,
    ac: &Poly,
    bc: &Poly,
) -> Result<(Vec<f64>, Robustness)> {
    if !(lo.is_finite() && hi.is_finite() && hi >= lo && (2..=10_000).contains(&n)) {
        return Err(Error::InvalidInput(format!(
            "the parameter range needs lo <= hi and 2 to 10000 samples, got [{lo}, {hi}], {n}"
        )));
    }
    let ps: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let plants = ps.iter().map(|&p| plant(p)).collect::<Result<Vec<_>>>()?;
    Ok((ps, robustness(&plants, ac, bc)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdm::design::design;
    use crate::cdm::design::tests::spec;

    /// Seed 003 Table 7 / §5: CDM has a first-order controller, infinite gain margin, PM 52.94 deg and a
    /// -40 dB/decade roll-off (2.9155/s)^2; the LQ servo matched to tau = 1 has a second-order Bc, infinite
    /// gain margin, PM >= 60 deg, -20 dB/decade. (The seed's servo weights are not given; its loop's PM
    /// 98.427 deg is checked in tests/margins.rs.)
    #[test]
    fn comparison_with_lq() {
        let ap = Poly::new([0.25, 1.25, 1.0, 0.0]);
        let bp = Poly::new([1.0]);
        let d = design(&ap, &bp, &spec(0, 1, [1.0, 10.0])).unwrap();
        let rows = compare_with_lq(&ap, &bp, &d, None, 1.0).unwrap();
        let (c, l) = (&rows[0], &rows[1]);
        assert_eq!(c.controller_degrees, [0, 1]);
        assert_eq!(l.controller_degrees, [0, 2]);
        assert!(c.gm_db.is_none() && l.gm_db.is_none());
        assert!((c.pm_deg.unwrap() - 52.935).abs() < 1e-3);
        assert!(l.pm_deg.unwrap() > 60.0);
        assert_eq!((c.rolloff_order, l.rolloff_order), (2, 1));
        assert!((c.rolloff_rad_s - 2.9155).abs() < 1e-4);
        assert!((c.tau - 1.0).abs() < 1e-9 && (l.tau - 1.0).abs() < 1e-9);
        // both reach the reference (unity steady state)
        assert!((c.step.steady_state.unwrap() - 1.0).abs() < 1e-9);
        assert!((l.step.steady_state.unwrap() - 1.0).abs() < 1e-9);
    }
}
