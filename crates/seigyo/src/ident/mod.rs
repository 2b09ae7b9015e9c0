//! Identification and autotuning: from measured signals to a model with its exact dead time.
//!
//! | module | concept |
//! |---|---|
//! | [`data`] | measured records: parsing (CSV, TSV, whitespace), checks naming line and column, resampling, detrending, windowing, decimation |
//! | [`excite`] | excitation signals: multisine (Schroeder / low-crest phases), PRBS, chirp, step; crest factor |
//! | [`frd`] | frequency-response data: periodic (FFT per period) and Welch/H1 estimates with their uncertainty; margins, loops `C L`, the closed-loop verdict data allow |
//! | [`frd_format`] | the FRD document format (`"kind": "frd"`): `Frd`'s `Serialize`/`Deserialize`, [`Frd::read`], [`Frd::validate`] |
//! | [`fit`] | parametric models with exact delays fitted to an FRD or to time-domain data, with uncertainty |
//! | [`rls`] | recursive least squares with forgetting, ARX and static maps; seed 000's adaptive inverse model |
//! | [`relay`] | relay autotuning (Åström–Hägglund): limit cycle, `Ku`, `Tu`, and the rules that take them |
//!
//! The core does no I/O: records are parsed from text the front end has read.

pub mod data;
pub mod excite;
pub mod fit;
pub mod frd;
pub mod frd_format;
pub mod relay;
pub mod rls;

pub use data::Record;
pub use frd::Frd;
pub use frd_format::{FRD_FORMAT_VERSION, FRD_KIND};
