//! The Routh–Hurwitz table, with both special cases done so that the counts are right by construction.
//!
//! # The table
//! Rows `f_0, f_1, ...` are the even and odd parts of `p` and then `f_{k+1} = f_{k-1} - (lead f_{k-1} /
//! lead f_k) s f_k` (Routh's recurrence, a Euclidean remainder sequence of `f_0` and `f_1`; Gantmacher, *The
//! Theory of Matrices* II, ch. XV §2–§6). The number of sign changes of the first column is the number of
//! roots in the open right half-plane. Two special cases:
//!
//! - **All-zero row** (Ogata, *Modern Control Engineering*, 5th ed., §5-6, case 2): the Euclidean sequence has
//!   ended at `A = gcd(f_{k-1}, f_k)`, the auxiliary polynomial of the row above. For the first such row
//!   `A = gcd(p(s), p(-s))` holds every root `z` of `p` whose mirror `-z` is a root too, in particular every
//!   imaginary-axis root with its full multiplicity. The zero row is replaced by `A'`. The rows from `A` on
//!   are the rows of `A + A'` (times `gcd(A, A')`), so a nested all-zero row appears exactly when `A` has
//!   repeated roots, and its auxiliary polynomial is `A_2 = gcd(A, A')` (every root of `A` once less).
//!   On `s = jw`, `A'/A = sum mu_i / (s - z_i)` has a pole at each *distinct* axis root of `A` with a
//!   positive residue, so by the Cauchy-index form of the Routh–Hurwitz theorem (Gantmacher §3) the block of
//!   rows from `A_i` down to `A_{i+1}` has `V_i = (deg A_i - deg A_{i+1} - J_i) / 2` sign changes, where `J_i`
//!   is the number of distinct axis roots of `A_i`. Hence `J_i = deg A_i - deg A_{i+1} - 2 V_i`, the axis
//!   roots of `A_i / A_{i+1}` (square-free) are listed once per level, i.e. with multiplicity
//!   (`(s^2+1)^2 (s+2)` lists `±j` twice, `s^2` lists `0` twice), and the total number of sign changes is
//!   still the right-half-plane count.
//! - **Zero first element in a nonzero row** (Ogata §5-6, case 1): the zero is replaced by a small `eps > 0`
//!   and signs are taken as `eps -> 0+`. The rows below are then exactly the Routh table of a polynomial
//!   whose coefficients are affine in `eps` (the two rows above the `eps` with the `eps` put in); its roots
//!   are continuous in `eps`, so the count is that of `eps = 0` **provided the pair of rows has no root on
//!   the imaginary axis**, i.e. no common factor. This proviso is why the rule can go wrong when such a row
//!   comes before an all-zero row; here the common factor `D = gcd` of the two rows is first divided out
//!   (the `eps` goes into the reduced rows, whose table is then multiplied back by `D`), which makes the rule
//!   valid and makes `D` the auxiliary polynomial of the all-zero row that follows.
//!
//! # Arithmetic
//! Entries after an `eps` are Laurent series in `eps`, truncated to `K` terms and carrying the order up to
//! which they are known (a product, quotient or difference knows no more than its operands allow), so a
//! sign is only ever read from a coefficient that is known; if one is not, the table is redone with twice
//! the terms, and an error is returned rather than a guess. Work is `O(n^2 K^2)`, polynomial (the exact
//! rational functions of the textbook rule grow exponentially: thirty coefficients took minutes). Rows
//! are scaled by powers of two (exact, and a positive scale of a row scales the rows it produces by the
//! same factor, so no sign changes), which keeps `1e308 1e308 1e308` in range. A difference that cancels
//! to `1e-10` of its operands is an exact zero (floating-point coefficients of exact cases such as
//! `(s^2+1)^2 (s+2)`); so are common factors found by the Euclidean algorithm to the same tolerance.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;

/// Relative size below which a computed coefficient is a cancellation to zero.
const ZERO_RTOL: f64 = 1e-10;
/// Largest relative size of a difference that its running rounding-error bound can declare zero.
const ERR_CAP: f64 = 1e-4;
/// Relative size of a Euclidean remainder taken as zero (common factor of two rows).
const GCD_RTOL: f64 = 1e-9;
/// "Known to every order" (an exact entry).
const EXACT: i32 = i32::MAX / 4;

fn sat_add(p: i32, v: i32) -> i32 {
    if p >= EXACT {
        EXACT
    } else {
        (p + v).min(EXACT - 1)
    }
}

/// `x 2^e` without intermediate overflow (exact unless the result over- or underflows).
fn ldexp(mut x: f64, mut e: i32) -> f64 {
    while e > 1000 {
        x *= 2f64.powi(1000);
        e -= 1000;
    }
    while e < -1000 {
        x *= 2f64.powi(-1000);
        e += 1000;
    }
    x * 2f64.powi(e)
}

/// A truncated Laurent series `sum_k c[k] eps^(v+k) + O(eps^p)` (`p = EXACT`: no error term).
#[derive(Clone, Debug, PartialEq)]
struct Ser {
    v: i32,
    c: Vec<f64>,
    p: i32,
    /// A running bound on the rounding error of every coefficient (absolute; 0 for input data).
    err: f64,
}

/// Unit roundoff with a margin for the few operations per entry.
const ULP: f64 = 2.3e-16;

fn cmax(c: &[f64]) -> f64 {
    c.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

impl Ser {
    fn num(x: f64) -> Self {
        Ser {
            v: 0,
            c: vec![x],
            p: EXACT,
            err: 0.0,
        }
        .norm(usize::MAX)
    }
    fn eps() -> Self {
        Ser {
            v: 1,
            c: vec![1.0],
            p: EXACT,
            err: 0.0,
        }
    }
    /// Exactly zero (not merely zero to the known order).
    fn is_zero(&self) -> bool {
        self.c.is_empty() && self.p >= EXACT
    }
    /// An exact constant (no `eps` in it).
    fn is_const(&self) -> bool {
        self.p >= EXACT && (self.c.is_empty() || (self.v == 0 && self.c.len() == 1))
    }
    /// Strips leading zeros and truncates to `k` terms.
    fn norm(mut self, k: usize) -> Self {
        let lead = self.c.iter().position(|x| *x != 0.0);
        match lead {
            None => {
                self.c.clear();
                self.v = if self.p >= EXACT { 0 } else { self.p };
            }
            Some(i) => {
                self.c.drain(..i);
                self.v += i as i32;
                let known = if self.p >= EXACT {
                    usize::MAX
                } else {
                    (self.p - self.v).max(0) as usize
                };
                let keep = known.min(k);
                if self.c.len() > keep {
                    self.c.truncate(keep);
                    if keep < known {
                        self.p = self.v + keep as i32;
                    }
                }
                while self.c.last() == Some(&0.0) {
                    self.c.pop();
                }
                if self.c.is_empty() {
                    self.v = if self.p >= EXACT { 0 } else { self.p };
                }
            }
        }
        self
    }
    fn scale(&self, f: f64) -> Self {
        Ser {
            v: self.v,
            c: self.c.iter().map(|x| x * f).collect(),
            p: self.p,
            err: self.err * f.abs(),
        }
    }
    fn mul(&self, b: &Ser, k: usize) -> Ser {
        if self.is_zero() || b.is_zero() {
            return Ser::num(0.0);
        }
        let mut c = vec![0.0; (self.c.len() + b.c.len()).saturating_sub(1)];
        for (i, x) in self.c.iter().enumerate() {
            for (j, y) in b.c.iter().enumerate() {
                c[i + j] += x * y;
            }
        }
        let p = sat_add(self.p, b.v).min(sat_add(b.p, self.v));
        let (ma, mb) = (cmax(&self.c), cmax(&b.c));
        let terms = self.c.len().min(b.c.len()).max(1) as f64;
        let err = terms * (ma * b.err + mb * self.err + self.err * b.err + ULP * ma * mb);
        Ser {
            v: self.v + b.v,
            c,
            p,
            err,
        }
        .norm(k)
    }
    /// `1/self`; `None` when the leading coefficient is not known.
    fn inv(&self, k: usize) -> Option<Ser> {
        let b0 = *self.c.first()?;
        let rel = if self.p >= EXACT {
            usize::MAX
        } else {
            (self.p - self.v) as usize
        };
        let terms = rel.min(k);
        let mut d = vec![0.0; terms.min(k)];
        for i in 0..d.len() {
            let mut s = if i == 0 { 1.0 } else { 0.0 };
            for j in 1..=i {
                s -= self.c.get(j).copied().unwrap_or(0.0) * d[i - j];
            }
            d[i] = s / b0;
        }
        let p = if rel == usize::MAX && self.c.len() == 1 {
            EXACT
        } else {
            -self.v + terms as i32
        };
        Some(
            Ser {
                v: -self.v,
                err: {
                    let md = cmax(&d);
                    md * (2.0 * self.err / b0.abs() + ULP)
                },
                c: d,
                p,
            }
            .norm(k),
        )
    }
    /// `self - b`, with coefficients that cancel to rounding level set to exactly zero.
    fn sub(&self, b: &Ser, k: usize) -> Ser {
        let p = self.p.min(b.p);
        let v0 = match (self.c.is_empty(), b.c.is_empty()) {
            (true, true) => {
                return Ser {
                    v: p,
                    c: vec![],
                    p,
                    err: self.err + b.err,
                }
                .norm(k);
            }
            (true, false) => b.v,
            (false, true) => self.v,
            (false, false) => self.v.min(b.v),
        };
        let end_a = self.v + self.c.len() as i32;
        let end_b = b.v + b.c.len() as i32;
        let mut end = end_a.max(end_b);
        if p < EXACT {
            end = end.min(p);
        }
        let err_in = self.err + b.err;
        let get = |s: &Ser, o: i32| -> f64 {
            if o < s.v {
                0.0
            } else {
                s.c.get((o - s.v) as usize).copied().unwrap_or(0.0)
            }
        };
        let c: Vec<f64> = (v0..end.max(v0))
            .map(|o| {
                let x = get(self, o);
                let y = get(b, o);
                let r = x - y;
                // A cancellation to rounding level: relative to the operands, or within the running
                // bound of their own rounding errors (the bound is pessimistic: it counts only up to
                // ERR_CAP of the operands).
                let m = x.abs().max(y.abs());
                if r.abs() <= (ZERO_RTOL * m).max((8.0 * err_in).min(ERR_CAP * m)) {
                    0.0
                } else {
                    r
                }
            })
            .collect();
        let err = err_in + ULP * cmax(&self.c).max(cmax(&b.c));
        Ser { v: v0, c, p, err }.norm(k)
    }
    /// Sign as `eps -> 0+`; `None` when the leading term is not known.
    fn sign(&self) -> Option<i32> {
        if self.is_zero() {
            return Some(0);
        }
        self.c.first().map(|x| if *x > 0.0 { 1 } else { -1 })
    }
    /// Limit as `eps -> 0+` (infinite for a pole at `eps = 0`), of the entry times `2^sc`.
    fn limit(&self, sc: i32) -> f64 {
        match self.c.first() {
            None => 0.0,
            Some(&a) => {
                if self.v > 0 {
                    0.0
                } else if self.v == 0 {
                    ldexp(a, sc)
                } else if a > 0.0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                }
            }
        }
    }
    fn display(&self, sc: i32) -> String {
        if self.is_const() {
            return crate::poly::fmt_num(self.limit(sc));
        }
        let Some(&a) = self.c.first() else {
            return "0".into();
        };
        let c = ldexp(a, sc);
        let k = self.v;
        let cs = if c == 1.0 {
            String::new()
        } else if c == -1.0 {
            "-".into()
        } else {
            format!("{}*", crate::poly::fmt_num(c))
        };
        match k {
            0 => crate::poly::fmt_num(c),
            1 => format!("{cs}eps"),
            -1 => format!("{}/eps", crate::poly::fmt_num(c)),
            k if k > 0 => format!("{cs}eps^{k}"),
            k => format!("{}/eps^{}", crate::poly::fmt_num(c), -k),
        }
    }
}

/// One row: entries for `s^P, s^(P-2), ...`, the true values being `e[j] 2^sc`.
#[derive(Clone, Debug)]
struct Row {
    e: Vec<Ser>,
    sc: i32,
}

impl Row {
    fn from_f64(v: &[f64], width: usize) -> Row {
        let mut e: Vec<Ser> = v.iter().map(|x| Ser::num(*x)).collect();
        e.resize(width, Ser::num(0.0));
        Row { e, sc: 0 }.rescale()
    }
    fn zero(width: usize) -> Row {
        Row {
            e: vec![Ser::num(0.0); width],
            sc: 0,
        }
    }
    fn is_zero(&self) -> bool {
        self.e.iter().all(Ser::is_zero)
    }
    fn is_const(&self) -> bool {
        self.e.iter().all(Ser::is_const)
    }
    /// Scales by a power of two so that the largest coefficient is in `[1, 2)`.
    fn rescale(mut self) -> Row {
        let m = self
            .e
            .iter()
            .flat_map(|s| s.c.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        if m > 0.0 && m.is_finite() {
            let t = m.log2().floor() as i32;
            if t != 0 {
                let f = ldexp(1.0, -t);
                // Two steps when 2^-t itself is out of range.
                let (f1, f2) = if f.is_finite() && f > 0.0 {
                    (f, 1.0)
                } else {
                    (ldexp(1.0, -t / 2), ldexp(1.0, -t + t / 2))
                };
                self.e = self.e.iter().map(|s| s.scale(f1).scale(f2)).collect();
                self.sc += t;
            }
        }
        self
    }
    /// Stored (scaled) constant values; only for constant rows.
    fn values(&self) -> Vec<f64> {
        self.e.iter().map(|s| s.limit(0)).collect()
    }
}

/// A degree-`P` polynomial from a row: `sum_j r[j] s^(P-2j)`, descending coefficients.
fn row_poly(r: &[f64], pw: usize) -> Vec<f64> {
    let mut a = vec![0.0; pw + 1];
    for (j, x) in r.iter().enumerate() {
        if 2 * j <= pw {
            a[2 * j] = *x;
        }
    }
    a
}

/// The row of a polynomial of degree at most `pw` with the parity of `pw`.
fn poly_row(a: &[f64], pw: usize, width: usize) -> Vec<f64> {
    // a descending with a.len() - 1 <= pw
    let off = pw + 1 - a.len();
    let mut r = vec![0.0; width];
    for (i, x) in a.iter().enumerate() {
        let k = i + off;
        if k % 2 == 0 && k / 2 < width {
            r[k / 2] = *x;
        }
    }
    r
}

fn strip(mut a: Vec<f64>) -> Vec<f64> {
    let i = a.iter().position(|x| *x != 0.0).unwrap_or(a.len());
    a.drain(..i);
    a
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Remainder of `a / b` (descending, `b[0] != 0`), with cancellation to `GCD_RTOL` of `|a|` set to zero.
fn prem(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = a.to_vec();
    let tol = GCD_RTOL * max_abs(a);
    if r.len() < b.len() {
        return strip(r);
    }
    for i in 0..=r.len() - b.len() {
        let f = r[i] / b[0];
        for (j, &bj) in b.iter().enumerate() {
            r[i + j] -= f * bj;
        }
        r[i] = 0.0;
    }
    let mut r = r[r.len() - b.len() + 1..].to_vec();
    for x in r.iter_mut() {
        if x.abs() <= tol {
            *x = 0.0;
        }
    }
    strip(r)
}

fn normalized(a: Vec<f64>) -> Vec<f64> {
    let m = max_abs(&a);
    if m > 0.0 {
        a.iter().map(|x| x / m).collect()
    } else {
        a
    }
}

/// Exact-looking quotient `a / d`, or `None` when the remainder is not small.
fn exact_div(a: &[f64], d: &[f64]) -> Option<Vec<f64>> {
    exact_div_tol(a, d, 1e-7)
}

/// [`exact_div`] with a stated relative tolerance on the remainder.
fn exact_div_tol(a: &[f64], d: &[f64], tol: f64) -> Option<Vec<f64>> {
    let (q, r) = Poly::new(a.to_vec()).div_rem(&Poly::new(d.to_vec())).ok()?;
    let scale = max_abs(a).max(max_abs(q.coeffs()) * max_abs(d));
    (r.norm_inf() <= tol * scale).then(|| q.coeffs().to_vec())
}

/// Common factor of degree ≥ 1 of two polynomials (Euclid to `GCD_RTOL`), checked by dividing it out.
fn common_factor(a: &[f64], b: &[f64]) -> Option<Vec<f64>> {
    let (mut x, mut y) = (normalized(strip(a.to_vec())), normalized(strip(b.to_vec())));
    if x.len() < y.len() {
        std::mem::swap(&mut x, &mut y);
    }
    if y.is_empty() {
        return None;
    }
    loop {
        let r = prem(&x, &y);
        if r.is_empty() {
            break;
        }
        x = y;
        y = normalized(r);
    }
    if y.len() < 2 {
        return None;
    }
    exact_div(a, &y)?;
    exact_div(b, &y)?;
    Some(y)
}

struct Ctx {
    k: usize,
    /// (row index, power, stored coefficients, scale) of auxiliary polynomials.
    aux: Vec<(usize, usize, Vec<f64>, i32)>,
    eps_rows: Vec<usize>,
}

/// The Routh recurrence `b - c e / a`.
fn step(a: &Ser, b: &Ser, c: &Ser, e: &Ser, k: usize) -> Option<Ser> {
    Some(b.sub(&c.mul(&e.mul(&a.inv(k)?, k), k), k))
}

fn unknown() -> Error {
    Error::Numerical(
        "Routh table: a first-column sign is not determined at this series length".into(),
    )
}

/// Rows for powers `n, n-1, ..., 0` of the table that starts with `r0`, `r1` (row indices from `base`).
fn build(r0: Row, r1: Row, n: usize, width: usize, base: usize, ctx: &mut Ctx) -> Result<Vec<Row>> {
    let mut rows = vec![r0];
    if n == 0 {
        return Ok(rows);
    }
    rows.push(r1);
    let mut k = 1;
    while k <= n {
        let power = n - k;
        if rows[k].is_zero() {
            // The auxiliary polynomial is the limit of the row above (the table from here on is that of
            // A + A', fresh: see the module documentation).
            if rows[k - 1]
                .e
                .iter()
                .any(|x| !x.is_zero() && (x.c.is_empty() || x.v < 0))
            {
                return Err(Error::Numerical(
                    "Routh table: an all-zero row below an unbounded eps row".into(),
                ));
            }
            let lim: Vec<f64> = rows[k - 1].e.iter().map(|x| x.limit(0)).collect();
            let errs: Vec<f64> = rows[k - 1].e.iter().map(|x| x.err).collect();
            let sc = rows[k - 1].sc;
            let mut fresh = Row::from_f64(&lim, width);
            // Keep the rounding-error bounds (in the fresh row's scale).
            let f = ldexp(1.0, -fresh.sc);
            for (x, e) in fresh.e.iter_mut().zip(&errs) {
                x.err = e * f;
            }
            let emax = errs.iter().fold(0.0f64, |m, x| m.max(*x)) * f;
            fresh.sc += sc;
            rows[k - 1] = fresh;
            let above = &rows[k - 1];
            let pa = power + 1;
            let aux = row_poly(&above.values(), pa);
            ctx.aux.push((base + k - 1, pa, aux.clone(), above.sc));
            let d = Poly::new(aux).derivative();
            let nr: Vec<f64> = (0..width)
                .map(|j| {
                    let pw = pa as isize - 1 - 2 * j as isize;
                    if pw >= 0 { d.coeff(pw as usize) } else { 0.0 }
                })
                .collect();
            let mut r = Row::from_f64(&nr, width);
            let f = ldexp(1.0, -r.sc) * pa as f64;
            for x in r.e.iter_mut() {
                x.err = emax * f;
            }
            r.sc += above.sc;
            rows[k] = r;
        }
        if rows[k].e[0].is_zero() {
            let top = n - (k - 1);
            if rows[k - 1].is_const() && rows[k].is_const() {
                let f = row_poly(&rows[k - 1].values(), top);
                let h = row_poly(&rows[k].values(), top - 1);
                if let Some(dd) = common_factor(&f, &h) {
                    // Divide the common factor out, run the reduced table, multiply it back.
                    let m = dd.len() - 1;
                    let fr = exact_div(&f, &dd).ok_or_else(unknown)?;
                    let hr = exact_div(&h, &dd).ok_or_else(unknown)?;
                    let wr = (top - m) / 2 + 1;
                    let mut ra = Row::from_f64(&poly_row(&fr, top - m, wr), wr);
                    let mut rb = Row::from_f64(&poly_row(&hr, top - m - 1, wr), wr);
                    ra.sc += rows[k - 1].sc;
                    rb.sc += rows[k].sc;
                    let mut sub = Ctx {
                        k: ctx.k,
                        aux: vec![],
                        eps_rows: vec![],
                    };
                    let red = build(ra, rb, top - m, wr, 0, &mut sub)?;
                    if !sub.aux.is_empty() {
                        return Err(Error::Numerical(
                            "Routh table: the reduced rows still have a common factor".into(),
                        ));
                    }
                    ctx.eps_rows.extend(sub.eps_rows.iter().map(|p| p + m));
                    rows.truncate(k - 1);
                    for (i, r) in red.iter().enumerate() {
                        let pw = top - m - i;
                        rows.push(times_poly(r, pw, &dd, width, ctx.k));
                    }
                    // The next row (power m - 1) is all zero: the loop takes the auxiliary polynomial.
                    k = rows.len();
                    if k > n {
                        break;
                    }
                    rows.push(Row::zero(width));
                    continue;
                }
            }
            // eps in true units (the row is stored scaled by 2^-sc).
            rows[k].e[0] = Ser::eps().scale(ldexp(1.0, -rows[k].sc));
            ctx.eps_rows.push(power);
        }
        if k == n {
            break;
        }
        let (up, cur) = (&rows[k - 1], &rows[k]);
        let mut next = Row::zero(width);
        for j in 0..width - 1 {
            next.e[j] = step(&cur.e[0], &up.e[j + 1], &up.e[0], &cur.e[j + 1], ctx.k)
                .ok_or_else(unknown)?;
        }
        next.sc = up.sc;
        rows.push(next.rescale());
        k += 1;
    }
    Ok(rows)
}

/// `row(s) * d(s)`: a row of power `pw` times an even or odd polynomial, as a row of power `pw + deg d`.
fn times_poly(r: &Row, pw: usize, d: &[f64], width: usize, k: usize) -> Row {
    let m = d.len() - 1;
    let mut out = Row::zero(width);
    // coefficient of s^(pw + m - 2J) = sum_t d[2t] r[J - t]
    for (jj, slot) in out.e.iter_mut().enumerate() {
        if 2 * jj > pw + m {
            break;
        }
        let mut acc = Ser::num(0.0);
        for t in 0..=jj {
            if 2 * t <= m && jj - t < r.e.len() && 2 * (jj - t) <= pw {
                let term = r.e[jj - t].scale(d[2 * t]);
                acc = acc.sub(&term.scale(-1.0), k);
            }
        }
        *slot = acc;
    }
    out.sc = r.sc;
    out.rescale()
}

/// The Routh table of a polynomial and what it says.
#[derive(Clone, Debug, Serialize)]
pub struct RouthTable {
    /// The polynomial's coefficients, descending.
    pub coefficients: Vec<f64>,
    /// Rows `s^n ... s^0`: the limits of the entries as `eps -> 0+` (`inf` where an entry grows like `1/eps`).
    #[serde(serialize_with = "ser_rows")]
    pub rows: Vec<Vec<f64>>,
    /// The same rows as text, with `eps` shown where the zero-first-element rule put it (`-2/eps`): the
    /// leading term of the entry as `eps -> 0+`.
    pub rows_text: Vec<Vec<String>>,
    /// The power of `s` each row belongs to.
    pub row_powers: Vec<usize>,
    /// Sign of each first-column entry in the limit.
    pub first_column_signs: Vec<i32>,
    /// Number of roots with positive real part (sign changes of the first column), with multiplicity.
    pub rhp_roots: usize,
    /// Number of roots with negative real part, with multiplicity (`degree - rhp - imaginary-axis`).
    pub lhp_roots: usize,
    /// Roots on the imaginary axis (from the auxiliary polynomials), `{re, im}`, each listed as often as its
    /// multiplicity.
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
///
/// ```
/// use seigyo::{Poly, routh::routh};
/// // s^3 + s^2 + 2 s + 24 = (s + 3)(s^2 - 2 s + 8): two roots 1 +- j sqrt(7) in the right half-plane.
/// // First column by hand: 1, 1, (1*2 - 1*24)/1 = -22, 24: two sign changes.
/// let t = routh(&Poly::new([1.0, 1.0, 2.0, 24.0]))?;
/// assert_eq!((t.rhp_roots, t.lhp_roots, t.stable), (2, 1, false));
/// assert_eq!(t.first_column_signs, vec![1, 1, -1, 1]);
/// // (s + 1)(s^2 + 4): a row of zeros, the auxiliary polynomial s^2 + 4 gives the roots +-2j.
/// let t = routh(&Poly::new([1.0, 1.0, 4.0, 4.0]))?;
/// assert_eq!((t.rhp_roots, t.imaginary_axis_roots.len()), (0, 2));
/// assert!(t.imaginary_axis_roots.iter().all(|z| (z.im.abs() - 2.0).abs() < 1e-12));
/// # Ok::<(), seigyo::Error>(())
/// ```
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
    let n = p.degree();
    let mut k = 16usize;
    let cap = 4 * n + 64;
    loop {
        match routh_with(p, k) {
            Err(e) if k < cap && e == unknown() => k *= 2,
            r => return r,
        }
    }
}

fn routh_with(p: &Poly, kterms: usize) -> Result<RouthTable> {
    let c = p.coeffs().to_vec();
    let n = p.degree();
    let width = n / 2 + 1;
    let even: Vec<f64> = c.iter().step_by(2).copied().collect();
    let odd: Vec<f64> = c.iter().skip(1).step_by(2).copied().collect();
    let mut ctx = Ctx {
        k: kterms,
        aux: vec![],
        eps_rows: vec![],
    };
    let rows = build(
        Row::from_f64(&even, width),
        Row::from_f64(&odd, width),
        n,
        width,
        0,
        &mut ctx,
    )?;
    let signs: Vec<i32> = rows
        .iter()
        .map(|r| r.e[0].sign().ok_or_else(unknown))
        .collect::<Result<_>>()?;
    let changes = |a: usize, b: usize| -> usize {
        signs[a..=b].windows(2).filter(|w| w[0] * w[1] < 0).count()
    };
    let rhp = changes(0, n);
    // Imaginary-axis roots, block by block (see the module documentation).
    let mut imag_roots: Vec<C64> = Vec::new();
    let numerical = |m: &str| Error::Numerical(format!("Routh table: {m}"));
    for (i, (idx, pa, a, _)) in ctx.aux.iter().enumerate() {
        let (end, pb, b) = match ctx.aux.get(i + 1) {
            Some((j, pb, b, _)) => (*j, *pb, b.clone()),
            None => (n, 0, vec![1.0]),
        };
        let vi = changes(*idx, end);
        let d = pa - pb;
        let ji = d
            .checked_sub(2 * vi)
            .ok_or_else(|| numerical("sign changes exceed the degree of an auxiliary block"))?;
        if ji == 0 {
            continue;
        }
        // The auxiliary polynomials carry the rounding of the rows above them: a looser check.
        let mut s = exact_div_tol(a, &b, 1e-4).ok_or_else(|| {
            numerical(&format!(
                "the auxiliary polynomial {:?} (degree {pb}) does not divide {:?} (degree {pa})",
                b, a
            ))
        })?;
        for (t, x) in s.iter_mut().enumerate() {
            if t % 2 == 1 {
                *x = 0.0;
            }
        }
        let mut z = Poly::new(s).roots()?;
        z.sort_by(|x, y| {
            (x.re.abs() / (1.0 + x.norm())).total_cmp(&(y.re.abs() / (1.0 + y.norm())))
        });
        if z.len() < ji {
            return Err(numerical("too few roots in an auxiliary polynomial"));
        }
        imag_roots.extend(z[..ji].iter().map(|w| C64::new(0.0, w.im)));
    }
    let jw = imag_roots.len();
    let lhp = n
        .checked_sub(rhp + jw)
        .ok_or_else(|| numerical("root counts exceed the degree"))?;
    imag_roots.sort_by(|a, b| b.im.total_cmp(&a.im));
    let stable = rhp == 0 && jw == 0 && signs.iter().all(|&s| s != 0);
    let shown = |k: usize| -> usize { (n - k) / 2 + 1 };
    Ok(RouthTable {
        coefficients: c,
        rows: rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                r.e[..shown(k).min(width)]
                    .iter()
                    .map(|x| x.limit(r.sc))
                    .collect()
            })
            .collect(),
        rows_text: rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                r.e[..shown(k).min(width)]
                    .iter()
                    .map(|x| x.display(r.sc))
                    .collect()
            })
            .collect(),
        row_powers: (0..=n).rev().collect(),
        first_column_signs: signs,
        rhp_roots: rhp,
        lhp_roots: lhp,
        imaginary_axis_roots: imag_roots,
        auxiliary_polynomials: ctx
            .aux
            .iter()
            .map(|(_, pa, a, sc)| (*pa, a.iter().map(|x| ldexp(*x, *sc)).collect()))
            .collect(),
        eps_rows: ctx.eps_rows,
        stable,
    })
}

#[cfg(test)]
mod tests;
