//! The coefficient diagram method (Manabe; seed 003): analysis of a characteristic polynomial by its
//! stability indices and equivalent time constant, the design solver ("calculation optimize", seed 003
//! §3.1 Table 4), one-parameter recomputation ("screen optimize") and robustness over plant variations.
//!
//! With the controller `Ac u = Ba r - Bc y` around the plant `Ap y = Bp u`, the closed loop is
//! `y/r = Bp Ba / P`, `P = Ap Ac + Bp Bc = a_n s^n + ... + a_0`, and
//! - the stability indices `gamma_i = a_i^2/(a_{i+1} a_{i-1})`, `i = 1..n-1` (seed 003 eq. 3);
//! - their limits `gamma_i* = 1/gamma_{i+1} + 1/gamma_{i-1}` with `gamma_0 = gamma_n = inf`;
//! - the equivalent time constant `tau = a_1/a_0` (eq. 5).
//!
//! Coefficients are stored in descending powers, as everywhere in seigyo; `a(i)` below is the coefficient of
//! `s^i`.
//!
//! The module is split by topic: the analysis of `P`, the design solver, the studio's design screen
//! (session) and the loop, robustness and LQ comparison; every item is re-exported here.

mod analysis;
mod design;
mod robustness;
mod session;

pub use analysis::{
    Analysis, Diagram, analyze, from_gamma, stability_indices, stability_limits, standard_gamma,
    standard_span_decades,
};
pub use design::{
    CdmWarning, Coef, Design, DesignSpec, EXACT_TOLERANCE, MAX_DEGREE, Structure, TargetProblem,
    design, design_and_report, plant_polys, structure, target_problems,
};
pub use robustness::{
    ComparisonRow, Robustness, compare_with_lq, control_loop, loop_analysis, robustness,
    robustness_range,
};
pub use session::{Change, Screen, ScreenView};
