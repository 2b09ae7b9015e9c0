//! Gramians, Hankel singular values and balanced reduction (robust::gramian, robust::balred): against
//! `sqrt(eig(P Q))` from the crate's general Lyapunov solvers, similarity invariance, balanced Gramians,
//! the error bound `σ_{r+1} <= ‖G - G_r‖∞ <= 2 sum_{i>r} σ_i` on hundreds of seeded random systems,
//! DC gain under residualization, non-minimal input, SLICOT fixtures (`fixtures/norms_python_control.json`,
//! made by `fixtures/make_norms.py`) and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

mod sysgen;

use seigyo::linalg::{Matrix, dlyap, lyap};
use seigyo::robust::{
    BalredMethod, GramianKind, HSV_ZERO_RTOL, balreal, balred, gram, gram_factor, hinfnorm, hsvd,
    reduction_error,
};
use seigyo::ss::{Sampling, StateSpace};
use seigyo::{C64, Error};
use sysgen::{Rng, eval, normal, random_stable};

fn sampling(discrete: bool) -> Sampling {
    if discrete {
        Sampling::Discrete { ts: 0.05 }
    } else {
        Sampling::Continuous
    }
}

/// `sqrt(eig(P Q))`, nonincreasing, with `P`, `Q` from `linalg::lyap`/`dlyap` (two Schur forms per
/// equation: not the solver under test) and the eigenvalues of the nonsymmetric product.
fn hsv_reference(sys: &StateSpace, discrete: bool) -> Vec<f64> {
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let bb = b * &b.transpose();
    let cc = &c.transpose() * c;
    let (p, q) = if discrete {
        (dlyap(a, &bb).unwrap(), dlyap(&a.transpose(), &cc).unwrap())
    } else {
        (lyap(a, &bb).unwrap(), lyap(&a.transpose(), &cc).unwrap())
    };
    let mut s: Vec<f64> = (&p * &q)
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re.max(0.0).sqrt())
        .collect();
    s.sort_by(|x, y| y.total_cmp(x));
    s
}

fn system(r: &mut Rng, k: usize, nmax: usize, discrete: bool) -> StateSpace {
    let n = 1 + r.below(nmax);
    let (m, p) = if k % 2 == 0 {
        (1, 1)
    } else {
        (1 + r.below(3), 1 + r.below(3))
    };
    let wd = r.chance(0.5);
    random_stable(r, n, m, p, discrete, 2.0, wd)
}

/// 200 systems (n ≤ 15, half discrete): our σ_i against `sqrt(eig(P Q))` for σ_i ≥ 1e-5 σ_1, relative
/// 1e-6 plus 1e-7 σ_1 (both sides lose about `sqrt(eps) σ_1` on the small values, see gram_factor); the Gramians
/// themselves against `lyap`/`dlyap`, relative `1e-12 (1 + ||A||_F / d)` (Frobenius; `d` the distance of the
/// nearest pole to the stability boundary: the conditioning of the equation).
#[test]
fn hsv_against_eig_pq() {
    let mut r = Rng(0x15ba_0001);
    for k in 0..200 {
        let discrete = k % 4 >= 2;
        let sys = system(&mut r, k, 15, discrete);
        let s = hsvd(&sys, sampling(discrete)).unwrap();
        assert_eq!(s.len(), sys.nstates());
        let want = hsv_reference(&sys, discrete);
        for (i, (x, y)) in s.iter().zip(&want).enumerate() {
            if *y >= 1e-5 * want[0] {
                assert!(
                    (x - y).abs() <= 1e-6 * y + 1e-7 * want[0],
                    "case {k} σ_{i}: {x} vs {y}"
                );
            }
        }
        assert!(s.windows(2).all(|w| w[0] >= w[1]));
        let p = gram(&sys, sampling(discrete), GramianKind::Controllability).unwrap();
        let bb = sys.b() * &sys.b().transpose();
        let p0 = if discrete {
            dlyap(sys.a(), &bb).unwrap()
        } else {
            lyap(sys.a(), &bb).unwrap()
        };
        let dist = sys
            .poles()
            .unwrap()
            .iter()
            .map(|z| if discrete { 1.0 - z.norm() } else { -z.re })
            .fold(f64::INFINITY, f64::min);
        let tol = 1e-12 * (1.0 + sys.a().norm_fro() / dist);
        let err = (&p - &p0).norm_fro() / p0.norm_fro();
        assert!(
            err <= tol,
            "case {k}: P differs from lyap's by {err:e} (relative), tolerance {tol:e}"
        );
        let l = gram_factor(&sys, sampling(discrete), GramianKind::Observability).unwrap();
        let q = gram(&sys, sampling(discrete), GramianKind::Observability).unwrap();
        assert!(
            (&(&l * &l.transpose()) - &q).norm_fro() <= 1e-12 * q.norm_fro().max(1e-300) * 10.0,
            "case {k}: L L^T"
        );
    }
}

/// 100 systems: the σ_i of `(V^-1 A V, V^-1 B, C V, D)` for a random `V` (condition below 1e3) equal
/// the originals, relative 1e-6 plus 1e-7 σ_1, for σ_i ≥ 1e-5 σ_1.
#[test]
fn hsv_similarity_invariant() {
    let mut r = Rng(0x15ba_0002);
    for k in 0..100 {
        let discrete = k % 2 == 1;
        let sys = system(&mut r, k, 15, discrete);
        let n = sys.nstates();
        let v = Matrix::from_fn(n, n, |i, j| {
            (if i == j { 2.0 } else { 0.0 }) + 0.5 * normal(&mut r)
        });
        let Ok(vi) = v.inverse(1e-3) else { continue };
        let t = StateSpace::new(
            &(&vi * sys.a()) * &v,
            &vi * sys.b(),
            sys.c() * &v,
            sys.d().clone(),
        )
        .unwrap();
        let (s0, s1) = (
            hsvd(&sys, sampling(discrete)).unwrap(),
            hsvd(&t, sampling(discrete)).unwrap(),
        );
        for i in 0..n {
            if s0[i] >= 1e-5 * s0[0] {
                assert!(
                    (s0[i] - s1[i]).abs() <= 1e-6 * s0[i] + 1e-7 * s0[0],
                    "case {k} σ_{i}: {} vs {}",
                    s0[i],
                    s1[i]
                );
            }
        }
    }
}

/// 100 systems: the balanced realization has `P = Q = diag(σ)` (to 1e-7 σ_1, entrywise) and the same
/// transfer matrix (to 1e-8 of its H∞ norm plus the bound of the states cut below HSV_ZERO_RTOL, at 5
/// frequencies).
#[test]
fn balreal_is_balanced() {
    let mut r = Rng(0x15ba_0003);
    for k in 0..100 {
        let discrete = k % 2 == 1;
        let sys = system(&mut r, k, 12, discrete);
        let b = balreal(&sys, sampling(discrete)).unwrap();
        let s = &b.hankel_singular_values;
        let kk = b.sys.nstates();
        let p = gram(&b.sys, sampling(discrete), GramianKind::Controllability).unwrap();
        let q = gram(&b.sys, sampling(discrete), GramianKind::Observability).unwrap();
        for i in 0..kk {
            for j in 0..kk {
                let want = if i == j { s[i] } else { 0.0 };
                assert!(
                    (p[(i, j)] - want).abs() <= 1e-7 * s[0],
                    "case {k}: P[{i},{j}] {} vs {want}",
                    p[(i, j)]
                );
                assert!(
                    (q[(i, j)] - want).abs() <= 1e-7 * s[0],
                    "case {k}: Q[{i},{j}] {} vs {want}",
                    q[(i, j)]
                );
            }
        }
        let ti_t = &b.ti * &b.t;
        assert!(
            (&ti_t - &Matrix::identity(kk)).norm_max() <= 1e-8,
            "case {k}: Ti T"
        );
        let h = hinfnorm(&sys, sampling(discrete)).unwrap().value;
        for w in [0.0, 0.1, 1.0, 7.0, 30.0] {
            let z = if discrete {
                C64::new(0.0, w * 0.05).exp()
            } else {
                C64::new(0.0, w)
            };
            let (g0, g1) = (eval(&sys, z).unwrap(), eval(&b.sys, z).unwrap());
            for (r0, r1) in g0.iter().zip(&g1) {
                for (x, y) in r0.iter().zip(r1) {
                    assert!(
                        (x - y).norm() <= 1e-8 * h + b.error_bound,
                        "case {k} w {w}: {x} vs {y}"
                    );
                }
            }
        }
    }
}

/// 200 systems (n ≤ 20, SISO and MIMO, half discrete), every order `r` with `σ_{r+1} ≥ 1e-6 σ_1` up to 6
/// orders each, both methods: `σ_{r+1} (1 - 1e-6) <= ‖G - G_r‖∞ <= 2 sum_{i>r} σ_i (1 + 1e-6)`, the error
/// computed by hinfnorm; the reduced model has `r` states and is stable.
#[test]
fn error_bound_holds() {
    let mut r = Rng(0x15ba_0004);
    let mut checked = 0;
    for k in 0..200 {
        let discrete = k % 2 == 1;
        let sys = system(&mut r, k, 20, discrete);
        let n = sys.nstates();
        let s = hsvd(&sys, sampling(discrete)).unwrap();
        for order in (0..n).filter(|&o| s[o] >= 1e-6 * s[0]).take(6) {
            for method in [BalredMethod::Truncate, BalredMethod::Residualize] {
                let red = balred(&sys, sampling(discrete), order, method).unwrap();
                assert_eq!(red.sys.nstates(), order);
                let bound = 2.0 * s[order..].iter().sum::<f64>();
                assert!((red.error_bound - bound).abs() <= 1e-12 * bound.max(1e-300) + 1e-7 * s[0]);
                let e = reduction_error(&sys, &red.sys, sampling(discrete)).unwrap();
                assert!(
                    e <= red.error_bound * (1.0 + 1e-6),
                    "case {k} {method:?} r {order}: error {e} above the bound {}",
                    red.error_bound
                );
                assert!(
                    e >= s[order] * (1.0 - 1e-6),
                    "case {k} {method:?} r {order}: error {e} below σ_(r+1) {}",
                    s[order]
                );
                assert!(hinfnorm(&red.sys, sampling(discrete)).unwrap().stable);
                checked += 1;
            }
        }
    }
    assert!(checked >= 1000, "{checked}");
}

/// Residualization keeps the DC gain (G(0), or G(1) discrete), relative 1e-8 of ‖G‖∞; truncation does
/// not in general (checked: it differs somewhere in 100 systems).
#[test]
fn residualization_keeps_dc_gain() {
    let mut r = Rng(0x15ba_0005);
    let mut truncation_differs = false;
    for k in 0..100 {
        let discrete = k % 2 == 1;
        let sys = system(&mut r, k, 12, discrete);
        if sys.nstates() < 2 {
            continue;
        }
        let z = C64::new(1.0 * f64::from(u8::from(discrete)), 0.0);
        let h = hinfnorm(&sys, sampling(discrete)).unwrap().value;
        let g0 = eval(&sys, z).unwrap();
        for method in [BalredMethod::Residualize, BalredMethod::Truncate] {
            let red = balred(&sys, sampling(discrete), 1, method).unwrap();
            let g1 = eval(&red.sys, z).unwrap();
            let diff = g0
                .iter()
                .flatten()
                .zip(g1.iter().flatten())
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
            match method {
                BalredMethod::Residualize => {
                    assert!(diff <= 1e-8 * h, "case {k}: DC differs by {diff}")
                }
                BalredMethod::Truncate => truncation_differs |= diff > 1e-3 * h,
            }
        }
    }
    assert!(truncation_differs);
}

/// A non-minimal input: a 4-state system with 3 uncontrollable and 2 unobservable states appended (and
/// hidden by a similarity): 5 Hankel singular values are zero (below 1e-12 σ_1, far below HSV_ZERO_RTOL), balreal returns the
/// 4-state minimal balanced realization with the same transfer function, and balred refuses order 5.
#[test]
fn non_minimal_input() {
    let mut r = Rng(0x15ba_0006);
    for k in 0..20 {
        let discrete = k % 2 == 1;
        let g = random_stable(&mut r, 4, 2, 2, discrete, 1.0, true);
        let e1 = random_stable(&mut r, 3, 1, 1, discrete, 1.0, false);
        let e2 = random_stable(&mut r, 2, 1, 1, discrete, 1.0, false);
        let n = 9;
        let a = Matrix::from_fn(n, n, |i, j| {
            if i < 4 && j < 4 {
                g.a()[(i, j)]
            } else if (4..7).contains(&i) && (4..7).contains(&j) {
                e1.a()[(i - 4, j - 4)]
            } else if i >= 7 && j >= 7 {
                e2.a()[(i - 7, j - 7)]
            } else {
                0.0
            }
        });
        // states 4..7 uncontrollable (B = 0), states 7..9 unobservable (C = 0)
        let b = Matrix::from_fn(n, 2, |i, j| {
            if i < 4 {
                g.b()[(i, j)]
            } else if i >= 7 {
                normal(&mut r)
            } else {
                0.0
            }
        });
        let c = Matrix::from_fn(2, n, |i, j| {
            if j < 4 {
                g.c()[(i, j)]
            } else if j < 7 {
                normal(&mut r)
            } else {
                0.0
            }
        });
        let v = Matrix::from_fn(n, n, |i, j| {
            (if i == j { 2.0 } else { 0.0 }) + 0.3 * normal(&mut r)
        });
        let vi = v.inverse(1e-6).unwrap();
        let sys = StateSpace::new(&(&vi * &a) * &v, &vi * &b, &c * &v, g.d().clone()).unwrap();
        let s = hsvd(&sys, sampling(discrete)).unwrap();
        // Hammarling's factors: a zero σ is at rounding level (measured <= 1.1e-13 σ_1 over these cases; the
        // eigendecomposition factors gave up to 1.2e-6 σ_1 on case 15, an uncontrollable mode at |z| = 0.9985)
        assert!(s[4] <= 1e-12 * s[0], "case {k}: {:e}", s[4] / s[0]);
        assert!(s[3] > 1e-6 * s[0], "case {k}: {s:?}");
        assert!(
            s[4..].iter().all(|x| *x <= HSV_ZERO_RTOL * s[0]),
            "case {k}: {s:?}"
        );
        let bal = balreal(&sys, sampling(discrete)).unwrap();
        assert_eq!(bal.sys.nstates(), 4, "case {k}: {s:?}");
        let h = hinfnorm(&g, sampling(discrete)).unwrap().value;
        let e = reduction_error(&g, &bal.sys, sampling(discrete)).unwrap();
        assert!(
            e <= 1e-8 * h,
            "case {k}: the minimal balanced realization differs by {e}"
        );
        let e = balred(&sys, sampling(discrete), 5, BalredMethod::Truncate).unwrap_err();
        assert!(
            e.is_input_error() && e.to_string().contains("minimal order 4"),
            "{e}"
        );
    }
}

fn mat(v: &serde_json::Value) -> Matrix {
    let rows = v.as_array().unwrap();
    let n = rows.len();
    let m = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    Matrix::from_fn(n, m, |i, j| rows[i][j].as_f64().unwrap())
}

/// SLICOT through slycot 0.7.1 (AB09AD square-root truncation, AB09ND singular perturbation): 40 cases,
/// continuous and discrete. Hankel singular values relative 1e-6 for σ_i ≥ 1e-4 σ_1 (absolute 1e-6 σ_1
/// below: SLICOT's Hammarling factors are the more accurate there); the reduced models' frequency
/// responses at 7 frequencies equal ours to 1e-6 ‖G‖∞ (a balanced reduction's transfer function is unique
/// when σ_r > σ_{r+1}).
///
/// Found: SLICOT's discrete singular perturbation (AB09ND, `DICO = 'D'`) does not keep the DC gain `G(1)`
/// (case 1: `G(1)[0][0] = -10.6320`, SLICOT's reduced model gives `-10.8525`, ours `-10.6320`), so the
/// discrete `matchdc` cases are checked for their order and for ours keeping `G(1)` instead.
#[test]
fn matches_slicot() {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/norms_python_control.json")).unwrap();
    let cases = v["cases"].as_array().unwrap();
    for (k, c) in cases.iter().enumerate() {
        let sys = StateSpace::new(mat(&c["a"]), mat(&c["b"]), mat(&c["c"]), mat(&c["d"])).unwrap();
        let ts = c["ts"].as_f64().unwrap();
        let smp = if ts > 0.0 {
            Sampling::Discrete { ts }
        } else {
            Sampling::Continuous
        };
        let s = hsvd(&sys, smp).unwrap();
        let want: Vec<f64> = c["hsv"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (i, (x, y)) in s.iter().zip(&want).enumerate() {
            let tol = if *y >= 1e-4 * want[0] {
                1e-6 * y
            } else {
                1e-6 * want[0]
            };
            assert!((x - y).abs() <= tol, "case {k} σ_{i}: {x} vs SLICOT {y}");
        }
        let order = c["order"].as_u64().unwrap() as usize;
        let h = c["linfnorm"].as_f64().unwrap();
        let w: Vec<f64> = c["w"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (key, method) in [
            ("truncate", BalredMethod::Truncate),
            ("matchdc", BalredMethod::Residualize),
        ] {
            let red = balred(&sys, smp, order, method).unwrap();
            assert_eq!(
                red.sys.nstates(),
                c[key]["nstates"].as_u64().unwrap() as usize,
                "case {k} {key}"
            );
            if ts > 0.0 && method == BalredMethod::Residualize {
                let (g0, g1) = (
                    eval(&sys, C64::new(1.0, 0.0)).unwrap(),
                    eval(&red.sys, C64::new(1.0, 0.0)).unwrap(),
                );
                for (x, y) in g0.iter().flatten().zip(g1.iter().flatten()) {
                    assert!(
                        (x - y).norm() <= 1e-8 * h,
                        "case {k}: G(1) {x} vs reduced {y}"
                    );
                }
                continue;
            }
            for (wk, fr) in w.iter().zip(c[key]["freqresp"].as_array().unwrap()) {
                let z = if ts > 0.0 {
                    C64::new(0.0, wk * ts).exp()
                } else {
                    C64::new(0.0, *wk)
                };
                let g = eval(&red.sys, z).unwrap();
                let (re, im) = (mat(&fr["re"]), mat(&fr["im"]));
                for i in 0..re.nrows() {
                    for j in 0..re.ncols() {
                        let theirs = C64::new(re[(i, j)], im[(i, j)]);
                        assert!(
                            (g[i][j] - theirs).norm() <= 1e-6 * h,
                            "case {k} {key} r {order} w {wk}: {} vs SLICOT {theirs}",
                            g[i][j]
                        );
                    }
                }
            }
        }
    }
}

/// Bad input: unstable systems (named error, the pole in the message), orders above n, mismatched sizes,
/// bad sample times.
#[test]
fn bad_input() {
    let u = StateSpace::from_rows(
        &[vec![-1.0, 0.0], vec![0.0, 0.5]],
        &[vec![1.0], vec![1.0]],
        &[vec![1.0, 1.0]],
        &[vec![0.0]],
    )
    .unwrap();
    for smp in [Sampling::Continuous, Sampling::Discrete { ts: 1.0 }] {
        let a = if smp == Sampling::Continuous {
            u.clone()
        } else {
            StateSpace::new(
                &u.a().clone() * 3.0,
                u.b().clone(),
                u.c().clone(),
                u.d().clone(),
            )
            .unwrap()
        };
        for e in [
            gram(&a, smp, GramianKind::Controllability).unwrap_err(),
            gram_factor(&a, smp, GramianKind::Observability).unwrap_err(),
            hsvd(&a, smp).unwrap_err(),
            balreal(&a, smp).unwrap_err(),
            balred(&a, smp, 1, BalredMethod::Truncate).unwrap_err(),
        ] {
            assert!(
                matches!(e, Error::Unsupported(_)) && e.to_string().contains("pole"),
                "{e}"
            );
        }
    }
    let g = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let e = balred(&g, Sampling::Continuous, 2, BalredMethod::Residualize).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("exceeds the number of states 1"),
        "{e}"
    );
    let g2 = StateSpace::from_rows(
        &[vec![-1.0]],
        &[vec![1.0, 1.0]],
        &[vec![1.0]],
        &[vec![0.0, 0.0]],
    )
    .unwrap();
    let e = reduction_error(&g, &g2, Sampling::Continuous).unwrap_err();
    assert!(e.is_input_error(), "{e}");
    for ts in [0.0, -0.1, f64::INFINITY] {
        assert!(
            hsvd(&g, Sampling::Discrete { ts })
                .unwrap_err()
                .is_input_error()
        );
        assert!(
            gram(&g, Sampling::Discrete { ts }, GramianKind::Controllability)
                .unwrap_err()
                .is_input_error()
        );
    }
    // order 0: the static part (truncation: D; residualization: the DC gain)
    let r0 = balred(&g, Sampling::Continuous, 0, BalredMethod::Residualize).unwrap();
    assert_eq!(r0.sys.nstates(), 0);
    assert!((r0.sys.d()[(0, 0)] - 1.0).abs() < 1e-14);
    assert!((r0.error_bound - 1.0).abs() < 1e-14);
}
