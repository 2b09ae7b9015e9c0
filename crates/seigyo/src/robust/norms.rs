//! System norms: H2 from a Gramian's square-root factor, H∞ (L∞) by the Boyd–Balakrishnan / Bruinsma–Steinbuch
//! Hamiltonian iteration, for continuous and discrete MIMO state-space models (python-control's
//! `norm(sys, 2)`, `norm(sys, inf)` and `linfnorm`; MATLAB's `norm(sys, 2)`, `norm(sys, Inf)`).

use faer::{Mat, MatRef};

use super::gramian::{check_stable, factor_parts, is_discrete, quasi_triangular_eigenvalues};
use crate::error::{Error, Result};
use crate::linalg::{self, C64, Matrix, schur};
use crate::ss::{Sampling, StateSpace};

/// The relative tolerance of [`hinfnorm`]: the value returned is a gain the system attains (at
/// `peak_w_rad_s`), and the Hamiltonian test certifies that none exceeds `(1 + 2 HINF_RTOL)` times it.
pub const HINF_RTOL: f64 = 1e-10;

/// The H∞ (for an unstable system: L∞) norm and where it is attained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HinfNorm {
    /// `sup_w σ_max(G(jw))` (continuous) or `sup_θ σ_max(G(e^{jθ}))` (discrete); `f64::INFINITY` when
    /// a pole lies on the imaginary axis (the unit circle).
    pub value: f64,
    /// The frequency of the peak in rad/s (discrete: `θ / ts`, in `[0, π/ts]`); `f64::INFINITY` for a
    /// continuous system whose supremum is approached only as `w → ∞` (then `value = σ_max(D)`); for an
    /// infinite norm, the frequency of the pole on the boundary.
    pub peak_w_rad_s: f64,
    /// All poles strictly stable: then `value` is the H∞ norm; otherwise it is the L∞ norm (the
    /// supremum over the boundary of the transfer matrix of an unstable system), which is what the
    /// Hamiltonian test measures.
    pub stable: bool,
    /// Hamiltonian eigenvalue problems solved.
    pub iterations: usize,
}

/// The H∞ norm `‖G‖∞ = sup_w σ_max(G(jw))` of a continuous or discrete MIMO model (the L∞ norm for an
/// unstable one, flagged by [`HinfNorm::stable`]), with the peak frequency.
///
/// Continuous: the two-step algorithm of Bruinsma & Steinbuch (Systems & Control Letters 14, 1990),
/// after Boyd, Balakrishnan & Kabamba (Math. Control Signals Systems 2, 1989) and Boyd & Balakrishnan
/// (Systems & Control Letters 15, 1990). For `γ > σ_max(D)`, `γ` is a singular value of `G(jw)` exactly
/// when `jw` is an eigenvalue of the Hamiltonian
/// `H(γ) = [A + B R^-1 D^T C, B R^-1 B^T; -C^T (I + D R^-1 D^T) C, -(A + B R^-1 D^T C)^T]`,
/// `R = γ^2 I - D^T D`. Starting from the lower bound `γ_lb = max σ_max(G(jw))` over `w = 0`, `∞`, the
/// pole magnitudes `|λ_i|` and a coarse grid, the best of them refined by golden-section search, each
/// step takes `γ = (1 + 2 HINF_RTOL) γ_lb`, finds the imaginary-axis
/// eigenvalues `jw_1 < ... < jw_k` of `H(γ)` (real part below `1e-7 |λ| + 1e-12 ρ(H)`, and a singular
/// value of `G(jw_i)` within `1e-3 γ` of `γ`), and raises `γ_lb` to the largest `σ_max` at the midpoints
/// `(w_i + w_{i+1})/2`; it stops when `H(γ)` has no imaginary eigenvalue (then `γ_lb <= ‖G‖∞ <= γ`) or
/// no midpoint exceeds `γ`. Convergence is quadratic. (When the largest gain found is `σ_max(D)` at
/// `w = ∞`, the test level is `(1 + 1e-8) σ_max(D)`, where `γ^2 I - D^T D` is far enough from
/// singular.) `σ_max(G(jw))` is evaluated on the real Schur form `A = U T U^T` (a Hessenberg solve,
/// `O(n^2)` per input).
///
/// Discrete (`z = e^{jθ}`, `θ = w ts`): the exact bilinear map `z = (1 + s)/(1 - s)` to the continuous
/// `G_c(s) = G(z)` with `A_c = (A + I)^-1 (A - I)`, `B_c = √2 (A + I)^-1 B`, `C_c = √2 C (A + I)^-1`,
/// `D_c = D - C (A + I)^-1 B`, which maps the unit circle onto the imaginary axis (`w_c = tan(θ/2)`),
/// so `‖G‖∞ = ‖G_c‖∞` and the peak maps back by `θ = 2 atan(w_c)` (the Cayley transform; e.g. Zhou,
/// Doyle & Glover, *Robust and Optimal Control*, 1996, the bilinear transformation between continuous
/// and discrete H∞ problems).
///
/// Poles on the boundary (`|Re λ| <= 1e-13 ||A||_F`, or `||λ| - 1| <= 1e-13 (1 + ||A||_F)` discrete,
/// uncontrollable or unobservable ones included: use [`StateSpace::minreal`] first if that matters) give
/// `value = ∞`. Tolerance: [`HINF_RTOL`] (relative); checked against dense frequency sweeps to `1e-9`
/// (tests/norms.rs).
///
/// ```
/// use seigyo::linalg::Matrix;
/// use seigyo::robust::hinfnorm;
/// use seigyo::ss::{Sampling, StateSpace};
/// // 1/(s^2 + 2 ζ s + 1), ζ = 0.1: peak 1/(2 ζ sqrt(1 - ζ^2)) at w = sqrt(1 - 2 ζ^2)
/// let z = 0.1f64;
/// let g = StateSpace::new("0 1; -1 -0.2".parse()?, "0; 1".parse()?, "1 0".parse()?, Matrix::zeros(1, 1))?;
/// let n = hinfnorm(&g, Sampling::Continuous)?;
/// assert!((n.value - 1.0 / (2.0 * z * (1.0 - z * z).sqrt())).abs() < 1e-9);
/// assert!((n.peak_w_rad_s - (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-5);
/// # Ok::<(), seigyo::Error>(())
/// ```
///
/// **Weighted small-gain quantities** such as the seed's `‖T W‖∞` are the norm of a series product
/// ([`StateSpace::series`]: `W` first, then `T`):
///
/// ```
/// use seigyo::linalg::Matrix;
/// use seigyo::robust::hinfnorm;
/// use seigyo::ss::{Sampling, StateSpace};
/// let one = |x: f64| Matrix::from_fn(1, 1, |_, _| x);
/// // T = 1/(s + 1) (a complementary sensitivity), W = 10 (s + 1)/(s + 10) (a weight)
/// let t = StateSpace::new(one(-1.0), one(1.0), one(1.0), one(0.0))?;
/// let w = StateSpace::new(one(-10.0), one(1.0), one(-90.0), one(10.0))?;
/// let tw = w.series(&t)?; // T W = 10/(s + 10): peak 1 at w = 0
/// let n = hinfnorm(&tw, Sampling::Continuous)?;
/// assert!((n.value - 1.0).abs() < 1e-10 && n.peak_w_rad_s.abs() < 1e-6);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn hinfnorm(sys: &StateSpace, sampling: Sampling) -> Result<HinfNorm> {
    let discrete = is_discrete(sampling)?;
    let (a, b, c, d) = (
        sys.a().as_ref(),
        sys.b().as_ref(),
        sys.c().as_ref(),
        sys.d().as_ref(),
    );
    let n = a.nrows();
    if n == 0 || sys.ninputs() == 0 || sys.noutputs() == 0 {
        let v = linalg::singular_values(d)?.first().copied().unwrap_or(0.0);
        return Ok(HinfNorm {
            value: v,
            peak_w_rad_s: 0.0,
            stable: true,
            iterations: 0,
        });
    }
    // σ(G) is always evaluated on the model itself (its real Schur form, whose diagonal blocks also give
    // the poles); the Hamiltonian test of a discrete model runs on its bilinear image, whose frequencies
    // w_c map to z = (1 + j w_c)/(1 - j w_c)
    let (u, t) = schur(&Matrix::from_mat(a.to_owned()))?;
    let (u, t) = (u.as_ref(), t.as_ref());
    let poles = quasi_triangular_eigenvalues(t);
    let norm_a = a.norm_l2();
    let ts = match sampling {
        Sampling::Discrete { ts } => ts,
        Sampling::Continuous => 1.0,
    };
    for z in &poles {
        let on_boundary = if discrete {
            (z.norm() - 1.0).abs() <= 1e-13 * (1.0 + norm_a)
        } else {
            z.re.abs() <= 1e-13 * norm_a
        };
        if on_boundary {
            return Ok(HinfNorm {
                value: f64::INFINITY,
                peak_w_rad_s: if discrete {
                    z.arg().abs() / ts
                } else {
                    z.im.abs()
                },
                stable: false,
                iterations: 0,
            });
        }
    }
    let stable = check_stable(&poles, discrete, "").is_ok();
    let schur_poles = &poles;
    let bt = u.transpose() * b;
    let ct = c * u;
    let mut ev = FreqEval::new(t.to_owned(), bt.clone(), ct.clone(), d.to_owned(), discrete);
    let (value, wc, iterations) = if discrete {
        let (ac, bc, cc, dc) = bilinear_to_continuous(t, bt.as_ref(), ct.as_ref(), d)?;
        // trial points: θ = 0, the pole angles (w_c = tan(θ/2)) and the magnitudes of the image's poles
        // (z - 1)/(z + 1); θ = π is w_c = ∞
        let one = C64::new(1.0, 0.0);
        let trials: Vec<f64> = core::iter::once(0.0)
            .chain(
                schur_poles
                    .iter()
                    .filter(|z| z.im >= 0.0)
                    .map(|z| (0.5 * z.arg()).tan()),
            )
            .chain(
                schur_poles
                    .iter()
                    .filter(|z| z.im >= 0.0)
                    .map(|z| ((z - one) / (z + one)).norm()),
            )
            .filter(|w| w.is_finite() && *w >= 0.0)
            .collect();
        hinf_core(
            [ac.as_ref(), bc.as_ref(), cc.as_ref(), dc.as_ref()],
            &mut ev,
            &trials,
        )?
    } else {
        let trials: Vec<f64> = core::iter::once(0.0)
            .chain(schur_poles.iter().filter(|z| z.im >= 0.0).map(|z| z.norm()))
            .collect();
        hinf_core([t, bt.as_ref(), ct.as_ref(), d], &mut ev, &trials)?
    };
    let peak_w_rad_s = if discrete {
        (if wc.is_finite() {
            2.0 * wc.atan()
        } else {
            core::f64::consts::PI
        }) / ts
    } else {
        wc
    };
    Ok(HinfNorm {
        value,
        peak_w_rad_s,
        stable,
        iterations,
    })
}

/// The exact bilinear (Cayley) map `z = (1 + s)/(1 - s)` of a discrete model to a continuous one with
/// `G_c(s) = G(z)` (see [`hinfnorm`]); fails when `A + I` is singular (a pole at `z = -1`).
fn bilinear_to_continuous(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    let api = Mat::from_fn(n, n, |i, j| a[(i, j)] + if i == j { 1.0 } else { 0.0 });
    let inv = linalg::inverse(api.as_ref(), 1e-14)
        .map_err(|_| Error::Numerical("hinfnorm: A + I is singular (a pole at z = -1)".into()))?;
    let ami = Mat::from_fn(n, n, |i, j| a[(i, j)] - if i == j { 1.0 } else { 0.0 });
    let s2 = core::f64::consts::SQRT_2;
    let ac = &inv * &ami;
    let ib = &inv * b;
    let bc = &ib * s2;
    let cc = (c * &inv) * s2;
    let dc = d - c * &ib;
    Ok((ac, bc, cc, dc))
}

/// `σ(G(jw))` on the real Schur form: `G(jw) = C U (jw I - T)^-1 U^T B + D` with `T` upper
/// quasi-triangular (so Hessenberg: one elimination step per column, pivoting between adjacent rows).
/// Hand-written: faer has no Hessenberg solver, and the general complex LU costs `O(n^3)` per frequency.
struct FreqEval {
    n: usize,
    m: usize,
    p: usize,
    t: Mat<f64>,
    bt: Mat<f64>,
    ct: Mat<f64>,
    d: Mat<f64>,
    lu: Vec<C64>,
    x: Vec<C64>,
    g: Mat<C64>,
    /// Evaluate at `z = (1 + j w)/(1 - j w)` instead of `s = j w`.
    discrete: bool,
}

impl FreqEval {
    fn new(t: Mat<f64>, bt: Mat<f64>, ct: Mat<f64>, d: Mat<f64>, discrete: bool) -> Self {
        let (n, m, p) = (t.nrows(), bt.ncols(), ct.nrows());
        FreqEval {
            n,
            m,
            p,
            t,
            bt,
            ct,
            d,
            lu: vec![C64::new(0.0, 0.0); n * n],
            x: vec![C64::new(0.0, 0.0); n * m],
            g: Mat::zeros(p, m),
            discrete,
        }
    }

    /// Fills `self.g` with `G(jw)` (continuous; `D` at `w = ∞`) or `G(z)`, `z = (1 + jw)/(1 - jw)`
    /// (discrete; `z = -1` at `w = ∞`); `false` when `s I - T` is singular (a pole there).
    fn eval(&mut self, w: f64) -> bool {
        let (n, m) = (self.n, self.m);
        let zero = C64::new(0.0, 0.0);
        let s = if self.discrete {
            if w.is_finite() {
                let den = 1.0 + w * w;
                C64::new((1.0 - w * w) / den, 2.0 * w / den)
            } else {
                C64::new(-1.0, 0.0)
            }
        } else if w.is_finite() {
            C64::new(0.0, w)
        } else {
            for r in 0..self.p {
                for q in 0..m {
                    self.g[(r, q)] = C64::new(self.d[(r, q)], 0.0);
                }
            }
            return true;
        };
        for i in 0..n {
            for j in 0..n {
                let v = if i == j {
                    s - self.t[(i, j)]
                } else {
                    C64::new(-self.t[(i, j)], 0.0)
                };
                self.lu[i * n + j] = if j + 1 < i { zero } else { v };
            }
            for k in 0..m {
                self.x[i * m + k] = C64::new(self.bt[(i, k)], 0.0);
            }
        }
        let (lu, x) = (&mut self.lu, &mut self.x);
        for k in 0..n.saturating_sub(1) {
            let sub = lu[(k + 1) * n + k];
            if sub == zero {
                continue;
            }
            if sub.norm_sqr() > lu[k * n + k].norm_sqr() {
                for j in k..n {
                    lu.swap(k * n + j, (k + 1) * n + j);
                }
                for q in 0..m {
                    x.swap(k * m + q, (k + 1) * m + q);
                }
            }
            let l = lu[(k + 1) * n + k] / lu[k * n + k];
            lu[(k + 1) * n + k] = zero;
            for j in k + 1..n {
                let v = lu[k * n + j];
                lu[(k + 1) * n + j] -= l * v;
            }
            for q in 0..m {
                let v = x[k * m + q];
                x[(k + 1) * m + q] -= l * v;
            }
        }
        for i in (0..n).rev() {
            let piv = lu[i * n + i];
            if piv == zero {
                return false;
            }
            for q in 0..m {
                let mut s = x[i * m + q];
                for j in i + 1..n {
                    s -= lu[i * n + j] * x[j * m + q];
                }
                x[i * m + q] = s / piv;
            }
        }
        for r in 0..self.p {
            for q in 0..m {
                let mut s = C64::new(self.d[(r, q)], 0.0);
                for k in 0..n {
                    s += self.ct[(r, k)] * x[k * m + q];
                }
                self.g[(r, q)] = s;
            }
        }
        true
    }

    /// `σ_max(G(jw))` (`∞` at a pole).
    fn sigma_max(&mut self, w: f64) -> f64 {
        if !self.eval(w) {
            return f64::INFINITY;
        }
        if self.m == 1 || self.p == 1 {
            let mut s = 0.0;
            for r in 0..self.p {
                for q in 0..self.m {
                    s += self.g[(r, q)].norm_sqr();
                }
            }
            return s.sqrt();
        }
        self.g
            .singular_values()
            .ok()
            .and_then(|s| s.first().copied())
            .unwrap_or(f64::NAN)
    }

    /// True when some singular value of `G(jw)` is within `rtol γ` of `γ`.
    fn has_singular_value_near(&mut self, w: f64, gamma: f64, rtol: f64) -> bool {
        if !self.eval(w) {
            return false;
        }
        if self.m == 1 || self.p == 1 {
            let mut s = 0.0;
            for r in 0..self.p {
                for q in 0..self.m {
                    s += self.g[(r, q)].norm_sqr();
                }
            }
            return (s.sqrt() - gamma).abs() <= rtol * gamma;
        }
        match self.g.singular_values() {
            Ok(s) => s.iter().any(|&x| (x - gamma).abs() <= rtol * gamma),
            Err(_) => true,
        }
    }
}

/// `(‖G‖∞, peak w, iterations)` by the Bruinsma–Steinbuch iteration: the Hamiltonian of the continuous
/// model `ham = [A, B, C, D]` (the model itself, or the bilinear image of a discrete one), the gains from
/// `ev` (the model itself at the corresponding point), starting from `w = ∞` and `trials`.
fn hinf_core(
    ham: [MatRef<'_, f64>; 4],
    ev: &mut FreqEval,
    trials: &[f64],
) -> Result<(f64, f64, usize)> {
    let [t, bt, ct, d] = ham;
    let n = t.nrows();
    let (m, p) = (bt.ncols(), ct.nrows());
    let (mut lb, mut peak) = (ev.sigma_max(f64::INFINITY), f64::INFINITY);
    let trial = |w: f64, lb: &mut f64, peak: &mut f64, ev: &mut FreqEval| {
        let s = ev.sigma_max(w);
        if s > *lb {
            *lb = s;
            *peak = w;
        }
    };
    for &w in trials {
        trial(w, &mut lb, &mut peak, ev);
    }
    // and a coarse logarithmic grid over the trial range (16 points), so that the start is rarely σ(D)
    // at w = ∞, where γ^2 I - D^T D is nearly singular
    let lo = trials
        .iter()
        .copied()
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = trials.iter().copied().fold(0.0, f64::max);
    if lo.is_finite() && hi > 0.0 {
        let (lo, hi) = (0.1 * lo, 10.0 * hi);
        for k in 0..16 {
            trial(lo * (hi / lo).powf(k as f64 / 15.0), &mut lb, &mut peak, ev);
        }
    }
    if !lb.is_finite() {
        return Ok((f64::INFINITY, peak, 0));
    }
    // refine the best trial point by golden-section search on log w over [w/2, 2w] (60 steps, O(n^2)
    // each): when it is the global peak, the first Hamiltonian test already certifies it
    if peak.is_finite() && peak > 0.0 {
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = ((0.5 * peak).ln(), (2.0 * peak).ln());
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut f1, mut f2) = (ev.sigma_max(x1.exp()), ev.sigma_max(x2.exp()));
        for _ in 0..60 {
            if f1 > f2 {
                (b, x2, f2) = (x2, x1, f1);
                x1 = b - g * (b - a);
                f1 = ev.sigma_max(x1.exp());
            } else {
                (a, x1, f1) = (x1, x2, f2);
                x2 = a + g * (b - a);
                f2 = ev.sigma_max(x2.exp());
            }
        }
        for (f, x) in [(f1, x1), (f2, x2)] {
            if f > lb && f.is_finite() {
                (lb, peak) = (f, x.exp());
            }
        }
    }
    if lb == 0.0 {
        // G vanishes at all trial points: try a log grid before giving up
        let lo = trials
            .iter()
            .copied()
            .filter(|w| *w > 0.0)
            .fold(f64::INFINITY, f64::min);
        let lo = if lo.is_finite() { lo } else { 1.0 };
        let hi = trials.iter().copied().fold(lo, f64::max);
        for k in 0..=40 {
            let w = lo * 1e-2 * (hi / lo * 1e4).powf(k as f64 / 40.0);
            trial(w, &mut lb, &mut peak, ev);
        }
        if lb == 0.0 {
            return Ok((0.0, 0.0, 0));
        }
    }
    // G as seen by the Hamiltonian: the Schur coordinates (same eigenvalues)
    let dtd = d.transpose() * d;
    let dtc = d.transpose() * ct;
    let mut iterations = 0;
    let mut cand: Vec<f64> = Vec::with_capacity(2 * n);
    for _ in 0..60 {
        iterations += 1;
        // at a supremum approached only as w → ∞, γ^2 I - D^T D is singular at γ = σ(D): test slightly
        // higher (relative 1e-8 instead of HINF_RTOL)
        let rtol = if peak.is_infinite() {
            1e-8
        } else {
            2.0 * HINF_RTOL
        };
        let gamma = (1.0 + rtol) * lb;
        let r = Mat::from_fn(m, m, |i, j| {
            (if i == j { gamma * gamma } else { 0.0 }) - dtd[(i, j)]
        });
        let rinv = linalg::inverse(r.as_ref(), 1e-15)
            .map_err(|_| Error::Numerical("hinfnorm: γ^2 I - D^T D is singular".into()))?;
        // Ā = T + B R^-1 D^T C, G = B R^-1 B^T, Qh = C^T (I + D R^-1 D^T) C
        let rb = &rinv * bt.transpose();
        let abar = t + bt * (&rinv * &dtc);
        let gg = bt * &rb;
        let drd = d * &rinv * d.transpose();
        let ip = Mat::from_fn(p, p, |i, j| drd[(i, j)] + if i == j { 1.0 } else { 0.0 });
        let qh = ct.transpose() * &ip * ct;
        let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => abar[(i, j)],
            (true, false) => gg[(i, j - n)],
            (false, true) => -qh[(i - n, j)],
            (false, false) => -abar[(j - n, i - n)],
        });
        let eig = linalg::eigenvalues(h.as_ref())?;
        let rho = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
        cand.clear();
        for z in &eig {
            if z.re.abs() <= 1e-7 * z.norm() + 1e-12 * rho
                && ev.has_singular_value_near(z.im.abs(), gamma, 1e-3)
            {
                cand.push(z.im);
            }
        }
        if cand.is_empty() {
            break;
        }
        cand.sort_by(f64::total_cmp);
        let mut best = (f64::NEG_INFINITY, 0.0);
        if cand.len() == 1 {
            let w = cand[0].abs();
            best = (ev.sigma_max(w), w);
        }
        for k in 0..cand.len().saturating_sub(1) {
            let mid = 0.5 * (cand[k] + cand[k + 1]);
            if mid < 0.0 {
                continue;
            }
            let s = ev.sigma_max(mid);
            if s > best.0 {
                best = (s, mid);
            }
        }
        if !(best.0 > gamma) {
            if best.0 > lb {
                (lb, peak) = best;
            }
            break;
        }
        (lb, peak) = best;
    }
    Ok((lb, peak, iterations))
}

/// The singular values of a continuous model's frequency response, MATLAB's and python-control's `sigma`:
/// for each `w` (rad/s) the `min(p, m)` singular values of `G(jw)`, nonincreasing (not finite at a pole on
/// the axis). By the real embedding `[[Re G, −Im G], [Im G, Re G]]`, whose singular values are those of
/// `G`, each twice (faer's real SVD).
///
/// ```
/// use seigyo::robust::sigma;
/// use seigyo::ss::StateSpace;
/// // G = diag(1/(s+1), 2/(s+2)): at w = 1, |G11| = 1/sqrt(2), |G22| = 2/sqrt(5)
/// let g = StateSpace::new("-1 0; 0 -2".parse()?, "1 0; 0 2".parse()?, "1 0; 0 1".parse()?, "0 0; 0 0".parse()?)?;
/// let s = sigma(&g, &[1.0])?;
/// assert!((s[0][0] - 2.0 / 5f64.sqrt()).abs() < 1e-14 && (s[0][1] - 0.5f64.sqrt()).abs() < 1e-14);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn sigma(sys: &StateSpace, w: &[f64]) -> Result<Vec<Vec<f64>>> {
    let (p, m) = (sys.noutputs(), sys.ninputs());
    let k = p.min(m);
    let mut out = Vec::with_capacity(w.len());
    let mut e = Mat::<f64>::zeros(2 * p, 2 * m);
    for &om in w {
        if !om.is_finite() {
            return Err(Error::InvalidInput(format!(
                "sigma: the frequency {om} is not finite"
            )));
        }
        let g = sys.eval_jw(om);
        let finite = (0..p).all(|i| {
            (0..m).all(|j| {
                let z = g[(i, j)];
                z.re.is_finite() && z.im.is_finite()
            })
        });
        if !finite {
            out.push(vec![f64::INFINITY; k]);
            continue;
        }
        for i in 0..p {
            for j in 0..m {
                let z = g[(i, j)];
                e[(i, j)] = z.re;
                e[(i + p, j + m)] = z.re;
                e[(i, j + m)] = -z.im;
                e[(i + p, j)] = z.im;
            }
        }
        let sv = linalg::singular_values(e.as_ref())?;
        out.push(sv.iter().step_by(2).take(k).copied().collect());
    }
    Ok(out)
}

/// The H2 norm: continuous `‖G‖2 = sqrt(trace(C P C^T)) = ‖C R‖_F` with the controllability Gramian `P = R R^T` (Hammarling's factor, [`crate::robust::gram_factor`])
/// (`A P + P A^T + B B^T = 0`; the energy of the impulse response `sqrt(int_0^inf ‖C e^{At} B‖_F^2 dt)`),
/// which is finite only for `D = 0`: a nonzero `D` gives `f64::INFINITY` (the impulse response has a
/// `D δ(t)` term). Discrete `‖G‖2 = sqrt(trace(C P C^T + D D^T))` (`A P A^T - P + B B^T = 0`,
/// `sqrt(sum_k ‖h_k‖_F^2)` with `h_0 = D`, `h_k = C A^{k-1} B`); frequency-independent of `ts` (MATLAB's
/// and python-control's convention). Fails with [`Error::Unsupported`] for an unstable system (the norm
/// is infinite or, for the L2 norm of an unstable system, not what this computes); see
/// [`crate::robust::gram`] for the Gramian.
///
/// ```
/// use seigyo::robust::h2norm;
/// use seigyo::ss::{Sampling, StateSpace};
/// // 1/(s + 1): int e^{-2t} dt = 1/2
/// let g = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]])?;
/// assert!((h2norm(&g, Sampling::Continuous)? - 0.5f64.sqrt()).abs() < 1e-15);
/// // with D = 1: infinite
/// let g1 = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![1.0]])?;
/// assert_eq!(h2norm(&g1, Sampling::Continuous)?, f64::INFINITY);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn h2norm(sys: &StateSpace, sampling: Sampling) -> Result<f64> {
    let discrete = is_discrete(sampling)?;
    let d = sys.d();
    if !discrete && d.norm_max() != 0.0 {
        // stability is still required for the statement to mean anything
        if sys.nstates() > 0 {
            check_stable(
                &linalg::eigenvalues(sys.a().as_ref())?,
                false,
                "the H2 norm",
            )?;
        }
        return Ok(f64::INFINITY);
    }
    // trace(C P C^T) = ||C R||_F^2 with Hammarling's factor P = R R^T (a sum of squares: never negative)
    let (r, _) = factor_parts(
        sys.a().as_ref(),
        sys.b().as_ref(),
        sys.c().as_ref(),
        discrete,
        true,
        false,
    )
    .map_err(|e| e.context("the H2 norm"))?;
    let r = r.ok_or_else(|| Error::Numerical("h2norm: no Gramian factor".into()))?;
    let cr = sys.c().as_ref() * &r;
    let mut tr = 0.0;
    for j in 0..cr.ncols() {
        for i in 0..cr.nrows() {
            tr += cr[(i, j)] * cr[(i, j)];
        }
    }
    if discrete {
        tr += d.norm_fro().powi(2);
    }
    // rounding can leave a tiny negative trace for a system with (numerically) zero gain
    Ok(tr.max(0.0).sqrt())
}
