//! Step responses of a unity-feedback loop of plant and controller, with the control signal.

use serde::Serialize;

use super::analysis::{StepAnalysis, StepRequest};
use super::metrics::{StepNote, StepOptions};
use super::simulate::{Input, simulate};
use crate::error::{Error, Result};
use crate::tf::Tf;

/// Which step enters the unity-feedback loop `u = C (r - y)`, `y = G (u + d)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopInput {
    /// A unit reference step `r`: `y = CG/(1+CG) r`, `u = C/(1+CG) r`.
    Reference,
    /// A unit step `d` at the plant input: `y = G/(1+CG) d`, `u = -CG/(1+CG) d` (the controller's output).
    InputDisturbance,
}

/// Output and control signal of a loop, both simulated with the exact delays.
#[derive(Clone, Debug, Serialize)]
pub struct LoopStep {
    /// The output response and its metrics.
    pub output: StepAnalysis,
    /// The control signal on the same times.
    pub u: Vec<f64>,
}

/// Step response of the loop of plant `g` and controller `c` to a reference or input-disturbance step,
/// with the control signal. A controller with an ideal derivative makes `u` improper (an impulse at each
/// step): that is refused with the explanation, as for any improper model.
pub fn loop_step(
    g: &Tf,
    c: &Tf,
    which: LoopInput,
    t_final: Option<f64>,
    points: usize,
    opt: &StepOptions,
) -> Result<LoopStep> {
    let l = c.mul(g)?;
    let (y_tf, u_tf) = match which {
        LoopInput::Reference => (l.feedback_unity()?, c.feedback(g)?),
        LoopInput::InputDisturbance => (g.feedback(c)?, l.feedback_unity()?.neg()),
    };
    if !u_tf.is_proper() {
        return Err(Error::Unsupported(format!(
            "the control signal u = {u_tf} is improper: the controller's ideal derivative puts an impulse into u at the step; add a derivative filter (Td*s/(Td/N*s + 1))"
        )));
    }
    let opt = match which {
        LoopInput::Reference => *opt,
        // the output should stay at 0: the error integrals are those of e = -y
        LoopInput::InputDisturbance => opt.for_disturbance(),
    };
    let mut output = StepRequest::new(&y_tf)
        .horizon(t_final)
        .points(points)
        .options(opt)
        .run()?;
    if which == LoopInput::InputDisturbance {
        output.info.notes.push(StepNote::InputDisturbance);
    }
    let u = simulate(
        &u_tf,
        &Input::Step,
        &output.response.t,
        Some(output.response.horizon_s / 500.0),
    )?
    .y;
    Ok(LoopStep { output, u })
}

#[cfg(test)]
#[path = "loop_tests.rs"]
mod tests;
