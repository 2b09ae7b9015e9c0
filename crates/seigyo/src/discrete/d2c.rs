//! `d2c` of transfer functions: matched pole–zero, zero-order hold (by residues or through state space)
//! and the bilinear family.

use crate::error::{Error, Result};
use crate::linalg::{self, C64, Mat};
use crate::poly::Poly;
use crate::ss::StateSpace;
use crate::tf::Tf;

use super::c2d::substitute;
use super::{DiscreteTf, Method, check_prewarp, d2c_ss};

/// `d2c` by matched pole–zero: `s = ln(z)/T` for poles and zeros, the DC gain matched (python-control's
/// `c2d` convention run backwards; zeros at infinity stay there).
fn d2c_matched(h: &DiscreteTf) -> Result<Tf> {
    let map = |z: &C64| -> Result<C64> {
        if z.norm() == 0.0 || (z.im == 0.0 && z.re < 0.0) {
            return Err(Error::Unsupported(format!(
                "d2c matched: the root {z} has no continuous counterpart (z <= 0)"
            )));
        }
        Ok(z.ln() / h.ts)
    };
    let zs: Vec<C64> = h.zeros()?.iter().map(map).collect::<Result<_>>()?;
    let ps: Vec<C64> = h.den.roots()?.iter().map(map).collect::<Result<_>>()?;
    let n = Poly::from_roots(&zs, 1.0);
    let d = Poly::from_roots(&ps, 1.0);
    let k = match (h.dc_gain(), n.eval(0.0), d.eval(0.0)) {
        (Some(g), n0, d0) if n0 != 0.0 && d0 != 0.0 => g * d0 / n0,
        _ => {
            let w = 0.1 * core::f64::consts::PI / h.ts;
            let hz = h.eval_w(w);
            let gc = n.eval_c(C64::new(0.0, w)) / d.eval_c(C64::new(0.0, w));
            let sign = if (hz / gc).re < 0.0 { -1.0 } else { 1.0 };
            sign * hz.norm() / gc.norm()
        }
    };
    Tf::rational(n.scale(k), d)
}

/// `d2c` by zero-order hold: the matrix logarithm of `[[Phi, Gamma], [0, I]]` divided by `T` gives
/// `[[A, B], [0, 0]]` (the inverse of the ZOH's matrix exponential). Poles at `z = 0` (whole-sample delays
/// `z^-d`) become the delay `d T`; other poles on the closed negative real axis have no continuous
/// counterpart and are refused.
fn d2c_zoh(h: &DiscreteTf) -> Result<Tf> {
    let d = h.den.zero_root_multiplicity();
    let den = h.den.deflate_zero_roots(d);
    let (num, d_extra) = {
        // Numerator factors z^j cancel against the delay first.
        let j = h.num.zero_root_multiplicity().min(d);
        (h.num.deflate_zero_roots(j), d - j)
    };
    if num.degree() > den.degree() {
        return Err(Error::Unsupported(
            "d2c: the model without its z^-d delay is not causal".into(),
        ));
    }
    if let Some(g) = d2c_zoh_residues(&num, &den, h.ts)? {
        return Tf::with_delay(g.0, g.1, d_extra as f64 * h.ts);
    }
    let ss = StateSpace::from_polys(&num, &den)?;
    let n = ss.nstates();
    let m = Mat::from_fn(n + 1, n + 1, |i, j| {
        if i < n && j < n {
            ss.a_mat()[(i, j)]
        } else if i < n {
            ss.b_mat()[(i, 0)]
        } else if j == n {
            1.0
        } else {
            0.0
        }
    });
    let l = linalg::logm(m.as_ref())?;
    let a = Mat::from_fn(n, n, |i, j| l[(i, j)] / h.ts);
    let b = Mat::from_fn(n, 1, |i, _| l[(i, n)] / h.ts);
    let cont = StateSpace::from_mats(a, b, ss.c_mat().clone(), ss.d_mat().clone())?;
    let g = cont.to_tf(0, 0)?;
    let delay = d_extra as f64 * h.ts;
    let (gn, gd) = (
        g.num().as_poly().unwrap_or_default(),
        g.den().as_poly().unwrap_or_default(),
    );
    let s = gd.norm_inf().max(gn.norm_inf());
    let clean = |p: Poly| -> Poly {
        Poly::new(
            p.raw()
                .iter()
                .map(|c| if c.abs() <= 1e-12 * s { 0.0 } else { *c })
                .collect::<Vec<_>>(),
        )
    };
    Tf::with_delay(clean(gn), clean(gd), delay)
}

/// `d2c` by zero-order hold for distinct poles, term by term: the zero-order hold of `r/(s - a)` is
/// `r (e^{aT} - 1)/a / (z - e^{aT})` (`(1 - z^-1) Z{r/(s(s - a))}`; `r T/(z - 1)` for `a = 0`), so a pole
/// `p` of `H(z) = D + sum R/(z - p)` maps to `a = ln(p)/T` exactly with `r = R a/(p - 1)`. This avoids the
/// matrix logarithm, whose inverse scaling and squaring lost a pole at `z = 1e-100` (`T = 0.1`: `-679`
/// instead of `ln(1e-100)/0.1 = -2302.585`). Used only when a pole lies within 1e-3 of `z = 0`; `None`
/// otherwise and when poles are repeated (the matrix logarithm handles those).
fn d2c_zoh_residues(num: &Poly, den: &Poly, ts: f64) -> Result<Option<(Poly, Poly)>> {
    let n = den.degree();
    if n == 0 || num.degree() > n {
        return Ok(None);
    }
    let poles = den.roots()?;
    // Only where the matrix logarithm fails (poles near z = 0): for close poles the residues are
    // ill-conditioned (three poles 2 % apart lost 1e-4 in a c2d/d2c round trip), the logarithm is not.
    if poles.iter().all(|p| p.norm() >= 1e-3) {
        return Ok(None);
    }
    for (i, p) in poles.iter().enumerate() {
        if p.im == 0.0 && p.re < 0.0 || p.norm() == 0.0 {
            return Err(Error::Unsupported(format!(
                "d2c zoh: the pole {p} has no continuous counterpart (z <= 0)"
            )));
        }
        for q in &poles[..i] {
            if (p - q).norm() <= 1e-6 * (1.0 + p.norm()) {
                return Ok(None);
            }
        }
    }
    let lead = den.leading();
    let dd = if num.degree() == n {
        num.leading() / lead
    } else {
        0.0
    };
    let rest = num - &den.scale(dd);
    let dden = den.derivative();
    let one = C64::new(1.0, 0.0);
    let mut terms = Vec::with_capacity(n);
    for p in &poles {
        let big_r = rest.eval_c(*p) / dden.eval_c(*p);
        let a = p.ln() / ts;
        let r = if (p - one).norm() <= 1e-12 {
            big_r / ts
        } else {
            big_r * a / (p - one)
        };
        terms.push((a, r));
    }
    // G(s) = D + sum r_i / (s - a_i) over the common denominator prod (s - a_i) (real: conjugate pairs).
    let cpoly_mul = |x: &[C64], root: C64| -> Vec<C64> {
        let mut y = vec![C64::new(0.0, 0.0); x.len() + 1];
        for (k, c) in x.iter().enumerate() {
            y[k] += c;
            y[k + 1] -= c * root;
        }
        y
    };
    let mut gden = vec![one];
    for (a, _) in &terms {
        gden = cpoly_mul(&gden, *a);
    }
    let mut gnum: Vec<C64> = gden.iter().map(|c| c * dd).collect();
    for (i, (_, r)) in terms.iter().enumerate() {
        let mut prod = vec![one];
        for (j, (a, _)) in terms.iter().enumerate() {
            if j != i {
                prod = cpoly_mul(&prod, *a);
            }
        }
        let off = gnum.len() - prod.len();
        for (k, c) in prod.iter().enumerate() {
            gnum[off + k] += c * r;
        }
    }
    let real = |v: &[C64]| -> Result<Poly> {
        let m = v.iter().fold(0.0f64, |m, c| m.max(c.norm()));
        if v.iter().any(|c| c.im.abs() > 1e-8 * m.max(1e-300)) {
            return Err(Error::Numerical(
                "d2c zoh: the continuous model is not real".into(),
            ));
        }
        Ok(Poly::new(v.iter().map(|c| c.re).collect::<Vec<_>>()))
    };
    Ok(Some((real(&gnum)?, real(&gden)?)))
}

/// `d2c` for zero-order hold (matrix logarithm) and for the invertible substitution methods (forward,
/// backward, Tustin, prewarp: the inverse Möbius map `z = (d s - b)/(a - c s)`).
///
/// ```
/// use seigyo::{Poly, discrete::{DiscreteTf, Method, d2c}};
/// // The ZOH image of 1/(s + 1) at T = 0.1 is (1 - a)/(z - a), a = e^{-0.1}; d2c maps it back (pole at
/// // ln(a)/T = -1, DC gain 1).
/// let a = (-0.1f64).exp();
/// let h = DiscreteTf::new(Poly::constant(1.0 - a), Poly::new([1.0, -a]), 0.1)?;
/// let g = d2c(&h, Method::Zoh)?;
/// assert!((g.poles()?[0].re + 1.0).abs() < 1e-12 && (g.dc_gain().unwrap() - 1.0).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn d2c(h: &DiscreteTf, method: Method) -> Result<Tf> {
    check_prewarp(method, h.ts)?;
    if method == Method::Zoh {
        return d2c_zoh(h);
    }
    if method == Method::Foh || method == Method::Impulse {
        let ss = StateSpace::from_polys(&h.num, &h.den)?;
        return d2c_ss(&ss, h.ts, method)?.to_tf(0, 0);
    }
    if method == Method::Matched {
        return d2c_matched(h);
    }
    let m = method.mobius(h.ts).ok_or_else(|| {
        Error::Unsupported(format!("d2c by {method:?} is not available (it is not invertible in closed form); use zoh, tustin, prewarp, forward or backward"))
    })?;
    // s = (a z + b)/(c z + d)  =>  z = (d s - b)/(-c s + a)
    let inv = [m[3], -m[1], -m[2], m[0]];
    let deg = h.num.degree().max(h.den.degree());
    let num = substitute(&h.num, deg, inv);
    let den = substitute(&h.den, deg, inv);
    let k = den.leading();
    let s = den.norm_inf().max(num.norm_inf());
    let clean = |p: Poly| -> Poly {
        Poly::new(
            p.raw()
                .iter()
                .map(|c| if c.abs() <= 1e-13 * s { 0.0 } else { *c })
                .collect::<Vec<_>>(),
        )
    };
    Tf::rational(clean(num.scale(1.0 / k)), clean(den.scale(1.0 / k)))
}
