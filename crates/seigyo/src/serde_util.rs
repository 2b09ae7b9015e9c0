//! Serialisation helpers: complex numbers as `{"re", "im"}` and non-finite numbers as `null`, as the
//! conventions fix for JSON output.

use crate::linalg::C64;
use serde::Serializer;
use serde::ser::{SerializeSeq, SerializeStruct};

/// A complex number as `{"re": .., "im": ..}`.
pub struct ReIm(pub C64);

impl serde::Serialize for ReIm {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Complex", 2)?;
        st.serialize_field("re", &finite(self.0.re))?;
        st.serialize_field("im", &finite(self.0.im))?;
        st.end()
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// A list of complex numbers as `[{"re", "im"}, ...]`.
pub fn complex_vec<S: Serializer>(v: &[C64], s: S) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for z in v {
        seq.serialize_element(&ReIm(*z))?;
    }
    seq.end()
}

/// A number, `null` when infinite or NaN.
pub fn finite_or_null<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    match finite(*x) {
        Some(v) => s.serialize_f64(v),
        None => s.serialize_none(),
    }
}

/// A list of numbers, each `null` when infinite or NaN.
pub fn finite_vec<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for x in v {
        seq.serialize_element(&finite(*x))?;
    }
    seq.end()
}

/// A list of complex numbers as `[[re, im], ...]` (non-finite parts `null`).
pub fn complex_pairs<S: Serializer>(v: &[C64], s: S) -> Result<S::Ok, S::Error> {
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for z in v {
        seq.serialize_element(&[finite(z.re), finite(z.im)])?;
    }
    seq.end()
}

/// A value by its `Display` form (a transfer function as its expression).
pub fn display<T: std::fmt::Display, S: Serializer>(x: &T, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(x)
}

/// Implements `Serialize` for a warning or note enum as its `Display` text, so that a result's
/// `warnings: Vec<SomeWarning>` serialises to the same list of sentences that users and scripts read
/// (`["...", "..."]`), while code matches on the variants.
///
/// Convention for warnings and notes in the core: each analysis that can warn has its own enum
/// (`MarginWarning`, `C2dWarning`, ...) beside its result type, one variant per situation with the
/// numbers it reports as fields, `#[derive(Clone, Debug, PartialEq)]`, a `Display` that writes the
/// sentence, and `serialize_as_text!(ThatEnum);`.
macro_rules! serialize_as_text {
    ($($T:ty),+ $(,)?) => {
        $(impl ::serde::Serialize for $T {
            fn serialize<S: ::serde::Serializer>(
                &self,
                s: S,
            ) -> ::core::result::Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        })+
    };
}
pub(crate) use serialize_as_text;
