//! Hankel singular values, balanced realization and balanced model reduction (truncation and
//! singular-perturbation approximation) by the square-root method, continuous and discrete
//! (python-control's `hsvd`, `balreal`, `balred(sys, order, method='truncate' | 'matchdc')`; MATLAB's
//! `hsvd`, `balreal`, `balred`, and the older `balmr` / `schmr` of the Robust Control Toolbox).
//!
//! **Square-root method** (Laub, Heath, Paige & Ward, IEEE TAC 32, 1987; Tombs & Postlethwaite, Int. J.
//! Control 46, 1987): with square-root factors `P = R R^T`, `Q = L L^T` of the Gramians
//! ([`crate::robust::gram_factor`]: Hammarling's, `n × n`, accurate to `eps ||R||` so that the zero
//! singular values of a non-minimal system come out at rounding level) and the SVD `L^T R = W Σ V^T`, the Hankel singular values are the diagonal of `Σ`
//! (`σ_i = sqrt(λ_i(P Q))`, padded with zeros to `n`), and for the `k` singular values above
//! [`HSV_ZERO_RTOL`]` σ_1`, `T = R V_k Σ_k^{-1/2}` (`n × k`), `T_i = Σ_k^{-1/2} W_k^T L^T` (`k × n`,
//! `T_i T = I_k`) give the balanced realization `(T_i A T, T_i B, C T, D)` whose Gramians both equal
//! `Σ_k`: the states with zero Hankel singular value (uncontrollable or unobservable) are cut, so a
//! non-minimal input gives a minimal balanced realization of order `k`.
//!
//! **Reduction to order `r`**: truncation keeps the first `r` balanced states (Moore, IEEE TAC 26, 1981);
//! residualization (singular perturbation, Liu & Anderson, Int. J. Control 50, 1989) sets `x_2' = 0`
//! (continuous) or `x_2[k+1] = x_2[k]` (discrete) for the others, which keeps the DC gain. Both keep
//! stability and satisfy `σ_{r+1} <= ‖G - G_r‖∞ <= 2 sum_{i>r} σ_i` (Glover, Int. J. Control 39, 1984;
//! Enns 1984; discrete: Al-Saggaf & Franklin, IEEE TAC 32, 1987), the a-priori bound reported as
//! [`Reduced::error_bound`] (summed with multiplicity: a repeated σ counted every time, which is valid
//! and at most as tight as the sum over distinct values). [`reduction_error`] computes `‖G - G_r‖∞`
//! independently (by [`crate::robust::hinfnorm`]).
//!
//! Unstable systems are refused ([`Error::Unsupported`], naming the pole); splitting off the stable part
//! is not done here.
//!
//! Not implemented: the balancing-free square-root variant (Varga, 1991) and the Safonov–Chiang Schur
//! method; for the well-conditioned systems this toolkit handles the balancing square-root method gives
//! the same reduced transfer function.

use faer::{Mat, MatRef};

use super::gramian::{Gramians, is_discrete};
use super::norms::hinfnorm;
use crate::error::{Error, Result};
use crate::linalg::{self, Matrix};
use crate::ss::{Sampling, StateSpace};

/// Hankel singular values below `HSV_ZERO_RTOL σ_1` count as zero: their states are cut from the
/// balanced realization. The value sits above the accuracy floor of a small σ computed from the
/// eigendecomposition factors (about `sqrt(eps)` times `σ_1` and the conditioning of the realization,
/// measured up to `1e-7 σ_1` on the random non-minimal systems of tests/balred.rs; see
/// [`crate::robust::gram_factor`]), so that a non-minimal input gives its minimal order. The cut states'
/// share of the error is bounded by `2 sum` of their σ ([`Balanced::error_bound`]).
pub const HSV_ZERO_RTOL: f64 = 1e-6;

/// The method of [`balred`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BalredMethod {
    /// Balanced truncation (python-control's `method='truncate'`, MATLAB's `balmr`).
    Truncate,
    /// Singular-perturbation approximation of the balanced realization: the DC gain is kept
    /// (python-control's `method='matchdc'`, MATLAB's `balred(.., 'MatchDC')`).
    Residualize,
}

/// A balanced realization ([`balreal`]).
#[derive(Clone, Debug)]
pub struct Balanced {
    /// The balanced model `(T_i A T, T_i B, C T, D)` of order `k` (the number of nonzero Hankel
    /// singular values); both its Gramians are `diag(σ_1, ..., σ_k)`.
    pub sys: StateSpace,
    /// All `n` Hankel singular values, nonincreasing (the cut ones included, as zeros or rounding).
    pub hankel_singular_values: Vec<f64>,
    /// `T` (`n × k`): original states `x = T x_b` (on the balanced subspace).
    pub t: Matrix,
    /// `T_i` (`k × n`): balanced states `x_b = T_i x`; `T_i T = I_k`.
    pub ti: Matrix,
    /// `2 sum_{i>k} σ_i`: the bound on `‖G - G_b‖∞` from the cut states (zero up to rounding for a
    /// non-minimal input, a few `HSV_ZERO_RTOL σ_1` at most otherwise).
    pub error_bound: f64,
}

/// A reduced model ([`balred`]).
#[derive(Clone, Debug)]
pub struct Reduced {
    /// The reduced model `(A_r, B_r, C_r, D_r)`.
    pub sys: StateSpace,
    /// All `n` Hankel singular values of the original model, nonincreasing.
    pub hankel_singular_values: Vec<f64>,
    /// The a-priori bound `2 sum_{i>r} σ_i` on `‖G - G_r‖∞`.
    pub error_bound: f64,
    /// The method used.
    pub method: BalredMethod,
}

/// The Hankel singular values `σ_i = sqrt(λ_i(P Q))` of a stable model, nonincreasing, `n` of them
/// (python-control's and MATLAB's `hsvd`); by the square-root method (see [`balred`]).
/// Invariant under similarity transforms. Fails for an unstable model ([`Error::Unsupported`]).
///
/// ```
/// use seigyo::robust::hsvd;
/// use seigyo::ss::{Sampling, StateSpace};
/// // 1/(s + 1): P = 1/2, Q = 1/2, σ = 1/2
/// let g = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]])?;
/// assert!((hsvd(&g, Sampling::Continuous)?[0] - 0.5).abs() < 1e-15);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn hsvd(sys: &StateSpace, sampling: Sampling) -> Result<Vec<f64>> {
    Ok(SquareRoot::new(sys, sampling)?.hsv)
}

/// A balanced realization of a stable model by the square-root method (python-control's and MATLAB's
/// `balreal`; see [`balred`] for the method), the states with zero Hankel singular value (below
/// [`HSV_ZERO_RTOL`]` σ_1`) cut: a minimal realization. Fails for an unstable model.
///
/// ```
/// use seigyo::robust::{GramianKind, balreal, gram};
/// use seigyo::ss::{Sampling, StateSpace};
/// let g = StateSpace::new("0 1; -2 -3".parse()?, "0; 1".parse()?, "3 1".parse()?, "0".parse()?)?;
/// let b = balreal(&g, Sampling::Continuous)?;
/// let p = gram(&b.sys, Sampling::Continuous, GramianKind::Controllability)?;
/// let q = gram(&b.sys, Sampling::Continuous, GramianKind::Observability)?;
/// assert!((&p - &q).norm_max() < 1e-12 && p[(0, 1)].abs() < 1e-12);
/// assert!((p[(0, 0)] - b.hankel_singular_values[0]).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn balreal(sys: &StateSpace, sampling: Sampling) -> Result<Balanced> {
    let sr = SquareRoot::new(sys, sampling)?;
    let k = sr.rank;
    let (t, ti) = sr.projections(k);
    let s = project(sys, t.as_ref(), ti.as_ref())?;
    let error_bound = 2.0 * sr.hsv[k..].iter().sum::<f64>();
    Ok(Balanced {
        sys: s,
        error_bound,
        hankel_singular_values: sr.hsv,
        t: Matrix::from_mat(t),
        ti: Matrix::from_mat(ti),
    })
}

/// A reduced model of order `order` of a stable model by balanced truncation or residualization
/// (python-control's `balred(sys, order, method)`), with the Hankel singular values and the error bound
/// `2 sum_{i>r} σ_i`.
///
/// Square-root method (Laub, Heath, Paige & Ward, IEEE TAC 32, 1987; Tombs & Postlethwaite, Int. J.
/// Control 46, 1987): with Hammarling's factors `P = R R^T`, `Q = L L^T` ([`crate::robust::gram_factor`])
/// and the SVD `L^T R = W Σ V^T`, `T = R V_r Σ_r^{-1/2}`, `T_i = Σ_r^{-1/2} W_r^T L^T` and the reduced
/// model `(T_i A T, T_i B, C T, D)` (truncation, Moore, IEEE TAC 26, 1981). Residualization (singular
/// perturbation, Liu & Anderson, Int. J. Control 50, 1989) keeps `x_1 = T_i x` and sets `x_2' = 0`
/// (continuous) or `x_2[k+1] = x_2[k]` (discrete) for the rest, which keeps the DC gain exactly. Both
/// satisfy `σ_{r+1} <= ‖G - G_r‖∞ <= 2 sum_{i>r} σ_i` (Glover, Int. J. Control 39, 1984; Enns 1984;
/// discrete: Al-Saggaf & Franklin, IEEE TAC 32, 1987), checked independently by [`reduction_error`]. Fails for an unstable model ([`Error::Unsupported`])
/// and for an order above the number of nonzero Hankel singular values (the minimal order:
/// [`Error::InvalidInput`], naming it).
///
/// ```
/// use seigyo::robust::{BalredMethod, balred, reduction_error};
/// use seigyo::ss::{Sampling, StateSpace};
/// // (s + 3)/((s + 1)(s + 2)(s + 10)) to first order
/// let g = StateSpace::new(
///     "-1 0 0; 0 -2 0; 0 0 -10".parse()?, "1; 1; 1".parse()?, "0.2222 -0.125 -0.0972".parse()?, "0".parse()?,
/// )?;
/// let r = balred(&g, Sampling::Continuous, 1, BalredMethod::Truncate)?;
/// assert_eq!(r.sys.nstates(), 1);
/// let e = reduction_error(&g, &r.sys, Sampling::Continuous)?;
/// // this one attains the bound at w = 0 (to rounding)
/// assert!(e <= r.error_bound * (1.0 + 1e-12) && e >= r.hankel_singular_values[1]);
/// // residualization keeps the DC gain
/// let m = balred(&g, Sampling::Continuous, 1, BalredMethod::Residualize)?;
/// let dc = |s: &StateSpace| s.eval_jw(0.0)[(0, 0)].re;
/// assert!((dc(&m.sys) - dc(&g)).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn balred(
    sys: &StateSpace,
    sampling: Sampling,
    order: usize,
    method: BalredMethod,
) -> Result<Reduced> {
    let n = sys.nstates();
    if order > n {
        return Err(Error::InvalidInput(format!(
            "balred: order {order} exceeds the number of states {n}"
        )));
    }
    let sr = SquareRoot::new(sys, sampling)?;
    if order > sr.rank {
        return Err(Error::InvalidInput(format!(
            "balred: order {order} exceeds the minimal order {} (the number of nonzero Hankel singular values; the others are below {HSV_ZERO_RTOL:e} σ_1)",
            sr.rank
        )));
    }
    let error_bound = 2.0 * sr.hsv[order..].iter().sum::<f64>();
    let reduced = match method {
        BalredMethod::Truncate => {
            let (t, ti) = sr.projections(order);
            project(sys, t.as_ref(), ti.as_ref())?
        }
        BalredMethod::Residualize => {
            let (t, ti) = sr.projections(order);
            let full = complete_coordinates(sys, t.as_ref(), ti.as_ref())?;
            residualize(&full, order, sr.discrete)?
        }
    };
    Ok(Reduced {
        sys: reduced,
        hankel_singular_values: sr.hsv,
        error_bound,
        method,
    })
}

/// `‖G - G_r‖∞` by [`hinfnorm`] of the difference `G + (-G_r)` (parallel connection): the independent
/// check of [`Reduced::error_bound`]. Fails when the models' sizes differ.
pub fn reduction_error(sys: &StateSpace, reduced: &StateSpace, sampling: Sampling) -> Result<f64> {
    if sys.ninputs() != reduced.ninputs() || sys.noutputs() != reduced.noutputs() {
        return Err(Error::InvalidInput(format!(
            "reduction_error: the models have different sizes ({}×{} and {}×{})",
            sys.noutputs(),
            sys.ninputs(),
            reduced.noutputs(),
            reduced.ninputs()
        )));
    }
    let neg = StateSpace::new(
        reduced.a().clone(),
        reduced.b().clone(),
        -reduced.c(),
        -reduced.d(),
    )?;
    Ok(hinfnorm(&sys.parallel(&neg)?, sampling)?.value)
}

/// The square-root factors and the SVD `L^T R = W Σ V^T`.
struct SquareRoot {
    r: Mat<f64>,
    l: Mat<f64>,
    w: Mat<f64>,
    v: Mat<f64>,
    hsv: Vec<f64>,
    rank: usize,
    discrete: bool,
}

impl SquareRoot {
    fn new(sys: &StateSpace, sampling: Sampling) -> Result<Self> {
        let discrete = is_discrete(sampling)?;
        let n = sys.nstates();
        let (r, l) = Gramians::factors(sys, sampling)?;
        let mut hsv = vec![0.0; n];
        let (w, v, rank) = if r.ncols() == 0 || l.ncols() == 0 {
            (Mat::zeros(l.ncols(), 0), Mat::zeros(r.ncols(), 0), 0)
        } else {
            let m = l.transpose() * &r;
            let (w, s, v) = linalg::svd(m.as_ref())?;
            for (h, x) in hsv.iter_mut().zip(&s) {
                *h = *x;
            }
            let s1 = s.first().copied().unwrap_or(0.0);
            let rank = s
                .iter()
                .filter(|&&x| x > HSV_ZERO_RTOL * s1 && x > 0.0)
                .count();
            (w, v, rank)
        };
        Ok(SquareRoot {
            r,
            l,
            w,
            v,
            hsv,
            rank,
            discrete,
        })
    }

    /// `T = R V_k Σ_k^{-1/2}`, `T_i = Σ_k^{-1/2} W_k^T L^T` for the first `k` singular values.
    fn projections(&self, k: usize) -> (Mat<f64>, Mat<f64>) {
        let s: Vec<f64> = self.hsv[..k].iter().map(|x| 1.0 / x.sqrt()).collect();
        let vk = Mat::from_fn(self.v.nrows(), k, |i, j| self.v[(i, j)] * s[j]);
        let wk = Mat::from_fn(self.w.nrows(), k, |i, j| self.w[(i, j)] * s[j]);
        let t = &self.r * &vk;
        let ti = wk.transpose() * self.l.transpose();
        (t, ti)
    }
}

/// `(T_i A T, T_i B, C T, D)`.
fn project(sys: &StateSpace, t: MatRef<'_, f64>, ti: MatRef<'_, f64>) -> Result<StateSpace> {
    let a = ti * (sys.a().as_ref() * t);
    let b = ti * sys.b().as_ref();
    let c = sys.c().as_ref() * t;
    StateSpace::new(
        Matrix::from_mat(a),
        Matrix::from_mat(b),
        Matrix::from_mat(c),
        sys.d().clone(),
    )
}

/// The model in the coordinates `[x_1; x_2] = [T_i; Y] x`, `x = T x_1 + Z x_2`: `x_1` the balanced states
/// kept, `Z` an orthonormal basis of the null space of `T_i` (from its SVD) and `Y = Z^T (I - T T_i)`, so
/// that `[T_i; Y] [T, Z] = I`. Residualizing `x_2` depends only on `T` and on the row space of `Y` (the
/// annihilator of `T`), the same as that of the discarded balanced states: this is the balanced
/// singular-perturbation approximation, with the states cut for a zero Hankel singular value residualized
/// too (so the DC gain is kept exactly, also for a non-minimal input).
fn complete_coordinates(
    sys: &StateSpace,
    t: MatRef<'_, f64>,
    ti: MatRef<'_, f64>,
) -> Result<StateSpace> {
    let n = sys.nstates();
    let r = t.ncols();
    let z = if r == 0 {
        Mat::<f64>::identity(n, n)
    } else {
        let (_, _, v) = linalg::svd(ti)?;
        Mat::from_fn(n, n - r, |i, j| v[(i, r + j)])
    };
    let tti = t * ti;
    let y =
        z.transpose() * Mat::from_fn(n, n, |i, j| (if i == j { 1.0 } else { 0.0 }) - tti[(i, j)]);
    let s = Mat::from_fn(n, n, |i, j| if j < r { t[(i, j)] } else { z[(i, j - r)] });
    let si = Mat::from_fn(n, n, |i, j| if i < r { ti[(i, j)] } else { y[(i - r, j)] });
    project(sys, s.as_ref(), si.as_ref())
}

/// Singular perturbation of a (balanced) model: the states `r..` are residualized.
/// Continuous (`x_2' = 0`): `A_r = A11 - A12 A22^-1 A21`, `B_r = B1 - A12 A22^-1 B2`,
/// `C_r = C1 - C2 A22^-1 A21`, `D_r = D - C2 A22^-1 B2`. Discrete (`x_2[k+1] = x_2[k]`): the same with
/// `-A22^-1` replaced by `(I - A22)^-1`.
fn residualize(bal: &StateSpace, r: usize, discrete: bool) -> Result<StateSpace> {
    let k = bal.nstates();
    if r == k {
        return Ok(bal.clone());
    }
    let (a, b, c, d) = (
        bal.a().as_ref(),
        bal.b().as_ref(),
        bal.c().as_ref(),
        bal.d().as_ref(),
    );
    let q = k - r;
    let a11 = a.submatrix(0, 0, r, r);
    let a12 = a.submatrix(0, r, r, q);
    let a21 = a.submatrix(r, 0, q, r);
    let a22 = a.submatrix(r, r, q, q);
    let b1 = b.subrows(0, r);
    let b2 = b.subrows(r, q);
    let c1 = c.subcols(0, r);
    let c2 = c.subcols(r, q);
    // M = -A22^-1 (continuous) or (I - A22)^-1 (discrete), so that x_2 = M (A21 x_1 + B2 u)
    let m = if discrete {
        let ima = Mat::from_fn(q, q, |i, j| (if i == j { 1.0 } else { 0.0 }) - a22[(i, j)]);
        linalg::inverse(ima.as_ref(), 1e-14)
    } else {
        linalg::inverse(a22, 1e-14).map(|x| -x)
    }
    .map_err(|_| {
        Error::Numerical(
            "balred: the residualized block is singular (a pole at the DC point)".into(),
        )
    })?;
    let ma21 = &m * a21;
    let mb2 = &m * b2;
    let ar = a11 + a12 * &ma21;
    let br = b1 + a12 * &mb2;
    let cr = c1 + c2 * &ma21;
    let dr = d + c2 * &mb2;
    StateSpace::new(
        Matrix::from_mat(ar),
        Matrix::from_mat(br),
        Matrix::from_mat(cr),
        Matrix::from_mat(dr),
    )
}
