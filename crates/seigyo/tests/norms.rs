//! System norms (robust::norms): H∞ against a dense frequency sweep of the largest singular value on
//! hundreds of seeded random systems, H2 against the Kronecker-form Gramian and the impulse-response
//! sum, python-control/slycot fixtures (`fixtures/norms_python_control.json`, made by
//! `fixtures/make_norms.py`), closed forms and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

mod sysgen;

use seigyo::linalg::Matrix;
use seigyo::robust::{h2norm, hinfnorm};
use seigyo::ss::{Sampling, StateSpace};
use seigyo::{C64, Error};
use sysgen::{Rng, random_stable, sigma_max, sweep_truth};

fn check_against_sweep(sys: &StateSpace, ts: Option<f64>, label: &str) {
    let sampling = match ts {
        None => Sampling::Continuous,
        Some(ts) => Sampling::Discrete { ts },
    };
    let got = hinfnorm(sys, sampling).unwrap();
    let (truth, w_truth) = sweep_truth(sys, ts, 1500);
    assert!(got.stable, "{label}");
    if got.iterations > 8 {
        eprintln!("{label}: {} iterations", got.iterations);
    }
    // Tolerance: relative 1e-9, plus the conditioning of evaluating G near a lightly damped pole (an
    // error eps ||A|| in A moves a pole by about that, a relative change of G of eps ||A|| / distance
    // of the pole to the boundary): 1e-13 max_i ||A||_F / dist_i.
    let dist = sys
        .poles()
        .unwrap()
        .iter()
        .map(|z| if ts.is_some() { 1.0 - z.norm() } else { -z.re })
        .fold(f64::INFINITY, f64::min);
    let tol = 1e-9 + 1e-13 * sys.a().norm_fro() / dist;
    // the gain at the reported peak frequency (evaluated independently) is the value: it is attained
    let at_peak = if got.peak_w_rad_s.is_infinite() {
        sysgen::singular_values(
            &(0..sys.noutputs())
                .map(|i| {
                    (0..sys.ninputs())
                        .map(|j| C64::new(sys.d()[(i, j)], 0.0))
                        .collect()
                })
                .collect::<Vec<_>>(),
        )[0]
    } else {
        sigma_max(sys, got.peak_w_rad_s, ts)
    };
    assert!(
        (at_peak - got.value).abs() <= tol * got.value,
        "{label}: σ_max at the peak {} is {at_peak}, value {} (sweep {truth} at {w_truth}, tol {tol:e})",
        got.peak_w_rad_s,
        got.value
    );
    // and no gain found by the sweep exceeds it: the sweep is a lower bound of the true norm
    let rel = (truth - got.value) / truth;
    assert!(
        rel <= tol,
        "{label}: hinfnorm {} at {} rad/s, sweep {truth} at {w_truth} rad/s (relative {rel:e})",
        got.value,
        got.peak_w_rad_s
    );
}

/// 300 continuous systems: SISO and MIMO (up to 3×3), n up to 20, poles over 4 decades with damping
/// down to 1e-3, D = 0 or not. Tolerance: relative 1e-9 against the refined sweep.
#[test]
fn hinf_continuous_against_sweep() {
    let mut r = Rng(0x154e_0001);
    for k in 0..300 {
        let n = 1 + r.below(20);
        let (m, p) = if k % 2 == 0 {
            (1, 1)
        } else {
            (1 + r.below(3), 1 + r.below(3))
        };
        let wd = r.chance(0.5);
        let sys = random_stable(&mut r, n, m, p, false, 4.0, wd);
        check_against_sweep(&sys, None, &format!("continuous case {k} (n {n}, {p}x{m})"));
    }
}

/// 150 discrete systems (ts = 0.01 and 1): radii up to 1 - 1e-3, D = 0 or not; relative 1e-9.
#[test]
fn hinf_discrete_against_sweep() {
    let mut r = Rng(0x154e_0002);
    for k in 0..150 {
        let n = 1 + r.below(20);
        let (m, p) = if k % 2 == 0 {
            (1, 1)
        } else {
            (1 + r.below(3), 1 + r.below(3))
        };
        let wd = r.chance(0.5);
        let sys = random_stable(&mut r, n, m, p, true, 0.0, wd);
        let ts = if k % 3 == 0 { 1.0 } else { 0.01 };
        check_against_sweep(
            &sys,
            Some(ts),
            &format!("discrete case {k} (n {n}, {p}x{m})"),
        );
    }
}

/// Unstable systems: the L∞ norm (sup over the axis), flagged as not stable; checked against the sweep.
#[test]
fn linf_of_unstable_systems() {
    let mut r = Rng(0x154e_0003);
    for k in 0..40 {
        let n = 2 + r.below(8);
        let wd = r.chance(0.5);
        let s = random_stable(&mut r, n, 1, 1, false, 2.0, wd);
        // mirror the poles into the right half-plane: A -> -A keeps |G(jw)| as a set (w -> -w, conj)
        let u = StateSpace::new(-s.a(), s.b().clone(), -s.c(), s.d().clone()).unwrap();
        let got = hinfnorm(&u, Sampling::Continuous).unwrap();
        assert!(!got.stable, "case {k}");
        let want = hinfnorm(&s, Sampling::Continuous).unwrap().value;
        let (truth, _) = sweep_truth(&u, None, 1500);
        assert!(
            (got.value - truth).abs() <= 1e-9 * truth,
            "case {k}: {} vs sweep {truth}",
            got.value
        );
        assert!(
            (got.value - want).abs() <= 1e-9 * want,
            "case {k}: {} vs mirrored {want}",
            got.value
        );
    }
}

/// Closed forms: the second-order resonance, a first-order lag with feedthrough, a pole on the axis.
#[test]
fn hinf_closed_forms() {
    for z in [0.7, 0.3, 0.1, 0.01, 1e-3] {
        for wn in [1e-3, 1.0, 1e3] {
            let a = Matrix::from_rows(&[[0.0, 1.0], [-wn * wn, -2.0 * z * wn]]).unwrap();
            let b = Matrix::from_rows(&[[0.0], [wn * wn]]).unwrap();
            let c = Matrix::from_rows(&[[1.0, 0.0]]).unwrap();
            let g = StateSpace::new(a, b, c, Matrix::zeros(1, 1)).unwrap();
            let n = hinfnorm(&g, Sampling::Continuous).unwrap();
            let (want, wp) = if z < 0.5f64.sqrt() {
                (
                    1.0 / (2.0 * z * (1.0 - z * z).sqrt()),
                    wn * (1.0 - 2.0 * z * z).sqrt(),
                )
            } else {
                (1.0, 0.0)
            };
            assert!(
                (n.value - want).abs() <= 1e-9 * want,
                "ζ {z} ωn {wn}: {} vs {want}",
                n.value
            );
            assert!(
                (n.peak_w_rad_s - wp).abs() <= 1e-4 * wn,
                "ζ {z} ωn {wn}: peak {}",
                n.peak_w_rad_s
            );
        }
    }
    // (s + 2)/(s + 1) = 1 + 1/(s + 1): peak 2 at w = 0
    let g = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![1.0]]).unwrap();
    let n = hinfnorm(&g, Sampling::Continuous).unwrap();
    assert!((n.value - 2.0).abs() < 1e-12 && n.peak_w_rad_s == 0.0);
    // (s + 1)/(s + 2) ... = 1 - 1/(s + 2): sup 1 as w -> ∞
    let g =
        StateSpace::from_rows(&[vec![-2.0]], &[vec![1.0]], &[vec![-1.0]], &[vec![1.0]]).unwrap();
    let n = hinfnorm(&g, Sampling::Continuous).unwrap();
    assert!(
        (n.value - 1.0).abs() < 1e-12 && n.peak_w_rad_s.is_infinite(),
        "{n:?}"
    );
    // an integrator: infinite, the pole at w = 0
    let g = StateSpace::from_rows(&[vec![0.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let n = hinfnorm(&g, Sampling::Continuous).unwrap();
    assert!(n.value.is_infinite() && n.peak_w_rad_s == 0.0 && !n.stable);
    // an undamped oscillator at 3 rad/s
    let g = StateSpace::from_rows(
        &[vec![0.0, 3.0], vec![-3.0, 0.0]],
        &[vec![0.0], vec![1.0]],
        &[vec![1.0, 0.0]],
        &[vec![0.0]],
    )
    .unwrap();
    let n = hinfnorm(&g, Sampling::Continuous).unwrap();
    assert!(n.value.is_infinite() && (n.peak_w_rad_s - 3.0).abs() < 1e-12);
    // discrete: a pole at z = 1 (a summator), and 1/(z - 0.5) with peak 2 at θ = 0
    let g = StateSpace::from_rows(&[vec![1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    assert!(
        hinfnorm(&g, Sampling::Discrete { ts: 0.1 })
            .unwrap()
            .value
            .is_infinite()
    );
    let g = StateSpace::from_rows(&[vec![0.5]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let n = hinfnorm(&g, Sampling::Discrete { ts: 0.1 }).unwrap();
    assert!(
        (n.value - 2.0).abs() < 1e-12 && n.peak_w_rad_s.abs() < 1e-6,
        "{n:?}"
    );
    // 1/(z + 0.5): peak 2 at θ = π, i.e. w = π/ts
    let g = StateSpace::from_rows(&[vec![-0.5]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let n = hinfnorm(&g, Sampling::Discrete { ts: 0.1 }).unwrap();
    assert!((n.value - 2.0).abs() < 1e-12, "{n:?}");
    assert!(
        (n.peak_w_rad_s - core::f64::consts::PI / 0.1).abs() < 1e-4,
        "{n:?}"
    );
}

/// `vec(P)` from the Kronecker form `(I ⊗ A + A ⊗ I) vec(P) = -vec(B B^T)`, by the crate's dense LU (not
/// the Schur-form solver under test).
fn gramian_kronecker(a: &Matrix, b: &Matrix) -> Matrix {
    let n = a.nrows();
    let k = Matrix::from_fn(n * n, n * n, |r, c| {
        let (i, j) = (r % n, r / n);
        let (k, l) = (c % n, c / n);
        (if j == l { a[(i, k)] } else { 0.0 }) + if i == k { a[(j, l)] } else { 0.0 }
    });
    let bb = b * &b.transpose();
    let rhs: Vec<f64> = (0..n * n).map(|r| -bb[(r % n, r / n)]).collect();
    let x = k.solve(&rhs, 1e-14).unwrap();
    Matrix::from_fn(n, n, |i, j| x[j * n + i])
}

/// H2, continuous: 200 systems (n ≤ 10, MIMO), against `sqrt(trace(C P C^T))` with `P` from the
/// Kronecker form; relative `1e-13 (1 + ||A||_F / d)` (`d` the distance of the nearest pole to the axis: the
/// equation's conditioning; 1e-12 for a well-conditioned system). D ≠ 0 gives ∞.
#[test]
fn h2_continuous_against_kronecker() {
    let mut r = Rng(0x154e_0004);
    for k in 0..200 {
        let n = 1 + r.below(10);
        let (m, p) = (1 + r.below(3), 1 + r.below(3));
        let sys = random_stable(&mut r, n, m, p, false, 3.0, false);
        let pk = gramian_kronecker(sys.a(), sys.b());
        let cpc = &(sys.c() * &pk) * &sys.c().transpose();
        let want = (0..p).map(|i| cpc[(i, i)]).sum::<f64>().sqrt();
        let got = h2norm(&sys, Sampling::Continuous).unwrap();
        // the Lyapunov equation's conditioning ~ ||A||_F / d, d the nearest pole's distance to the axis (both
        // the Kronecker reference and the Schur-form solver err in proportion); measured at most 0.11 of
        // this tolerance (case 116: d = 2.3e-4, ||A|| = 292)
        let dist = sys
            .poles()
            .unwrap()
            .iter()
            .map(|z| -z.re)
            .fold(f64::INFINITY, f64::min);
        let tol = 1e-13 * (1.0 + sys.a().norm_fro() / dist);
        assert!(
            (got - want).abs() <= tol * want,
            "case {k} (n {n}): {got} vs {want}"
        );
        let with_d = StateSpace::new(
            sys.a().clone(),
            sys.b().clone(),
            sys.c().clone(),
            &sys.d().clone() + &Matrix::from_fn(p, m, |_, _| 0.1),
        )
        .unwrap();
        assert_eq!(
            h2norm(&with_d, Sampling::Continuous).unwrap(),
            f64::INFINITY
        );
    }
    // ωn^2/(s^2 + 2 ζ ωn s + ωn^2): H2^2 = ωn/(4 ζ)
    for (z, wn) in [(0.5, 2.0), (0.01, 100.0), (2.0, 0.1)] {
        let a = Matrix::from_rows(&[[0.0, 1.0], [-wn * wn, -2.0 * z * wn]]).unwrap();
        let b = Matrix::from_rows(&[[0.0], [wn * wn]]).unwrap();
        let g = StateSpace::new(
            a,
            b,
            Matrix::from_rows(&[[1.0, 0.0]]).unwrap(),
            Matrix::zeros(1, 1),
        )
        .unwrap();
        let want = (wn / (4.0 * z)).sqrt();
        let got = h2norm(&g, Sampling::Continuous).unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "ζ {z}: {got} vs {want}");
    }
}

/// H2, discrete: 150 systems (radii ≤ 0.9 so the sum converges), against the impulse-response energy
/// `sqrt(sum_k ‖h_k‖_F^2)`, `h_0 = D`, `h_k = C A^{k-1} B`, summed until the terms vanish; relative 1e-9.
#[test]
fn h2_discrete_against_impulse_response() {
    let mut r = Rng(0x154e_0005);
    let mut done = 0;
    while done < 150 {
        let n = 1 + r.below(12);
        let (m, p) = (1 + r.below(3), 1 + r.below(3));
        let wd = r.chance(0.5);
        let sys = random_stable(&mut r, n, m, p, true, 0.0, wd);
        if sys.poles().unwrap().iter().any(|z| z.norm() > 0.9) {
            continue;
        }
        done += 1;
        let mut sum = sys.d().norm_fro().powi(2);
        let mut x = sys.b().clone(); // A^{k-1} B
        for _ in 0..20000 {
            let h = sys.c() * &x;
            let e = h.norm_fro().powi(2);
            sum += e;
            x = sys.a() * &x;
            if e <= 1e-300
                || (e < 1e-34 * sum && x.norm_fro() < 1e-17 * sys.b().norm_fro().max(1e-300))
            {
                break;
            }
        }
        let want = sum.sqrt();
        let got = h2norm(&sys, Sampling::Discrete { ts: 0.5 }).unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "case {done} (n {n}): {got} vs {want}"
        );
    }
}

fn mat(v: &serde_json::Value) -> Matrix {
    let rows = v.as_array().unwrap();
    let n = rows.len();
    let m = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    Matrix::from_fn(n, m, |i, j| rows[i][j].as_f64().unwrap())
}

/// python-control 0.10.2 with slycot (SLICOT AB13DD for linfnorm, tol 1e-12; norm(sys, 2)): 40 cases,
/// continuous and discrete; relative 1e-8 on the norms, the peak frequency to 1e-4 (relative) where the
/// peak is sharp enough to define it.
#[test]
fn matches_python_control() {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/norms_python_control.json")).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 40);
    for (k, c) in cases.iter().enumerate() {
        let sys = StateSpace::new(mat(&c["a"]), mat(&c["b"]), mat(&c["c"]), mat(&c["d"])).unwrap();
        let ts = c["ts"].as_f64().unwrap();
        let sampling = if ts > 0.0 {
            Sampling::Discrete { ts }
        } else {
            Sampling::Continuous
        };
        let h = hinfnorm(&sys, sampling).unwrap();
        let want = c["linfnorm"].as_f64().unwrap();
        let tsopt = (ts > 0.0).then_some(ts);
        if (h.value - want).abs() > 1e-8 * want {
            let (sw, ww) = sweep_truth(&sys, tsopt, 3000);
            let at = sigma_max(&sys, h.peak_w_rad_s, tsopt);
            panic!(
                "case {k}: {h:?} (σ there {at}) vs slycot {want} at {}; sweep {sw} at {ww}",
                c["linfnorm_peak_w"]
            );
        }
        assert!(
            (h.value - want).abs() <= 1e-8 * want,
            "case {k}: {} vs slycot {want}",
            h.value
        );
        let wp = c["linfnorm_peak_w"].as_f64().unwrap();
        // the same gain at both peak frequencies (a flat peak may be reported anywhere on it)
        if wp.is_finite() && h.peak_w_rad_s.is_finite() {
            let s_their = sigma_max(&sys, wp, tsopt);
            assert!(
                (s_their - h.value).abs() <= 1e-8 * want,
                "case {k}: σ at slycot's peak {wp}: {s_their}"
            );
        }
        match c["h2"].as_f64() {
            Some(want) => {
                let got = h2norm(&sys, sampling).unwrap();
                assert!(
                    (got - want).abs() <= 1e-8 * want,
                    "case {k}: H2 {got} vs {want}"
                );
            }
            None => assert_eq!(h2norm(&sys, sampling).unwrap(), f64::INFINITY, "case {k}"),
        }
    }
}

/// Bad input: an unstable system has no H2 norm (a named error); a bad sample time is the user's error.
#[test]
fn bad_input() {
    let u = StateSpace::from_rows(&[vec![1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let e = h2norm(&u, Sampling::Continuous).unwrap_err();
    assert!(
        matches!(e, Error::Unsupported(_)) && e.to_string().contains("pole"),
        "{e}"
    );
    let e = h2norm(&u, Sampling::Discrete { ts: 1.0 }).unwrap_err();
    assert!(matches!(e, Error::Unsupported(_)), "{e}");
    for ts in [0.0, -1.0, f64::NAN] {
        assert!(
            hinfnorm(&u, Sampling::Discrete { ts })
                .unwrap_err()
                .is_input_error()
        );
        assert!(
            h2norm(&u, Sampling::Discrete { ts })
                .unwrap_err()
                .is_input_error()
        );
    }
    // no states: the norm of D
    let s = StateSpace::new(
        Matrix::zeros(0, 0),
        Matrix::zeros(0, 2),
        Matrix::zeros(2, 0),
        Matrix::from_rows(&[[3.0, 0.0], [0.0, 4.0]]).unwrap(),
    )
    .unwrap();
    assert_eq!(hinfnorm(&s, Sampling::Continuous).unwrap().value, 4.0);
}
