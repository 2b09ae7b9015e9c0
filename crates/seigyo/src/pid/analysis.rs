//! The analysis every PID design returns: the loop with the exact delay — margins, reference and
//! disturbance steps, the control signal, the rightmost closed-loop roots.

use serde::Serialize;

use super::{Pid, Structure, loops};
use crate::design::Loop;
use crate::error::Result;
use crate::freq::Margins;
use crate::stability::CharacteristicRoots;
use crate::tf::Tf;
use crate::time::{StepAnalysis, StepOptions, StepRequest};

/// A PID loop analysed with the exact delay.
#[derive(Clone, Debug, Serialize)]
pub struct PidAnalysis {
    /// The structure analysed.
    pub structure: Structure,
    /// Margins of the loop `C_y G` (the foundation's margin fields).
    pub margins: Margins,
    /// Unit reference step: output and metrics.
    pub step: StepAnalysis,
    /// The control signal of the reference step on the same times (`None` when it is improper: an ideal
    /// derivative acting on the reference puts an impulse into `u`).
    pub control: Option<Vec<f64>>,
    /// Unit step disturbance at the plant input: output and metrics (peak = largest deviation).
    pub disturbance_step: StepAnalysis,
    /// The 4 rightmost roots of the closed loop's characteristic equation `Dg Dc + Ng Ncy = 0` (the verdict
    /// `stable` is complete: an argument-principle count backs it).
    pub roots: CharacteristicRoots,
}

/// Analyses `pid` with structure `s` around `g` (delays exact): the closed-loop characteristic roots are
/// computed once; the reference and disturbance steps and the control signal come from one joint simulation
/// on the reference step's horizon ([`StepRequest::also`]).
pub fn analyze(
    g: &Tf,
    pid: &Pid,
    s: Structure,
    opts: &StepOptions,
    points: usize,
) -> Result<PidAnalysis> {
    let lp = loops(g, pid, s)?;
    analyze_loops(&lp, s, opts, points)
}

/// [`analyze`] for loops already built.
pub fn analyze_loops(
    lp: &Loop,
    s: Structure,
    opts: &StepOptions,
    points: usize,
) -> Result<PidAnalysis> {
    let margins = crate::freq::margins(&lp.open_loop)?;
    let roots = crate::stability::characteristic_roots(lp.reference.den(), 4)?;
    // One joint simulation of the output, the disturbance response and the control signal: the three share
    // the characteristic equation (`loops` builds them over one denominator).
    let proper_u = lp.control.is_proper();
    // the disturbance step's error integrals are of e = -y (the output should stay at 0); the control signal's
    // integrals are not reported
    let mut req = StepRequest::new(&lp.reference)
        .points(points)
        .options(*opts)
        .roots(&roots)
        .coarse()
        .also(&lp.disturbance, opts.for_disturbance());
    if proper_u {
        req = req.also(&lp.control, opts.for_disturbance());
    }
    let mut v = req.run_all()?;
    let control = if proper_u {
        v.pop().map(|a| a.response.y)
    } else {
        None
    };
    let (Some(disturbance_step), Some(step)) = (v.pop(), v.pop()) else {
        return Err(crate::error::Error::Numerical(
            "the joint step analysis returned fewer responses than it was given".into(),
        ));
    };
    Ok(PidAnalysis {
        structure: s,
        margins,
        step,
        control,
        disturbance_step,
        roots,
    })
}
