//! # seigyo — control-system analysis and design for plants with exact dead time
//!
//! The numerical core: no I/O, no printing. Front ends (the `seigyo` CLI, plotting, the studio) call it.
//! One module per concept:
//!
//! | module | concept |
//! |---|---|
//! | [`linalg`] | matrices, eigenvalues, SVD, solves (faer; the home of later Schur/Riccati code) |
//! | [`poly`] | polynomials: arithmetic, roots, minreal, Diophantine equations |
//! | [`delay`] | quasi-polynomials `sum p_k(s) exp(-tau_k s)`: delays kept exact |
//! | [`approx`] | Padé approximants of any order, `pade(model)`, Kitamori's denominator series |
//! | [`tf`] | SISO transfer functions with exact dead time |
//! | [`ss`] | MIMO state space, realizations, and the internal-delay (LFT) form |
//! | [`expr`] | the plant-expression parser of the conventions |
//! | [`routh`] | the Routh–Hurwitz table |
//! | [`freq`] | frequency response, Bode/Nyquist data, margins, sensitivity, Nyquist stability |
//! | [`time`] | time responses with exact delays, step metrics, loops with their control signal |
//! | [`stability`] | rightmost characteristic roots of delay equations, neutral radius, Lambert W |
//! | [`pid`] | PID forms and conversions, structures and their loops, classical tuning rules |
//! | [`discrete`] | c2d / d2c: holds, impulse invariance, Euler, Tustin, prewarp, matched; delays |
//! | [`sim`] | hybrid simulation: saturation, dead zone, relays, sampled blocks and exact delays |
//! | [`ident`] | identification from data: records, excitation, FRD estimates, fits with exact delays, RLS, relay autotuning |
//! | [`cancel`] | cancellation tokens checked by the long computations (optimisers, sweeps, root searches, simulations) |
//!
//! Later issues add PID design, CDM, robust design and identification as sibling modules on the same
//! types. The digital PID algorithms run in the `seigyo-runtime` crate (`no_std`).
//!
//! Conventions (units, coefficient order, JSON field names) are those of the repository's
//! `docs/conventions.md`: coefficients in descending powers, time in seconds, angular frequency in rad/s,
//! phase in degrees. Citations "seed 000".."seed 003" are the source documents listed in
//! `docs/references.md`.
//!
//! # A loop analysis in five lines
//! The plant of seed 001 §2, `e^{-0.1 s}/(0.1 s + 1)`, under a Ziegler–Nichols PID: parse, tune, build the
//! open loop by operator, take its margins and the closed-loop step. The names come from [`prelude`].
//!
//! ```
//! use seigyo::prelude::*;
//! let g: Tf = "exp(-0.1*s)/(0.1*s+1)".parse()?;
//! let pid = zn_ultimate(&g, Form::Pid)?.pid;
//! let l = &pid.tf()? * &g;
//! let m = margins(&l)?;
//! let y = StepRequest::new(&l.feedback_unity()?).points(400).run()?;
//!
//! // Independent truths. The ultimate point: phase -180 deg where x + atan x = pi, x = 0.1 w = 2.028758,
//! // so Ku = sqrt(1 + x^2) = 2.261826 and ZN's PID has Kp = 0.6 Ku.
//! assert!((pid.kp - 0.6 * 2.261826334).abs() < 1e-6);
//! // |L| = 1 at the gain crossover, and the delay margin is PM (rad) over that frequency.
//! let wc = m.gain_crossover_rad_s.unwrap();
//! assert!((l.eval_jw(wc).norm() - 1.0).abs() < 1e-9);
//! let dm = m.phase_margin_deg.unwrap().to_radians() / wc;
//! assert!((m.delay_margin_s.unwrap() - dm).abs() < 1e-12);
//! // Integral action: the closed loop's DC gain is 1, and the step settles to it with overshoot.
//! assert!(m.closed_loop_stable && (y.info.steady_state.unwrap() - 1.0).abs() < 1e-12);
//! assert!(y.info.overshoot_pct.unwrap() > 0.0 && y.info.settling_time.is_some());
//! # Ok::<(), seigyo::Error>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is the deliberate NaN-rejecting guard of numerical code (a NaN fails it); index loops over
// several arrays of one length are clearer than zipped iterators in the linear-algebra kernels; solver
// callbacks carry their full types and some kernels take many scalar arguments by design.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::needless_range_loop,
    clippy::type_complexity,
    clippy::too_many_arguments
)]

/// The README's Rust blocks, compiled and run by `cargo test -p seigyo --doc`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

pub mod approx;
pub mod cancel;
pub mod cdm;
pub mod delay;
pub mod design;
pub mod discrete;
pub mod error;
pub mod expr;
pub mod fit;
pub mod freq;
pub mod ident;
pub mod leadlag;
pub mod linalg;
pub mod pid;
pub mod poly;
pub mod prelude;
pub mod robust;
mod roots1d;
pub mod routh;
pub mod serde_util;
pub mod sim;
pub mod smith;
pub mod ss;
pub mod stability;
pub mod tf;
pub mod time;

pub use error::{Error, Result};
pub use linalg::C64;
pub use poly::Poly;
pub use tf::Tf;
