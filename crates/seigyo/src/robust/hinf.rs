//! Suboptimal H∞ output-feedback synthesis by the two Riccati equations, with γ-iteration: [`hinfsyn`].
//!
//! **The problem.** A generalized plant `P` (python-control's and MATLAB's convention: the last `nmeas`
//! outputs are the measurements `y`, the last `ncon` inputs the controls `u`)
//!
//! ```text
//!     x' = A  x + B1  w + B2  u          [ A  | B1  B2  ]
//!     z  = C1 x + D11 w + D12 u      P = [ C1 | D11 D12 ]
//!     y  = C2 x + D21 w + D22 u          [ C2 | D21 D22 ]
//! ```
//!
//! and a controller `u = K y` (positive feedback, as python-control's `hinfsyn`): find `K` that stabilizes
//! the loop and makes the closed loop `T_zw = F_l(P, K) = P11 + P12 K (I - P22 K)^-1 P21` satisfy
//! `||T_zw||∞ < γ`, with `γ` as small as the tolerance allows.
//!
//! **Reduction to the normalized problem** (Safonov, Limebeer & Chiang, Int. J. Control 50, 1989;
//! Zhou, Doyle & Glover, *Robust and Optimal Control*, 1996 (ZDG), §17.2):
//! - `D22` by loop shifting: synthesize `K̂` for the plant with `D22 = 0`, then `K = K̂ (I + D22 K̂)^-1`
//!   (`u = K̂ (y - D22 u)`); the loop must be well posed (`I + D̂K D22` invertible).
//! - `D12` (`p1 × m2`, full column rank) and `D21` (`p2 × m1`, full row rank) by their SVDs:
//!   `D12 = U12 [0; Σ12] V12^T`, `D21 = U21 [0, Σ21] V21^T` with `U12`, `V21` orthogonal (so the norm
//!   of `T_zw` is unchanged) give `z̃ = U12^T z`, `w = V21 w̃`, `ũ = Σ12 V12^T u`, `ỹ = Σ21^-1 U21^T y` and
//!   `D̃12 = [0; I]`, `D̃21 = [0, I]`; the controller of the scaled problem maps back as
//!   `K̂ = V12 Σ12^-1 K̃ Σ21^-1 U21^T`. A rank-deficient `D12` or `D21` (reciprocal condition
//!   `σ_min/σ_max <= sqrt(eps)`, SLICOT's default) is a singular problem and is refused.
//!
//! **The conditions** (Glover & Doyle, Systems & Control Letters 11, 1988, Theorem 3; ZDG Theorem 17.1;
//! for `D11 = 0` Doyle, Glover, Khargonekar & Francis (DGKF), IEEE TAC 34, 1989). With
//! `D1• = [D11 D12]`, `D•1 = [D11; D21]`, `B = [B1 B2]`, `C = [C1; C2]` and `D11` partitioned conformally
//! with `D̃12 = [0; I]` (rows) and `D̃21 = [0, I]` (columns) as `[D1111 D1112; D1121 D1122]`,
//! `R = D1•^T D1• - diag(γ² I, 0)`, `R̃ = D•1 D•1^T - diag(γ² I, 0)`,
//!
//! ```text
//!     H∞ = [A 0; -C1^T C1 -A^T] - [B; -C1^T D1•] R^-1 [D1•^T C1, B^T]
//!     J∞ = [A^T 0; -B1 B1^T -A] - [C^T; -B1 D•1^T] R̃^-1 [D•1 B1^T, C]
//! ```
//!
//! an admissible controller with `||T_zw||∞ < γ` exists if and only if
//! (i) `γ > max(σ̄[D1111, D1112], σ̄[D1111^T, D1121^T])`, (ii) `H∞` has a stabilizing Riccati solution
//! `X∞ >= 0`, (iii) `J∞` has one, `Y∞ >= 0`, (iv) `ρ(X∞ Y∞) < γ²`. Here `X∞` solves
//! `Ã^T X + X Ã - X G X + Q̃ = 0` with `Ã = A - B R^-1 D1•^T C1`, `G = B R^-1 B^T`,
//! `Q̃ = C1^T (I - D1• R^-1 D1•^T) C1` ([`crate::linalg::gcare`]; `Y∞` the dual), which is how `H∞` reads
//! as a Riccati equation.
//!
//! **The central controller** (ZDG Theorem 17.1, `Q = 0` in its parametrization; Glover & Doyle 1988):
//! with `F = -R^-1 (D1•^T C1 + B^T X∞) = [F11; F12; F2]` (rows `m1 - p2`, `p2`, `m2`),
//! `L = -(B1 D•1^T + Y∞ C^T) R̃^-1 = [L11, L12, L2]` (columns `p1 - m2`, `m2`, `p2`) and
//! `Z = (I - γ^-2 Y∞ X∞)^-1`,
//!
//! ```text
//!     D̂11 = -D1121 D1111^T (γ² I - D1111 D1111^T)^-1 D1112 - D1122
//!     D̂12 D̂12^T = I - D1121 (γ² I - D1111^T D1111)^-1 D1121^T      (Cholesky)
//!     D̂21^T D̂21 = I - D1112^T (γ² I - D1111 D1111^T)^-1 D1112      (Cholesky)
//!     B̂2 = Z (B2 + L12) D̂12,   Ĉ2 = -D̂21 (C2 + F12)
//!     B̂1 = -Z L2 + B̂2 D̂12^-1 D̂11,   Ĉ1 = F2 + D̂11 D̂21^-1 Ĉ2
//!     Â  = A + B F + B̂1 D̂21^-1 Ĉ2,   K̃ = [Â | B̂1; Ĉ1 | D̂11]   (order n)
//! ```
//!
//! **Assumptions, checked and named**: `(A, B2)` stabilizable and `(C2, A)` detectable (the LQ Riccati
//! equations with `Q = I`, `R = I` have stabilizing solutions; [`crate::linalg::care`]); no invariant zero of
//! `(A, B2, C1, D12)` or of `(A, B1, C2, D21)` on the imaginary axis (ZDG Corollary 13.10 / §14.2: the H2
//! Riccati equations `care(A, B2, C1^T C1, D12^T D12, C1^T D12)` and its dual have stabilizing solutions).
//! A zero on the axis would put eigenvalues of `H∞` (or `J∞`) on the axis for every `γ` — no γ-iteration
//! can succeed, so it is refused up front (move the weight's pole off the axis, e.g. `1/s -> 1/(s + ε)`).
//!
//! **γ-iteration.** Bisection (geometric while the bracket spans more than a factor 2) from the bracket
//! `[max(γ_min, bound of (i)), γ_max]` (without `γ_max`: grown tenfold from `max(1, 2 × bound)` until
//! feasible) until `γ_hi - γ_lo <= max(rel_tol γ_hi, abs_tol)`. A γ counts as feasible when conditions
//! (i)–(iv) hold **and** its central controller is verified: the closed loop `F_l(P, K)` is stable and its
//! H∞ norm, recomputed by [`hinfnorm`](super::hinfnorm) (Bruinsma–Steinbuch on the closed loop's own
//! Hamiltonian, independent of the synthesis Riccati equations), is at most `γ (1 + 1e-6)`. Near the
//! boundary a Riccati solution could be inaccurate while the conditions still read as met (a "stabilizing"
//! solution with a relative residual of 0.4, before `gcare` reported such candidates as
//! `GcareOutcome::Inaccurate`); the verification keeps such a γ out. The result is the controller at `γ_hi`, within `rel_tol` of the
//! boundary (MATLAB and SLICOT also return the controller at the last feasible γ of the bisection).
//!
//! Hand-written: no Rust crate does H∞ synthesis; the Riccati equations are the crate's own ([`gcare`]).

use faer::{Mat, MatRef};

use crate::error::{Error, Result};
use crate::linalg::{self, C64, GcareOutcome, Matrix, care, care_cross, gcare};
use crate::ss::StateSpace;

/// Relative tolerance of the rank test of `D12` and `D21` (`σ_min <= RANK_TOL σ_max`: rank deficient),
/// SLICOT's default `sqrt(eps)`.
const RANK_TOL: f64 = 1.4901161193847656e-8;
/// `X∞ >= 0` to this relative tolerance (smallest eigenvalue `>= -PSD_TOL max(||X||, x_scale)`, with
/// `x_scale` the natural size of `X` from the equation's data).
const PSD_TOL: f64 = 1e-8;
/// The swept closed-loop norm must be `<= γ (1 + NORM_CHECK_TOL)`: near the optimum the central
/// controller is ill-conditioned (`X∞` or `Z` large) and its closed loop meets `γ` only to about this.
const NORM_CHECK_TOL: f64 = 1e-6;
/// An `X∞` (or `Y∞`) with `||X|| <= X_ZERO` is zero to working precision (and so `>= 0`), whatever the
/// sign of its rounding-level eigenvalues.
const X_ZERO: f64 = 1e-10;
/// Largest number of γ tests.
const MAX_GAMMA_TESTS: usize = 300;

/// Options of [`hinfsyn`].
#[derive(Clone, Debug, PartialEq)]
pub struct HinfOptions {
    /// A fixed γ: return the central controller for it, or an error that names the failed condition
    /// when γ is at or below the optimum. `None` (default): γ-iteration.
    pub gamma: Option<f64>,
    /// Lower end of the search range (default: 0; the bound of condition (i) applies anyway).
    pub gamma_min: Option<f64>,
    /// Upper end of the search range (default: none, found by growing γ tenfold until feasible); an error
    /// if it is not feasible.
    pub gamma_max: Option<f64>,
    /// Relative tolerance of the γ-iteration (default `1e-4`): it stops when
    /// `γ_hi - γ_lo <= max(rel_tol γ_hi, abs_tol)`.
    pub rel_tol: f64,
    /// Absolute tolerance of the γ-iteration (default `1e-8`), for problems whose optimum is 0.
    pub abs_tol: f64,
}

impl Default for HinfOptions {
    fn default() -> Self {
        HinfOptions {
            gamma: None,
            gamma_min: None,
            gamma_max: None,
            rel_tol: 1e-4,
            abs_tol: 1e-8,
        }
    }
}

/// The result of [`hinfsyn`]: the central controller, the γ it achieves, the Riccati solutions and the
/// independently checked closed loop.
#[derive(Clone, Debug)]
pub struct HinfSyn {
    /// The central controller `u = K y` (order `n`, `ncon` outputs, `nmeas` inputs).
    pub controller: StateSpace,
    /// The γ the controller was built for: `||F_l(P, K)||∞ < gamma` by the theory, checked by
    /// `closed_loop_norm <= gamma (1 + 1e-6)`.
    pub gamma: f64,
    /// The smallest γ found at which conditions (i)–(iv) hold and the controller is verified (equal to
    /// `gamma`; the fixed γ with [`HinfOptions::gamma`]).
    pub gamma_feasible: f64,
    /// A lower bound on the optimal γ: the largest γ found at which a condition failed (or the bound of
    /// condition (i), or 0). `NaN` with a fixed γ.
    pub gamma_lower: f64,
    /// Number of γ tests (each: up to two Riccati equations and `ρ(X∞ Y∞)`), the final controller's included.
    pub iterations: usize,
    /// `X∞` at `gamma` (the same for the original and the scaled plant: the scalings are orthogonal on `z`
    /// and `w` and invertible on `u`, `y`).
    pub x: Matrix,
    /// `Y∞` at `gamma`.
    pub y: Matrix,
    /// `ρ(X∞ Y∞) / γ²` at `gamma` (`< 1`).
    pub coupling: f64,
    /// The closed loop `F_l(P, K)` from `w` to `z` (states `[x; x_K]`).
    pub closed_loop: StateSpace,
    /// Its poles.
    pub closed_loop_poles: Vec<C64>,
    /// All closed-loop poles in the open left half-plane.
    pub stable: bool,
    /// The closed-loop H∞ norm recomputed independently by [`hinfnorm`](super::hinfnorm):
    /// `<= gamma (1 + 1e-6)`.
    pub closed_loop_norm: f64,
    /// The frequency of that peak, rad/s (`f64::INFINITY` for the high-frequency limit `σ̄(D)`).
    pub peak_w_rad_s: f64,
}

/// Suboptimal H∞ synthesis (module docs for the formulas and sources): the central controller of the
/// Glover–Doyle two-Riccati solution for a generalized plant whose last `nmeas` outputs are measurements
/// and last `ncon` inputs are controls, at the smallest γ found by bisection to [`HinfOptions::rel_tol`]
/// (or at the fixed [`HinfOptions::gamma`]). The closed loop is built (`F_l(P, K)`), its poles checked and
/// its H∞ norm recomputed by [`hinfnorm`](super::hinfnorm).
///
/// Errors:
/// - [`Error::InvalidInput`]: `nmeas`/`ncon` out of range (`1 <= ncon <= p - nmeas`,
///   `1 <= nmeas <= m - ncon`), bad options, `(A, B2)` not stabilizable, `(C2, A)` not detectable, a fixed
///   γ (or `gamma_max`) at or below the optimum — the message names the condition that failed.
/// - [`Error::Unsupported`]: a plant without states, `D12` without full column rank or `D21` without full
///   row rank, an invariant zero of `(A, B2, C1, D12)` or `(A, B1, C2, D21)` on the imaginary axis, an
///   ill-posed loop (`I + D_K D22` singular).
/// - [`Error::Numerical`]: no feasible γ found, or the final controller fails its checks.
///
/// ```
/// use seigyo::linalg::Matrix;
/// use seigyo::robust::{HinfOptions, hinfsyn};
/// use seigyo::ss::StateSpace;
/// // x' = -x + w + u, z = [x; u], y = x + w: the optimum is γ = 1/sqrt(2) (derived in tests/hinf.rs)
/// let p = StateSpace::new(
///     Matrix::from_rows(&[[-1.0]])?,
///     Matrix::from_rows(&[[1.0, 1.0]])?,
///     Matrix::from_rows(&[[1.0], [0.0], [1.0]])?,
///     Matrix::from_rows(&[[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])?,
/// )?;
/// let s = hinfsyn(&p, 1, 1, &HinfOptions::default())?;
/// assert!(s.stable && s.closed_loop_norm <= s.gamma * (1.0 + 1e-6));
/// assert!(s.gamma_lower <= 0.5f64.sqrt() && 0.5f64.sqrt() <= s.gamma);
/// assert!(s.gamma / 0.5f64.sqrt() - 1.0 <= 1e-4);
/// // a fixed γ below the optimum names the failed condition
/// let low = HinfOptions { gamma: Some(0.6), ..HinfOptions::default() };
/// assert!(hinfsyn(&p, 1, 1, &low).unwrap_err().to_string().contains("condition (ii) fails"));
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn hinfsyn(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &HinfOptions,
) -> Result<HinfSyn> {
    check_options(opts)?;
    let sizes = Sizes::of(plant, nmeas, ncon)?;
    let prob = Normalized::new(plant, sizes)?;
    prob.check_assumptions()?;
    let mut tests = 0usize;
    match opts.gamma {
        Some(g) => {
            tests += 1;
            match prob.test(g)? {
                Ok(sol) => {
                    let mut out = prob.finish(plant, g, &sol)?;
                    out.iterations = tests;
                    Ok(out)
                }
                Err(f) => Err(Error::InvalidInput(format!(
                    "hinfsyn: γ = {g} is below the optimum: {}",
                    f.describe(g)
                ))),
            }
        }
        None => {
            let (mut out, lower) = prob.iterate(plant, opts, &mut tests)?;
            out.gamma_lower = lower;
            out.iterations = tests;
            Ok(out)
        }
    }
}

fn check_options(o: &HinfOptions) -> Result<()> {
    let bad = |what: &str, v: f64| {
        Err(Error::InvalidInput(format!(
            "hinfsyn: {what} must be finite and positive, got {v}"
        )))
    };
    if let Some(g) = o.gamma {
        if !(g.is_finite() && g > 0.0) {
            return bad("gamma", g);
        }
    }
    if let Some(g) = o.gamma_max {
        if !(g.is_finite() && g > 0.0) {
            return bad("gamma_max", g);
        }
    }
    if let Some(g) = o.gamma_min {
        if !(g.is_finite() && g >= 0.0) {
            return Err(Error::InvalidInput(format!(
                "hinfsyn: gamma_min must be finite and >= 0, got {g}"
            )));
        }
        if let Some(h) = o.gamma_max {
            if g >= h {
                return Err(Error::InvalidInput(format!(
                    "hinfsyn: gamma_min = {g} must be below gamma_max = {h}"
                )));
            }
        }
    }
    if !(o.rel_tol.is_finite() && o.rel_tol > 0.0 && o.rel_tol < 0.5) {
        return Err(Error::InvalidInput(format!(
            "hinfsyn: rel_tol must be in (0, 0.5), got {}",
            o.rel_tol
        )));
    }
    if !(o.abs_tol.is_finite() && o.abs_tol >= 0.0) {
        return Err(Error::InvalidInput(format!(
            "hinfsyn: abs_tol must be finite and >= 0, got {}",
            o.abs_tol
        )));
    }
    Ok(())
}

/// The partition sizes: `w` (`m1`), `u` (`m2`), `z` (`p1`), `y` (`p2`).
#[derive(Clone, Copy, Debug)]
struct Sizes {
    n: usize,
    m1: usize,
    m2: usize,
    p1: usize,
    p2: usize,
}

impl Sizes {
    fn of(plant: &StateSpace, nmeas: usize, ncon: usize) -> Result<Sizes> {
        let (n, m, p) = (plant.nstates(), plant.ninputs(), plant.noutputs());
        let err = |m: String| Err(Error::InvalidInput(format!("hinfsyn: {m}")));
        if ncon == 0 || nmeas == 0 {
            return err(format!(
                "ncon = {ncon} and nmeas = {nmeas} must both be at least 1"
            ));
        }
        if ncon >= m || nmeas >= p {
            return err(format!(
                "the plant has {m} inputs and {p} outputs: ncon = {ncon} controls and nmeas = {nmeas} measurements leave no disturbance input or no performance output"
            ));
        }
        let (m1, m2, p1, p2) = (m - ncon, ncon, p - nmeas, nmeas);
        if p1 < m2 {
            return err(format!(
                "D12 is {p1}×{m2} ({p1} performance outputs, {m2} controls): it cannot have full column rank (need ncon <= p - nmeas)"
            ));
        }
        if m1 < p2 {
            return err(format!(
                "D21 is {p2}×{m1} ({p2} measurements, {m1} disturbances): it cannot have full row rank (need nmeas <= m - ncon)"
            ));
        }
        if n == 0 {
            return Err(Error::Unsupported(
                "hinfsyn: the plant has no states (a static problem); the Riccati route needs n >= 1"
                    .into(),
            ));
        }
        Ok(Sizes { n, m1, m2, p1, p2 })
    }
}

/// Why a γ failed conditions (i)–(iv).
#[derive(Clone, Debug)]
enum Failure {
    /// (i): `γ <= bound`.
    DBound { bound: f64 },
    /// (ii) (`x = true`) or (iii): a Riccati equation without a stabilizing `>= 0` solution.
    Riccati { x: bool, why: RicFailure },
    /// (iv): `ρ(X∞ Y∞) >= γ²`.
    Coupling { rho: f64 },
}

#[derive(Clone, Debug)]
enum RicFailure {
    Axis { distance: f64, norm: f64 },
    NotAGraph { rcond: f64 },
    NotPsd { min_eig: f64, norm: f64 },
    Inaccurate { residual: f64 },
    Singular,
}

impl Failure {
    fn describe(&self, g: f64) -> String {
        match self {
            Failure::DBound { bound } => format!(
                "condition (i) fails: γ must exceed max(σ̄[D1111, D1112], σ̄[D1111', D1121']) = {bound:.6e}, the part of D11 no controller can change"
            ),
            Failure::Riccati { x, why } => {
                let (name, ham) = if *x {
                    ("X∞", "H∞")
                } else {
                    ("Y∞", "J∞")
                };
                let detail = match why {
                    RicFailure::Axis { distance, norm } => format!(
                        "the Hamiltonian {ham} has eigenvalues on the imaginary axis (|Re λ| = {distance:.1e}, ||{ham}|| = {norm:.1e})"
                    ),
                    RicFailure::NotAGraph { rcond } => format!(
                        "the stable invariant subspace of {ham} is not a graph (reciprocal condition {rcond:.1e})"
                    ),
                    RicFailure::NotPsd { min_eig, norm } => format!(
                        "the stabilizing solution is not positive semidefinite (smallest eigenvalue {min_eig:.3e}, ||{name}|| = {norm:.3e})"
                    ),
                    RicFailure::Inaccurate { residual } => format!(
                        "no reliable solution: the best candidate leaves a relative residual of {residual:.1e} (the stable subspace of {ham} is too ill-conditioned at this γ)"
                    ),
                    RicFailure::Singular => {
                        format!("R of the {name} equation is singular at this γ")
                    }
                };
                format!(
                    "condition ({}) fails: no stabilizing {name} >= 0: {detail}",
                    if *x { "ii" } else { "iii" }
                )
            }
            Failure::Coupling { rho } => format!(
                "condition (iv) fails: ρ(X∞ Y∞) = {rho:.6e} >= γ² = {:.6e}",
                g * g
            ),
        }
    }
}

/// A γ that meets (i)–(iv).
#[derive(Clone, Debug)]
struct Feasible {
    x: Mat<f64>,
    y: Mat<f64>,
    /// `F = -R^-1 (D1•^T C1 + B^T X)`.
    f: Mat<f64>,
    /// `L = -(B1 D•1^T + Y C^T) R̃^-1`.
    l: Mat<f64>,
    rho: f64,
}

/// The plant reduced to `D22 = 0`, `D12 = [0; I]`, `D21 = [0, I]` (module docs), with the maps back.
struct Normalized {
    s: Sizes,
    a: Mat<f64>,
    b1: Mat<f64>,
    b2: Mat<f64>,
    c1: Mat<f64>,
    c2: Mat<f64>,
    d11: Mat<f64>,
    /// `[B1 B2]`, `[C1; C2]`, `[D11 D12]`, `[D11; D21]` of the scaled plant.
    b: Mat<f64>,
    c: Mat<f64>,
    d1d: Mat<f64>,
    dd1: Mat<f64>,
    /// `u = tu ũ` (`V12 Σ12^-1`).
    tu: Mat<f64>,
    /// `ỹ = ty y` (`Σ21^-1 U21^T`).
    ty: Mat<f64>,
    /// The bound of condition (i).
    gamma_d: f64,
}

fn sub(m: MatRef<'_, f64>, r: usize, c: usize, nr: usize, nc: usize) -> Mat<f64> {
    m.submatrix(r, c, nr, nc).to_owned()
}

fn hcat(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let (r, ca) = (a.nrows(), a.ncols());
    Mat::from_fn(r, ca + b.ncols(), |i, j| {
        if j < ca { a[(i, j)] } else { b[(i, j - ca)] }
    })
}

fn vcat(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let (ra, c) = (a.nrows(), a.ncols());
    Mat::from_fn(ra + b.nrows(), c, |i, j| {
        if i < ra { a[(i, j)] } else { b[(i - ra, j)] }
    })
}

fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

fn scaled(m: MatRef<'_, f64>, k: f64) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| k * m[(i, j)])
}

fn symmetrized(m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]))
}

/// The inverse (0×0 allowed), `None` when singular to working precision.
fn inv(m: MatRef<'_, f64>) -> Option<Mat<f64>> {
    if m.nrows() == 0 {
        return Some(Mat::zeros(0, 0));
    }
    linalg::inverse(m, 1e-15).ok()
}

/// The spectral norm (0 for an empty matrix).
fn norm2(m: MatRef<'_, f64>) -> Result<f64> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(0.0);
    }
    Ok(linalg::singular_values(m)?.first().copied().unwrap_or(0.0))
}

fn fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

/// `L` lower triangular with `L L^T = M` (`M` symmetric positive definite), `None` otherwise.
fn cholesky(m: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = m.nrows();
    let mut l = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        let d = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if !(d > 0.0) {
            return None;
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in j + 1..n {
            let s = m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>();
            l[(i, j)] = s / djj;
        }
    }
    Some(l)
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", items.join(", "))
}

fn to_matrix(m: &Mat<f64>) -> Matrix {
    Matrix::from_mat(m.clone())
}

impl Normalized {
    fn new(plant: &StateSpace, s: Sizes) -> Result<Normalized> {
        let Sizes { n, m1, m2, p1, p2 } = s;
        let (a, b, c, d) = (
            plant.a().as_ref(),
            plant.b().as_ref(),
            plant.c().as_ref(),
            plant.d().as_ref(),
        );
        let b1 = sub(b, 0, 0, n, m1);
        let b2 = sub(b, 0, m1, n, m2);
        let c1 = sub(c, 0, 0, p1, n);
        let c2 = sub(c, p1, 0, p2, n);
        let d11 = sub(d, 0, 0, p1, m1);
        let d12 = sub(d, 0, m1, p1, m2);
        let d21 = sub(d, p1, 0, p2, m1);
        // D12 = U [Σ; 0] V^T (faer: full U, V); U12 = [U(:, m2..), U(:, ..m2)] puts Σ V^T at the bottom
        let (u, sv, v) = linalg::svd(d12.as_ref())?;
        let (smax, smin) = (sv[0], sv[m2 - 1]);
        if !(smax > 0.0) || smin <= RANK_TOL * smax {
            return Err(Error::Unsupported(format!(
                "hinfsyn: D12 ({p1}×{m2}) must have full column rank; its singular values are {} (a singular problem: penalize every control in z)",
                fmt_list(&sv)
            )));
        }
        let u12 = hcat(
            u.as_ref().submatrix(0, m2, p1, p1 - m2),
            u.as_ref().submatrix(0, 0, p1, m2),
        );
        let tu = Mat::<f64>::from_fn(m2, m2, |i, j| v[(i, j)] / sv[j]);
        // D21 = U [Σ, 0] V^T; V21 = [V(:, p2..), V(:, ..p2)]
        let (u2, sv2, v2) = linalg::svd(d21.as_ref())?;
        let (smax, smin) = (sv2[0], sv2[p2 - 1]);
        if !(smax > 0.0) || smin <= RANK_TOL * smax {
            return Err(Error::Unsupported(format!(
                "hinfsyn: D21 ({p2}×{m1}) must have full row rank; its singular values are {} (a singular problem: every measurement needs noise from w)",
                fmt_list(&sv2)
            )));
        }
        let v21 = hcat(
            v2.as_ref().submatrix(0, p2, m1, m1 - p2),
            v2.as_ref().submatrix(0, 0, m1, p2),
        );
        let ty = Mat::<f64>::from_fn(p2, p2, |i, j| u2[(j, i)] / sv2[i]);
        // the scaled plant
        let b1 = &b1 * &v21;
        let b2 = &b2 * &tu;
        let c1 = u12.transpose() * &c1;
        let c2 = &ty * &c2;
        let d11 = u12.transpose() * &d11 * &v21;
        let d12n = Mat::<f64>::from_fn(p1, m2, |i, j| if i == p1 - m2 + j { 1.0 } else { 0.0 });
        let d21n = Mat::<f64>::from_fn(p2, m1, |i, j| if j == m1 - p2 + i { 1.0 } else { 0.0 });
        let (r1, c1w) = (p1 - m2, m1 - p2);
        let d1111_12 = sub(d11.as_ref(), 0, 0, r1, m1); // [D1111 D1112]
        let d1111_21 = sub(d11.as_ref(), 0, 0, p1, c1w); // [D1111; D1121]
        let gamma_d = norm2(d1111_12.as_ref())?.max(norm2(d1111_21.as_ref())?);
        let bb = hcat(b1.as_ref(), b2.as_ref());
        let cc = vcat(c1.as_ref(), c2.as_ref());
        let d1d = hcat(d11.as_ref(), d12n.as_ref());
        let dd1 = vcat(d11.as_ref(), d21n.as_ref());
        Ok(Normalized {
            s,
            a: a.to_owned(),
            b1,
            b2,
            c1,
            c2,
            d11,
            b: bb,
            c: cc,
            d1d,
            dd1,
            tu,
            ty,
            gamma_d,
        })
    }

    /// Stabilizability, detectability and the imaginary-axis zeros of the two off-diagonal systems.
    fn check_assumptions(&self) -> Result<()> {
        let Sizes { n, m2, p2, .. } = self.s;
        let a = to_matrix(&self.a);
        let at = to_matrix(&self.a.transpose().to_owned());
        let i_n = Matrix::identity(n);
        if let Err(e) = care(&a, &to_matrix(&self.b2), &i_n, &Matrix::identity(m2)) {
            return Err(Error::InvalidInput(format!(
                "hinfsyn: (A, B2) is not stabilizable: {} (the LQ Riccati equation with Q = I, R = I has no stabilizing solution: {e})",
                self.unreachable_mode(true)
            )));
        }
        if let Err(e) = care(
            &at,
            &to_matrix(&self.c2.transpose().to_owned()),
            &i_n,
            &Matrix::identity(p2),
        ) {
            return Err(Error::InvalidInput(format!(
                "hinfsyn: (C2, A) is not detectable: {} (the dual LQ Riccati equation with Q = I, R = I has no stabilizing solution: {e})",
                self.unreachable_mode(false)
            )));
        }
        // (A3): care(A, B2, C1'C1, D12'D12 = I, C1'D12) — D12 = [0; I] picks the last m2 rows of C1
        let Sizes { p1, m1, .. } = self.s;
        let q = self.c1.transpose() * &self.c1;
        let s12 = sub(self.c1.transpose(), 0, p1 - m2, n, m2);
        if let Err(e) = care_cross(
            &a,
            &to_matrix(&self.b2),
            &to_matrix(&symmetrized(q.as_ref())),
            &Matrix::identity(m2),
            &to_matrix(&s12),
        ) {
            return Err(Error::Unsupported(format!(
                "hinfsyn: (A, B2, C1, D12) has an invariant zero on the imaginary axis{} (the H2 Riccati equation has no stabilizing solution: {e}); then H∞ has imaginary-axis eigenvalues for every γ — move the weight's pole or zero off the axis (e.g. 1/s -> 1/(s + ε))",
                self.axis_zero_hint(true)
            )));
        }
        // (A4): the dual, care(A', C2', B1 B1', D21 D21' = I, B1 D21')
        let q = &self.b1 * self.b1.transpose();
        let s21 = sub(self.b1.as_ref(), 0, m1 - p2, n, p2);
        if let Err(e) = care_cross(
            &at,
            &to_matrix(&self.c2.transpose().to_owned()),
            &to_matrix(&symmetrized(q.as_ref())),
            &Matrix::identity(p2),
            &to_matrix(&s21),
        ) {
            return Err(Error::Unsupported(format!(
                "hinfsyn: (A, B1, C2, D21) has an invariant zero on the imaginary axis{} (the dual H2 Riccati equation has no stabilizing solution: {e}); then J∞ has imaginary-axis eigenvalues for every γ — move the weight's pole or zero off the axis (e.g. 1/s -> 1/(s + ε))",
                self.axis_zero_hint(false)
            )));
        }
        Ok(())
    }

    /// The eigenvalue of `A` in the closed right half-plane least reachable from `B2` (`control`) or least
    /// visible from `C2`, by the PBH test `σ_min([A - λI, B2])`, for the error message.
    fn unreachable_mode(&self, control: bool) -> String {
        let n = self.s.n;
        let Ok(ev) = linalg::eigenvalues(self.a.as_ref()) else {
            return "a mode".into();
        };
        let other = if control {
            self.b2.clone()
        } else {
            self.c2.transpose().to_owned()
        };
        let k = other.ncols();
        let mut best: Option<(f64, C64)> = None;
        for lam in ev.iter().filter(|z| z.re >= -1e-9 * (1.0 + z.norm())) {
            // realified [A - λI, B] (or [A' - λ̄I, C']): [[Re, -Im], [Im, Re]]
            let mr = Mat::<f64>::from_fn(2 * n, 2 * (n + k), |i, j| {
                let (ii, jj) = (i % n, j % (n + k));
                let (bi, bj) = (i / n, j / (n + k));
                let (re, im) = if jj < n {
                    let aij = if control {
                        self.a[(ii, jj)]
                    } else {
                        self.a[(jj, ii)]
                    };
                    let d = if ii == jj { 1.0 } else { 0.0 };
                    (aij - d * lam.re, -d * lam.im)
                } else {
                    (other[(ii, jj - n)], 0.0)
                };
                match (bi, bj) {
                    (0, 0) | (1, 1) => re,
                    (0, _) => -im,
                    _ => im,
                }
            });
            let Ok(sv) = linalg::singular_values(mr.as_ref()) else {
                continue;
            };
            let smin = sv.last().copied().unwrap_or(0.0);
            if best.is_none_or(|(s, _)| smin < s) {
                best = Some((smin, *lam));
            }
        }
        match best {
            Some((s, l)) => format!(
                "the mode λ = {:.6} {} {:.6}j is {} (PBH: σ_min = {s:.1e})",
                l.re,
                if l.im < 0.0 { '-' } else { '+' },
                l.im.abs(),
                if control {
                    "not reached by the controls"
                } else {
                    "not seen by the measurements"
                }
            ),
            None => "a mode on or near the imaginary axis".into(),
        }
    }

    /// The imaginary-axis frequency of the H2 Hamiltonian's eigenvalue closest to the axis (the zero).
    fn axis_zero_hint(&self, x: bool) -> String {
        let Sizes { n, m1, m2, p1, p2 } = self.s;
        // H2 Hamiltonian of care(A, B2, C1'C1, I, C1'D12): Ã = A - B2 D12'C1, G = B2 B2', Q̃ = C1'(I - D12 D12')C1
        let (at, g, q) = if x {
            let c12 = sub(self.c1.as_ref(), p1 - m2, 0, m2, n);
            let c11 = sub(self.c1.as_ref(), 0, 0, p1 - m2, n);
            (
                &self.a - &self.b2 * &c12,
                &self.b2 * self.b2.transpose(),
                c11.transpose() * &c11,
            )
        } else {
            let b12 = sub(self.b1.as_ref(), 0, m1 - p2, n, p2);
            let b11 = sub(self.b1.as_ref(), 0, 0, n, m1 - p2);
            (
                self.a.transpose() - self.c2.transpose() * b12.transpose(),
                self.c2.transpose() * &self.c2,
                &b11 * b11.transpose(),
            )
        };
        let h = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => at[(i, j)],
            (true, false) => -g[(i, j - n)],
            (false, true) => -q[(i - n, j)],
            (false, false) => -at[(j - n, i - n)],
        });
        match linalg::eigenvalues(h.as_ref()) {
            Ok(ev) => match ev.iter().min_by(|a, b| a.re.abs().total_cmp(&b.re.abs())) {
                Some(z) => format!(" at s = ±{:.6}j", z.im.abs()),
                None => String::new(),
            },
            Err(_) => String::new(),
        }
    }

    /// The natural size of a Riccati solution of `Ã^T X + X Ã - X G X + Q = 0` (to judge `X >= 0`).
    fn x_scale(a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
        let (na, ng, nq) = (fro(a), fro(g), fro(q));
        let mut s: f64 = 0.0;
        if na > 0.0 {
            s = s.max(nq / na);
        }
        if ng > 0.0 {
            s = s.max(na / ng).max((nq / ng).sqrt());
        }
        s
    }

    /// One Riccati equation of the test: `Ok(X)` or why not.
    fn riccati(
        a: Mat<f64>,
        g: Mat<f64>,
        q: Mat<f64>,
        x: bool,
    ) -> Result<std::result::Result<Mat<f64>, Failure>> {
        // Balance first: X = alpha X̂ with X̂ solving the equation for (A, alpha G, Q/alpha), alpha =
        // sqrt(||Q||/||G||) — a similarity of the Hamiltonian (diag(I, alpha)), so that its off-diagonal
        // blocks have equal norms and the solver's imaginary-axis test, relative to ||H||, is not swamped
        // by a large γ^-2 term (small γ).
        // With Q = 0 (or G = 0) the balance is against A instead: alpha ||G|| = ||A|| (or ||Q|| / alpha = ||A||).
        let (na, ng, nq) = (fro(a.as_ref()), fro(g.as_ref()), fro(q.as_ref()));
        let alpha = if ng > 0.0 && nq > 0.0 {
            (nq / ng).sqrt()
        } else if ng > 0.0 && na > 0.0 {
            na / ng
        } else if nq > 0.0 && na > 0.0 {
            nq / na
        } else {
            1.0
        };
        let gs = Mat::from_fn(g.nrows(), g.ncols(), |i, j| {
            0.5 * alpha * (g[(i, j)] + g[(j, i)])
        });
        let qs = Mat::from_fn(q.nrows(), q.ncols(), |i, j| {
            0.5 * (q[(i, j)] + q[(j, i)]) / alpha
        });
        let scale = Self::x_scale(a.as_ref(), gs.as_ref(), qs.as_ref());
        let out = gcare(
            &Matrix::from_mat(a),
            &Matrix::from_mat(gs),
            &Matrix::from_mat(qs),
        )?;
        let why = match out {
            GcareOutcome::Stabilizing(s) => {
                if s.min_eigenvalue >= -PSD_TOL * s.norm.max(scale) || alpha * s.norm <= X_ZERO {
                    return Ok(Ok(scaled(s.x.as_ref(), alpha)));
                }
                RicFailure::NotPsd {
                    min_eig: alpha * s.min_eigenvalue,
                    norm: alpha * s.norm,
                }
            }
            GcareOutcome::ImaginaryAxis {
                distance,
                hamiltonian_norm,
            } => RicFailure::Axis {
                distance,
                norm: hamiltonian_norm,
            },
            GcareOutcome::NotAGraph { rcond } => RicFailure::NotAGraph { rcond },
            GcareOutcome::Inaccurate { relative_residual } => RicFailure::Inaccurate {
                residual: relative_residual,
            },
        };
        Ok(Err(Failure::Riccati { x, why }))
    }

    /// Conditions (i)–(iv) at `γ`.
    fn test(&self, g: f64) -> Result<std::result::Result<Feasible, Failure>> {
        let Sizes { m1, p1, .. } = self.s;
        if !(g > self.gamma_d * (1.0 + 1e-12)) {
            return Ok(Err(Failure::DBound {
                bound: self.gamma_d,
            }));
        }
        let g2 = g * g;
        // X∞: R = D1•'D1• - diag(γ² I, 0)
        let mut r = self.d1d.transpose() * &self.d1d;
        for i in 0..m1 {
            r[(i, i)] -= g2;
        }
        let Some(ri) = inv(r.as_ref()) else {
            return Ok(Err(Failure::Riccati {
                x: true,
                why: RicFailure::Singular,
            }));
        };
        let ri = symmetrized(ri.as_ref());
        let dc = self.d1d.transpose() * &self.c1; // D1•'C1
        let ax = &self.a - &self.b * &ri * &dc;
        let gx = &self.b * &ri * self.b.transpose();
        let qx = self.c1.transpose() * &self.c1 - dc.transpose() * &ri * &dc;
        let x = match Self::riccati(ax, gx, qx, true)? {
            Ok(x) => x,
            Err(f) => return Ok(Err(f)),
        };
        // Y∞: R̃ = D•1 D•1' - diag(γ² I, 0)
        let mut rt = &self.dd1 * self.dd1.transpose();
        for i in 0..p1 {
            rt[(i, i)] -= g2;
        }
        let Some(rti) = inv(rt.as_ref()) else {
            return Ok(Err(Failure::Riccati {
                x: false,
                why: RicFailure::Singular,
            }));
        };
        let rti = symmetrized(rti.as_ref());
        let db = &self.dd1 * self.b1.transpose(); // D•1 B1'
        let ay = self.a.transpose() - self.c.transpose() * &rti * &db;
        let gy = self.c.transpose() * &rti * &self.c;
        let qy = &self.b1 * self.b1.transpose() - db.transpose() * &rti * &db;
        let y = match Self::riccati(ay, gy, qy, false)? {
            Ok(y) => y,
            Err(f) => return Ok(Err(f)),
        };
        let xy = &x * &y;
        let rho = linalg::eigenvalues(xy.as_ref())?
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        if !(rho < g2) {
            return Ok(Err(Failure::Coupling { rho }));
        }
        // F = -R^-1 (D1•'C1 + B'X), L = -(B1 D•1' + Y C') R̃^-1
        let f = scaled((&ri * (&dc + self.b.transpose() * &x)).as_ref(), -1.0);
        let l = scaled(
            ((db.transpose() + &y * self.c.transpose()) * &rti).as_ref(),
            -1.0,
        );
        Ok(Ok(Feasible { x, y, f, l, rho }))
    }

    /// Conditions (i)–(iv) at `γ` and, when they hold, the central controller verified ([`Self::finish`]):
    /// `Err` with the reason otherwise (a failed verification counts as infeasible: near the boundary a
    /// Riccati solution can be inaccurate while the conditions still read as met).
    fn test_verified(
        &self,
        plant: &StateSpace,
        g: f64,
    ) -> Result<std::result::Result<HinfSyn, String>> {
        match self.test(g)? {
            Ok(sol) => Ok(self.finish(plant, g, &sol).map_err(|e| e.to_string())),
            Err(f) => Ok(Err(f.describe(g))),
        }
    }

    /// Bisection on (i)–(iv) with the verified controller: `(the result at γ_hi, γ_lo)`.
    fn iterate(
        &self,
        plant: &StateSpace,
        opts: &HinfOptions,
        tests: &mut usize,
    ) -> Result<(HinfSyn, f64)> {
        let mut lo = opts.gamma_min.unwrap_or(0.0).max(self.gamma_d);
        let (mut hi, mut best) = match opts.gamma_max {
            Some(h) => {
                *tests += 1;
                match self.test_verified(plant, h)? {
                    Ok(s) => (h, s),
                    Err(why) => {
                        return Err(Error::InvalidInput(format!(
                            "hinfsyn: gamma_max = {h} is below the optimum: {why}"
                        )));
                    }
                }
            }
            None => {
                let mut g = (2.0 * self.gamma_d).max(1.0).max(2.0 * lo);
                let mut found = None;
                let mut last = String::new();
                for _ in 0..40 {
                    *tests += 1;
                    match self.test_verified(plant, g)? {
                        Ok(s) => {
                            found = Some((g, s));
                            break;
                        }
                        Err(why) => {
                            last = why;
                            lo = lo.max(g);
                            g *= 10.0;
                        }
                    }
                }
                found.ok_or_else(|| {
                    Error::Numerical(format!(
                        "hinfsyn: no γ up to {g:.1e} satisfies the H∞ conditions although the assumptions hold (at the last: {last})"
                    ))
                })?
            }
        };
        while hi - lo > (opts.rel_tol * hi).max(opts.abs_tol) {
            crate::cancel::check()?;
            if *tests >= MAX_GAMMA_TESTS {
                return Err(Error::Numerical(format!(
                    "hinfsyn: the γ-iteration did not converge in {MAX_GAMMA_TESTS} tests (bracket [{lo}, {hi}])"
                )));
            }
            let mid = if lo <= 0.0 {
                hi / 10.0
            } else if hi > 2.0 * lo {
                (lo * hi).sqrt()
            } else {
                0.5 * (lo + hi)
            };
            *tests += 1;
            match self.test_verified(plant, mid)? {
                Ok(s) => {
                    hi = mid;
                    best = s;
                }
                Err(_) => lo = mid,
            }
        }
        Ok((best, lo))
    }

    /// The central controller of the scaled problem at `γ` (module docs), mapped back to the plant's
    /// `u`, `y` (still for `D22 = 0`).
    fn central(&self, g: f64, s: &Feasible) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)> {
        let Sizes { n, m1, m2, p1, p2 } = self.s;
        let g2 = g * g;
        let (r1, c1w) = (p1 - m2, m1 - p2);
        let d = self.d11.as_ref();
        let d1111 = sub(d, 0, 0, r1, c1w);
        let d1112 = sub(d, 0, c1w, r1, p2);
        let d1121 = sub(d, r1, 0, m2, c1w);
        let d1122 = sub(d, r1, c1w, m2, p2);
        let fail = |what: &str| {
            Error::Numerical(format!(
                "hinfsyn: the central controller at γ = {g}: {what} (γ too close to the bound of condition (i)?)"
            ))
        };
        // (γ² I - D1111 D1111')^-1 and (γ² I - D1111' D1111)^-1
        let mut w1 = scaled((&d1111 * d1111.transpose()).as_ref(), -1.0);
        for i in 0..r1 {
            w1[(i, i)] += g2;
        }
        let w1i = inv(w1.as_ref()).ok_or_else(|| fail("γ² I - D1111 D1111' is singular"))?;
        let mut w2 = scaled((d1111.transpose() * &d1111).as_ref(), -1.0);
        for i in 0..c1w {
            w2[(i, i)] += g2;
        }
        let w2i = inv(w2.as_ref()).ok_or_else(|| fail("γ² I - D1111' D1111 is singular"))?;
        let d11h = scaled(
            (&d1121 * d1111.transpose() * &w1i * &d1112 + &d1122).as_ref(),
            -1.0,
        );
        let m12 = eye(m2) - &d1121 * &w2i * d1121.transpose();
        let m21 = eye(p2) - d1112.transpose() * &w1i * &d1112;
        let d12h = cholesky(symmetrized(m12.as_ref()).as_ref()).ok_or_else(|| {
            fail("I - D1121 (γ² I - D1111' D1111)^-1 D1121' is not positive definite")
        })?;
        let d21h = cholesky(symmetrized(m21.as_ref()).as_ref())
            .ok_or_else(|| {
                fail("I - D1112' (γ² I - D1111 D1111')^-1 D1112 is not positive definite")
            })?
            .transpose()
            .to_owned();
        let d12hi = inv(d12h.as_ref()).ok_or_else(|| fail("D̂12 is singular"))?;
        let d21hi = inv(d21h.as_ref()).ok_or_else(|| fail("D̂21 is singular"))?;
        // Z = (I - γ^-2 Y X)^-1
        let zm = eye(n) - scaled((&s.y * &s.x).as_ref(), 1.0 / g2);
        let z = inv(zm.as_ref()).ok_or_else(|| fail("I - γ^-2 Y∞ X∞ is singular"))?;
        let f = s.f.as_ref();
        let f12 = sub(f, c1w, 0, p2, n);
        let f2 = sub(f, m1, 0, m2, n);
        let l = s.l.as_ref();
        let l12 = sub(l, 0, r1, n, m2);
        let l2 = sub(l, 0, p1, n, p2);
        let b2h = &z * (&self.b2 + &l12) * &d12h;
        let c2h = scaled((&d21h * (&self.c2 + &f12)).as_ref(), -1.0);
        let b1h = &b2h * &d12hi * &d11h - &z * &l2;
        let c1h = &f2 + &d11h * &d21hi * &c2h;
        let ah = &self.a + &self.b * f + &b1h * &d21hi * &c2h;
        // back to the plant's u and y: K̂ = tu K̃ ty
        let bk = &b1h * &self.ty;
        let ck = &self.tu * &c1h;
        let dk = &self.tu * &d11h * &self.ty;
        Ok((ah, bk, ck, dk))
    }

    /// The controller for the plant with its `D22`, the closed loop and its checks.
    fn finish(&self, plant: &StateSpace, g: f64, s: &Feasible) -> Result<HinfSyn> {
        let Sizes { n, m1, m2, p1, p2 } = self.s;
        let (ak, bk, ck, dk) = self.central(g, s)?;
        let d22 = sub(plant.d().as_ref(), p1, m1, p2, m2);
        // loop shift: K = K̂ (I + D22 K̂)^-1: with M = (I + D̂ D22)^-1, u = M (Ĉ x_K + D̂ y),
        // x_K' = Â x_K + B̂ (y - D22 u)
        let (ak, bk, ck, dk) = if fro(d22.as_ref()) == 0.0 {
            (ak, bk, ck, dk)
        } else {
            let mm = eye(m2) + &dk * &d22;
            let mi = inv(mm.as_ref()).ok_or_else(|| {
                Error::Unsupported(format!(
                    "hinfsyn: the loop with D22 is ill posed at γ = {g}: I + D_K D22 is singular"
                ))
            })?;
            let ck2 = &mi * &ck;
            let dk2 = &mi * &dk;
            let ak2 = &ak - &bk * &d22 * &ck2;
            let bk2 = &bk * (eye(p2) - &d22 * &dk2);
            (ak2, bk2, ck2, dk2)
        };
        let controller = StateSpace::from_mats(ak.clone(), bk.clone(), ck.clone(), dk.clone())?;
        let closed_loop = plant
            .lft_lower(&controller)
            .map_err(|e| e.context("hinfsyn"))?;
        let poles = linalg::eigenvalues(closed_loop.a().as_ref())?;
        let worst = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        let stable = worst < 0.0;
        if !stable {
            return Err(Error::Numerical(format!(
                "hinfsyn: the central controller at γ = {g} does not stabilize the loop (largest closed-loop real part {worst:.3e})"
            )));
        }
        let checked = super::hinfnorm(&closed_loop, crate::ss::Sampling::Continuous)?;
        let (norm, peak) = (checked.value, checked.peak_w_rad_s);
        if !(norm <= g * (1.0 + NORM_CHECK_TOL)) {
            return Err(Error::Numerical(format!(
                "hinfsyn: the closed loop with the central controller at γ = {g} has H∞ norm {norm} > γ (recomputed by hinfnorm, peak at {peak} rad/s)"
            )));
        }
        let _ = n;
        Ok(HinfSyn {
            controller,
            gamma: g,
            gamma_feasible: g,
            gamma_lower: f64::NAN,
            iterations: 0,
            x: Matrix::from_mat(s.x.clone()),
            y: Matrix::from_mat(s.y.clone()),
            coupling: s.rho / (g * g),
            closed_loop,
            closed_loop_poles: poles,
            stable,
            closed_loop_norm: norm,
            peak_w_rad_s: peak,
        })
    }
}

#[cfg(test)]
mod tests;
