//! The CDM design solver ("calculation optimize", seed 003 §3.1 Table 4) and the plant of a design.

use serde::Serialize;

use super::analysis::{Analysis, analyze, from_gamma, standard_gamma, standard_span_decades};
use super::robustness::loop_analysis;
use crate::error::{Error, Result};
use crate::poly::Poly;

/// The largest degree of `P(s)` a CDM design accepts. With Manabe's standard indices
/// `a_n/(a_0 tau^n) = prod_{k=1}^{n-1} gamma_k^{-(n-k)}`, about `10^{-0.15 n^2}`: at `n = 20` the
/// coefficients already span 59 decades (with `tau = 1`), at `n = 44` they span 290 and overflow, and the
/// least-squares design equations (scaled by those coefficients) lose every digit long before.
pub const MAX_DEGREE: usize = 20;

/// The relative coefficient mismatch above which an exactly solvable design (cases `equal` and
/// `more_unknowns`) is refused as numerically lost.
pub const EXACT_TOLERANCE: f64 = 1e-6;

fn span_decades(t: &[f64]) -> f64 {
    let (lo, hi) = t.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
        (lo.min(x.abs()), hi.max(x.abs()))
    });
    (hi / lo).log10()
}

// ---------------------------------------------------------------------------------------------------------
// Design: "calculation optimize" (seed 003 §3.1, Table 4)
// ---------------------------------------------------------------------------------------------------------

/// A controller coefficient: of `Ac` or `Bc`, by the power of `s`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "poly", content = "power")]
pub enum Coef {
    /// The coefficient of `s^k` in `Ac`.
    Ac(usize),
    /// The coefficient of `s^k` in `Bc`.
    Bc(usize),
}

/// What to design.
#[derive(Clone, Debug)]
pub struct DesignSpec {
    /// Degree of `Ac`.
    pub ac_deg: usize,
    /// Degree of `Bc`.
    pub bc_deg: usize,
    /// Integral action: `Ac(0) = 0`.
    pub integral: bool,
    /// Coefficients fixed by the user. Unless one is given, `Ac`'s leading coefficient is fixed to 1 (the
    /// design is invariant to scaling the controller).
    pub fixed: Vec<(Coef, f64)>,
    /// Target ranges `[lo, hi]` of `gamma_1..gamma_{n-1}` (`lo = hi` for a fixed target); default Manabe's
    /// standard form.
    pub gamma: Option<Vec<[f64; 2]>>,
    /// Target range of `tau` (s).
    pub tau: [f64; 2],
}

/// A CDM design.
#[derive(Clone, Debug, Serialize)]
pub struct Design {
    /// `Ac`, descending.
    pub ac: Vec<f64>,
    /// `Bc`, descending.
    pub bc: Vec<f64>,
    /// The pre-filter `Ba` (a constant, `P(0)/Bp(0)`: zero steady-state error), descending.
    pub ba: Vec<f64>,
    /// `P = Ap Ac + Bp Bc`, descending (computed from the controller, not from the targets).
    pub char_poly: Vec<f64>,
    /// The analysis of `P` (achieved `gamma`, `tau`, stability).
    pub analysis: Analysis,
    /// The targets used (after the search over the ranges): `gamma`, then `tau`.
    pub target_gamma: Vec<f64>,
    /// The target `tau`.
    pub target_tau: f64,
    /// Which case of seed 003 Table 4: `"equal"`, `"more_unknowns"` or `"fewer_unknowns"`.
    pub case: &'static str,
    /// How the case was resolved, in words.
    pub method: String,
    /// Relative mismatch `||(P_i - a_0 T_i)/(a_0 T_i)||_inf` between `P` and the target polynomial.
    pub mismatch: f64,
    /// Unknown controller coefficients and conditions.
    pub unknowns: usize,
    /// Conditions (`n + 1` coefficients of `P`, one of them the free scale `a_0`).
    pub equations: usize,
    /// Notes: targets not met, an improper or unstable controller, a Padé model used.
    pub warnings: Vec<CdmWarning>,
}

/// What a CDM [`Design`] says about itself; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum CdmWarning {
    /// An achieved stability index outside its target range.
    GammaOutside {
        /// Which index (`gamma_1` is 1).
        index: usize,
        /// The achieved value.
        gamma: f64,
        /// The target's lower end.
        lo: f64,
        /// The target's upper end.
        hi: f64,
    },
    /// The achieved equivalent time constant outside its target range.
    TauOutside {
        /// The achieved value (s).
        tau: f64,
        /// The target's lower end (s).
        lo: f64,
        /// The target's upper end (s).
        hi: f64,
    },
    /// The closed loop `P(s)` is not stable.
    Unstable,
    /// The controller `Bc/Ac` is improper.
    ImproperController {
        /// `deg Bc`.
        deg_bc: usize,
        /// `deg Ac`.
        deg_ac: usize,
    },
    /// `Ac` has right-half-plane roots.
    UnstableController,
    /// `Bp(0) = 0`: no constant pre-filter removes the steady-state error.
    NoPrefilter,
    /// The plant's delay was replaced by a Padé approximant for the design ([`plant_polys`]).
    PadeModel {
        /// The delay (s).
        delay_s: f64,
        /// The approximant's order (numerator and denominator).
        order: usize,
    },
}

impl core::fmt::Display for CdmWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CdmWarning::GammaOutside {
                index,
                gamma,
                lo,
                hi,
            } => write!(
                f,
                "gamma_{index} = {gamma:.6} is outside its target [{lo}, {hi}]"
            ),
            CdmWarning::TauOutside { tau, lo, hi } => {
                write!(f, "tau = {tau:.6} s is outside its target [{lo}, {hi}]")
            }
            CdmWarning::Unstable => write!(f, "the closed loop P(s) is NOT stable"),
            CdmWarning::ImproperController { deg_bc, deg_ac } => write!(
                f,
                "the controller Bc/Ac is improper (deg Bc = {deg_bc} > deg Ac = {deg_ac}): it differentiates the output; realise it with a filter"
            ),
            CdmWarning::UnstableController => write!(
                f,
                "the controller Ac has roots in the right half-plane (an unstable controller)"
            ),
            CdmWarning::NoPrefilter => write!(
                f,
                "Bp(0) = 0: no constant pre-filter gives zero steady-state error; Ba = 1"
            ),
            CdmWarning::PadeModel { delay_s, order } => write!(
                f,
                "the delay {delay_s} s is replaced by its [{order}/{order}] Padé approximant for the design; margins and the step response keep it exact"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(CdmWarning);

/// How a CDM design is posed (seed 003 Table 4): the degree `n` of `P(s)`, the unknowns (the free
/// controller coefficients and the free scale `a_0`) and the `n + 1` coefficient conditions. With fewer
/// unknowns than conditions, `equations - unknowns` of the `n` targets (`gamma_1..gamma_{n-1}`, `tau`)
/// follow from the others: they must be left to a range for the design to search (seed 003's DC motor
/// with `Ac = 1`, `Bc = k1 s + k0`: 3 unknowns for 4 conditions, so `tau` follows from `gamma_1`,
/// `gamma_2`, and a fixed `tau` with fixed `gamma`s has no design).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Structure {
    /// The degree of `P(s) = Ac Ap + Bc Bp`.
    pub degree: usize,
    /// Free controller coefficients and the scale `a_0`.
    pub unknowns: usize,
    /// The coefficient conditions, `degree + 1`.
    pub equations: usize,
}

impl Structure {
    /// How many stability indices a target list gives: `gamma_1..gamma_{n-1}`.
    pub fn gamma_count(&self) -> usize {
        self.degree.saturating_sub(1)
    }

    /// How many of the `n` targets follow from the others (0 when there are as many unknowns as
    /// conditions or more): that many must have a range to search.
    pub fn dependent_targets(&self) -> usize {
        self.equations.saturating_sub(self.unknowns)
    }

    /// Whether a fixed `tau` can be met together with the `gamma` targets of `spec` (each fixed or a
    /// range): when no target follows from the others, or when a `gamma` range is left to search.
    pub fn tau_settable(&self, spec: &DesignSpec) -> bool {
        self.dependent_targets() == 0
            || spec
                .gamma
                .as_ref()
                .is_some_and(|g| g.iter().any(|r| r[1] > r[0]))
    }
}

/// What a CDM design's targets cannot be, named by the [`DesignSpec`] field at fault (`gamma` or `tau`),
/// so that a front end shows the message beside that field. [`design`] refuses with the same message.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetProblem {
    /// `gamma` or `tau`.
    pub key: &'static str,
    /// The sentence.
    pub message: String,
}

/// The structure of the design `spec` for the plant `Ap`, `Bp` ([`Structure`]), without solving it.
pub fn structure(ap: &Poly, bp: &Poly, spec: &DesignSpec) -> Result<Structure> {
    let lin = linear_map(ap, bp, spec)?;
    Ok(Structure {
        degree: lin.n,
        unknowns: lin.unknowns.len() + 1,
        equations: lin.n + 1,
    })
}

/// The targets' problems of `spec` on a design of structure `st`: a `gamma` list of the wrong length,
/// a range that is not `0 < lo <= hi`, and targets all fixed where some must be searched (the first
/// problem of each field; none when the design can be posed).
pub fn target_problems(st: &Structure, spec: &DesignSpec) -> Vec<TargetProblem> {
    let n = st.degree;
    let mut out = Vec::new();
    let bad_range = |r: &[f64; 2]| !(r[0] > 0.0 && r[1] >= r[0] && r[1].is_finite());
    let range_msg = |r: &[f64; 2]| {
        format!(
            "targets must be positive ranges lo <= hi, got [{}, {}]",
            r[0], r[1]
        )
    };
    if let Some(g) = &spec.gamma {
        if g.len() != st.gamma_count() {
            out.push(TargetProblem {
                key: "gamma",
                message: format!(
                    "P(s) has degree {n}: give {} stability indices gamma_1..gamma_{}, got {}",
                    st.gamma_count(),
                    st.gamma_count(),
                    g.len()
                ),
            });
        } else if let Some(r) = g.iter().find(|r| bad_range(r)) {
            out.push(TargetProblem {
                key: "gamma",
                message: range_msg(r),
            });
        }
    }
    if bad_range(&spec.tau) {
        out.push(TargetProblem {
            key: "tau",
            message: range_msg(&spec.tau),
        });
    }
    if out.is_empty() && st.dependent_targets() > 0 {
        let ranged = spec.tau[1] > spec.tau[0]
            || spec
                .gamma
                .as_ref()
                .is_some_and(|g| g.iter().any(|r| r[1] > r[0]));
        if !ranged {
            out.push(TargetProblem {
                key: "tau",
                message: format!(
                    "the controller's degrees are too low to place P(s): {} unknowns (with the scale a_0) for {} coefficient conditions, and no target range to search; raise deg Ac/Bc or give ranges for gamma/tau",
                    st.unknowns, st.equations
                ),
            });
        }
    }
    out
}

/// The unknown controller coefficients and the linear map to `P`'s ascending coefficients:
/// `P = M x + c`.
struct Linear {
    unknowns: Vec<Coef>,
    m: Vec<Vec<f64>>, // (n + 1) rows, one column per unknown
    c: Vec<f64>,
    n: usize,
}

fn linear_map(ap: &Poly, bp: &Poly, spec: &DesignSpec) -> Result<Linear> {
    let n = (ap.degree() + spec.ac_deg).max(bp.degree() + spec.bc_deg);
    let mut fixed = spec.fixed.clone();
    if spec.integral {
        if spec.ac_deg == 0 {
            return Err(Error::InvalidInput(
                "integral action (Ac(0) = 0) needs deg Ac >= 1".into(),
            ));
        }
        if !fixed.iter().any(|(c, _)| *c == Coef::Ac(0)) {
            fixed.push((Coef::Ac(0), 0.0));
        }
    }
    for (c, v) in &fixed {
        let ok = match c {
            Coef::Ac(k) => *k <= spec.ac_deg,
            Coef::Bc(k) => *k <= spec.bc_deg,
        };
        if !ok || !v.is_finite() {
            return Err(Error::InvalidInput(format!(
                "the fixed coefficient {c:?} = {v} is outside the controller's degrees or not finite"
            )));
        }
    }
    if !fixed.iter().any(|(_, v)| *v != 0.0) {
        fixed.push((Coef::Ac(spec.ac_deg), 1.0));
    }
    let all: Vec<Coef> = (0..=spec.ac_deg)
        .map(Coef::Ac)
        .chain((0..=spec.bc_deg).map(Coef::Bc))
        .collect();
    let contribution = |c: Coef| -> Vec<f64> {
        // ascending coefficients of s^k Ap (or s^k Bp), length n + 1
        let (p, k) = match c {
            Coef::Ac(k) => (ap, k),
            Coef::Bc(k) => (bp, k),
        };
        let mut v = vec![0.0; n + 1];
        for j in 0..=p.degree() {
            if j + k <= n {
                v[j + k] += p.coeff(j);
            }
        }
        v
    };
    let mut c = vec![0.0; n + 1];
    let mut unknowns = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for coef in all {
        match fixed.iter().find(|(f, _)| *f == coef) {
            Some((_, v)) => {
                for (ci, x) in c.iter_mut().zip(contribution(coef)) {
                    *ci += v * x;
                }
            }
            None => {
                unknowns.push(coef);
                cols.push(contribution(coef));
            }
        }
    }
    let m = (0..=n)
        .map(|i| cols.iter().map(|col| col[i]).collect())
        .collect();
    Ok(Linear { unknowns, m, c, n })
}

/// Ascending target coefficients `T_i` with `T_0 = 1` (`a_i = a_0 T_i`).
fn target(gamma: &[f64], tau: f64) -> Vec<f64> {
    let mut t = from_gamma(1.0, tau, gamma).coeffs().to_vec();
    t.reverse();
    t
}

/// Solves `M x - a0 T = -c` (weighted by `1/T_i`, i.e. relative) in the least-squares, minimum-norm sense;
/// returns `(x, a0, relative mismatch)`.
fn solve_for(lin: &Linear, t: &[f64]) -> Result<(Vec<f64>, f64, f64)> {
    let (rows, k) = (lin.n + 1, lin.unknowns.len());
    let a = crate::linalg::Mat::<f64>::from_fn(rows, k + 1, |i, j| {
        if j < k { lin.m[i][j] / t[i] } else { -1.0 }
    });
    let b: Vec<f64> = (0..rows).map(|i| -lin.c[i] / t[i]).collect();
    let (z, _) = crate::linalg::lstsq(a.as_ref(), &b, 1e-13)?;
    let a0 = z[k];
    let x = z[..k].to_vec();
    let mut worst = 0.0f64;
    for i in 0..rows {
        let pi: f64 = lin.c[i] + (0..k).map(|j| lin.m[i][j] * x[j]).sum::<f64>();
        let r = (pi - a0 * t[i]) / (a0 * t[i]);
        worst = worst.max(if r.is_finite() {
            r.abs()
        } else {
            f64::INFINITY
        });
    }
    Ok((x, a0, worst))
}

/// CDM design (seed 003 Table 4): the three cases by the count of unknowns against the `n + 1` coefficient
/// conditions (`a_0` itself free):
/// - **equal**: one exact algebraic solution;
/// - **more unknowns**: the minimum-norm solution among the exact ones (the stated rule: the extra freedom
///   goes to the smallest controller coefficients; fix coefficients with [`DesignSpec::fixed`] to choose
///   otherwise);
/// - **fewer unknowns**: the targets with a range (`lo < hi`) are searched (COBYLA in log coordinates,
///   inside the ranges) for the smallest relative coefficient mismatch; with no range to search the
///   problem is refused (the degree is too low to place `P`).
///
/// Ranged targets in the first two cases take their nominal values: `gamma` the standard value clamped to its
/// range, `tau` the geometric mean of its range.
///
/// ```
/// use seigyo::{Poly, cdm::{DesignSpec, design}};
/// // Plant 1/(s (s + 1)), controller Bc/Ac of degree 1 with Ac monic: P = s^3 + (1 + l0) s^2 + (l0 + k1) s
/// // + k0. The standard form of degree 3 with tau = 1 (a1 = a0, a2 = a0/2.5, a3 = a0/12.5, monic: a0 = 12.5)
/// // gives by hand l0 = 4, k1 = 8.5, k0 = 12.5: Ac = s + 4, Bc = 8.5 s + 12.5 (the "equal" case).
/// let spec = DesignSpec { ac_deg: 1, bc_deg: 1, integral: false, fixed: vec![], gamma: None, tau: [1.0, 1.0] };
/// let d = design(&Poly::new([1.0, 1.0, 0.0]), &Poly::constant(1.0), &spec)?;
/// let close = |x: &[f64], w: &[f64]| x.len() == w.len() && x.iter().zip(w).all(|(a, b)| (a - b).abs() < 1e-9);
/// assert!(close(&d.ac, &[1.0, 4.0]) && close(&d.bc, &[8.5, 12.5]), "{:?} {:?}", d.ac, d.bc);
/// assert_eq!(d.case, "equal");
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn design(ap: &Poly, bp: &Poly, spec: &DesignSpec) -> Result<Design> {
    if ap.is_zero() || bp.is_zero() {
        return Err(Error::InvalidInput("Ap and Bp must be nonzero".into()));
    }
    if !ap.is_finite() || !bp.is_finite() {
        return Err(Error::InvalidInput("Ap and Bp must be finite".into()));
    }
    if bp.degree() > ap.degree() {
        return Err(Error::InvalidInput(format!(
            "the plant Bp/Ap is improper (deg Bp = {} > deg Ap = {})",
            bp.degree(),
            ap.degree()
        )));
    }
    // coprime: a common root cannot be moved by the controller
    if let Ok(za) = ap.roots() {
        if let Ok(zb) = bp.roots() {
            if let Some(z) = za.iter().find(|z| {
                zb.iter()
                    .any(|w| (*z - w).norm() <= 1e-8 * (1.0 + z.norm()))
            }) {
                return Err(Error::Unsupported(format!(
                    "Ap and Bp share the root {z}: they are not coprime, and no controller moves that root"
                )));
            }
        }
    }
    let n = (ap.degree() + spec.ac_deg).max(bp.degree() + spec.bc_deg);
    if n > MAX_DEGREE {
        return Err(Error::InvalidInput(format!(
            "deg Ac = {}, deg Bc = {} give a characteristic polynomial of degree {n}; CDM is limited to degree {MAX_DEGREE}: with Manabe's standard indices the coefficients of P(s) span {:.0} decades (a_i/a_0 tau^-i = prod gamma_k^-(i-k)) beyond the degree's own, past what double precision resolves (16 digits) in the design equations and the roots, so the design would be numerically meaningless",
            spec.ac_deg,
            spec.bc_deg,
            standard_span_decades(n)
        )));
    }
    let lin = linear_map(ap, bp, spec)?;
    let n = lin.n;
    if n < 2 {
        return Err(Error::InvalidInput(format!(
            "the characteristic polynomial has degree {n}: CDM needs degree >= 2"
        )));
    }
    let st = Structure {
        degree: n,
        unknowns: lin.unknowns.len() + 1,
        equations: n + 1,
    };
    if let Some(pr) = target_problems(&st, spec).into_iter().next() {
        return Err(Error::InvalidInput(pr.message));
    }
    let gamma_ranges = match &spec.gamma {
        Some(g) => g.clone(),
        None => standard_gamma(n).iter().map(|g| [*g, *g]).collect(),
    };
    let k = lin.unknowns.len();
    let equations = n + 1;
    let unknowns = k + 1;
    let std_g = standard_gamma(n);
    let nominal_g: Vec<f64> = gamma_ranges
        .iter()
        .zip(&std_g)
        .map(|(r, s)| s.clamp(r[0], r[1]))
        .collect();
    let nominal_tau = (spec.tau[0] * spec.tau[1]).sqrt();
    let free: Vec<usize> = (0..n)
        .filter(|&j| {
            let r = if j < n - 1 { gamma_ranges[j] } else { spec.tau };
            r[1] > r[0]
        })
        .collect();
    let (case, g_used, tau_used, method) = if unknowns >= equations {
        (
            if unknowns == equations {
                "equal"
            } else {
                "more_unknowns"
            },
            nominal_g.clone(),
            nominal_tau,
            if unknowns == equations {
                "exact algebraic solution".to_string()
            } else {
                format!(
                    "{} more unknowns than conditions: the minimum-norm solution among the exact ones",
                    unknowns - equations
                )
            },
        )
    } else {
        // target_problems refused a search without a range: `free` is not empty here
        // search the free targets (log coordinates) for the least mismatch
        let pack = |z: &[f64]| -> (Vec<f64>, f64) {
            let mut g = nominal_g.clone();
            let mut t = nominal_tau;
            for (q, &j) in free.iter().enumerate() {
                if j < n - 1 {
                    g[j] = z[q].exp();
                } else {
                    t = z[q].exp();
                }
            }
            (g, t)
        };
        let cost = |z: &[f64], _: &mut ()| -> f64 {
            let (g, t) = pack(z);
            match solve_for(&lin, &target(&g, t)) {
                Ok((_, _, m)) if m.is_finite() => m,
                _ => 1e300,
            }
        };
        let bounds: Vec<(f64, f64)> = free
            .iter()
            .map(|&j| {
                let r = if j < n - 1 { gamma_ranges[j] } else { spec.tau };
                (r[0].ln(), r[1].ln())
            })
            .collect();
        let x0: Vec<f64> = free
            .iter()
            .map(|&j| {
                if j < n - 1 {
                    nominal_g[j].ln()
                } else {
                    nominal_tau.ln()
                }
            })
            .collect();
        let cons: [fn(&[f64], &mut ()) -> f64; 0] = [];
        let tol = cobyla::StopTols {
            ftol_abs: 1e-15,
            xtol_rel: 1e-12,
            ..Default::default()
        };
        let z = match cobyla::minimize(
            cost,
            &x0,
            &bounds,
            &cons,
            (),
            3000,
            cobyla::RhoBeg::All(0.3),
            Some(tol),
        ) {
            Ok((_, z, _)) | Err((_, z, _)) => z,
        };
        let (g, t) = pack(&z);
        (
            "fewer_unknowns",
            g,
            t,
            format!(
                "{} fewer unknowns than conditions: the ranged targets ({} of them) searched for the smallest relative coefficient mismatch",
                equations - unknowns,
                free.len()
            ),
        )
    };
    let t = target(&g_used, tau_used);
    let (x, _a0, mismatch) = solve_for(&lin, &t)?;
    // an exactly solvable case must be solved: a large mismatch is lost precision, not a design
    if case != "fewer_unknowns" && (mismatch.is_nan() || mismatch > EXACT_TOLERANCE) {
        return Err(Error::Numerical(format!(
            "the CDM design equations lost their precision at degree {n}: the solution misses the target coefficients by a relative {mismatch:.3e} (the target's coefficients span {:.1} decades, double precision resolves 16); lower deg Ac/Bc",
            span_decades(&t)
        )));
    }
    // assemble the controller
    let mut ac_asc = vec![0.0; spec.ac_deg + 1];
    let mut bc_asc = vec![0.0; spec.bc_deg + 1];
    let mut fixed = spec.fixed.clone();
    if spec.integral && !fixed.iter().any(|(c, _)| *c == Coef::Ac(0)) {
        fixed.push((Coef::Ac(0), 0.0));
    }
    if !fixed.iter().any(|(_, v)| *v != 0.0) {
        fixed.push((Coef::Ac(spec.ac_deg), 1.0));
    }
    for (c, v) in &fixed {
        match c {
            Coef::Ac(k) => ac_asc[*k] = *v,
            Coef::Bc(k) => bc_asc[*k] = *v,
        }
    }
    for (c, v) in lin.unknowns.iter().zip(&x) {
        match c {
            Coef::Ac(k) => ac_asc[*k] = *v,
            Coef::Bc(k) => bc_asc[*k] = *v,
        }
    }
    ac_asc.reverse();
    bc_asc.reverse();
    let ac = Poly::new(ac_asc);
    let bc = Poly::new(bc_asc);
    finish(
        ap,
        bp,
        ac,
        bc,
        g_used,
        tau_used,
        case,
        method,
        mismatch,
        unknowns,
        equations,
        &gamma_ranges,
        spec.tau,
    )
}

#[allow(clippy::too_many_arguments)]
fn finish(
    ap: &Poly,
    bp: &Poly,
    ac: Poly,
    bc: Poly,
    target_gamma: Vec<f64>,
    target_tau: f64,
    case: &'static str,
    method: String,
    mismatch: f64,
    unknowns: usize,
    equations: usize,
    gamma_ranges: &[[f64; 2]],
    tau_range: [f64; 2],
) -> Result<Design> {
    let p = &(ap * &ac) + &(bp * &bc);
    let analysis = analyze(&p)?;
    let mut warnings = Vec::new();
    for (i, (g, r)) in analysis.gamma.iter().zip(gamma_ranges).enumerate() {
        if !(*g >= r[0] * (1.0 - 1e-6) && *g <= r[1] * (1.0 + 1e-6)) {
            warnings.push(CdmWarning::GammaOutside {
                index: i + 1,
                gamma: *g,
                lo: r[0],
                hi: r[1],
            });
        }
    }
    if !(analysis.tau >= tau_range[0] * (1.0 - 1e-6) && analysis.tau <= tau_range[1] * (1.0 + 1e-6))
    {
        warnings.push(CdmWarning::TauOutside {
            tau: analysis.tau,
            lo: tau_range[0],
            hi: tau_range[1],
        });
    }
    if !analysis.stable {
        warnings.push(CdmWarning::Unstable);
    }
    if bc.degree() > ac.degree() {
        warnings.push(CdmWarning::ImproperController {
            deg_bc: bc.degree(),
            deg_ac: ac.degree(),
        });
    }
    if let Ok(r) = ac.roots() {
        if r.iter().any(|z| z.re > 1e-12 * (1.0 + z.norm())) {
            warnings.push(CdmWarning::UnstableController);
        }
    }
    let b0 = bp.coeff(0);
    let ba = if b0 != 0.0 {
        vec![p.coeff(0) / b0]
    } else {
        warnings.push(CdmWarning::NoPrefilter);
        vec![1.0]
    };
    Ok(Design {
        ac: ac.coeffs().to_vec(),
        bc: bc.coeffs().to_vec(),
        ba,
        char_poly: p.coeffs().to_vec(),
        analysis,
        target_gamma,
        target_tau,
        case,
        method,
        mismatch,
        unknowns,
        equations,
        warnings,
    })
}

/// The plant of a CDM design from a model rational times one delay: `(Ap, Bp, delay, note)`. A delay is
/// replaced by its `[order/order]` Padé approximant for the design (the note says so); [`loop_analysis`]
/// keeps it exact.
pub fn plant_polys(
    g: &crate::tf::Tf,
    pade_order: usize,
) -> Result<(Poly, Poly, f64, Option<CdmWarning>)> {
    let (n, d, l) = g.as_rational_delay().ok_or_else(|| {
        Error::InvalidInput(format!(
            "a CDM plant must be rational times one delay, got {g}"
        ))
    })?;
    if l == 0.0 {
        return Ok((d.clone(), n.clone(), 0.0, None));
    }
    if !(1..=10).contains(&pade_order) {
        return Err(Error::InvalidInput(format!(
            "the Padé order must be 1 to 10, got {pade_order}"
        )));
    }
    let pm = crate::approx::pade(g, pade_order, None)?;
    let (Some(pn), Some(pd)) = (pm.model.num().as_poly(), pm.model.den().as_poly()) else {
        return Err(Error::Numerical("the Padé model is not rational".into()));
    };
    Ok((
        pd,
        pn,
        l,
        Some(CdmWarning::PadeModel {
            delay_s: l,
            order: pade_order,
        }),
    ))
}

/// [`design`] and the [`loop_analysis`] of the result (delay exact), with the plant's note added to the
/// warnings.
pub fn design_and_report(
    ap: &Poly,
    bp: &Poly,
    delay: f64,
    note: Option<CdmWarning>,
    spec: &DesignSpec,
    points: usize,
) -> Result<(Design, crate::design::LoopAnalysis)> {
    let mut d = design(ap, bp, spec)?;
    d.warnings.extend(note);
    let (ac, bc, ba) = (
        Poly::new(d.ac.clone()),
        Poly::new(d.bc.clone()),
        Poly::new(d.ba.clone()),
    );
    let rep = loop_analysis(ap, bp, delay, (&ac, &bc, &ba), points)?;
    Ok((d, rep))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    pub(in crate::cdm) fn spec(ac: usize, bc: usize, tau: [f64; 2]) -> DesignSpec {
        DesignSpec {
            ac_deg: ac,
            bc_deg: bc,
            integral: false,
            fixed: vec![],
            gamma: None,
            tau,
        }
    }

    /// Seed 003 §4 (Table 6): the DC motor `Ap = 0.25 s^3 + 1.25 s^2 + s`, `Bp = 1`, `Ac = 1`,
    /// `Bc = k1 s + k0`, standard gamma (2.5, 2), tau in [1, 10]: three conditions for two unknowns (Table 4's
    /// third case). By hand: gamma_2 = a_2^2/(a_3 a_1) = 2 gives a_1 = 3.125, tau/ (gamma_1 gamma_2) =
    /// a_3/a_2 = 0.2 gives tau = 1, gamma_1 = 2.5 gives a_0 = 3.125: Bc = 2.125 s + 3.125. The seed prints
    /// 2.125 s + 3.15; its phase margin 52.936 deg belongs to 3.125 (with 3.15 it is 52.683 deg).
    #[test]
    fn seed_003_dc_motor() {
        let ap = Poly::new([0.25, 1.25, 1.0, 0.0]);
        let bp = Poly::new([1.0]);
        let d = design(&ap, &bp, &spec(0, 1, [1.0, 10.0])).unwrap();
        assert_eq!(d.case, "fewer_unknowns");
        assert_eq!((d.unknowns, d.equations), (3, 4));
        assert!(
            (d.bc[0] - 2.125).abs() < 1e-9 && (d.bc[1] - 3.125).abs() < 1e-9,
            "{d:?}"
        );
        assert!((d.ac[0] - 1.0).abs() < 1e-15 && d.ac.len() == 1);
        assert!(
            (d.analysis.tau - 1.0).abs() < 1e-9 && d.mismatch < 1e-9,
            "{d:?}"
        );
        assert!(
            d.warnings
                .iter()
                .all(|w| matches!(w, CdmWarning::ImproperController { .. })),
            "{:?}",
            d.warnings
        );
        // Ba = P(0)/Bp(0) = 3.125: unity steady state
        assert!((d.ba[0] - 3.125).abs() < 1e-9);
        let loop_pm = |k0: f64| {
            let l = crate::tf::Tf::rational(Poly::new([2.125, k0]), ap.clone()).unwrap();
            crate::freq::margins(&l).unwrap().phase_margin_deg.unwrap()
        };
        assert!(
            // exact 52.9352 deg; the seed prints 52.936
            (loop_pm(d.bc[1]) - 52.936).abs() < 1e-3,
            "{}",
            loop_pm(d.bc[1])
        );
        assert!((loop_pm(3.15) - 52.683).abs() < 1e-3);
    }

    /// Table 4's first two cases on `Ap = s (s + 1)`, `Bp = 1`, checked by rebuilding `P` from the
    /// controller (independently of the solve) and comparing it with the target polynomial.
    #[test]
    fn exact_and_underdetermined_cases() {
        let ap = Poly::new([1.0, 1.0, 0.0]);
        let bp = Poly::new([1.0]);
        // equal: Ac = s + l0, Bc = k1 s + k0 -> n = 3, unknowns 3 + a0 = 4 conditions
        let d = design(&ap, &bp, &spec(1, 1, [2.0, 2.0])).unwrap();
        assert_eq!(d.case, "equal");
        let p = &(&ap * &Poly::new(d.ac.clone())) + &(&bp * &Poly::new(d.bc.clone()));
        let want = from_gamma(p.coeff(0), 2.0, &standard_gamma(3));
        for (x, y) in p.coeffs().iter().zip(want.coeffs()) {
            assert!(
                (x - y).abs() < 1e-12 * y.abs().max(1.0),
                "{p:?} vs {want:?}"
            );
        }
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        // more unknowns: Ac deg 2, Bc deg 2 -> n = 4, 5 unknowns + a0 = 6 > 5: minimum norm
        let d2 = design(&ap, &bp, &spec(2, 2, [1.5, 1.5])).unwrap();
        assert_eq!(d2.case, "more_unknowns");
        assert!(d2.mismatch < 1e-10, "{d2:?}");
        let a2 = analyze(&Poly::new(d2.char_poly.clone())).unwrap();
        for (g, w) in a2.gamma.iter().zip(standard_gamma(4)) {
            assert!((g - w).abs() < 1e-9);
        }
        assert!((a2.tau - 1.5).abs() < 1e-9);
        // integral action: PI for the first-order lag 1/(0.5 s + 1): Ac = s, Bc = k1 s + k0
        let mut sp = spec(1, 1, [0.8, 0.8]);
        sp.integral = true;
        let d3 = design(&Poly::new([0.5, 1.0]), &bp, &sp).unwrap();
        assert_eq!(d3.case, "equal");
        assert_eq!(d3.ac, vec![1.0, 0.0]);
        assert!((d3.analysis.gamma[0] - 2.5).abs() < 1e-9 && (d3.analysis.tau - 0.8).abs() < 1e-9);
    }

    #[test]
    fn bad_designs_are_refused() {
        let ap = Poly::new([1.0, 3.0, 2.0]);
        // not coprime: (s+1)(s+2) and (s+1)
        let e = design(&ap, &Poly::new([1.0, 1.0]), &spec(1, 1, [1.0, 1.0])).err();
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains("not coprime")),
            "{e:?}"
        );
        // degree too low with fixed targets: Ac = 1, Bc = k0 for a 3rd-order plant
        let e = design(
            &Poly::new([1.0, 2.0, 3.0, 1.0]),
            &Poly::new([1.0]),
            &spec(0, 0, [1.0, 1.0]),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("too low"), "{e}");
        // gamma <= 0, wrong number of gammas, tau range inverted
        let mut sp = spec(1, 1, [1.0, 1.0]);
        sp.gamma = Some(vec![[2.5, 2.5], [0.0, 0.0]]);
        let e = design(&Poly::new([1.0, 1.0, 0.0]), &Poly::new([1.0]), &sp).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("got [0, 0]")),
            "{e:?}"
        );
        sp.gamma = Some(vec![[2.5, 2.5]]);
        let e = design(&Poly::new([1.0, 1.0, 0.0]), &Poly::new([1.0]), &sp).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("2 stability indices")),
            "{e:?}"
        );
        let e = design(
            &Poly::new([1.0, 1.0, 0.0]),
            &Poly::new([1.0]),
            &spec(1, 1, [2.0, 1.0]),
        )
        .err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("got [2, 1]")),
            "{e:?}"
        );
        let mut sp = spec(0, 1, [1.0, 1.0]);
        sp.integral = true;
        let e = design(&Poly::new([1.0, 1.0, 0.0]), &Poly::new([1.0]), &sp).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("integral action")),
            "{e:?}"
        );
    }

    /// Issue 13 item 12: high degrees are refused with the reason, never a panic. The span of the standard
    /// form by hand: n = 20: 19 log10 2.5 + (18 + 17 + ... + 1) log10 2 = 7.561 + 171 * 0.30103 = 59.04
    /// decades. Every degree pair up to the limit either designs or fails with an error.
    #[test]
    fn degree_limit() {
        assert!(
            (standard_span_decades(20) - (19.0 * 2.5f64.log10() + 171.0 * 2f64.log10())).abs()
                < 1e-12
        );
        let ap = Poly::new([0.25, 1.25, 1.0, 0.0]);
        let bp = Poly::new([1.0]);
        for (a, b) in [(44, 44), (35, 35), (43, 40), (18, 17), (0, 21)] {
            let e = design(&ap, &bp, &spec(a, b, [1.0, 1.0])).unwrap_err();
            assert!(matches!(e, Error::InvalidInput(_)), "{e}");
            assert!(e.to_string().contains("limited to degree 20"), "{e}");
        }
        // below the limit: a design whose P matches its target (checked by rebuilding P from the
        // controller), or a refusal naming the lost precision; never a garbage "design"
        let mut ok = 0;
        for k in 0..=17usize {
            for (a, b) in [(k, k), (k, k.saturating_sub(1)), (k.saturating_sub(1), k)] {
                match design(&ap, &bp, &spec(a, b, [1.0, 1.0])) {
                    Ok(d) => {
                        if d.case != "fewer_unknowns" {
                            let p = &(&ap * &Poly::new(d.ac.clone()))
                                + &(&bp * &Poly::new(d.bc.clone()));
                            let want = from_gamma(p.coeff(0), 1.0, &standard_gamma(p.degree()));
                            for (x, y) in p.coeffs().iter().zip(want.coeffs()) {
                                assert!(
                                    (x - y).abs() <= 1e-5 * y.abs(),
                                    "{a} {b}: {p:?} vs {want:?}"
                                );
                            }
                        }
                        ok += 1;
                    }
                    Err(e) => assert!(
                        e.to_string().contains("lost their precision")
                            || e.to_string().contains("too low"),
                        "{a} {b}: {e}"
                    ),
                }
            }
        }
        assert!(ok > 10, "{ok}");
        let e = design(&ap, &bp, &spec(10, 10, [1.0, 1.0])).unwrap_err();
        assert!(matches!(e, Error::Numerical(_)), "{e}");
    }

    /// The sentences of CDM warnings, pinned as text (the JSON carries them); numbers print as before:
    /// gamma to 6 decimals, the targets by `Display`.
    #[test]
    fn cdm_warnings_keep_their_sentences() {
        assert_eq!(
            CdmWarning::GammaOutside {
                index: 2,
                gamma: 1.5,
                lo: 2.0,
                hi: 2.5
            }
            .to_string(),
            "gamma_2 = 1.500000 is outside its target [2, 2.5]"
        );
        assert_eq!(
            CdmWarning::PadeModel {
                delay_s: 0.2,
                order: 3
            }
            .to_string(),
            "the delay 0.2 s is replaced by its [3/3] Padé approximant for the design; margins and the step response keep it exact"
        );
        assert_eq!(
            serde_json::to_string(&CdmWarning::Unstable).unwrap(),
            "\"the closed loop P(s) is NOT stable\""
        );
        // plant_polys says which approximant it used, as data
        let g = crate::expr::parse("exp(-0.2*s)/(s+1)").unwrap();
        let (_, _, l, note) = plant_polys(&g, 3).unwrap();
        assert_eq!(l, 0.2);
        assert_eq!(
            note,
            Some(CdmWarning::PadeModel {
                delay_s: 0.2,
                order: 3
            })
        );
    }
}
