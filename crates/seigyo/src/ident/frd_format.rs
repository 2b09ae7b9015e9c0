//! The FRD document format: how an [`Frd`] is serialised and read back (`"kind": "frd"`, format 1).
//!
//! ```json
//! {
//!   "kind": "frd",
//!   "format_version": 1,
//!   "freq_rad_s": [1.0, 2.0],
//!   "response": [{"re": 0.5, "im": -0.5}, {"re": 0.2, "im": -0.4}],
//!   "std_dev": [0.01, 0.02],
//!   "coherence": [0.99, 0.98],
//!   "notes": ["how it was obtained"]
//! }
//! ```
//!
//! - `kind` (required): the string `"frd"`.
//! - `format_version` (optional, 1 when absent): this library reads and writes version 1.
//! - `freq_rad_s` (required): the frequencies in rad/s, at least one, finite, positive, strictly increasing.
//! - `response` (required): the complex response at each frequency, `{"re": .., "im": ..}` (the
//!   conventions' form of a complex number), as many as frequencies, finite.
//! - `std_dev` (optional, `null` or absent when unknown): the standard deviation of each complex estimate
//!   (`sqrt(E|G^ - G|^2)`, same units as the response), finite and `>= 0`.
//! - `coherence` (optional, `null` or absent): each in `[0, 1]`.
//! - `notes` (optional): strings.
//!
//! Any other key is ignored (front ends add derived values such as magnitude and phase for reading).
//! Every refusal names the field and, for an entry, its 0-based index (`freq_rad_s[3]`).

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::frd::Frd;
use crate::linalg::C64;
use crate::{Error, Result};

/// The value of the `kind` field of an FRD document.
pub const FRD_KIND: &str = "frd";

/// The FRD document format version this library writes (and the only one it reads).
pub const FRD_FORMAT_VERSION: u64 = 1;

fn complex_slice<S: Serializer>(v: &&[C64], s: S) -> std::result::Result<S::Ok, S::Error> {
    crate::serde_util::complex_vec(v, s)
}

#[derive(Serialize)]
struct FrdOut<'a> {
    kind: &'static str,
    format_version: u64,
    freq_rad_s: &'a [f64],
    #[serde(serialize_with = "complex_slice")]
    response: &'a [C64],
    std_dev: &'a Option<Vec<f64>>,
    coherence: &'a Option<Vec<f64>>,
    notes: &'a [String],
}

impl Serialize for Frd {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        FrdOut {
            kind: FRD_KIND,
            format_version: FRD_FORMAT_VERSION,
            freq_rad_s: &self.freq_rad_s,
            response: &self.response,
            std_dev: &self.std_dev,
            coherence: &self.coherence,
            notes: &self.notes,
        }
        .serialize(s)
    }
}

/// A complex number as read: a missing or `null` part is `None` (refused with its index).
#[derive(Deserialize)]
#[serde(rename = "complex number {\"re\", \"im\"}")]
struct RawComplex {
    re: Option<f64>,
    im: Option<f64>,
}

/// The document as read, before validation.
#[derive(Deserialize)]
struct RawFrd {
    kind: Option<String>,
    format_version: Option<u64>,
    freq_rad_s: Option<Vec<Option<f64>>>,
    response: Option<Vec<RawComplex>>,
    std_dev: Option<Vec<Option<f64>>>,
    coherence: Option<Vec<Option<f64>>>,
    #[serde(default)]
    notes: Option<Vec<String>>,
}

fn numbers(field: &str, v: Vec<Option<f64>>) -> Result<Vec<f64>> {
    v.into_iter()
        .enumerate()
        .map(|(i, x)| {
            x.ok_or_else(|| {
                Error::InvalidInput(format!(
                    "{field}[{i}] is null: every entry must be a finite number"
                ))
            })
        })
        .collect()
}

impl RawFrd {
    fn check(self) -> Result<Frd> {
        match self.kind.as_deref() {
            Some(FRD_KIND) => {}
            Some(k) => {
                return Err(Error::InvalidInput(format!(
                    "\"kind\" is \"{k}\": not frequency-response data (an FRD document has \"kind\": \"{FRD_KIND}\")"
                )));
            }
            None => {
                return Err(Error::InvalidInput(format!(
                    "no \"kind\" field: an FRD document has \"kind\": \"{FRD_KIND}\" (as `seigyo ident frd -o` writes it)"
                )));
            }
        }
        if let Some(v) = self.format_version {
            if v != FRD_FORMAT_VERSION {
                return Err(Error::InvalidInput(format!(
                    "\"format_version\" is {v}: this version of seigyo reads FRD format {FRD_FORMAT_VERSION}"
                )));
            }
        }
        let missing = |f: &str, what: &str| {
            Error::InvalidInput(format!("no \"{f}\" field ({what}): it is required"))
        };
        let freq_rad_s = numbers(
            "freq_rad_s",
            self.freq_rad_s
                .ok_or_else(|| missing("freq_rad_s", "the frequencies in rad/s"))?,
        )?;
        let response = self
            .response
            .ok_or_else(|| missing("response", "the complex response, [{\"re\", \"im\"}, ...]"))?
            .into_iter()
            .enumerate()
            .map(|(i, z)| match (z.re, z.im) {
                (Some(re), Some(im)) => Ok(C64::new(re, im)),
                (None, _) => Err(Error::InvalidInput(format!(
                    "response[{i}].re is missing or null: every part must be a finite number"
                ))),
                (_, None) => Err(Error::InvalidInput(format!(
                    "response[{i}].im is missing or null: every part must be a finite number"
                ))),
            })
            .collect::<Result<Vec<_>>>()?;
        let std_dev = self.std_dev.map(|v| numbers("std_dev", v)).transpose()?;
        let coherence = self
            .coherence
            .map(|v| numbers("coherence", v))
            .transpose()?;
        let frd = Frd {
            freq_rad_s,
            response,
            std_dev,
            coherence,
            notes: self.notes.unwrap_or_default(),
        };
        frd.validate()?;
        Ok(frd)
    }
}

impl<'de> Deserialize<'de> for Frd {
    /// Reads the FRD document format (see the module `ident::frd_format`) and validates it
    /// ([`Frd::validate`]); [`Frd::read`] adds the path of a type error to the message.
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Frd, D::Error> {
        RawFrd::deserialize(d)?.check().map_err(D::Error::custom)
    }
}

impl Frd {
    /// Reads an FRD document from any serde deserializer (the CLI passes a JSON one: the core does no
    /// I/O), validated as [`Frd::validate`] says. Every refusal is an [`Error::InvalidInput`] that names
    /// the field and the entry (`freq_rad_s[3]`, `response[2].im`), or the deserializer's own message with
    /// the path where it arose.
    ///
    /// The format (`"kind": "frd"`, `"format_version": 1`, `freq_rad_s`, `response` as `{"re", "im"}`,
    /// optional `std_dev`, `coherence`, `notes`; other keys ignored) is exactly what `Frd`'s `Serialize`
    /// writes:
    ///
    /// ```
    /// use seigyo::ident::Frd;
    /// let g: seigyo::Tf = "exp(-0.1*s)/(s+1)".parse()?;
    /// let f = Frd::from_model(&g, &[0.1, 1.0, 10.0])?;
    /// let text = serde_json::to_string(&f).unwrap();
    /// assert!(text.starts_with(r#"{"kind":"frd","format_version":1,"freq_rad_s":[0.1,1.0,10.0]"#));
    /// let back = Frd::read(&mut serde_json::Deserializer::from_str(&text))?;
    /// assert_eq!(back, f);
    /// let bad = r#"{"kind": "frd", "freq_rad_s": [1, 0.5], "response": [{"re": 1, "im": 0}, {"re": 1, "im": 0}]}"#;
    /// let e = Frd::read(&mut serde_json::Deserializer::from_str(bad)).unwrap_err();
    /// assert!(e.to_string().contains("freq_rad_s[1]"), "{e}");
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn read<'de, D: Deserializer<'de>>(d: D) -> Result<Frd> {
        serde_path_to_error::deserialize(d).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            if path == "." || path.is_empty() {
                Error::InvalidInput(inner)
            } else {
                Error::InvalidInput(format!("{path}: {inner}"))
            }
        })
    }

    /// Checks what the FRD document format requires, naming the field and the 0-based entry of the first
    /// problem: at least one frequency; `freq_rad_s` finite, positive and strictly increasing; as many
    /// `response` values, each finite; `std_dev` (when given) as many, finite and `>= 0`; `coherence`
    /// (when given) as many, in `[0, 1]`.
    pub fn validate(&self) -> Result<()> {
        let w = &self.freq_rad_s;
        let bad = |m: String| Err(Error::InvalidInput(m));
        if w.is_empty() {
            return bad("freq_rad_s is empty: an FRD needs at least one frequency".into());
        }
        if let Some(i) = w.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return bad(format!(
                "freq_rad_s[{i}] is {}: every frequency must be positive and finite (rad/s)",
                w[i]
            ));
        }
        if let Some(i) = w.windows(2).position(|p| !(p[1] > p[0])) {
            return bad(format!(
                "freq_rad_s[{}] = {} does not exceed freq_rad_s[{i}] = {}: the frequencies must increase strictly",
                i + 1,
                w[i + 1],
                w[i]
            ));
        }
        let n = w.len();
        if self.response.len() != n {
            return bad(format!(
                "response has {} entries and freq_rad_s {n}: one response per frequency",
                self.response.len()
            ));
        }
        if let Some(i) = self
            .response
            .iter()
            .position(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            let z = self.response[i];
            return bad(format!(
                "response[{i}] = {{\"re\": {}, \"im\": {}}} is not finite",
                z.re, z.im
            ));
        }
        for (name, v, hi, range) in [
            ("std_dev", &self.std_dev, f64::INFINITY, "finite and >= 0"),
            ("coherence", &self.coherence, 1.0, "in [0, 1]"),
        ] {
            let Some(v) = v else { continue };
            if v.len() != n {
                return bad(format!(
                    "{name} has {} entries and freq_rad_s {n}: one per frequency",
                    v.len()
                ));
            }
            if let Some(i) = v
                .iter()
                .position(|x| !(x.is_finite() && *x >= 0.0 && *x <= hi))
            {
                return bad(format!("{name}[{i}] is {}: it must be {range}", v[i]));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn read(text: &str) -> Result<Frd> {
        Frd::read(&mut serde_json::Deserializer::from_str(text))
    }

    #[test]
    fn json_round_trip_is_exact_and_tagged() {
        let g: crate::Tf = "2*exp(-0.1*s)/(0.1*s+1)".parse().unwrap();
        let mut f = Frd::from_model(&g, &crate::freq::logspace(0.01, 1e3, 300)).unwrap();
        f.std_dev = Some(f.response.iter().map(|z| 0.01 * z.norm()).collect());
        f.coherence = Some(vec![0.99; 300]);
        f.notes.push("a note".into());
        let text = serde_json::to_string(&f).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["kind"], "frd");
        assert_eq!(v["format_version"], 1);
        assert_eq!(v["response"][0].as_object().unwrap().len(), 2); // {"re", "im"}
        // every value back to 1 ulp (serde_json writes the shortest round-tripping decimal; its default
        // parser, without the float_roundtrip feature, may be one ulp off)
        let close = |a: &Frd, b: &Frd| {
            let near = |x: f64, y: f64| (x - y).abs() <= f64::EPSILON * x.abs().max(y.abs());
            let all = |x: &[f64], y: &[f64]| {
                x.len() == y.len() && x.iter().zip(y).all(|(x, y)| near(*x, *y))
            };
            let re = |v: &[C64]| v.iter().flat_map(|z| [z.re, z.im]).collect::<Vec<_>>();
            all(&a.freq_rad_s, &b.freq_rad_s)
                && all(&re(&a.response), &re(&b.response))
                && all(
                    a.std_dev.as_deref().unwrap_or(&[]),
                    b.std_dev.as_deref().unwrap_or(&[]),
                )
                && a.std_dev.is_some() == b.std_dev.is_some()
                && a.coherence == b.coherence
                && a.notes == b.notes
        };
        assert!(close(&read(&text).unwrap(), &f));
        let pretty = serde_json::to_string_pretty(&f).unwrap();
        assert!(close(&read(&pretty).unwrap(), &f));
        // the plain serde path agrees
        assert!(close(&serde_json::from_str::<Frd>(&text).unwrap(), &f));

        // optional fields absent or null, unknown keys ignored, format_version optional
        let min = r#"{"kind": "frd", "freq_rad_s": [1, 2], "response": [{"re": 1, "im": 0}, {"re": 0, "im": -1}],
                     "std_dev": null, "magnitude": [1, 1], "phase_deg": [0, -90]}"#;
        let m = read(min).unwrap();
        assert_eq!(m.response[1], C64::new(0.0, -1.0));
        assert!(m.std_dev.is_none() && m.coherence.is_none() && m.notes.is_empty());
    }

    #[test]
    fn every_refusal_names_the_field_and_entry() {
        let r = r#"[{"re": 1, "im": 0}, {"re": 1, "im": 0}]"#;
        for (doc, expect) in [
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": [1], "response": {r}}}"#),
                "response has 2 entries and freq_rad_s 1",
            ),
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": [2, 1], "response": {r}}}"#),
                "freq_rad_s[1] = 1 does not exceed freq_rad_s[0] = 2",
            ),
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": [1, 1], "response": {r}}}"#),
                "freq_rad_s[1] = 1 does not exceed",
            ),
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": [0, 1], "response": {r}}}"#),
                "freq_rad_s[0] is 0",
            ),
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": [1, null], "response": {r}}}"#),
                "freq_rad_s[1] is null",
            ),
            (
                r#"{"kind": "frd", "freq_rad_s": [], "response": []}"#.to_string(),
                "freq_rad_s is empty",
            ),
            (
                format!(
                    r#"{{"kind": "frd", "freq_rad_s": [1, 2], "response": {r}, "std_dev": [0.1, -0.1]}}"#
                ),
                "std_dev[1] is -0.1",
            ),
            (
                format!(
                    r#"{{"kind": "frd", "freq_rad_s": [1, 2], "response": {r}, "coherence": [0.5]}}"#
                ),
                "coherence has 1 entries",
            ),
            (
                r#"{"kind": "frd", "freq_rad_s": [1, 2], "response": [{"re": 1, "im": 0}, {"im": 0}]}"#.to_string(),
                "response[1].re is missing",
            ),
            (
                r#"{"kind": "frd", "freq_rad_s": [1, 2], "response": [1, 2]}"#.to_string(),
                "response[0]: invalid type",
            ),
            (
                format!(r#"{{"kind": "model", "freq_rad_s": [1, 2], "response": {r}}}"#),
                "\"kind\" is \"model\"",
            ),
            (
                format!(r#"{{"freq_rad_s": [1, 2], "response": {r}}}"#),
                "no \"kind\" field",
            ),
            (
                format!(r#"{{"kind": "frd", "response": {r}}}"#),
                "no \"freq_rad_s\" field",
            ),
            (
                r#"{"kind": "frd", "freq_rad_s": [1, 2]}"#.to_string(),
                "no \"response\" field",
            ),
            (
                format!(
                    r#"{{"kind": "frd", "format_version": 7, "freq_rad_s": [1, 2], "response": {r}}}"#
                ),
                "\"format_version\" is 7",
            ),
            (
                format!(r#"{{"kind": "frd", "freq_rad_s": "1 2", "response": {r}}}"#),
                "freq_rad_s: invalid type",
            ),
        ] {
            let e = read(&doc).unwrap_err();
            assert!(e.is_input_error(), "{e}");
            assert!(
                e.to_string().contains(expect),
                "{doc}: expected '{expect}' in '{e}'"
            );
        }
        // a value that cannot be serialised as a number is refused by validate (the writer writes null)
        let f = Frd {
            freq_rad_s: vec![1.0],
            response: vec![C64::new(f64::NAN, 0.0)],
            std_dev: None,
            coherence: None,
            notes: vec![],
        };
        assert!(
            f.validate()
                .unwrap_err()
                .to_string()
                .contains("response[0]")
        );
        let text = serde_json::to_string(&f).unwrap();
        assert!(
            read(&text)
                .unwrap_err()
                .to_string()
                .contains("response[0].re")
        );
    }
}
