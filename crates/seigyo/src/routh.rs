//! The Routh–Hurwitz table, with both special cases done exactly:
//!
//! - a zero first element in an otherwise nonzero row is replaced by `eps`, and the table is carried on with
//!   entries that are rational functions of `eps`; signs are taken in the limit `eps -> 0+` (Routh's own
//!   rule; Ogata, *Modern Control Engineering*, 5th ed., §5-6, case 1);
//! - an all-zero row is replaced by the derivative of the auxiliary polynomial formed from the row above; the
//!   auxiliary polynomial's roots are symmetric about the origin and include every root on the imaginary axis
//!   (Ogata §5-6, case 2).
//!
//! The number of sign changes in the first column is the number of roots in the open right half-plane.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;

/// A table entry: a rational function `n(eps)/d(eps)` of the small positive `eps` (ascending powers).
#[derive(Clone, Debug, PartialEq)]
struct EpsRat {
    n: Vec<f64>,
    d: Vec<f64>,
}

/// Relative size below which a computed coefficient is a cancellation to zero.
const ZERO_RTOL: f64 = 1e-11;

fn trim(v: &mut Vec<f64>) {
    while v.len() > 1 && *v.last().unwrap_or(&1.0) == 0.0 {
        v.pop();
    }
    if v.is_empty() {
        v.push(0.0);
    }
}

fn pmul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

/// `a - b` with coefficients that cancel to rounding level set to exactly zero.
fn psub_clean(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut c = vec![0.0; n];
    for (k, ck) in c.iter_mut().enumerate() {
        let x = a.get(k).copied().unwrap_or(0.0);
        let y = b.get(k).copied().unwrap_or(0.0);
        let r = x - y;
        *ck = if r.abs() <= ZERO_RTOL * x.abs().max(y.abs()) {
            0.0
        } else {
            r
        };
    }
    trim(&mut c);
    c
}

fn low_order(v: &[f64]) -> Option<(usize, f64)> {
    v.iter()
        .enumerate()
        .find(|(_, x)| **x != 0.0)
        .map(|(k, x)| (k, *x))
}

impl EpsRat {
    fn num(x: f64) -> Self {
        EpsRat {
            n: vec![x],
            d: vec![1.0],
        }
    }
    fn eps() -> Self {
        EpsRat {
            n: vec![0.0, 1.0],
            d: vec![1.0],
        }
    }
    fn is_zero(&self) -> bool {
        self.n.iter().all(|x| *x == 0.0)
    }
    /// Sign as eps -> 0+.
    fn sign(&self) -> i32 {
        match (low_order(&self.n), low_order(&self.d)) {
            (Some((_, a)), Some((_, b))) => {
                if (a > 0.0) == (b > 0.0) {
                    1
                } else {
                    -1
                }
            }
            _ => 0,
        }
    }
    /// Limit as eps -> 0+ (infinite for a pole at eps = 0).
    fn limit(&self) -> f64 {
        match (low_order(&self.n), low_order(&self.d)) {
            (None, _) => 0.0,
            (Some((kn, a)), Some((kd, b))) => {
                if kn > kd {
                    0.0
                } else if kn == kd {
                    a / b
                } else if (a > 0.0) == (b > 0.0) {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                }
            }
            (Some(_), None) => f64::NAN,
        }
    }
    fn simplify(mut self) -> Self {
        // Cancel common powers of eps and normalise the denominator's lowest coefficient.
        let kn = low_order(&self.n).map(|x| x.0).unwrap_or(0);
        let kd = low_order(&self.d).map(|x| x.0).unwrap_or(0);
        let k = kn.min(kd);
        if k > 0 && !self.is_zero() {
            self.n.drain(..k);
            self.d.drain(..k);
        }
        if self.is_zero() {
            return EpsRat::num(0.0);
        }
        if let Some((_, lo)) = low_order(&self.d) {
            self.n.iter_mut().for_each(|x| *x /= lo);
            self.d.iter_mut().for_each(|x| *x /= lo);
        }
        trim(&mut self.n);
        trim(&mut self.d);
        self
    }
    /// `b - c*e/a`, the Routh recurrence, with cancellation cleaned.
    fn routh(a: &EpsRat, b: &EpsRat, c: &EpsRat, e: &EpsRat) -> EpsRat {
        // = (b.n * c.d * e.d * a.n - c.n * e.n * a.d * b.d) / (b.d * c.d * e.d * a.n)
        let p = pmul(&pmul(&pmul(&b.n, &c.d), &e.d), &a.n);
        let q = pmul(&pmul(&pmul(&c.n, &e.n), &a.d), &b.d);
        let n = psub_clean(&p, &q);
        let d = pmul(&pmul(&pmul(&b.d, &c.d), &e.d), &a.n);
        EpsRat { n, d }.simplify()
    }
    fn display(&self) -> String {
        let is_const = self.n.len() == 1 && self.d.len() == 1;
        if is_const {
            return crate::poly::fmt_num(self.n[0] / self.d[0]);
        }
        // Leading behaviour as eps -> 0+.
        let (kn, a) = low_order(&self.n).unwrap_or((0, 0.0));
        let (kd, b) = low_order(&self.d).unwrap_or((0, 1.0));
        let c = a / b;
        let k = kn as isize - kd as isize;
        let cs = if c == 1.0 {
            String::new()
        } else if c == -1.0 {
            "-".into()
        } else {
            format!("{}*", crate::poly::fmt_num(c))
        };
        match k {
            0 => crate::poly::fmt_num(c),
            1 => format!("{cs}eps").replace("*eps", "*eps"),
            -1 => format!("{}/eps", crate::poly::fmt_num(c)),
            k if k > 0 => format!("{cs}eps^{k}"),
            k => format!("{}/eps^{}", crate::poly::fmt_num(c), -k),
        }
    }
}

/// The Routh table of a polynomial and what it says.
#[derive(Clone, Debug, Serialize)]
pub struct RouthTable {
    /// The polynomial's coefficients, descending.
    pub coefficients: Vec<f64>,
    /// Rows `s^n ... s^0`: the limits of the entries as `eps -> 0+` (`inf` where an entry grows like `1/eps`).
    #[serde(serialize_with = "ser_rows")]
    pub rows: Vec<Vec<f64>>,
    /// The same rows as text, with `eps` shown where the zero-first-element rule put it (`-2/eps`).
    pub rows_text: Vec<Vec<String>>,
    /// The power of `s` each row belongs to.
    pub row_powers: Vec<usize>,
    /// Sign of each first-column entry in the limit.
    pub first_column_signs: Vec<i32>,
    /// Number of roots with positive real part (sign changes of the first column).
    pub rhp_roots: usize,
    /// Roots on the imaginary axis (from the auxiliary polynomials), `{re, im}`.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub imaginary_axis_roots: Vec<C64>,
    /// Auxiliary polynomials used for all-zero rows, with the power of the row they came from.
    pub auxiliary_polynomials: Vec<(usize, Vec<f64>)>,
    /// Rows where the `eps` rule was applied (by power of `s`).
    pub eps_rows: Vec<usize>,
    /// True when every root is in the open left half-plane.
    pub stable: bool,
}

fn ser_rows<S: serde::Serializer>(
    rows: &[Vec<f64>],
    s: S,
) -> core::result::Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(rows.len()))?;
    for r in rows {
        let v: Vec<Option<f64>> = r.iter().map(|x| x.is_finite().then_some(*x)).collect();
        seq.serialize_element(&v)?;
    }
    seq.end()
}

/// Builds the Routh table of `p` (descending coefficients, degree ≥ 1 for a useful table).
pub fn routh(p: &Poly) -> Result<RouthTable> {
    if p.is_zero() {
        return Err(Error::InvalidInput(
            "the Routh table of the zero polynomial is undefined".into(),
        ));
    }
    if !p.is_finite() {
        return Err(Error::InvalidInput(
            "polynomial has non-finite coefficients".into(),
        ));
    }
    let c = p.coeffs().to_vec();
    let n = p.degree();
    let width = n / 2 + 1;
    let mut rows: Vec<Vec<EpsRat>> = Vec::with_capacity(n + 1);
    let mut r0 = vec![EpsRat::num(0.0); width];
    let mut r1 = vec![EpsRat::num(0.0); width];
    for (i, &ci) in c.iter().enumerate() {
        if i % 2 == 0 {
            r0[i / 2] = EpsRat::num(ci);
        } else {
            r1[i / 2] = EpsRat::num(ci);
        }
    }
    rows.push(r0);
    let mut aux_polys = Vec::new();
    let mut eps_rows = Vec::new();
    let mut imag_roots: Vec<C64> = Vec::new();
    if n >= 1 {
        rows.push(r1);
    }
    let mut k = 1; // index of the row being checked
    while k <= n {
        let power = n - k;
        // All-zero row: derivative of the auxiliary polynomial of the row above.
        if rows[k].iter().all(EpsRat::is_zero) {
            let above = &rows[k - 1];
            let pa = power + 1; // the row above belongs to s^(power+1)
            // A(s) = sum_j above[j] s^(pa - 2j)
            let mut aux = vec![0.0; pa + 1];
            for (j, e) in above.iter().enumerate() {
                if 2 * j <= pa {
                    aux[2 * j] = e.limit();
                }
            }
            let ap = Poly::new(aux.clone());
            if ap.is_finite() && !ap.is_zero() {
                for z in ap.roots()? {
                    if z.re.abs() <= 1e-7 * z.norm().max(1e-300) || z.norm() == 0.0 {
                        imag_roots.push(C64::new(0.0, z.im));
                    }
                }
            }
            aux_polys.push((pa, aux.clone()));
            let dap = ap.derivative();
            let mut new_row = vec![EpsRat::num(0.0); width];
            // A'(s) has powers pa-1, pa-3, ...: entries j of the new row.
            for j in 0..width {
                let pw = pa as isize - 1 - 2 * j as isize;
                if pw >= 0 {
                    new_row[j] = EpsRat::num(dap.coeff(pw as usize));
                }
            }
            rows[k] = new_row;
        }
        if rows[k][0].is_zero() {
            rows[k][0] = EpsRat::eps();
            eps_rows.push(power);
        }
        if k == n {
            break;
        }
        let a = rows[k][0].clone();
        let c0 = rows[k - 1][0].clone();
        let mut next = vec![EpsRat::num(0.0); width];
        for j in 0..width - 1 {
            let b = rows[k - 1][j + 1].clone();
            let e = rows[k][j + 1].clone();
            next[j] = EpsRat::routh(&a, &b, &c0, &e);
        }
        rows.push(next);
        k += 1;
    }
    let signs: Vec<i32> = rows.iter().map(|r| r[0].sign()).collect();
    let rhp = signs.windows(2).filter(|w| w[0] * w[1] < 0).count();
    imag_roots.sort_by(|a, b| b.im.total_cmp(&a.im));
    let stable = rhp == 0 && imag_roots.is_empty() && signs.iter().all(|&s| s != 0);
    // Row widths shrink as the table goes down; show only meaningful columns.
    let shown = |k: usize| -> usize { (n - k) / 2 + 1 };
    Ok(RouthTable {
        coefficients: c,
        rows: rows
            .iter()
            .enumerate()
            .map(|(k, r)| r[..shown(k).min(width)].iter().map(EpsRat::limit).collect())
            .collect(),
        rows_text: rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                r[..shown(k).min(width)]
                    .iter()
                    .map(EpsRat::display)
                    .collect()
            })
            .collect(),
        row_powers: (0..=n).rev().collect(),
        first_column_signs: signs,
        rhp_roots: rhp,
        imaginary_axis_roots: imag_roots,
        auxiliary_polynomials: aux_polys,
        eps_rows,
        stable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(c: &[f64]) -> RouthTable {
        routh(&Poly::new(c.to_vec())).unwrap()
    }

    #[test]
    fn regular_table() {
        // s^3 + 2 s^2 + 3 s + 4: rows 1 3 / 2 4 / 1 / 4 (Ogata-style textbook case), stable.
        let r = t(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            r.rows,
            vec![vec![1.0, 3.0], vec![2.0, 4.0], vec![1.0], vec![4.0]]
        );
        assert!(r.stable);
        // s^4 + 2 s^3 + 3 s^2 + 4 s + 5: first column 1, 2, 1, -6, 5: two RHP roots.
        let r = t(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(r.rhp_roots, 2);
        assert_eq!(r.rows[3], vec![-6.0]);
    }

    #[test]
    fn zero_first_element() {
        // s^5 + 2s^4 + 2s^3 + 4s^2 + 11s + 10: the s^3 row starts with 0 -> eps; two RHP roots.
        let r = t(&[1.0, 2.0, 2.0, 4.0, 11.0, 10.0]);
        assert_eq!(r.eps_rows, vec![3]);
        assert_eq!(r.rhp_roots, 2);
        assert_eq!(r.rows_text[2][0], "eps");
        // s^3 - 3s + 2 = (s-1)^2 (s+2): zero in the s^2 row, two RHP roots.
        let r = t(&[1.0, 0.0, -3.0, 2.0]);
        assert_eq!(r.rhp_roots, 2);
    }

    #[test]
    fn all_zero_row() {
        // s^5 + 7s^4 + 6s^3 + 42s^2 + 8s + 56: the s^3 row vanishes; A = 7s^4 + 42s^2 + 56 = 7(s^2+2)(s^2+4).
        let r = t(&[1.0, 7.0, 6.0, 42.0, 8.0, 56.0]);
        assert_eq!(
            r.auxiliary_polynomials,
            vec![(4, vec![7.0, 0.0, 42.0, 0.0, 56.0])]
        );
        assert_eq!(r.rhp_roots, 0);
        assert!(!r.stable);
        let im: Vec<f64> = r.imaginary_axis_roots.iter().map(|z| z.im).collect();
        let want = [2.0, 2f64.sqrt(), -(2f64.sqrt()), -2.0];
        for (a, b) in im.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{im:?}");
        }
        // s^4 - 1 = (s^2+1)(s-1)(s+1): row s^3 is zero; one RHP root, ±j on the axis.
        let r = t(&[1.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(r.rhp_roots, 1);
        assert_eq!(r.imaginary_axis_roots.len(), 2);
        // a root at the origin: s^3 + 2s^2 + s = s (s+1)^2
        let r = t(&[1.0, 2.0, 1.0, 0.0]);
        assert_eq!(r.rhp_roots, 0);
        assert_eq!(r.imaginary_axis_roots, vec![C64::new(0.0, 0.0)]);
        assert!(!r.stable);
    }

    /// Routh counts against root counts on many random polynomials (integer coefficients hit the special
    /// cases now and then; real ones exercise the regular table).
    #[test]
    fn counts_agree_with_roots() {
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut checked = 0;
        for trial in 0..3000 {
            let deg = 1 + (rnd() % 8) as usize;
            let c: Vec<f64> = (0..=deg)
                .map(|i| {
                    let v = if trial % 2 == 0 {
                        (rnd() % 11) as f64 - 3.0
                    } else {
                        (rnd() % 2_000_001) as f64 / 1e5 - 5.0
                    };
                    if i == 0 && v == 0.0 { 1.0 } else { v }
                })
                .collect();
            let p = Poly::new(c.clone());
            let roots = p.roots().unwrap();
            // Skip polynomials with roots too close to the axis to classify by floating point.
            if roots.iter().any(|z| z.re.abs() < 1e-6 * (1.0 + z.norm())) {
                continue;
            }
            let want = roots.iter().filter(|z| z.re > 0.0).count();
            let r = routh(&p).unwrap();
            assert_eq!(
                r.rhp_roots, want,
                "{c:?}: roots {roots:?}, table {:?}",
                r.rows_text
            );
            assert_eq!(r.stable, want == 0, "{c:?}");
            checked += 1;
        }
        assert!(checked > 2000);
    }
}
