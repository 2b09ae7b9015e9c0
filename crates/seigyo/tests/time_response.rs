//! Time responses with exact delays against closed forms (relative error <= 1e-6 at every sample).
//!
//! The closed forms come from expanding the closed loop as a series in the delay operator,
//! `L/(1+L) = sum_k (-1)^(k+1) L^k`, whose terms invert term by term: for `1/(s (T s + 1)^m)` the inverse
//! is the Erlang distribution function `P_m(t/T) = 1 - e^{-t/T} sum_{j<m} (t/T)^j / j!`, shifted by the
//! term's delay (a finite sum on any bounded horizon). This is the method of steps written in closed form.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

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
    // a zero horizon and a single point: malformed requests (input errors)
    let e = step(&parse("1/(s+1)").unwrap(), 0.0, 10)
        .map(|_| ())
        .unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
    let e = step(&parse("1/(s+1)").unwrap(), 1.0, 1)
        .map(|_| ())
        .unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
}

// ---------------------------------------------------------------------------------------------------------
// Step metrics (issue 13, items 6 and 14): closed forms, whatever the horizon.
// ---------------------------------------------------------------------------------------------------------

use seigyo::time::{LoopInput, StepInfo, StepOptions, StepRequest, loop_step};

fn info(e: &str, t_final: Option<f64>) -> StepInfo {
    StepRequest::new(&parse(e).unwrap())
        .horizon(t_final)
        .points(1000)
        .run()
        .unwrap()
        .info
}

fn close(what: &str, got: Option<f64>, want: f64, rel: f64) {
    let g = got.unwrap_or_else(|| panic!("{what}: missing (want {want})"));
    assert!(
        (g - want).abs() <= rel * want.abs().max(1e-300),
        "{what}: {g} vs {want} (rel {:.2e})",
        (g - want) / want
    );
}

/// A lag 1000x faster than its horizon: `y = 1 - e^{-t/T}`, `T = 1e-8`: rise `T ln 9`, settling
/// `T ln 50`, no overshoot (was 1408 % and a rise 2.5x too short: the fast transient fell inside one step).
#[test]
fn stiff_lag_metrics_on_a_long_horizon() {
    let t = 1e-8;
    let i = info("1/(1e-8*s+1)", Some(1.0));
    close("rise", i.rise_time, t * 9f64.ln(), 1e-6);
    close("settling", i.settling_time, t * 50f64.ln(), 1e-6);
    assert!(i.overshoot_pct.unwrap() < 1e-6, "{:?}", i.overshoot_pct);
    // IAE = T (1 - e^{-1/T}) = T; the simulation's accuracy (1e-9 of the peak, here a ~1e-11 offset of the
    // settled output from the exponential of a step of 2e5 time constants) integrates over the 1 s horizon
    let iae = i.iae.unwrap();
    assert!((iae - t).abs() <= 1e-10, "iae {iae} vs {t}");
}

/// `e^{-0.1 s}/(s+1)` on a horizon of 1e6 s: rise `ln 9` (was 2.1959), IAE `L + tau = 1.1` (was 1.09918),
/// settling `L + ln 50`, ISE `L + tau/2`.
#[test]
fn delayed_lag_metrics_on_a_huge_horizon() {
    let i = info("exp(-0.1*s)/(s+1)", Some(1e6));
    close("rise", i.rise_time, 9f64.ln(), 1e-7);
    close("settling", i.settling_time, 0.1 + 50f64.ln(), 1e-7);
    close("iae", i.iae, 1.1, 1e-7);
    close("ise", i.ise, 0.6, 1e-7);
}

/// Biproper models, measured from `y(0-) = 0` as MATLAB's `stepinfo` does for a model (`yinit = 0`):
/// `(2s+1)/(s+1)`: `y = 1 + e^{-t}`, `y(0+) = 2`: overshoot 100 %, peak 2 at t = 0, rise 0, settling `ln 50`;
/// `(0.5s+1)/(s+1)`: `y = 1 - 0.5 e^{-t}`: rise from t = 0 to `ln 5`, settling `ln 25`, no overshoot.
#[test]
fn biproper_models_measured_from_rest() {
    let i = info("(2*s+1)/(s+1)", Some(20.0));
    close("overshoot", i.overshoot_pct, 100.0, 1e-9);
    close("peak", i.peak, 2.0, 1e-9);
    assert_eq!(i.peak_time, Some(0.0));
    assert_eq!(i.rise_time, Some(0.0));
    close("settling", i.settling_time, 50f64.ln(), 1e-7);
    let i = info("(0.5*s+1)/(s+1)", Some(20.0));
    close("rise", i.rise_time, 5f64.ln(), 1e-7);
    close("settling", i.settling_time, 25f64.ln(), 1e-7);
    assert_eq!(i.overshoot_pct, Some(0.0));
    assert_eq!(i.undershoot_pct, Some(0.0));
}

/// `(1-s)/(s^2+s+1)`: `y = 1 - e^{-t/2} (cos(wd t) + sqrt3 sin(wd t))`, `wd = sqrt3/2`; `y' = 0` where
/// `tan(wd t) = 1/sqrt3`, i.e. `t* = pi/(3 sqrt3)`, and `y(t*) = 1 - sqrt3 e^{-t*/2}`: undershoot
/// 28.0187 % (was read off the nodes: 28.0104 %).
#[test]
fn undershoot_refined_like_the_peak() {
    let ts = std::f64::consts::PI / (3.0 * 3f64.sqrt());
    let want = 100.0 * (3f64.sqrt() * (-ts / 2.0).exp() - 1.0);
    for h in [None, Some(30.0), Some(300.0)] {
        let i = info("(-s+1)/(s^2+s+1)", h);
        close("undershoot", i.undershoot_pct, want, 1e-7);
    }
}

/// Disturbance step of `G = 1/(s+1)` under `C = 2 (s+1)/s`: `y = G/(1+CG) = s/((s+1)(s+2))` per unit step,
/// `y(t) = e^{-t} - e^{-2t}`; the error is `e = -y` (reference 0), so over the horizon `H`:
/// `IAE = (1 - e^{-H}) - (1 - e^{-2H})/2`, `ISE = 1/2 (1-e^{-2H}) - 2/3 (1-e^{-3H}) + 1/4 (1-e^{-4H})`,
/// `ITAE = q(1) - q(2)` with `q(a) = (1 - e^{-aH}(1 + aH))/a^2`. (Was measured against 1: ~H - IAE.) The
/// horizon comes from the loop's dynamics (7/1 s), not doubled for a response that "never settles".
#[test]
fn disturbance_integrals_against_zero() {
    let g = parse("1/(s+1)").unwrap();
    let c = parse("2*(s+1)/s").unwrap();
    let d = loop_step(
        &g,
        &c,
        LoopInput::InputDisturbance,
        None,
        1000,
        &StepOptions::default(),
    )
    .unwrap();
    let i = &d.output.info;
    let h = i.horizon_s;
    assert!(h <= 10.0, "horizon {h}");
    let ex = |a: f64| 1.0 - (-a * h).exp();
    let q = |a: f64| (1.0 - (-a * h).exp() * (1.0 + a * h)) / (a * a);
    close("iae", i.iae, ex(1.0) - ex(2.0) / 2.0, 1e-8);
    close(
        "ise",
        i.ise,
        ex(2.0) / 2.0 - 2.0 * ex(3.0) / 3.0 + ex(4.0) / 4.0,
        1e-8,
    );
    close("itae", i.itae, q(1.0) - q(2.0), 1e-8);
    assert_eq!(i.reference, 0.0);
    // peak 1/4 at ln 2; settling: e^{-t} - e^{-2t} = 0.02/4 on the way down
    close("peak", i.peak, 0.25, 1e-9);
    close("peak time", i.peak_time, 2f64.ln(), 1e-6);
    let x = (1.0 + (1.0f64 - 4.0 * 0.005).sqrt()) / 2.0; // e^{-t} root of x - x^2 = 0.005, larger root
    let ts = -(1.0 - x).ln();
    let ts = ts.max(-x.ln());
    close("settling", i.settling_time, ts, 1e-7);
}
