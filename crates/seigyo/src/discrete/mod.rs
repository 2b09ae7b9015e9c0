//! Discretization: `c2d` and `d2c` for transfer functions and state space.
//!
//! Methods (names as in MATLAB/python-control): zero-order hold, first-order (triangle) hold, impulse
//! invariant, forward and backward Euler, Tustin, Tustin prewarped at a frequency, matched pole–zero.
//! Delays: whole samples exactly (`z^-d`); a fractional part exactly under zero-order hold (the modified
//! z-transform: Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., §2.3), and under the other
//! methods by a first-order Thiran all-pass or by rounding to whole samples (said in the result).

mod c2d;
mod d2c;
mod method;
mod model;
mod state_space;

pub use c2d::{C2d, C2dWarning, c2d};
pub use d2c::d2c;
pub use method::{BilinearScaling, FractionalDelay, Method, check_prewarp};
pub use model::{DiscreteMargins, DiscreteStability, DiscreteTf, discrete_margins};
pub use state_space::{c2d_ss, d2c_ss};
