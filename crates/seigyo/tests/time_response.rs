//! Time responses with exact delays against closed forms (relative error <= 1e-6 at every sample).
//!
//! The closed forms come from expanding the closed loop as a series in the delay operator,
//! `L/(1+L) = sum_k (-1)^(k+1) L^k`, whose terms invert term by term: for `1/(s (T s + 1)^m)` the inverse
//! is the Erlang distribution function `P_m(t/T) = 1 - e^{-t/T} sum_{j<m} (t/T)^j / j!`, shifted by the
//! term's delay (a finite sum on any bounded horizon). This is the method of steps written in closed form.

use seigyo::expr::parse;
use seigyo::time::{Response, step};

fn erlang_cdf(m: usize, x: f64) -> f64 {
    if x < 0.0 {
        return 0.0;
    }
    if m == 0 {
        return 1.0;
    }
    let mut term = 1.0;
    let mut sum = 1.0;
    for j in 1..m {
        term *= x / j as f64;
        sum += term;
    }
    1.0 - (-x).exp() * sum
}

fn check(r: &Response, want: impl Fn(f64) -> f64, tol: f64) {
    let scale = r.y.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    for (t, y) in r.t.iter().zip(r.y.iter()) {
        let w = want(*t);
        // relative error, with the response's own scale as the floor near zero crossings
        let err = (y - w).abs() / w.abs().max(1e-3 * scale);
        assert!(err <= tol, "t = {t}: {y} vs {w} (rel err {err:.2e})");
    }
}

/// `x'(t) = -x(t-1) + 1(t)` (seed 002 eq. 7 with a step input): `1/(s + e^{-s})`. Method of steps:
/// `x(t) = sum_{k=0}^{floor t} (-1)^k (t-k)^(k+1) / (k+1)!`.
#[test]
fn method_of_steps_for_x_dot_equals_minus_x_delayed() {
    let g = parse("1/(s + exp(-s))").unwrap();
    let r = step(&g, 6.0, 601).unwrap();
    check(
        &r,
        |t| {
            let mut s = 0.0;
            let mut k = 0;
            while (k as f64) <= t {
                let x = t - k as f64;
                let mut f = 1.0;
                for j in 1..=(k + 1) {
                    f *= x / j as f64;
                }
                s += if k % 2 == 0 { f } else { -f };
                k += 1;
            }
            s
        },
        1e-6,
    );
}

/// P control of a first-order-plus-delay plant over ten delay intervals:
/// `K e^{-Ls}/(Ts + 1 + K e^{-Ls})`, `y = sum_k (-1)^(k+1) K^k P_k((t - kL)/T)`.
#[test]
fn p_control_of_foptd_over_several_delay_intervals() {
    let (k, t_c, l): (f64, f64, f64) = (0.8, 1.0, 0.5);
    let g = parse(&format!("feedback({k}*exp(-{l}*s)/({t_c}*s+1))")).unwrap();
    let r = step(&g, 5.0, 1001).unwrap();
    check(
        &r,
        |t| {
            (1..=60)
                .map(|m| {
                    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
                    sign * k.powi(m as i32) * erlang_cdf(m, (t - m as f64 * l) / t_c)
                })
                .sum()
        },
        1e-6,
    );
}

/// A neutral loop (biproper loop with a delay: the jump at t = 0 comes back at every t = k tau):
/// `feedback(0.5 (s+2)/(s+1) e^{-0.3 s})`; `L^k/s = 0.5^k e^{-0.3 k s} sum_j C(k,j) / (s (s+1)^j)`.
#[test]
fn neutral_loop_with_propagating_jumps() {
    let g = parse("feedback(0.5*(s+2)/(s+1)*exp(-0.3*s))").unwrap();
    let r = step(&g, 3.0, 301).unwrap();
    let binom = |n: usize, k: usize| -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    };
    check(
        &r,
        |t| {
            let mut y = 0.0;
            for k in 1..=40usize {
                let d = 0.3 * k as f64;
                if t < d - 1e-12 {
                    break;
                }
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                let inner: f64 = (0..=k).map(|j| binom(k, j) * erlang_cdf(j, t - d)).sum();
                y += sign * 0.5f64.powi(k as i32) * inner;
            }
            y
        },
        1e-6,
    );
    // The samples at t = 0.3 k are right limits: the k-th jump is included.
    let i = r.t.iter().position(|t| (t - 0.3).abs() < 1e-12).unwrap();
    // the first jump is the loop's high-frequency gain 0.5 (s+2)/(s+1) -> 0.5
    assert!((r.y[i] - 0.5).abs() < 1e-9, "{}", r.y[i]);
    assert!(r.y[i - 1].abs() < 1e-12);
}

/// Two different delays in one loop: `feedback(e^{-0.3 s}/(s+1), 0.5 e^{-0.2 s})`,
/// `y = sum_k (-0.5)^k P_{k+1}(t - 0.3 (k+1) - 0.2 k)`; and a parallel sum of two delayed lags.
#[test]
fn several_delays() {
    let g = parse("feedback(exp(-0.3*s)/(s+1), 0.5*exp(-0.2*s))").unwrap();
    let r = step(&g, 6.0, 777).unwrap();
    check(
        &r,
        |t| {
            (0..40)
                .map(|k| {
                    (-0.5f64).powi(k)
                        * erlang_cdf(k as usize + 1, t - 0.3 * (k + 1) as f64 - 0.2 * k as f64)
                })
                .sum()
        },
        1e-6,
    );
    let g = parse("exp(-0.3*s)/(s+1) + 0.5*exp(-0.7*s)/(s+2)").unwrap();
    let r = step(&g, 4.0, 333).unwrap();
    check(
        &r,
        |t| erlang_cdf(1, t - 0.3) + 0.25 * erlang_cdf(1, 2.0 * (t - 0.7)),
        1e-6,
    );
}

/// The output grid does not have to align with the delays, and the dense interpolant between samples is as
/// accurate as the samples.
#[test]
fn dense_output_between_samples() {
    let g = parse("exp(-0.123*s)/(0.5*s+1)").unwrap();
    let r = step(&g, 2.0, 37).unwrap();
    for i in 0..200 {
        let t = 2.0 * i as f64 / 199.0;
        let want = if t < 0.123 {
            0.0
        } else {
            1.0 - (-(t - 0.123) / 0.5).exp()
        };
        assert!(
            (r.eval(t) - want).abs() < 1e-6,
            "t={t}: {} vs {want}",
            r.eval(t)
        );
    }
}

#[test]
fn improper_models_are_refused() {
    let e = step(&parse("s + 1").unwrap(), 1.0, 10)
        .unwrap_err()
        .to_string();
    assert!(e.contains("impulse"), "{e}");
    assert!(step(&parse("1/(s+1)").unwrap(), 0.0, 10).is_err());
    assert!(step(&parse("1/(s+1)").unwrap(), 1.0, 1).is_err());
}
