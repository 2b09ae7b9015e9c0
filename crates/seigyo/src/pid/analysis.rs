//! The analysis of a PID loop: the design layer's one [`LoopAnalysis`] of the loop `loops(g, pid, s)`,
//! with the time series of its responses.

use super::{Pid, Structure, loops};
use crate::design::{AnalysisOptions, LoopAnalysis};
use crate::error::Result;
use crate::tf::Tf;
use crate::time::StepOptions;

/// Analyses `pid` with structure `s` around `g` (delays exact): margins, the 4 rightmost closed-loop roots
/// of `Dg Dc + Ng Ncy = 0` (the verdict backed by an argument-principle count), and the reference and
/// disturbance steps and the control signal from one joint simulation on `points` points
/// ([`LoopAnalysis::responses`]; of an unstable loop too, where they show the growth).
///
/// ```
/// use seigyo::pid::{Pid, Structure, analyze};
/// let g = seigyo::expr::parse("exp(-0.1*s)/(0.1*s+1)")?;
/// let pi = Pid::new(1.0, 5.0, 0.0, 0.0)?;
/// let a = analyze(&g, &pi, Structure::Pid, &Default::default(), 500)?;
/// assert!(a.closed_loop_stable);
/// // integral action: the reference step settles at 1
/// let r = &a.responses.as_ref().unwrap().reference;
/// assert!((r.info.steady_state.unwrap() - 1.0).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn analyze(
    g: &Tf,
    pid: &Pid,
    s: Structure,
    opts: &StepOptions,
    points: usize,
) -> Result<LoopAnalysis> {
    loops(g, pid, s)?.analyze(&AnalysisOptions {
        step: *opts,
        spec: None,
        roots: 4,
        responses: Some(points),
    })
}
