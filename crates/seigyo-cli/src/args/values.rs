//! The closed sets of values of the command line.

use clap::ValueEnum;

/// A closed set of values: the enum, its `ValueEnum` (the names clap accepts) and `name()` (the same name,
/// echoed in JSON or handed to the core), from one list.
macro_rules! value_enum {
    ($(#[$m:meta])* $name:ident { $($(#[$vm:meta])* $var:ident = $s:literal $(| $alias:literal)*,)* }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
        pub enum $name {
            $($(#[$vm])* #[value(name = $s $(, alias = $alias)*)] $var,)*
        }
        impl $name {
            /// The name on the command line.
            #[allow(dead_code)] // not every set's name is echoed or handed on
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$var => $s,)*
                }
            }
        }
    };
}

value_enum! {
    /// A discretization method (`seigyo::discrete::Method::parse` reads the name).
    DiscMethod {
        /// Zero-order hold.
        Zoh = "zoh",
        /// First-order hold (triangle).
        Foh = "foh",
        /// Impulse invariance.
        Impulse = "impulse",
        /// Forward Euler.
        Forward = "forward" | "euler",
        /// Backward Euler.
        Backward = "backward",
        /// Tustin (bilinear).
        Tustin = "tustin" | "bilinear",
        /// Tustin with prewarping at --prewarp-rad-s.
        Prewarp = "prewarp",
        /// Matched poles and zeros.
        Matched = "matched",
    }
}

value_enum! {
    /// A fractional delay under methods other than zoh.
    Fractional {
        /// A Thiran all-pass.
        Thiran = "thiran",
        /// Rounded to whole samples.
        Round = "round",
    }
}

value_enum! {
    /// The state-space Tustin/Euler scaling of B and C.
    Scaling {
        /// MATLAB c2d tustin/prewarp, scipy, python-control.
        ScaledB = "scaled-b",
        /// The balanced sqrt(T) form (SLICOT AB04MD, Octave).
        Symmetric = "symmetric",
        /// The scaling on C.
        ScaledC = "scaled-c",
        /// The old MATLAB bilin.m form (B_d = 2 M B, C_d = (T/2) C M; tustin and prewarp).
        Bilin = "bilin",
    }
}

value_enum! {
    /// The PID algorithm of an exported controller.
    Algorithm {
        /// Position form.
        Position = "position",
        /// Velocity (incremental) form.
        Velocity = "velocity",
    }
}

value_enum! {
    /// The scalar type of an exported snippet.
    Scalar {
        /// 32-bit floats.
        F32 = "f32",
        /// 64-bit floats.
        F64 = "f64",
    }
}

value_enum! {
    /// How a plant is reduced to a rule's model form.
    FitArg {
        /// Least squares on the step response.
        Step = "step",
        /// Least squares on the frequency response.
        Frequency = "frequency",
        /// Skogestad's half rule.
        HalfRule = "half-rule",
    }
}

value_enum! {
    /// What the CHR rule is tuned for.
    ChrResponse {
        /// Set-point steps.
        Setpoint = "setpoint",
        /// Load steps.
        Load = "load",
    }
}

value_enum! {
    /// The CHR table (% overshoot).
    ChrOvershoot {
        /// The aperiodic table.
        Zero = "0",
        /// The 20 % overshoot table.
        Twenty = "20",
    }
}

value_enum! {
    /// The kinds of `seigyo plot`.
    PlotKind {
        /// Bode diagram.
        Bode = "bode",
        /// Nyquist diagram.
        Nyquist = "nyquist",
        /// Step response.
        Step = "step",
        /// Impulse response.
        Impulse = "impulse",
        /// The model's step against its Padé approximants.
        Pade = "pade",
        /// Characteristic roots and zeros.
        Pzmap = "pzmap",
        /// Coefficient diagram of a polynomial.
        Cdm = "cdm",
        /// Pole-placement gains against the pole frequency (--placement).
        Sweep = "sweep",
        /// The same for each delay of --delays.
        Delays = "delays",
        /// The rightmost root of a Smith predictor around EXPR with --controller against the delay mismatch.
        Smith = "smith",
    }
}

value_enum! {
    /// What `seigyo sweep` sweeps.
    SweepWhat {
        /// Pole placement over the pole frequency.
        PolePlacement = "pole-placement",
    }
}

/// The core's values of the closed sets it defines.
macro_rules! into_core {
    ($from:ident => $to:path { $($a:ident => $b:ident),* $(,)? }) => {
        impl From<$from> for $to {
            fn from(v: $from) -> $to {
                match v {
                    $($from::$a => <$to>::$b,)*
                }
            }
        }
    };
}

into_core!(FitArg => seigyo::fit::FitMethod { Step => Step, Frequency => Frequency, HalfRule => HalfRule });
into_core!(Fractional => seigyo::discrete::FractionalDelay { Thiran => Thiran, Round => Round });
into_core!(Scaling => seigyo::discrete::BilinearScaling {
    ScaledB => ScaledB,
    Symmetric => Symmetric,
    ScaledC => ScaledC,
    Bilin => Bilin,
});

// The core's tables (one name list, `seigyo::design::Named`) as clap values: the accepted names, the
// help's list and the error's list are the core's.
/// A PID structure (where the set point enters; 2dof with --b, --c).
pub type StructureArg = seigyo::design::StructureKind;
/// The controller form a rule designs.
pub type FormArg = seigyo::pid::Form;
/// The criterion of an optimised PID.
pub type CriterionArg = seigyo::pid::Criterion;
/// The step an optimisation criterion measures.
pub type StepInputArg = seigyo::pid::StepInput;
/// A closed-loop pole pattern for pole placement.
pub type PlacementArg = seigyo::pid::Placement;

/// The clap parser of a core table: exactly its names.
pub fn core_names<T: seigyo::design::Named + Clone + Send + Sync>()
-> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(T::NAMES).try_map(|s| T::parse_name(&s))
}

value_enum! {
    /// A system norm.
    NormKind {
        /// The H-infinity norm (peak of the largest singular value).
        Hinf = "hinf" | "inf",
        /// The H2 norm.
        H2 = "h2" | "2",
    }
}

value_enum! {
    /// A balanced-reduction method.
    BalredArg {
        /// Balanced truncation.
        Truncate = "truncate",
        /// Singular-perturbation approximation (residualization; keeps the DC gain).
        Residualize = "residualize" | "matchdc",
    }
}

into_core!(BalredArg => seigyo::robust::BalredMethod { Truncate => Truncate, Residualize => Residualize });

value_enum! {
    /// A frequency unit.
    FreqUnit {
        /// Hertz.
        Hz = "hz",
        /// Radians per second.
        RadS = "rad-s" | "rad/s",
    }
}

value_enum! {
    /// Phases of a multisine.
    PhaseKind {
        /// Schroeder's phases (low crest factor in closed form).
        Schroeder = "schroeder",
        /// Iteratively minimised crest factor.
        MinCrest = "min-crest",
        /// Random phases (seeded).
        Random = "random",
    }
}

value_enum! {
    /// Weights of an FRD fit.
    FitWeighting {
        /// Known variances when the FRD has them, else relative.
        Auto = "auto",
        /// Relative errors.
        Relative = "relative",
        /// Equal weights.
        Uniform = "uniform",
    }
}

value_enum! {
    /// How a time-domain fit reads the input between samples.
    InputHoldArg {
        /// Linear between samples (a sampled smooth signal).
        Linear = "linear",
        /// Held to the next sample (a zero-order hold, what a DAC drives).
        Zoh = "zoh",
    }
}
into_core!(InputHoldArg => seigyo::ident::fit::InputHold { Linear => Linear, Zoh => Zoh });
