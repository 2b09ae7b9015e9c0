//! Frequency domain with exact delays: frequency response, Bode and Nyquist data, gain/phase/delay margins,
//! sensitivity peaks, and closed-loop stability by the Nyquist criterion.
//!
//! Every evaluation uses `exp(-j w tau)` exactly; no delay is approximated here.
//!
//! Files: `response` (`G(jw)`, Bode and Nyquist data, frequency ranges and grids), `factored` (the factored
//! evaluation behind the exact searches: `ln|L|`, continuous phase, slope bounds), `margins` (every gain and
//! phase crossover, the margins), `stable_gains`, `sensitivity` (`|S|`, `|T|` and their peaks) and `nyquist`
//! (the Nyquist count). The 1-D root and extremum finders they share are in `crate::roots1d`.

mod factored;
mod margins;
mod nyquist;
mod response;
mod sensitivity;
mod stable_gains;

pub(crate) use crate::roots1d::{bisect, refine_peak};
pub use factored::Factored;
pub(crate) use margins::crossings_on_grid;
pub use margins::{
    Crossings, GainCrossing, MAX_PHASE_CROSSINGS, MarginWarning, Margins, PhaseCrossing, margins,
};
pub use nyquist::{NyquistStability, nyquist_stability, rhp_zeros_quasi};
pub use response::{
    Bode, MAX_AUTO_POINTS, Nyquist, auto_grid, bode, default_range, feature_frequencies, freqresp,
    grid_between, logspace, nyquist, plot_range, unwrap_phase,
};
pub use sensitivity::{Sensitivity, SensitivityWarning, sensitivity};
pub use stable_gains::{StableGains, StableGainsWarning, stable_gains};
