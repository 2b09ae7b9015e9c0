//! The names most programs need, in one import: `use seigyo::prelude::*;`.
//!
//! Models ([`Tf`] with exact delays, [`Poly`], [`QuasiPoly`]), analysis ([`margins`], [`stable_gains`],
//! [`StepRequest`], [`characteristic_roots`], [`routh`], [`pade`]), design (the PID rules, Kitamori's
//! matching, pole placement, the [`cdm`] module, the Smith predictor) and sampling ([`c2d`], [`d2c`]).
//! The operator traits of `Tf` need no import. Enums whose names are generic keep a prefix here:
//! [`Discretization`] is [`crate::discrete::Method`].
//!
//! # Margins
//! `L = 2 e^{-0.1 s}/(0.1 s + 1)` (the loop of seed 001 §2 with `K = 2`). By hand: the gain crossover solves
//! `4 = 1 + (0.1 w)^2`, `w_c = sqrt(300) = 17.3205` rad/s; the phase there is
//! `-0.1 w_c - atan(0.1 w_c) = -1.73205 - pi/3` rad, so `PM = 180 - 99.2392 - 60 = 20.7608` deg and the
//! delay margin is `PM/w_c = 0.0209200` s. The phase crossover solves `x + atan x = pi` for `x = 0.1 w`,
//! `x = 2.028758`, where `|L| = 2/sqrt(1 + x^2)`: `GM = 2.261826/2 = 1.130913`.
//!
//! ```
//! use seigyo::prelude::*;
//! let l: Tf = "2*exp(-0.1*s)/(0.1*s+1)".parse()?;
//! let m = margins(&l)?;
//! assert!((m.gain_crossover_rad_s.unwrap() - 300f64.sqrt()).abs() < 1e-9);
//! assert!((m.phase_margin_deg.unwrap() - 20.760798824).abs() < 1e-7);
//! assert!((m.delay_margin_s.unwrap() - 0.0209199576).abs() < 1e-9);
//! assert!((m.gain_margin.unwrap() - 1.1309131671).abs() < 1e-8);
//! assert!((m.phase_crossover_rad_s.unwrap() - 20.28757838).abs() < 1e-6);
//! assert!(m.closed_loop_stable);
//! # Ok::<(), seigyo::Error>(())
//! ```
//!
//! A third-order lag `K/(s + 1)^3`: the phase is `-180` deg at `w = sqrt(3)` (`3 atan w = pi`), where
//! `|L| = K/8`, so the gain margin is `8/K`; with `K = 4` it is 2 (6.0206 dB).
//!
//! ```
//! use seigyo::prelude::*;
//! let m = margins(&"4/(s+1)^3".parse()?)?;
//! assert!((m.gain_margin.unwrap() - 2.0).abs() < 1e-12);
//! assert!((m.gain_margin_db.unwrap() - 20.0 * 2f64.log10()).abs() < 1e-10);
//! assert!((m.phase_crossover_rad_s.unwrap() - 3f64.sqrt()).abs() < 1e-12);
//! # Ok::<(), seigyo::Error>(())
//! ```
//!
//! # Stabilising gains
//! P control of `e^{-s}/(s + 1)` (seed 002 eq. 12–16, `s + 1 + K e^{-s} = 0`): stable for
//! `-1 < K < K_u`; `K = -1` puts a root at `s = 0`, and `K_u = sqrt(1 + w^2) = 2.261826` at the `w` that
//! solves `w + atan w = pi` (`w = 2.028758`).
//!
//! ```
//! use seigyo::prelude::*;
//! let sg = stable_gains(&"exp(-s)/(s+1)".parse()?)?;
//! let [lo, hi] = sg.intervals[0];
//! assert_eq!(sg.intervals.len(), 1);
//! assert!((lo + 1.0).abs() < 1e-9 && (hi - 2.261826334).abs() < 1e-8);
//! # Ok::<(), seigyo::Error>(())
//! ```

pub use crate::approx::{denominator_series, pade, pade_delay};
pub use crate::cdm;
pub use crate::delay::QuasiPoly;
pub use crate::design::{self, Context, Designed, Loop, LoopAnalysis, Method, MethodKind};
pub use crate::discrete::{
    C2d, DiscreteTf, FractionalDelay, Method as Discretization, c2d, d2c, discrete_margins,
};
pub use crate::error::{Error, Result};
pub use crate::expr::{parse, parse_poly};
pub use crate::fit::FitMethod;
pub use crate::freq::{Margins, bode, margins, sensitivity, stable_gains};
pub use crate::leadlag::{LeadLag, lead_lag};
pub use crate::linalg::C64;
pub use crate::pid::{
    self, Form, Pid, Placement, PolePlacement, Rule, StandardForm, Structure, Tuning, kitamori,
    pole_placement, rule, zn_ultimate,
};
pub use crate::poly::Poly;
pub use crate::routh::{RouthTable, routh};
pub use crate::smith::{self, SmithPredictor};
pub use crate::stability::{CharacteristicRoots, characteristic_roots};
pub use crate::tf::Tf;
pub use crate::time::{
    Input, Response, StepAnalysis, StepInfo, StepOptions, StepRequest, simulate, step,
};
