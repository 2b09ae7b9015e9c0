//! Optimal and robust control, one file per concept: the LQ servo of the CDM comparison (`servo`:
//! [`lq_servo`]); LQ regulators and estimators and the static output-feedback check (`lq`: [`lqr`],
//! [`dlqr`], [`lqi`], [`lqry`], [`lqe`], [`dlqe`], [`sof_check`]); Gramians (`gramian`: [`gram`]); H2 and
//! H∞ norms (`norms`: [`h2norm`], [`hinfnorm`]); balanced reduction (`balred`: [`hsvd`], [`balreal`],
//! [`balred()`]); the parametrization of all stabilizing controllers around a static output feedback
//! (`youla`: [`StabilizingControllers`], seed 001 §5) and PID+Q (`pidq`: [`PidQ`], §6); H∞ synthesis (`hinf`: [`hinfsyn`]; `mixsyn`: the
//! mixed-sensitivity plant [`augw`]; `hinf_design`: [`hinf_design`] from a specification); frequency-response singular values ([`sigma`]); a PID+Q design from
//! a specification, the crane-lifter chain (`pidq_design`: [`pidq_design`]).

mod balred;
mod gramian;
mod hinf;
mod hinf_design;
mod lq;
mod mixsyn;
mod norms;
mod pidq;
mod pidq_design;
mod servo;
mod youla;

pub use balred::{
    Balanced, BalredMethod, HSV_ZERO_RTOL, Reduced, balreal, balred, hsvd, reduction_error,
};
pub use gramian::{GramianKind, gram, gram_factor};
pub use hinf::{HinfOptions, HinfSyn, hinfsyn};
pub use hinf_design::{
    CheckOut, GeneralizedPlantSpec, HinfDesign, HinfOptionsSpec, HinfSpec, MixsynSpec, ModelSpec,
    hinf_design,
};
pub use lq::{
    Lqe, Lqr, SofCheck, dlqe, dlqr, lqe, lqe_ss, lqi, lqr, lqr_ss, lqry, sof_check, sof_check_ss,
};
pub use mixsyn::augw;
pub use norms::{HINF_RTOL, HinfNorm, h2norm, hinfnorm, sigma};
pub use pidq::{PidGains, PidQ, PidStructure, augmented_plant, pid_output_filter};
pub use pidq_design::{
    DiscreteOut, DiscretizeSpec, LoopOut, LqWeights, PidSpec, PidqCurves, PidqDesign,
    PidqPlantSpec, PidqProblemKind, PidqProblemSpec, PidqSpec, ProblemOut, ReduceSpec, ReducedOut,
    SsOut, SsSpec, WeightSpec, pidq_design,
};
pub use servo::{LqServo, lq_servo, rolloff, speed_matched};
pub use youla::{QOfController, StabilizingControllers};
