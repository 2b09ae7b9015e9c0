//! Real polynomials in descending powers, as MATLAB and python-control write them:
//! `[0.25, 1.25, 1, 0]` is `0.25 s^3 + 1.25 s^2 + s`.
//!
//! Roots come from the eigenvalues of the balanced companion matrix (the method of MATLAB's `roots`), are
//! polished by Newton's method on the original coefficients, and clusters that are numerically one multiple
//! root are recognised as such (see [`Poly::roots`]).

use core::fmt;
use core::ops::{Add, Mul, Neg, Sub};

use crate::error::{Error, Result};
use crate::linalg::{self, C64};

/// A real polynomial, coefficients in descending powers. The zero polynomial has no coefficients.
///
/// ```
/// use seigyo::Poly;
/// let p = Poly::new([1.0, 3.0, 2.0]); // s^2 + 3 s + 2
/// assert_eq!(p.degree(), 2);
/// assert_eq!(p.eval(1.0), 6.0); // 1 + 3 + 2
/// let q = &p * &Poly::new([1.0, -1.0]); // (s^2 + 3 s + 2)(s - 1) = s^3 + 2 s^2 - s - 2
/// assert_eq!(q.coeffs(), &[1.0, 2.0, -1.0, -2.0]);
/// assert_eq!(p.to_string(), "s^2 + 3*s + 2");
/// ```
#[derive(Clone, PartialEq, Default)]
pub struct Poly {
    c: Vec<f64>,
}

/// The zero polynomial, for borrowing.
pub static ZERO_POLY: Poly = Poly { c: Vec::new() };

impl fmt::Debug for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Poly({:?})", self.coeffs())
    }
}

impl Poly {
    /// A polynomial from coefficients in descending powers; leading zeros are dropped.
    pub fn new(coeffs: impl Into<Vec<f64>>) -> Self {
        let mut c = coeffs.into();
        let lead = c.iter().position(|&x| x != 0.0).unwrap_or(c.len());
        c.drain(..lead);
        Poly { c }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { c: Vec::new() }
    }

    /// The constant polynomial `k`.
    pub fn constant(k: f64) -> Self {
        Poly::new(vec![k])
    }

    /// The monomial `s`.
    pub fn s() -> Self {
        Poly { c: vec![1.0, 0.0] }
    }

    /// Coefficients in descending powers (`[0.0]` for the zero polynomial).
    pub fn coeffs(&self) -> &[f64] {
        if self.c.is_empty() { &[0.0] } else { &self.c }
    }

    /// Coefficients, empty for the zero polynomial.
    pub fn raw(&self) -> &[f64] {
        &self.c
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.c.is_empty()
    }

    /// Degree (0 for constants and for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.c.len().saturating_sub(1)
    }

    /// Leading coefficient (0 for the zero polynomial).
    pub fn leading(&self) -> f64 {
        self.c.first().copied().unwrap_or(0.0)
    }

    /// Coefficient of `s^k`.
    pub fn coeff(&self, k: usize) -> f64 {
        if k >= self.c.len() {
            0.0
        } else {
            self.c[self.c.len() - 1 - k]
        }
    }

    /// True if every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.c.iter().all(|x| x.is_finite())
    }

    /// The monic polynomial with the given roots (complex roots must come in conjugate pairs; the imaginary
    /// parts of the product are dropped), times `gain`.
    ///
    /// ```
    /// use seigyo::{C64, Poly};
    /// // 2 (s + 1)(s + 2) = 2 s^2 + 6 s + 4
    /// let p = Poly::from_roots(&[C64::new(-1.0, 0.0), C64::new(-2.0, 0.0)], 2.0);
    /// assert_eq!(p.coeffs(), &[2.0, 6.0, 4.0]);
    /// ```
    pub fn from_roots(roots: &[C64], gain: f64) -> Self {
        let mut acc = vec![C64::new(1.0, 0.0)];
        for &r in roots {
            let mut next = vec![C64::new(0.0, 0.0); acc.len() + 1];
            for (i, &a) in acc.iter().enumerate() {
                next[i] += a;
                next[i + 1] -= a * r;
            }
            acc = next;
        }
        Poly::new(acc.into_iter().map(|z| z.re * gain).collect::<Vec<_>>())
    }

    /// `p(x)` at a real point (Horner).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().fold(0.0, |acc, &a| acc * x + a)
    }

    /// `p(z)` at a complex point (Horner).
    #[inline]
    pub fn eval_c(&self, z: C64) -> C64 {
        let mut re = 0.0;
        let mut im = 0.0;
        for &a in &self.c {
            let r = re * z.re - im * z.im + a;
            im = re * z.im + im * z.re;
            re = r;
        }
        C64::new(re, im)
    }

    /// `p(jw)` on the imaginary axis, with real arithmetic only (about half the work of [`Poly::eval_c`]).
    #[inline]
    pub fn eval_jw(&self, w: f64) -> C64 {
        // p(jw) = sum a_k (jw)^k: even powers are real with sign (-1)^(k/2), odd powers imaginary.
        let w2 = w * w;
        let n = self.c.len();
        let mut even = 0.0;
        let mut odd = 0.0;
        // Accumulate from the highest power down in w^2.
        for (idx, &a) in self.c.iter().enumerate() {
            let k = n - 1 - idx;
            if k % 2 == 0 {
                even = even * (-w2) + a;
            } else {
                odd = odd * (-w2) + a;
            }
        }
        // After the loop `even` holds sum over even k of a_k (-w2)^(k/2), likewise `odd` for (k-1)/2.
        // The interleaving is valid because each accumulator is multiplied once per power of w^2.
        C64::new(even, odd * w)
    }

    /// `p(z)` and `p'(z)` together at a complex point.
    #[inline]
    pub fn eval_with_derivative(&self, z: C64) -> (C64, C64) {
        let mut p = C64::new(0.0, 0.0);
        let mut dp = C64::new(0.0, 0.0);
        for &a in &self.c {
            dp = dp * z + p;
            p = p * z + a;
        }
        (p, dp)
    }

    /// The derivative `p'(s)`.
    pub fn derivative(&self) -> Poly {
        let n = self.c.len();
        if n <= 1 {
            return Poly::zero();
        }
        Poly::new(
            self.c[..n - 1]
                .iter()
                .enumerate()
                .map(|(i, &a)| a * (n - 1 - i) as f64)
                .collect::<Vec<_>>(),
        )
    }

    /// The composition `p(q(s))`, by Horner's scheme on polynomials.
    pub fn compose(&self, q: &Poly) -> Poly {
        let mut acc = Poly::zero();
        for &a in &self.c {
            acc = &(&acc * q) + &Poly::constant(a);
        }
        acc
    }

    /// `p(-s)`.
    pub fn mirror(&self) -> Poly {
        let n = self.c.len();
        Poly::new(
            self.c
                .iter()
                .enumerate()
                .map(|(i, &a)| if (n - 1 - i) % 2 == 1 { -a } else { a })
                .collect::<Vec<_>>(),
        )
    }

    /// `k p(s)`.
    pub fn scale(&self, k: f64) -> Poly {
        Poly::new(self.c.iter().map(|a| a * k).collect::<Vec<_>>())
    }

    /// `p(s)^k`.
    pub fn pow(&self, k: u32) -> Poly {
        let mut acc = Poly::constant(1.0);
        for _ in 0..k {
            acc = &acc * self;
        }
        acc
    }

    /// Number of roots at `s = 0` (trailing zero coefficients).
    pub fn zero_root_multiplicity(&self) -> usize {
        self.c.iter().rev().take_while(|&&x| x == 0.0).count()
    }

    /// `p(s) / s^k`, for `k` not above [`Poly::zero_root_multiplicity`].
    pub fn deflate_zero_roots(&self, k: usize) -> Poly {
        let k = k.min(self.zero_root_multiplicity());
        Poly::new(self.c[..self.c.len() - k].to_vec())
    }

    /// Long division: `self = q d + r`, `deg r < deg d`.
    pub fn div_rem(&self, d: &Poly) -> Result<(Poly, Poly)> {
        if d.is_zero() {
            return Err(Error::InvalidInput("polynomial division by zero".into()));
        }
        if self.c.len() < d.c.len() {
            return Ok((Poly::zero(), self.clone()));
        }
        let mut r = self.c.clone();
        let nq = self.c.len() - d.c.len() + 1;
        let mut q = vec![0.0; nq];
        for i in 0..nq {
            let f = r[i] / d.c[0];
            q[i] = f;
            for (j, &dj) in d.c.iter().enumerate() {
                r[i + j] -= f * dj;
            }
            r[i] = 0.0;
        }
        Ok((Poly::new(q), Poly::new(r)))
    }

    /// The largest absolute coefficient (0 for the zero polynomial).
    pub fn norm_inf(&self) -> f64 {
        self.c.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Drops leading coefficients smaller than `tol * max|c|` (for results of cancellation).
    pub fn trim_relative(&self, tol: f64) -> Poly {
        let m = self.norm_inf();
        let lead = self
            .c
            .iter()
            .position(|x| x.abs() > tol * m)
            .unwrap_or(self.c.len());
        Poly::new(self.c[lead..].to_vec())
    }

    /// Roots of the polynomial (all `deg p` of them, with multiplicity), sorted by decreasing real part,
    /// then decreasing imaginary part.
    ///
    /// Method: zero roots are split off exactly; the others are the eigenvalues of the Parlett–Reinsch
    /// balanced companion matrix (Edelman & Murakami, Math. Comp. 64, 1995: backward stable in the
    /// coefficients), computed by the Francis QR iteration of [`linalg::hessenberg_eigenvalues`] (faer as a
    /// fallback), then polished by Newton steps on the original coefficients, each step kept only if it
    /// reduces the residual. A cluster of `m` computed roots whose centre `c` satisfies
    /// `|p^(k)(c)/k!| <= 8 n eps sum_i C(i,k)|a_i||c|^(i-k)` for all `k < m` — that is, `p` is an `m`-fold
    /// root at `c` up to the rounding error of its own coefficients — is returned as that multiple root
    /// (so `(s+100)^4` gives `-100` four times, not a ring of radius `1e-2`). Other clusters are left as the
    /// eigenvalues give them, accurate as their conditioning allows.
    ///
    /// Errors: the zero polynomial and non-finite coefficients.
    ///
    /// ```
    /// use seigyo::Poly;
    /// // s^2 + 3 s + 2 = (s + 1)(s + 2); s^2 + 1 has the roots +-j.
    /// let r = Poly::new([1.0, 3.0, 2.0]).roots()?;
    /// assert!((r[0].re + 1.0).abs() < 1e-14 && (r[1].re + 2.0).abs() < 1e-14);
    /// let r = Poly::new([1.0, 0.0, 1.0]).roots()?;
    /// assert!(r.iter().all(|z| z.re.abs() < 1e-15 && (z.im.abs() - 1.0).abs() < 1e-15));
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn roots(&self) -> Result<Vec<C64>> {
        if self.is_zero() {
            return Err(Error::InvalidInput(
                "the zero polynomial has no well-defined roots".into(),
            ));
        }
        if !self.is_finite() {
            return Err(Error::InvalidInput(
                "polynomial has non-finite coefficients".into(),
            ));
        }
        let nz = self.zero_root_multiplicity();
        let core = self.deflate_zero_roots(nz);
        let n = core.degree();
        let mut roots: Vec<C64> = Vec::with_capacity(n + nz);
        if n == 1 {
            roots.push(C64::new(-core.c[1] / core.c[0], 0.0));
        } else if n >= 2 {
            let lead = core.c[0];
            let mut h = vec![0.0; n * n];
            for j in 0..n {
                h[j] = -core.c[j + 1] / lead;
            }
            for i in 1..n {
                h[i * n + i - 1] = 1.0;
            }
            let coeffs_finite = h.iter().all(|x| x.is_finite());
            if !coeffs_finite {
                return Err(Error::Numerical(
                    "polynomial roots: coefficients overflow after normalisation by the leading one".into(),
                ));
            }
            linalg::balance(&mut h, n);
            let ev = match linalg::hessenberg_eigenvalues(&mut h.clone(), n) {
                Some(ev) if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => ev,
                _ => {
                    let m = linalg::Mat::<f64>::from_fn(n, n, |i, j| h[i * n + j]);
                    linalg::eigenvalues(m.as_ref())?
                }
            };
            roots.extend(ev);
            polish_and_merge(&core, &mut roots);
        }
        roots.extend(std::iter::repeat_n(C64::new(0.0, 0.0), nz));
        sort_roots(&mut roots);
        Ok(roots)
    }

    /// Real roots only (roots whose imaginary part is below `1e-9 (1 + |z|)` after polishing), ascending.
    pub fn real_roots(&self) -> Result<Vec<f64>> {
        let mut r: Vec<f64> = self
            .roots()?
            .into_iter()
            .filter(|z| z.im.abs() <= 1e-9 * (1.0 + z.norm()))
            .map(|z| z.re)
            .collect();
        r.sort_by(f64::total_cmp);
        Ok(r)
    }
}

/// `max_k |q_k - p_k|` for `q = lead(p) prod (s - r)`: how far the roots are from being those of `p`.
fn backward_error(p: &Poly, roots: &[C64]) -> f64 {
    let q = Poly::from_roots(roots, p.leading());
    q.raw()
        .iter()
        .zip(p.raw())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// `max_k |q_k - p_k| / S_k` for the polynomial `q` rebuilt from `roots`, with `S_k` the coefficients of
/// `|a_n| prod (s + |r_i|)` (the scale of the rounding in the product): a coefficient-wise backward error
/// that small coefficients count in.
fn relative_backward_error(p: &Poly, roots: &[C64]) -> f64 {
    let q = Poly::from_roots(roots, p.leading());
    let s = Poly::from_roots(
        &roots
            .iter()
            .map(|z| C64::new(-z.norm(), 0.0))
            .collect::<Vec<_>>(),
        p.leading().abs(),
    );
    q.raw()
        .iter()
        .zip(p.raw())
        .zip(s.raw())
        .map(|((a, b), sk)| (a - b).abs() / (sk + b.abs()).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

/// Sorts roots by decreasing real part, then decreasing imaginary part.
pub fn sort_roots(roots: &mut [C64]) {
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}

/// Taylor coefficients `p^(k)(c)/k!` for `k = 0..=kmax` by repeated synthetic division, and the matching
/// rounding-error scale `sum_i C(i,k)|a_i||c|^(i-k)`.
fn taylor(p: &Poly, c: C64, kmax: usize) -> (Vec<C64>, Vec<f64>) {
    let mut work: Vec<C64> = p.c.iter().map(|&a| C64::new(a, 0.0)).collect();
    let mut absw: Vec<f64> = p.c.iter().map(|a| a.abs()).collect();
    let ca = c.norm();
    let mut t = Vec::with_capacity(kmax + 1);
    let mut e = Vec::with_capacity(kmax + 1);
    let mut len = work.len();
    for _ in 0..=kmax {
        if len == 0 {
            t.push(C64::new(0.0, 0.0));
            e.push(0.0);
            continue;
        }
        for i in 1..len {
            let prev = work[i - 1];
            work[i] += prev * c;
            absw[i] += absw[i - 1] * ca;
        }
        t.push(work[len - 1]);
        e.push(absw[len - 1]);
        len -= 1;
    }
    (t, e)
}

fn polish_and_merge(p: &Poly, roots: &mut [C64]) {
    let n = p.degree();
    // Newton polishing, each step kept only if the residual drops.
    let unpolished = roots.to_vec();
    for z in roots.iter_mut() {
        let (mut fz, _) = p.eval_with_derivative(*z);
        for _ in 0..4 {
            let (f, df) = p.eval_with_derivative(*z);
            if df.norm() == 0.0 || f.norm() == 0.0 {
                break;
            }
            let cand = *z - f / df;
            let (fc, _) = p.eval_with_derivative(cand);
            if fc.norm() < fz.norm() && cand.re.is_finite() && cand.im.is_finite() {
                *z = cand;
                fz = fc;
            } else {
                break;
            }
        }
    }
    // Newton on one member of a cluster lowers its own residual by pulling it towards the cluster's centre,
    // which can move the set away from the polynomial (a triple root beside a simple one lost 2.5e-4 in the
    // rebuilt coefficients). Per cluster, keep the polish only if the coefficient-wise backward error of the
    // whole set is not worse than with the cluster's eigenvalues (backward stable).
    let mut seen = vec![false; roots.len()];
    for i in 0..roots.len() {
        if seen[i] {
            continue;
        }
        let rad = 2e-2 * unpolished[i].norm().max(f64::MIN_POSITIVE);
        let members: Vec<usize> = (0..roots.len())
            .filter(|&j| !seen[j] && (unpolished[j] - unpolished[i]).norm() <= rad)
            .collect();
        for &j in &members {
            seen[j] = true;
        }
        if members.len() < 2 {
            continue;
        }
        let mut trial = roots.to_vec();
        for &j in &members {
            trial[j] = unpolished[j];
        }
        if relative_backward_error(p, &trial) < relative_backward_error(p, roots) {
            roots.copy_from_slice(&trial);
        }
    }
    // Multiple roots: clusters that are one root up to the coefficients' rounding.
    let eps = f64::EPSILON;
    let mut assigned = vec![false; roots.len()];
    for i in 0..roots.len() {
        if assigned[i] {
            continue;
        }
        let zi = roots[i];
        let rad = 2e-2 * zi.norm().max(f64::MIN_POSITIVE);
        let members: Vec<usize> = (0..roots.len())
            .filter(|&j| !assigned[j] && (roots[j] - zi).norm() <= rad)
            .collect();
        let m = members.len();
        if m < 2 {
            continue;
        }
        let mut c = members.iter().map(|&j| roots[j]).sum::<C64>() / m as f64;
        // Newton on p^(m-1), for which c is a simple root.
        let mut dm = p.clone();
        for _ in 0..m - 1 {
            dm = dm.derivative();
        }
        for _ in 0..8 {
            let (f, df) = dm.eval_with_derivative(c);
            if df.norm() == 0.0 {
                break;
            }
            let step = f / df;
            c -= step;
            if step.norm() <= 4.0 * eps * c.norm() {
                break;
            }
        }
        if (c - zi).norm() > rad {
            continue;
        }
        let (t, e) = taylor(p, c, m);
        let tol = 8.0 * (n as f64 + 1.0) * eps;
        let is_multiple = (0..m).all(|k| t[k].norm() <= tol * e[k]) && t[m].norm() > tol * e[m];
        if is_multiple {
            // Real multiple roots of a real polynomial are real.
            if c.im.abs() <= rad * 1e-3 {
                c.im = 0.0;
            }
            // The evaluation test above bounds rounding *at c*, which is loose near a cluster: a close pair
            // (2e-3 apart among other nearby roots) passes it although merging changes the coefficients by
            // 1e-6 relative. Merge only if the polynomial rebuilt from the roots does not move away from `p`
            // (backward error in the coefficients), so merging never costs accuracy elsewhere.
            let mut trial = roots.to_vec();
            for &j in &members {
                trial[j] = c;
            }
            let before = backward_error(p, roots);
            let after = backward_error(p, &trial);
            let scale = Poly::from_roots(
                &roots
                    .iter()
                    .map(|z| C64::new(-z.norm(), 0.0))
                    .collect::<Vec<_>>(),
                p.leading().abs(),
            )
            .norm_inf();
            if !(after <= 4.0 * before + 64.0 * eps * scale) {
                continue;
            }
            for &j in &members {
                roots[j] = c;
                assigned[j] = true;
            }
        }
    }
    // Conjugate symmetry: snap nearly-real roots and pair the rest.
    for z in roots.iter_mut() {
        if z.im != 0.0 && z.im.abs() <= 64.0 * eps * z.norm() {
            z.im = 0.0;
        }
    }
}

/// Serialised as its coefficients in descending powers (`[1.0, 3.0, 2.0]` for `s^2 + 3 s + 2`, `[0.0]`
/// for the zero polynomial), the form of coefficient lists in `results.json` (conventions: coefficient
/// order); a non-finite coefficient is `null` in JSON.
impl serde::Serialize for Poly {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        serde::Serialize::serialize(self.coeffs(), s)
    }
}

impl fmt::Display for Poly {
    /// Writes `0.25*s^3 + 1.25*s^2 + s`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_poly(f, self, "s")
    }
}

impl core::str::FromStr for Poly {
    type Err = Error;

    /// A coefficient list in descending powers or a polynomial expression in `s`
    /// ([`crate::expr::parse_poly`]).
    ///
    /// ```
    /// use seigyo::Poly;
    /// let a: Poly = "[0.25 1.25 1 0]".parse()?;
    /// let b: Poly = "0.25*s^3 + 1.25*s^2 + s".parse()?;
    /// assert_eq!(a, b); // the two spellings of the conventions are one polynomial
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    fn from_str(s: &str) -> Result<Poly> {
        crate::expr::parse_poly(s)
    }
}

/// Writes a polynomial in the variable `var` as an expression the parser reads back.
pub fn write_poly(f: &mut impl fmt::Write, p: &Poly, var: &str) -> fmt::Result {
    if p.is_zero() {
        return write!(f, "0");
    }
    let n = p.degree();
    let mut first = true;
    for (i, &a) in p.c.iter().enumerate() {
        if a == 0.0 {
            continue;
        }
        let k = n - i;
        let mag = a.abs();
        if first {
            if a < 0.0 {
                write!(f, "-")?;
            }
        } else {
            write!(f, " {} ", if a < 0.0 { '-' } else { '+' })?;
        }
        first = false;
        let show_coef = k == 0 || mag != 1.0;
        if show_coef {
            write!(f, "{}", fmt_num(mag))?;
        }
        if k > 0 {
            if show_coef {
                write!(f, "*")?;
            }
            write!(f, "{var}")?;
            if k > 1 {
                write!(f, "^{k}")?;
            }
        }
    }
    Ok(())
}

/// Shortest round-trip formatting of a number (`0.25`, `1e-8`).
pub fn fmt_num(x: f64) -> String {
    // Shortest round-trip digits; scientific outside [1e-4, 1e15) so that 1e-300 is not printed as 300
    // zeros (the expression grammar reads both forms).
    if x != 0.0 && x.is_finite() && (x.abs() < 1e-4 || x.abs() >= 1e15) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        let n = self.c.len().max(o.c.len());
        let mut c = vec![0.0; n];
        for (i, &a) in self.c.iter().enumerate() {
            c[n - self.c.len() + i] += a;
        }
        for (i, &a) in o.c.iter().enumerate() {
            c[n - o.c.len() + i] += a;
        }
        Poly::new(c)
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        self + &(-o)
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        Poly {
            c: self.c.iter().map(|a| -a).collect(),
        }
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly::zero();
        }
        let mut c = vec![0.0; self.c.len() + o.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in o.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

macro_rules! owned_ops {
    ($($tr:ident $m:ident),*) => {$(
        impl $tr for Poly { type Output = Poly; fn $m(self, o: Poly) -> Poly { (&self).$m(&o) } }
    )*};
}
owned_ops!(Add add, Sub sub, Mul mul);

/// Solves the Diophantine (Bezout) equation `A X + B Y = C` for polynomials, through the Sylvester
/// matrix, returning the solution with `deg Y < deg A` (then `deg X = max(deg B - 1, deg C - deg A)`).
///
/// The linear system is square; it is singular exactly when `A` and `B` have a common root. The
/// reciprocal condition number of the Sylvester matrix is checked against `1e-12`; below it the error names
/// the (approximate) common roots. Source: Kučera, *Discrete Linear Control* (1979), ch. 3; Åström &
/// Wittenmark, *Computer-Controlled Systems*, §5.2.
///
/// ```
/// use seigyo::Poly;
/// // Place (s + 2)^3 for the plant 1/(s (s + 1)): s (s + 1) X + Y = s^3 + 6 s^2 + 12 s + 8. By hand with
/// // X = s + x0, Y = y1 s + y0: 1 + x0 = 6, x0 + y1 = 12, y0 = 8, so X = s + 5, Y = 7 s + 8.
/// let (x, y) = seigyo::poly::diophantine(
///     &Poly::new([1.0, 1.0, 0.0]),
///     &Poly::constant(1.0),
///     &Poly::new([1.0, 6.0, 12.0, 8.0]),
/// )?;
/// let close = |p: &Poly, want: &[f64]| p.coeffs().iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12);
/// assert!(close(&x, &[1.0, 5.0]) && close(&y, &[7.0, 8.0]));
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn diophantine(a: &Poly, b: &Poly, c: &Poly) -> Result<(Poly, Poly)> {
    if a.is_zero() || b.is_zero() {
        return Err(Error::InvalidInput(
            "diophantine: A and B must be nonzero".into(),
        ));
    }
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return Err(Error::InvalidInput(
            "diophantine: non-finite coefficients".into(),
        ));
    }
    let na = a.degree();
    let nb = b.degree();
    if na == 0 {
        // A is a nonzero constant: Y = 0, X = C / A.
        return Ok((c.scale(1.0 / a.leading()), Poly::zero()));
    }
    let nc = if c.is_zero() { 0 } else { c.degree() };
    let dx = (nb as isize - 1).max(nc as isize - na as isize).max(0) as usize;
    let dy = na - 1;
    let nunk = dx + 1 + dy + 1;
    let neq = (dx + na).max(dy + nb) + 1;
    debug_assert_eq!(nunk, neq);
    let n = neq;
    // Row r holds the coefficient of s^(n-1-r). Column j < dx+1 is X's coefficient of s^(dx-j).
    let mut m = linalg::Mat::<f64>::zeros(n, n);
    for j in 0..=dx {
        let shift = dx - j; // multiply A by s^shift
        for k in 0..=na {
            let pow = na - k + shift;
            m[(n - 1 - pow, j)] += a.coeff(na - k);
        }
    }
    for j in 0..=dy {
        let shift = dy - j;
        for k in 0..=nb {
            let pow = nb - k + shift;
            m[(n - 1 - pow, dx + 1 + j)] += b.coeff(nb - k);
        }
    }
    let rhs: Vec<f64> = (0..n).map(|r| c.coeff(n - 1 - r)).collect();
    // Column scaling keeps the rank decision independent of the units of A and B.
    let sa = a.norm_inf();
    let sb = b.norm_inf();
    let mut ms = m.clone();
    for r in 0..n {
        for j in 0..n {
            ms[(r, j)] /= if j <= dx { sa } else { sb };
        }
    }
    let sol = match linalg::solve(ms.as_ref(), &rhs, 1e-12) {
        Ok(x) => x,
        Err(_) => {
            let ra = a.roots().unwrap_or_default();
            let rb = b.roots().unwrap_or_default();
            let common: Vec<String> = ra
                .iter()
                .filter(|z| {
                    rb.iter()
                        .any(|w| (*z - w).norm() <= 1e-6 * (1.0 + z.norm()))
                })
                .map(|z| format_complex(*z))
                .collect();
            return Err(Error::Unsupported(format!(
                "A and B are not coprime (common root{} {}): A X + B Y = C has no unique solution",
                if common.len() == 1 { "" } else { "s" },
                if common.is_empty() {
                    "near each other".to_string()
                } else {
                    common.join(", ")
                }
            )));
        }
    };
    let x = Poly::new(sol[..=dx].iter().map(|v| v / sa).collect::<Vec<_>>());
    let y = Poly::new(sol[dx + 1..].iter().map(|v| v / sb).collect::<Vec<_>>());
    Ok((x, y))
}

/// `re+imj` with the shortest round-trip numbers.
pub fn format_complex(z: C64) -> String {
    if z.im == 0.0 {
        fmt_num(z.re)
    } else if z.im > 0.0 {
        format!("{}+{}j", fmt_num(z.re), fmt_num(z.im))
    } else {
        format!("{}-{}j", fmt_num(z.re), fmt_num(-z.im))
    }
}

/// Cancels near-common roots of `num` and `den` (MATLAB `minreal` for transfer functions): a zero `z` and a
/// pole `p` cancel when `|z - p| <= tol * max(1, |p|)`. Returns the reduced pair (the gain is kept: the
/// leading coefficients' ratio is preserved) and the cancelled roots. The default tolerance of the callers is
/// `sqrt(eps) ≈ 1.5e-8`, as in MATLAB.
pub fn cancel_common_roots(num: &Poly, den: &Poly, tol: f64) -> Result<(Poly, Poly, Vec<C64>)> {
    if num.is_zero() {
        return Ok((Poly::zero(), Poly::constant(1.0), Vec::new()));
    }
    let zs = num.roots()?;
    let ps = den.roots()?;
    let mut used_p = vec![false; ps.len()];
    let mut keep_z = Vec::new();
    let mut cancelled = Vec::new();
    for z in zs {
        let best = ps
            .iter()
            .enumerate()
            .filter(|(i, _)| !used_p[*i])
            .map(|(i, p)| (i, (z - p).norm() / p.norm().max(1.0)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((i, d)) if d <= tol => {
                used_p[i] = true;
                cancelled.push(z);
            }
            _ => keep_z.push(z),
        }
    }
    if cancelled.is_empty() {
        return Ok((num.clone(), den.clone(), cancelled));
    }
    let keep_p: Vec<C64> = ps
        .iter()
        .enumerate()
        .filter(|(i, _)| !used_p[*i])
        .map(|(_, p)| *p)
        .collect();
    Ok((
        Poly::from_roots(&keep_z, num.leading()),
        Poly::from_roots(&keep_p, den.leading()),
        cancelled,
    ))
}

#[cfg(test)]
mod tests;
