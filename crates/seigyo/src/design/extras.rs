//! What a method found besides the controller: the `design` object of a `results.json` entry.

use serde::Serialize;

use crate::linalg::C64;
use crate::poly::Poly;
use crate::tf::Tf;

/// What a method found besides the controller (the `design` object of `results.json`).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Extras {
    /// Pole placement.
    PolePlacement {
        /// `Kp`, for a second-order controller.
        kp: Option<f64>,
        /// `Ki`.
        ki: Option<f64>,
        /// `Kd`.
        kd: Option<f64>,
        /// `tau_d` (s).
        tau_d: Option<f64>,
        /// The pole frequency (Hz).
        pole_hz: f64,
        /// Real parts of controller poles right of the axis (they matter once an actuator saturates).
        controller_rhp_poles: Vec<f64>,
        /// Notes on the controller: a negative derivative-filter constant, poles in the right half-plane
        /// (left out of the JSON when there are none).
        #[serde(skip_serializing_if = "Vec::is_empty")]
        warnings: Vec<crate::pid::PlacementWarning>,
    },
    /// A PID given by its gains.
    Pid {
        /// Gains.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter (s).
        tf: f64,
        /// Structure.
        structure: &'static str,
    },
    /// A tuned PID.
    Tune {
        /// Gains.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter (s).
        tf: f64,
        /// The rule and its source.
        method: String,
        /// Structure.
        structure: &'static str,
        /// The fitted low-order model.
        model: Option<crate::fit::Fit>,
        /// The optimiser's report.
        optimization: Option<crate::pid::Optimization>,
        /// Notes.
        warnings: Vec<crate::pid::TuningWarning>,
    },
    /// CDM.
    Cdm {
        /// `Ac` (serialised as its coefficients, descending).
        ac: Poly,
        /// `Bc`.
        bc: Poly,
        /// `Ba`.
        ba: Poly,
        /// Achieved stability indices.
        gamma: Vec<f64>,
        /// Achieved equivalent time constant (s).
        tau: f64,
        /// `P = Ap Ac + Bp Bc` (the Padé model's), serialised as its coefficients, descending.
        diagram_coeffs: Poly,
        /// Notes.
        warnings: Vec<crate::cdm::CdmWarning>,
        /// The comparison with the LQ servo.
        comparison: Option<Vec<crate::cdm::ComparisonRow>>,
    },
    /// Smith predictor.
    Smith {
        /// The primary controller (serialised as its expression).
        primary: Tf,
        /// The model's delay (s).
        model_delay_s: f64,
        /// The plant's delay (s).
        plant_delay_s: f64,
        /// Plant minus model delay (s).
        current_mismatch_s: f64,
        /// The verdict in words.
        verdict: crate::smith::SmithStability,
        /// The hidden plant modes, `[re, im]`.
        #[serde(serialize_with = "crate::serde_util::complex_pairs")]
        hidden_poles: Vec<C64>,
        /// The stable interval of delay mismatch (s), ends `null` when unbounded.
        delay_mismatch_range_s: Option<[Option<f64>; 2]>,
        /// The robust-stability bound on the mismatch (s).
        mismatch_bound_s: Option<f64>,
    },
    /// Lead-lag.
    LeadLag(crate::leadlag::LeadLag),
}
