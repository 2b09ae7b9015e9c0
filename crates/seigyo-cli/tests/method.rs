//! `seigyo method NAME --plant EXPR KEY=VALUE...`: the core's design methods by name. The command holds no
//! list of methods or parameters of its own, so the tests check it against the core: the names it accepts are
//! `MethodKind::NAMES`, and its JSON is the core's `Method::design` result for the same table, value for value.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::process::{Command, Output};

use seigyo::design::{Context, Method, MethodKind};
use serde_json::{Value, json};

fn seigyo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(args)
        .output()
        .expect("run seigyo")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Equal JSON, numbers to 2 ulp: serde_json's default float parser (without its `float_roundtrip` feature)
/// may read the CLI's shortest round-trip decimals one ulp off.
fn same(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            assert!(
                (x - y).abs() <= 2.0 * f64::EPSILON * x.abs().max(y.abs()),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (k, (p, q)) in x.iter().zip(y).enumerate() {
                same(p, q, &format!("{at}[{k}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            let kx: Vec<_> = x.keys().collect();
            let ky: Vec<_> = y.keys().collect();
            assert_eq!(kx, ky, "{at}: keys");
            for (k, v) in x {
                same(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// Every method of the core is a value of the command, and nothing else is.
#[test]
fn the_methods_are_the_core_table() {
    let o = seigyo(&["method", "--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let help = String::from_utf8_lossy(&o.stdout);
    let line = help
        .lines()
        .find(|l| l.contains("possible values"))
        .expect("the help lists the possible values");
    for name in MethodKind::NAMES {
        assert!(line.contains(name), "{name} missing from {line}");
    }
    let listed = line.split(':').nth(1).expect("a list").split(',').count();
    assert_eq!(listed, MethodKind::NAMES.len(), "{line}");
}

/// The lead-lag design (a method that was added to the core with no CLI code): the command's JSON is the
/// core's result for the same parameters, and the loop it reports meets the specification it was given
/// (phase margin 50 deg at the crossover 1 rad/s of 1/(s(s+1)), checked on the JSON's own numbers).
#[test]
fn lead_lag_is_the_cores_design() {
    let o = seigyo(&[
        "--json",
        "method",
        "lead-lag",
        "--plant",
        "1/(s*(s+1))",
        "wc_rad_s=1",
        "pm_deg=50",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let g: seigyo::Tf = "1/(s*(s+1))".parse().expect("plant");
    let m: Method =
        serde_json::from_value(json!({"method": "lead-lag", "wc_rad_s": 1.0, "pm_deg": 50.0}))
            .expect("the table");
    let want = serde_json::to_value(m.design("lead-lag", &Context::new(&g)).expect("design"))
        .expect("serialise");
    same(&got, &want, "");
    let pm = got["phase_margin_deg"].as_f64().expect("a phase margin");
    assert!((pm - 50.0).abs() < 1e-6, "PM {pm}");
    assert_eq!(got["method"], "lead-lag");
    assert_eq!(got["closed_loop_stable"], true);
}

/// A value is JSON where it parses as JSON, else text: `rule=zn-step` is the rule's name, `kp=...` numbers.
#[test]
fn values_are_json_or_text() {
    let o = seigyo(&[
        "--json",
        "method",
        "tune",
        "--plant",
        "exp(-s)/(s+1)",
        "rule=zn-step",
        "form=pi",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    // Ziegler–Nichols step-response PI for K = T = L = 1 (1942 table): Kp = 0.9 T/(K L), Ti = L/0.3
    let kp = got["design"]["kp"].as_f64().expect("kp");
    let ki = got["design"]["ki"].as_f64().expect("ki");
    assert!(
        (kp - 0.9).abs() < 1e-12 && (ki - 0.27).abs() < 1e-12,
        "{kp} {ki}"
    );
}

/// Mistakes in the parameters are bad input (exit 2) and name the key; a design the method cannot make is a
/// computation without an answer (exit 1).
#[test]
fn errors_name_the_key_and_their_kind() {
    let plant = "1/(s*(s+1))";
    for (params, code, needle) in [
        (vec!["wc_rad_s=1", "pm_deg=50", "bogus=3"], 2, "`bogus`"),
        (vec!["wc_rad_s=abc", "pm_deg=50"], 2, "`wc_rad_s`"),
        (vec!["wc_rad_s=1"], 2, "`pm_deg`"),
        (vec!["pm_deg"], 2, "KEY=VALUE"),
        (vec!["wc_rad_s=1", "wc_rad_s=2", "pm_deg=50"], 2, "twice"),
        (vec!["method=pid"], 2, "`method`"),
    ] {
        let mut args = vec!["method", "lead-lag", "--plant", plant];
        args.extend(params.iter());
        let o = seigyo(&args);
        assert_eq!(o.status.code(), Some(code), "{params:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{params:?}: {}", stderr(&o));
    }
    // 1/(s(s+1)^2) at 3 rad/s has phase -90 - 2 atan 3 = -233.1 deg: PM 50 needs 103.1 deg of lead
    let o = seigyo(&[
        "method",
        "lead-lag",
        "--plant",
        "1/(s*(s+1)^2)",
        "wc_rad_s=3",
        "pm_deg=50",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("103.1 deg"), "{}", stderr(&o));
    let o = seigyo(&["method", "no-such", "--plant", plant]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
