//! Issue 13 items 3, 5 and 11 end to end: Routh, several delays, discretization.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::process::Command;

fn seigyo(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(args)
        .output()
        .expect("run seigyo");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["--json"];
    a.extend_from_slice(args);
    let (code, out, err) = seigyo(&a);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// `(s+2)(s^2+1)^2`: ±j each twice (4 axis roots), no RHP root, one LHP root.
#[test]
fn routh_nested_zero_rows() {
    let v = json(&["routh", "1 2 2 4 1 2"]);
    assert_eq!(v["imaginary_axis_roots"].as_array().unwrap().len(), 4);
    assert_eq!(v["rhp_roots"], 0);
    assert_eq!(v["lhp_roots"], 1);
    assert_eq!(v["stable"], false);
    // 1e308 (s^2 + s + 1) is stable (roots -1/2 ± j sqrt(3)/2).
    let v = json(&["routh", "1e308 1e308 1e308"]);
    assert_eq!(v["stable"], true);
}

/// `(exp(-s)+exp(-2*s))/(s+1)` is shown with both delays (it printed `0/(s + 1)`).
#[test]
fn model_with_two_numerator_delays() {
    let (code, out, err) = seigyo(&["model", "(exp(-s)+exp(-2*s))/(s+1)"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("exp(-1*s) + exp(-2*s)"), "{out}");
    assert!(!out.contains("0/(s + 1)"), "{out}");
}

/// c2d of `1/(s+1)+exp(-s)/(s+2)` (it returned `H(z) = 0`): zoh gives a nonzero H with DC gain
/// 1 + 1/2 = 1.5 (ZOH keeps the DC gain); tustin is refused with exit 2.
#[test]
fn c2d_of_two_branches() {
    let v = json(&["c2d", "1/(s+1)+exp(-s)/(s+2)", "--ts", "0.1"]);
    let num: Vec<f64> = v["num"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let den: Vec<f64> = v["den"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let ev = |c: &[f64]| c.iter().fold(0.0, |a, x| a * 1.0 + x);
    assert!(
        (ev(&num) / ev(&den) - 1.5).abs() < 1e-12,
        "{num:?} / {den:?}"
    );
    let (code, _, err) = seigyo(&[
        "c2d",
        "1/(s+1)+exp(-s)/(s+2)",
        "--ts",
        "0.1",
        "--method",
        "tustin",
    ]);
    assert_eq!(code, 2, "{err}");
}

/// A prewarp frequency at pi/Ts is refused (exit 2); d2c --json keeps the sample delay: z^-3 at
/// Ts = 0.1 is a delay of 0.3 s; step --ts refuses options it would ignore.
#[test]
fn discretization_cli() {
    let (code, _, err) = seigyo(&[
        "c2d",
        "1/(s+1)",
        "--ts",
        "0.1",
        "--method",
        "prewarp",
        "--prewarp-rad-s",
        "31.42",
    ]);
    assert_eq!(code, 2, "{err}");
    let v = json(&["d2c", "0.5/(z^4-0.5*z^3)", "--ts", "0.1", "--method", "zoh"]);
    assert!((v["delay_s"].as_f64().unwrap() - 0.3).abs() < 1e-12, "{v}");
    for extra in [
        vec!["--controller", "2"],
        vec!["--t-final", "5"],
        vec!["--settling-band", "0.05"],
    ] {
        let mut a = vec!["step", "0.5/(z-0.5)", "--ts", "0.1"];
        a.extend(extra.iter().copied());
        let (code, _, err) = seigyo(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains("does not take"), "{err}");
    }
}
