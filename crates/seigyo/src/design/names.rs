//! The one name table of every closed set of choices a user writes (methods, rules, structures, forms,
//! pole patterns, criteria, fit methods): the design files, the command line, the studio's choice lists and
//! the error messages all read it from here, so that a name cannot be spelt two ways.
//!
//! [`names!`] gives a unit enum `NAMES`/`ALL`, `name()`, `parse()`, `FromStr`, `Display` and a
//! `Deserialize` from the name (its error lists the accepted names) and a `JsonSchema` (a string of those names).

use crate::error::{Error, Result};

/// Implements the name table of a unit enum: `ALL`, `NAMES`, `name`, `parse`, `FromStr`, `Display` and
/// `Deserialize` (from the name). `$what` names the choice in error messages ("unknown controller form
/// 'x' (p, pi, pd, pid)").
macro_rules! names {
    ($T:ident, $what:literal, { $($V:ident = $s:literal),+ $(,)? }) => {
        impl $T {
            /// Every choice, in the order of [`Self::NAMES`].
            pub const ALL: &'static [$T] = &[$($T::$V),+];
            /// The names users write, one per choice.
            pub const NAMES: &'static [&'static str] = &[$($s),+];
            /// What this set of choices is called in messages.
            pub const WHAT: &'static str = $what;

            /// The name users write.
            pub fn name(self) -> &'static str {
                match self {
                    $($T::$V => $s),+
                }
            }

            /// Parses a name of [`Self::NAMES`]; the error lists them.
            pub fn parse(s: &str) -> $crate::error::Result<$T> {
                $crate::design::names::lookup(s, Self::ALL, Self::NAMES, Self::WHAT)
            }
        }

        impl $crate::design::Named for $T {
            const NAMES: &'static [&'static str] = $T::NAMES;
            fn parse_name(s: &str) -> $crate::error::Result<$T> {
                $T::parse(s)
            }
            fn name_of(self) -> &'static str {
                self.name()
            }
        }

        impl ::core::str::FromStr for $T {
            type Err = $crate::error::Error;
            fn from_str(s: &str) -> $crate::error::Result<$T> {
                $T::parse(s)
            }
        }

        impl ::core::fmt::Display for $T {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::schemars::JsonSchema for $T {
            fn schema_name() -> ::std::borrow::Cow<'static, str> {
                stringify!($T).into()
            }
            fn json_schema(_: &mut ::schemars::SchemaGenerator) -> ::schemars::Schema {
                ::schemars::json_schema!({ "type": "string", "enum": $T::NAMES, "title": $what })
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $T {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> ::core::result::Result<$T, D::Error> {
                let s = <::std::borrow::Cow<'de, str> as ::serde::Deserialize>::deserialize(d)?;
                $T::parse(&s).map_err(::serde::de::Error::custom)
            }
        }
    };
}
pub(crate) use names;

/// `Serialize` by the name of [`names!`]'s table (for choices whose JSON spelling is the user's).
macro_rules! serialize_by_name {
    ($T:ident) => {
        impl ::serde::Serialize for $T {
            fn serialize<S: ::serde::Serializer>(
                &self,
                s: S,
            ) -> ::core::result::Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }
    };
}
pub(crate) use serialize_by_name;

/// A closed set of named choices (every table of this module): front ends build their parsers and choice
/// lists from it (e.g. a command-line value parser accepting exactly [`Named::NAMES`]).
pub trait Named: Copy + Sized + 'static {
    /// The names users write.
    const NAMES: &'static [&'static str];
    /// The choice of a name.
    fn parse_name(s: &str) -> Result<Self>;
    /// The name of a choice.
    fn name_of(self) -> &'static str;
}

/// The choice named `s`, or an input error listing the names.
pub(crate) fn lookup<T: Copy>(s: &str, all: &[T], names: &[&str], what: &str) -> Result<T> {
    names
        .iter()
        .position(|n| *n == s)
        .map(|i| all[i])
        .ok_or_else(|| Error::InvalidInput(format!("unknown {what} '{s}' ({})", names.join(", "))))
}

use crate::pid::{Criterion, Form, Placement, StepInput};

names!(Form, "controller form", { P = "p", Pi = "pi", Pd = "pd", Pid = "pid" });
names!(Placement, "placement", {
    Multiple = "multiple", Butterworth = "butterworth", Bessel = "bessel", Itae = "itae",
});
names!(Criterion, "criterion", { Iae = "iae", Ise = "ise", Itae = "itae" });
names!(StepInput, "input", { Reference = "reference", Disturbance = "disturbance" });

/// The name of a PID structure (the [`crate::pid::Structure`] without its set-point weights).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum StructureKind {
    /// All three actions on the error.
    #[default]
    Pid,
    /// Derivative on the output.
    PiD,
    /// Proportional and derivative on the output.
    IPd,
    /// Set-point weights `b`, `c`.
    TwoDof,
}
names!(StructureKind, "structure", { Pid = "pid", PiD = "pi-d", IPd = "i-pd", TwoDof = "2dof" });
serialize_by_name!(StructureKind);

impl StructureKind {
    /// The structure with its weights (`b`, `c` default 1; only [`StructureKind::TwoDof`] reads them).
    pub fn with_weights(self, b: Option<f64>, c: Option<f64>) -> crate::pid::Structure {
        use crate::pid::Structure;
        match self {
            StructureKind::Pid => Structure::Pid,
            StructureKind::PiD => Structure::PiD,
            StructureKind::IPd => Structure::IPd,
            StructureKind::TwoDof => Structure::TwoDof {
                b: b.unwrap_or(1.0),
                c: c.unwrap_or(1.0),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors_list_the_choices() {
        for f in Form::ALL {
            assert_eq!(f.name().parse::<Form>(), Ok(*f));
            assert_eq!(f.to_string(), f.name());
        }
        let e = "pdd".parse::<Form>().unwrap_err();
        assert_eq!(
            e,
            Error::InvalidInput("unknown controller form 'pdd' (p, pi, pd, pid)".into())
        );
        assert!(matches!(
            StructureKind::parse("pid2"),
            Err(Error::InvalidInput(_))
        ));
    }
}

/// Labels for reading (choice lists in the studio), beside the names of the tables above.
impl Form {
    /// The label of the choice.
    pub fn label(self) -> &'static str {
        match self {
            Form::P => "P",
            Form::Pi => "PI",
            Form::Pd => "PD",
            Form::Pid => "PID",
        }
    }
}

impl Placement {
    /// The label of the choice.
    pub fn label(self) -> &'static str {
        match self {
            Placement::Multiple => "multiple root",
            Placement::Butterworth => "Butterworth",
            Placement::Bessel => "Bessel",
            Placement::Itae => "ITAE",
        }
    }
}

impl StructureKind {
    /// The label of the choice.
    pub fn label(self) -> &'static str {
        match self {
            StructureKind::Pid => "PID",
            StructureKind::PiD => "PI-D",
            StructureKind::IPd => "I-PD",
            StructureKind::TwoDof => "2-DOF",
        }
    }
}

impl Criterion {
    /// The label of the choice.
    pub fn label(self) -> &'static str {
        match self {
            Criterion::Iae => "IAE",
            Criterion::Ise => "ISE",
            Criterion::Itae => "ITAE",
        }
    }
}

/// One choice of a table: its name and label (the studio's `/api/schema`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Choice {
    /// The name users write.
    pub name: &'static str,
    /// The label for reading.
    pub label: &'static str,
}

/// The choices of a table, in its order.
pub fn choices<T: Copy>(
    all: &[T],
    name: fn(T) -> &'static str,
    label: fn(T) -> &'static str,
) -> Vec<Choice> {
    all.iter()
        .map(|x| Choice {
            name: name(*x),
            label: label(*x),
        })
        .collect()
}
