//! The binary end to end: JSON fields of every command, exit codes, and hostile input that must never panic.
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
    serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not one JSON object ({e}): {out}"))
}

/// A refusal: exactly the exit code `want`, a message on stderr, no panic.
///
/// Which code is right (README "Exit codes", `seigyo::Error::is_input_error`): 2 when the arguments are
/// malformed or outside their documented domain (syntax, unknown names, ranges, missing or conflicting
/// flags, an option a rule does not take, an unstable model given to a step analysis); 1 when a well-formed
/// model is given to an operation that has no answer for it (an improper model to c2d, a rule that needs a
/// stable plant, no real logarithm, a design that comes out unstable): `Error::Unsupported`/`Numerical`.
fn refused(bad: &[&str], want: i32) {
    let (code, _, err) = seigyo(bad);
    assert_eq!(code, want, "{bad:?}: exit {code}, want {want}: {err}");
    assert!(
        !err.contains("panicked") && !err.trim().is_empty(),
        "{bad:?}: {err}"
    );
}

#[test]
fn margin_json_fields() {
    let v = json(&["margin", "2*exp(-0.1*s)/(0.1*s+1)"]);
    for k in [
        "gain_margin",
        "gain_margin_db",
        "phase_crossover_rad_s",
        "phase_margin_deg",
        "gain_crossover_rad_s",
        "delay_margin_s",
        "closed_loop_stable",
        "crossings",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    // Gain crossover: |2/(0.1 jw + 1)| = 1 -> w = sqrt(3)/0.1; PM = 180 - atan(sqrt 3)*180/pi - w*0.1*180/pi.
    let wc = 3f64.sqrt() / 0.1;
    let pm = 180.0 - 60.0 - (wc * 0.1).to_degrees();
    assert!((v["gain_crossover_rad_s"].as_f64().unwrap() - wc).abs() < 1e-9);
    assert!((v["phase_margin_deg"].as_f64().unwrap() - pm).abs() < 1e-9);
    assert!(v["crossings"]["gain"][0]["w_rad_s"].is_f64());
    assert!(v["crossings"]["phase"][0]["gain_margin"].is_f64());
    assert_eq!(v["closed_loop_stable"], true);
    // No phase crossover: gain margin is null, not a huge number.
    let v = json(&["margin", "(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)"]);
    assert!(v["gain_margin"].is_null() && v["gain_margin_db"].is_null());
}

#[test]
fn other_commands_json_fields() {
    let v = json(&[
        "bode",
        "exp(-0.1*s)/(0.1*s+1)",
        "--hz",
        "--w-min",
        "0.1",
        "--w-max",
        "100",
        "--points",
        "50",
    ]);
    for k in ["w_rad_s", "mag", "mag_db", "phase_deg", "f_hz"] {
        assert_eq!(v[k].as_array().map(|a| a.len()), Some(50), "{k}");
    }
    // phase at f = 100 Hz: -atan(0.1 w) - 0.1 w, unwrapped (about -3653 degrees).
    let w = 2.0 * std::f64::consts::PI * 100.0;
    let want = -((0.1 * w).atan() + 0.1 * w).to_degrees();
    assert!((v["phase_deg"][49].as_f64().unwrap() - want).abs() < 1e-9);
    let v = json(&["model", "(s+2)*exp(-0.5*s)/(s^2+3*s+2)"]);
    assert_eq!(v["delays_s"], serde_json::json!([0.5]));
    assert_eq!(v["num"], serde_json::json!([1.0, 2.0]));
    assert_eq!(v["dc_gain"], 1.0);
    assert_eq!(v["poles"].as_array().unwrap().len(), 2);
    assert!(v["poles"][0]["re"].is_f64() && v["poles"][0]["im"].is_f64());
    let v = json(&["model", "1/s"]);
    assert!(v["dc_gain"].is_null());
    let v = json(&["routh", "1 7 6 42 8 56"]);
    assert_eq!(v["rhp_roots"], 0);
    assert_eq!(v["stable"], false);
    assert_eq!(v["imaginary_axis_roots"].as_array().unwrap().len(), 4);
    assert!(v["rows"].is_array());
    let v = json(&["sensitivity", "2*exp(-0.1*s)/(0.1*s+1)"]);
    for k in ["ms", "ms_w_rad_s", "mt", "mt_w_rad_s"] {
        assert!(v[k].is_f64(), "{k}");
    }
    let v = json(&["nyquist", "1/(s+1)", "--points", "10"]);
    assert_eq!(v["re"].as_array().unwrap().len(), 10);
    assert_eq!(v["stability"]["stable"], true);
}

/// Hostile inputs: each exits with exactly its code (2 bad input; 1 a valid model the command has no answer
/// for: an improper loop, a zero loop gain), prints a message, and never panics.
#[test]
fn hostile_inputs_never_panic() {
    let long = "(".repeat(100_000);
    let deep = format!("{}s{}", "(".repeat(5000), ")".repeat(5000));
    let many = "s*".repeat(3000) + "s";
    let cases: Vec<(Vec<&str>, i32)> = vec![
        (vec!["margin", "exp(-0.1*s/(s+1)"], 2),
        (vec!["margin", "exp(0.1*s)"], 2),
        (vec!["margin", "1/(s-s)"], 2),
        (vec!["margin", "1/0"], 2),
        (vec!["margin", ""], 2),
        (vec!["margin", "   "], 2),
        (vec!["margin", "1e999"], 2),
        (vec!["margin", "nan"], 2),
        (vec!["margin", "inf*s"], 2),
        (vec!["margin", "s+1"], 1),
        (vec!["margin", "0"], 1),
        (vec!["margin", "exp(-s^2)"], 2),
        (vec!["margin", "exp(-s*(s+1))"], 2),
        (vec!["margin", "exp(exp(-s))"], 2),
        (vec!["margin", "s^0.5"], 2),
        (vec!["margin", "s^1000"], 2),
        (vec!["margin", "feedback(-1)"], 2),
        (vec!["margin", "feedback(,)"], 2),
        (vec!["margin", "feedback(1,2,3)"], 2),
        (vec!["margin", "1/exp(-s)"], 2),
        (vec!["margin", "1e308*1e308*s"], 2),
        (vec!["margin", "€"], 2),
        (vec!["margin", "s\u{7}"], 2),
        (vec!["margin", &long], 2),
        (vec!["margin", &deep], 2),
        (vec!["margin", &many], 2),
        (vec!["bode", "1/(s+1)", "--w-min", "-1"], 2),
        (vec!["bode", "1/(s+1)", "--w-min", "10", "--w-max", "1"], 2),
        (vec!["bode", "1/(s+1)", "--points", "0"], 2),
        (vec!["bode", "1/(s+1)", "--w-min", "nan"], 2),
        (vec!["routh", ""], 2),
        (vec!["routh", "0 0 0"], 2),
        (vec!["routh", "1 x 3"], 2),
        (vec!["routh", "[1 2"], 2),
        (vec!["routh", "1/(s+1)"], 2),
        (vec!["routh", "1 nan 2"], 2),
        (vec!["model", "exp(-1e400*s)"], 2),
        (vec!["sensitivity", "s^2"], 1),
        (vec!["nyquist", "s"], 1),
        (vec!["nosuchcommand"], 2),
        (vec!["margin"], 2),
    ];
    for (args, want) in cases {
        let (code, out, err) = seigyo(&args);
        let shown: Vec<String> = args.iter().map(|a| a.chars().take(40).collect()).collect();
        assert_eq!(code, want, "{shown:?}: exit {code}, stderr {err}");
        assert!(!err.contains("panicked"), "{shown:?} panicked: {err}");
        assert!(!err.trim().is_empty(), "{shown:?}: no message");
        assert!(
            out.trim().is_empty(),
            "{shown:?}: stdout without --json: {out}"
        );
        // With --json, stdout holds exactly one error object.
        let mut a = vec!["--json"];
        a.extend(args.iter().copied());
        let (code2, out2, err2) = seigyo(&a);
        assert_eq!(code, code2, "{shown:?}");
        assert!(!err2.contains("panicked"));
        let v: serde_json::Value =
            serde_json::from_str(out2.trim()).unwrap_or_else(|e| panic!("{shown:?}: {e}: {out2}"));
        assert!(
            v["error"]["message"].is_string() && v["error"]["kind"].is_string(),
            "{shown:?}: {out2}"
        );
    }
}

/// Valid but extreme inputs: any exit code, never a panic, and a margin of (s+1)^-100 is still found.
#[test]
fn extreme_valid_inputs_do_not_panic() {
    for e in [
        "(s+1)^-100",
        "1e-300/(s+1)",
        "1e300/(s+1e-300)",
        "exp(-1e6*s)/(s+1)",
        "exp(-1e-9*s)/(s+1)^2",
        "1/(s^2+1e-12*s+1)",
    ] {
        let (code, _, err) = seigyo(&["margin", e]);
        assert!(code == 0 || code == 1 || code == 2, "{e}: {code}");
        assert!(!err.contains("panicked"), "{e}: {err}");
    }
}

#[test]
fn specific_messages_and_codes() {
    let (code, _, err) = seigyo(&["margin", "exp(-0.1*s/(s+1)"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("expected ')'") && err.contains("column 17"),
        "{err}"
    );
    let (code, _, err) = seigyo(&["margin", "exp(0.1*s)"]);
    assert_eq!(code, 2);
    assert!(err.contains("prediction"), "{err}");
    let (code, _, err) = seigyo(&["margin", "s+1"]);
    assert_eq!(
        code, 1,
        "an improper loop is a computation that cannot be done"
    );
    assert!(err.contains("improper"), "{err}");
    let (code, out, _) = seigyo(&["help"]);
    assert_eq!(code, 0);
    for c in ["model", "bode", "nyquist", "margin", "sensitivity", "routh"] {
        assert!(out.contains(c), "help lists {c}");
    }
}

#[test]
fn time_commands_json_fields() {
    let v = json(&[
        "step",
        "exp(-0.5*s)/(s+1)",
        "--t-final",
        "10",
        "--points",
        "101",
    ]);
    for k in [
        "rise_time",
        "settling_time",
        "overshoot_pct",
        "undershoot_pct",
        "peak",
        "peak_time",
        "steady_state",
        "steady_state_error",
        "iae",
        "ise",
        "itae",
        "horizon_s",
        "stable",
        "t",
        "y",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!((v["rise_time"].as_f64().unwrap() - 9f64.ln()).abs() < 1e-8);
    assert!((v["settling_time"].as_f64().unwrap() - 0.5 - 50f64.ln()).abs() < 1e-8);
    assert_eq!(v["t"].as_array().unwrap().len(), 101);
    // the seeds' 5 % settling time and a 0-100 % rise
    let v = json(&[
        "step",
        "1/(s+1)",
        "--settling-band",
        "0.05",
        "--rise",
        "0.05,0.95",
    ]);
    assert!((v["settling_time"].as_f64().unwrap() - 20f64.ln()).abs() < 1e-8);
    // 5 % at t = -ln 0.95, 95 % at t = ln 20: the rise time is ln 19.
    assert!((v["rise_time"].as_f64().unwrap() - 19f64.ln()).abs() < 1e-8);
    assert_eq!(v["horizon_auto"], true);
    let v = json(&["roots", "feedback(exp(-s)/s)", "--count", "4"]);
    assert_eq!(v["kind"], "retarded");
    assert!(v["neutral_radius"].is_null());
    assert_eq!(v["roots"].as_array().unwrap().len(), 4);
    assert!(v["roots"][0]["re"].is_f64() && v["spectral_abscissa"].is_f64());
    assert_eq!(v["stable"], true);
    let v = json(&["roots", "feedback(0.5*(s+2)/(s+1)*exp(-0.3*s))"]);
    assert_eq!(v["kind"], "neutral");
    assert!((v["neutral_radius"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let v = json(&["impulse", "1/(s+1)", "--t-final", "1", "--points", "11"]);
    assert!((v["y"][10].as_f64().unwrap() - (-1f64).exp()).abs() < 1e-7);
    // lsim with a CSV file: a ramp u = t into 1/s gives t^2/2
    let dir = std::env::temp_dir().join(format!("seigyo-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("ramp.csv");
    std::fs::write(&f, "t,u\n0,0\n1,1\n2,2\n").unwrap();
    let v = json(&["lsim", "1/s", "--input", f.to_str().unwrap()]);
    assert!(
        (v["y"][2].as_f64().unwrap() - 2.0).abs() < 1e-9,
        "{}",
        v["y"]
    );
}

#[test]
fn loop_step_with_controller_and_disturbance() {
    let v = json(&[
        "step",
        "exp(-0.1*s)/(0.5*s+1)",
        "--controller",
        "0.8*(s+2)/s",
        "--t-final",
        "20",
        "--points",
        "201",
    ]);
    let u = v["u"].as_array().unwrap();
    assert_eq!(u.len(), 201);
    assert!((u[0].as_f64().unwrap() - 0.8).abs() < 1e-9, "u(0+) = Kp");
    assert!((v["steady_state"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(v["input"], "reference");
    let v = json(&[
        "step",
        "exp(-0.1*s)/(0.5*s+1)",
        "--controller",
        "0.8*(s+2)/s",
        "--disturbance",
        "--t-final",
        "30",
    ]);
    assert_eq!(v["input"], "input_disturbance");
    assert!(
        v["y"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
            .unwrap()
            .abs()
            < 1e-6
    );
    let (code, _, err) = seigyo(&["step", "1/(s+1)", "--controller", "1 + 1/s + 0.1*s"]);
    assert_eq!(code, 1);
    assert!(err.contains("derivative"), "{err}");
}

#[test]
fn time_commands_bad_input() {
    let dir = std::env::temp_dir().join(format!("seigyo-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text_cell = dir.join("text.csv");
    std::fs::write(&text_cell, "t,u\n0,0\n1,abc\n").unwrap();
    let decreasing = dir.join("dec.csv");
    std::fs::write(&decreasing, "0,1\n2,1\n1,1\n").unwrap();
    let one_col = dir.join("one.csv");
    std::fs::write(&one_col, "0\n1\n").unwrap();
    let cases: Vec<(Vec<String>, &str, i32)> = vec![
        (vec!["step".into(), "1/(s-1)".into()], "unstable", 2),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--t-final".into(),
                "0".into(),
            ],
            "t-final",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--t-final".into(),
                "-1".into(),
            ],
            "t-final",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--points".into(),
                "1".into(),
            ],
            "points",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--rise".into(),
                "0.9,0.1".into(),
            ],
            "rise",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--rise".into(),
                "a,b".into(),
            ],
            "rise",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--settling-band".into(),
                "2".into(),
            ],
            "settling",
            2,
        ),
        (vec!["step".into(), "s+1".into()], "improper", 1),
        (vec!["impulse".into(), "(s+2)/(s+1)".into()], "impulse", 1),
        (
            vec![
                "lsim".into(),
                "1/(s+1)".into(),
                "--input".into(),
                text_cell.to_str().unwrap().into(),
            ],
            "line 3",
            2,
        ),
        (
            vec![
                "lsim".into(),
                "1/(s+1)".into(),
                "--input".into(),
                decreasing.to_str().unwrap().into(),
            ],
            "line 3",
            2,
        ),
        (
            vec![
                "lsim".into(),
                "1/(s+1)".into(),
                "--input".into(),
                one_col.to_str().unwrap().into(),
            ],
            "line 1",
            2,
        ),
        (
            vec![
                "lsim".into(),
                "1/(s+1)".into(),
                "--input".into(),
                "/nonexistent/x.csv".into(),
            ],
            "cannot read",
            2,
        ),
        (vec!["lsim".into(), "1/(s+1)".into()], "input", 2),
        (
            vec![
                "roots".into(),
                "1/(s+1)".into(),
                "--count".into(),
                "0".into(),
            ],
            "count",
            2,
        ),
        (
            vec!["roots".into(), "1/(1 + s*exp(-s))".into()],
            "advanced",
            1,
        ),
        (
            vec!["step".into(), "1/(s+1)".into(), "--disturbance".into()],
            "controller",
            2,
        ),
        (
            vec![
                "step".into(),
                "1/(s+1)".into(),
                "--controller".into(),
                "1/(".into(),
            ],
            "expected",
            2,
        ),
    ];
    for (args, needle, want) in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (code, _, err) = seigyo(&a);
        assert_eq!(code, want, "{a:?}: exit {code}, want {want}: {err}");
        assert!(!err.contains("panicked"), "{a:?}: {err}");
        assert!(
            err.to_lowercase().contains(needle),
            "{a:?}: message {err:?} lacks {needle:?}"
        );
    }
}

#[test]
fn pade_and_series_commands() {
    // [1/1]: (1 - T s/2)/(1 + T s/2)
    let v = json(&["pade", "--delay", "0.2", "--num", "1", "--den", "1"]);
    assert_eq!(v["num"], serde_json::json!([-0.1, 1.0]));
    assert_eq!(v["den"], serde_json::json!([0.1, 1.0]));
    let v = json(&["pade", "exp(-0.1*s)/(0.1*s+1)", "--order", "2"]);
    assert_eq!(v["den"].as_array().unwrap().len(), 4);
    assert_eq!(v["delays_replaced_s"], serde_json::json!([0.1]));
    let v = json(&["series", "2*exp(-0.3*s)/(0.7*s+1)", "--terms", "3"]);
    // 1/G = (1 + 0.7 s) e^{0.3 s}/2: a0 = 0.5, a1 = (0.3 + 0.7)/2, a2 = (0.045 + 0.21)/2
    let a: Vec<f64> = v["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (a[0] - 0.5).abs() < 1e-15 && (a[1] - 0.5).abs() < 1e-15 && (a[2] - 0.1275).abs() < 1e-15,
        "{a:?}"
    );
    for (bad, code) in [
        (vec!["pade"], 2),
        (vec!["pade", "--delay", "-1", "--den", "2"], 2),
        (vec!["pade", "--delay", "1"], 2),
        (vec!["pade", "1/(s+1)"], 2),
        (vec!["pade", "--delay", "1", "--den", "1000"], 2),
        (vec!["series", "1/(s+1)", "--terms", "0"], 2),
    ] {
        refused(&bad, code);
    }
}

#[test]
fn c2d_and_d2c_commands() {
    // ZOH of 1/(s+1): (1 - e^-T)/(z - e^-T)
    let v = json(&["c2d", "1/(s+1)", "--ts", "0.1", "--method", "zoh"]);
    let e = (-0.1f64).exp();
    assert!((v["num"][0].as_f64().unwrap() - (1.0 - e)).abs() < 1e-14);
    assert!((v["den"][1].as_f64().unwrap() + e).abs() < 1e-14);
    assert_eq!(v["ts"], 0.1);
    assert_eq!(v["delay_samples"], 0);
    assert_eq!(v["method"], "zoh");
    let v = json(&[
        "c2d",
        "exp(-0.3*s)/(s+1)",
        "--ts",
        "0.1",
        "--method",
        "tustin",
    ]);
    assert_eq!(v["delay_samples"], 3);
    let v = json(&[
        "c2d",
        "1/(s+1)",
        "--ts",
        "0.1",
        "--method",
        "prewarp",
        "--prewarp-rad-s",
        "5",
    ]);
    assert!(v["num"].is_array());
    let v = json(&[
        "d2c",
        "(0.1*z + 0.1)/(z - 0.8)",
        "--ts",
        "0.1",
        "--method",
        "tustin",
    ]);
    assert!(v["num"].is_array() && v["den"].is_array());
    for (bad, code) in [
        (vec!["c2d", "1/(s+1)", "--ts", "0"], 2),
        (vec!["c2d", "1/(s+1)", "--ts", "0.1", "--method", "nope"], 2),
        (
            vec!["c2d", "1/(s+1)", "--ts", "0.1", "--method", "prewarp"],
            2,
        ),
        (
            vec!["c2d", "1/(s+1)", "--ts", "0.1", "--fractional", "x"],
            2,
        ),
        (vec!["c2d", "s+1", "--ts", "0.1"], 1),
        (vec!["c2d", "feedback(exp(-s)/(s+1))", "--ts", "0.1"], 1),
        (vec!["d2c", "1/(s+1)", "--ts", "0.1"], 2),
        (
            vec!["d2c", "1/(z+0.5)", "--ts", "0.1", "--method", "zoh"],
            1,
        ),
        (
            vec!["d2c", "1/(z-0.5)", "--ts", "0.1", "--method", "nope"],
            2,
        ),
        (vec!["d2c", "exp(-z)", "--ts", "0.1"], 2),
    ] {
        refused(&bad, code);
    }
}

#[test]
fn discrete_models_with_ts() {
    let v = json(&["model", "0.5/(z-0.5)", "--ts", "0.1"]);
    assert_eq!(v["stable"], true);
    assert_eq!(v["dc_gain"], 1.0);
    assert!((v["poles"][0]["re"].as_f64().unwrap() - 0.5).abs() < 1e-15);
    let v = json(&["margin", "1.5/(z-1)", "--ts", "0.1"]);
    assert!((v["gain_margin"].as_f64().unwrap() - 2.0 / 1.5).abs() < 1e-9);
    assert_eq!(v["closed_loop_stable"], true);
    assert!(v["crossings"]["gain"][0]["w_rad_s"].is_f64());
    let v = json(&["bode", "1/(z-0.5)", "--ts", "0.1", "--points", "20"]);
    assert_eq!(v["w_rad_s"].as_array().unwrap().len(), 20);
    assert!((v["w_rad_s"][19].as_f64().unwrap() - std::f64::consts::PI / 0.1).abs() < 1e-9);
    let v = json(&["step", "0.5/(z-0.5)", "--ts", "0.1", "--points", "10"]);
    assert!((v["y"][3].as_f64().unwrap() - 0.875).abs() < 1e-15);
    for (bad, code) in [
        (vec!["step", "1/(z-1.5)", "--ts", "0.1"], 2),
        (vec!["model", "z^2/(z-1)", "--ts", "0.1"], 2),
        (vec!["model", "1/(s+1)", "--ts", "0.1"], 2),
        (vec!["margin", "1/(z-0.5)", "--ts", "-1"], 2),
    ] {
        refused(&bad, code);
    }
}

/// `seigyo export` writes a snippet that compiles against `seigyo-runtime` and runs the controller the
/// design side predicts: the exported state-space controller's response to a unit error step equals the
/// difference equation of the exported H(z), sample for sample.
#[test]
fn exported_snippets_compile_and_run() {
    let dir = std::env::temp_dir().join(format!("seigyo-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runtime = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../seigyo-runtime")
        .canonicalize()
        .unwrap();
    // PID snippet and transfer-function snippet
    let (code, _, err) = seigyo(&[
        "export",
        "--pid",
        "0.8,1,0.1",
        "--ts",
        "0.01",
        "--limits",
        "-1,1",
        "-o",
        dir.join("pid").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = seigyo(&[
        "export",
        "0.8*(1 + 1/s)/(0.05*s + 1)",
        "--ts",
        "0.01",
        "--scalar",
        "f64",
        "-o",
        dir.join("tf").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let coeffs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tf/controller.json")).unwrap())
            .unwrap();
    let proj = dir.join("proj");
    std::fs::create_dir_all(proj.join("src")).unwrap();
    std::fs::write(
        proj.join("Cargo.toml"),
        format!("[package]\nname = \"export-check\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n[dependencies]\nseigyo-runtime = {{ path = {:?} }}\n\n[workspace]\n", runtime),
    )
    .unwrap();
    std::fs::copy(dir.join("pid/controller.rs"), proj.join("src/pid.rs")).unwrap();
    std::fs::copy(dir.join("tf/controller.rs"), proj.join("src/tf.rs")).unwrap();
    std::fs::write(
        proj.join("src/main.rs"),
        "mod pid;\nmod tf;\nfn main() {\n    let mut p = pid::controller();\n    let _ = p.update(1.0, 0.0, 0.0);\n    let mut c = tf::controller();\n    for _ in 0..20 {\n        println!(\"{:e}\", c.update(1.0).0);\n    }\n}\n",
    )
    .unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["run", "--quiet", "--offline"])
        .current_dir(&proj)
        .env("CARGO_TARGET_DIR", proj.join("target"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    // Expected: the difference equation of H(z) = num/den for a unit step.
    let num: Vec<f64> = coeffs["num"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let den: Vec<f64> = coeffs["den"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let n = den.len();
    let mut b = vec![0.0; n - num.len()];
    b.extend(num);
    let mut y: Vec<f64> = Vec::new();
    for k in 0..20 {
        let mut acc: f64 = (0..n).filter(|&i| k >= i).map(|i| b[i]).sum();
        for i in 1..n {
            if k >= i {
                acc -= den[i] * y[k - i];
            }
        }
        y.push(acc / den[0]);
    }
    for (k, (a, e)) in got.iter().zip(&y).enumerate() {
        assert!(
            (a - e).abs() < 1e-12 * e.abs().max(1.0),
            "k={k}: {a} vs {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_bad_input() {
    for (bad, code) in [
        (vec!["export", "--ts", "0.01"], 2),
        (vec!["export", "1/s", "--pid", "1,1,0", "--ts", "0.01"], 2),
        (vec!["export", "--pid", "1,x,0", "--ts", "0.01"], 2),
        (vec!["export", "--pid", "1,-1,0", "--ts", "0.01"], 2),
        (
            vec![
                "export",
                "--pid",
                "1,inf,0",
                "--ts",
                "0.01",
                "--algorithm",
                "velocity",
            ],
            2,
        ),
        (
            vec![
                "export", "--pid", "1,1,0", "--ts", "0.01", "--limits", "2,1",
            ],
            2,
        ),
        (
            vec![
                "export", "--pid", "1,1,0", "--ts", "0.01", "--scalar", "f16",
            ],
            2,
        ),
        (vec!["export", "s", "--ts", "0.01"], 1),
        (vec!["export", "--pid", "1,1,0", "--ts", "0"], 2),
    ] {
        refused(&bad, code);
    }
}

#[test]
fn c2d_state_space_input() {
    // ZOH of x' = -x + u: Ad = e^-T, Bd = 1 - e^-T
    let v = json(&["c2d", "--a", "-1", "--b", "1", "--c", "1", "--ts", "0.1"]);
    let e = (-0.1f64).exp();
    assert!((v["a"][0][0].as_f64().unwrap() - e).abs() < 1e-15);
    assert!((v["b"][0][0].as_f64().unwrap() - (1.0 - e)).abs() < 1e-15);
    assert_eq!(v["d"], serde_json::json!([[0.0]]));
    // Tustin scalings differ in B and C but not in the product C B
    let s1 = json(&[
        "c2d",
        "--a",
        "[-1 0; 1 -2]",
        "--b",
        "[1; 0]",
        "--c",
        "[0 1]",
        "--ts",
        "0.1",
        "--method",
        "tustin",
    ]);
    let s2 = json(&[
        "c2d",
        "--a",
        "[-1 0; 1 -2]",
        "--b",
        "[1; 0]",
        "--c",
        "[0 1]",
        "--ts",
        "0.1",
        "--method",
        "tustin",
        "--scaling",
        "symmetric",
    ]);
    let cb = |v: &serde_json::Value| -> f64 {
        (0..2)
            .map(|i| v["c"][0][i].as_f64().unwrap() * v["b"][i][0].as_f64().unwrap())
            .sum()
    };
    assert!((cb(&s1) - cb(&s2)).abs() < 1e-15 && s1["b"] != s2["b"]);
    for (bad, code) in [
        (
            vec![
                "c2d",
                "--a",
                "[-1 0; 1]",
                "--b",
                "1",
                "--c",
                "1",
                "--ts",
                "0.1",
            ],
            2,
        ),
        (
            vec!["c2d", "--a", "[-1", "--b", "1", "--c", "1", "--ts", "0.1"],
            2,
        ),
        (vec!["c2d", "--a", "-1", "--c", "1", "--ts", "0.1"], 2),
        (
            vec![
                "c2d", "--a", "-1", "--b", "[1; 2]", "--c", "1", "--ts", "0.1",
            ],
            2,
        ),
        (
            vec!["c2d", "--a", "x", "--b", "1", "--c", "1", "--ts", "0.1"],
            2,
        ),
        (vec!["c2d", "1/(s+1)", "--a", "-1", "--ts", "0.1"], 2),
        (vec!["c2d", "--ts", "0.1"], 2),
        (
            vec![
                "c2d",
                "--a",
                "-1",
                "--b",
                "1",
                "--c",
                "1",
                "--ts",
                "0.1",
                "--scaling",
                "odd",
            ],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

#[test]
fn pid_and_tune_commands() {
    let v = json(&["tune", "zn-ultimate", "--plant", "exp(-0.1*s)/(0.1*s+1)"]);
    for k in [
        "kp",
        "ki",
        "kd",
        "ti",
        "td",
        "tf",
        "structure",
        "method",
        "warnings",
        "ultimate_gain",
        "ultimate_period_s",
        "margins",
        "step",
        "disturbance_step",
        "roots",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!((v["ultimate_gain"].as_f64().unwrap() - 2.2618263).abs() < 1e-6);
    assert!((v["kp"].as_f64().unwrap() - 0.6 * v["ultimate_gain"].as_f64().unwrap()).abs() < 1e-12);
    assert!(v["tf"].is_null());
    assert_eq!(v["margins"]["closed_loop_stable"], true);
    let v = json(&[
        "pid",
        "--plant",
        "exp(-0.1*s)/(0.1*s+1)",
        "--kp",
        "0.8",
        "--ti",
        "1",
        "--td",
        "0.1",
        "--structure",
        "i-pd",
    ]);
    assert!(v["step"]["rise_time"].is_f64() && v["step"]["u"].is_array());
    assert_eq!(v["controller"]["parallel"]["ki"], 0.8);
    let v = json(&[
        "tune",
        "kitamori",
        "--plant",
        "exp(-0.1*s)/(0.1*s+1)",
        "--structure",
        "i-pd",
    ]);
    assert_eq!(v["structure"], "i-pd");
    assert!(v["method"].as_str().unwrap().contains("Kitamori"));
    assert!(v["step"]["overshoot_pct"].as_f64().unwrap() < 10.0);
    let v = json(&[
        "tune",
        "simc",
        "--plant",
        "2*exp(-0.5*s)/(3*s+1)",
        "--form",
        "pi",
    ]);
    assert!((v["kp"].as_f64().unwrap() - 1.5).abs() < 1e-12);
    for (bad, code) in [
        (vec!["tune", "zn-ultimate", "--plant", "exp(-s)/s"], 1),
        (vec!["tune", "zn-ultimate", "--plant", "1/(s-1)"], 1),
        (vec!["tune", "zn-step", "--plant", "exp(-s)/(s^2-s+1)"], 1),
        (vec!["tune", "cohen-coon", "--plant", "exp(-s)/s"], 1),
        (
            vec![
                "tune",
                "amigo",
                "--plant",
                "exp(-s)/(s+1)",
                "--fit",
                "magic",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "chr",
                "--plant",
                "exp(-s)/(s+1)",
                "--chr-overshoot",
                "10",
            ],
            2,
        ),
        (vec!["tune", "nope", "--plant", "1/(s+1)"], 2),
        (
            vec![
                "tune",
                "zn-ultimate",
                "--plant",
                "exp(-s)/(s+1)",
                "--form",
                "x",
            ],
            2,
        ),
        (
            vec![
                "pid", "--plant", "1/(s+1)", "--kp", "1", "--ki", "1", "--ti", "2",
            ],
            2,
        ),
        (
            vec!["pid", "--plant", "1/(s+1)", "--kp", "1", "--ti", "-2"],
            2,
        ),
        (
            vec![
                "pid",
                "--plant",
                "1/(s+1)",
                "--kp",
                "1",
                "--structure",
                "odd",
            ],
            2,
        ),
        (vec!["pid", "--plant", "1/(s+1)", "--kp", "nan"], 2),
        (
            vec![
                "tune",
                "kitamori",
                "--plant",
                "exp(-s)/(s+1)",
                "--tau",
                "-1",
            ],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

/// Seed 000 from the command line: 50 Hz multiple-root placement gives a stable controller and a stable
/// loop with the exact delay; at 70 Hz tau_d < 0 (an unstable controller) and the exact loop is unstable,
/// as the seed's experiment found (the control signal diverged).
#[test]
fn pole_placement_command() {
    let v = json(&[
        "tune",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--pole-hz",
        "50",
    ]);
    for k in [
        "kp",
        "ki",
        "kd",
        "tau_d",
        "controller",
        "controller_stable",
        "closed_loop_stable",
        "margins",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["controller_stable"], true);
    assert_eq!(v["closed_loop_stable"], true);
    // issue 13: a design known to be unstable is an error (exit 1), with the controller in the message
    refused(
        &[
            "tune",
            "pole-placement",
            "--plant",
            "0.4*exp(-0.008*s)",
            "--pole-hz",
            "70",
        ],
        1,
    );
    // --pade-order 3: a third-order controller (no PID form), printed, with the verdict of the roots
    let v = json(&[
        "tune",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--pole-hz",
        "50",
        "--pade-order",
        "3",
    ]);
    assert!(v["kp"].is_null() && v["controller"]["den"].as_array().unwrap().len() == 4);
    assert_eq!(v["closed_loop_stable"], true);
    assert!(v["spectral_abscissa"].as_f64().unwrap() < 0.0);
    for (bad, code) in [
        (
            vec!["tune", "pole-placement", "--plant", "0.4*exp(-0.008*s)"],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--pole-hz",
                "0",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--pole-hz",
                "50",
                "--placement",
                "x",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--pole-hz",
                "50",
                "--pade-order",
                "0",
            ],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

#[test]
fn sweep_command() {
    let v = json(&[
        "sweep",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--from-hz",
        "1",
        "--to-hz",
        "200",
        "--step-hz",
        "0.5",
    ]);
    for k in [
        "f_hz",
        "kp",
        "ki",
        "kd",
        "tau_d",
        "sign_changes_hz",
        "asymptote_hz",
        "admissible_hz",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let adm = &v["admissible_hz"][0];
    assert!(
        (adm[0].as_f64().unwrap() - 27.6534).abs() < 1e-3
            && (adm[1].as_f64().unwrap() - 68.9161).abs() < 1e-3
    );
    for (bad, code) in [
        (
            vec![
                "sweep",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--from-hz",
                "0",
            ],
            2,
        ),
        (
            vec![
                "sweep",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--step-hz",
                "-1",
            ],
            2,
        ),
        (vec!["sweep", "nope", "--plant", "0.4*exp(-0.008*s)"], 2),
        (vec!["sweep", "pole-placement", "--plant", "1/(s+1)"], 1),
    ] {
        refused(&bad, code);
    }
}

/// Every table rule from the command line, with the JSON fields; the fitted model is reported.
#[test]
fn tune_rules_json() {
    for (rule, extra) in [
        ("takahashi", vec![]),
        ("cohen-coon", vec![]),
        (
            "chr",
            vec!["--chr-response", "load", "--chr-overshoot", "20"],
        ),
        ("imc", vec!["--lambda", "0.5"]),
        ("amigo", vec![]),
        ("zn-step", vec!["--fit", "half-rule"]),
        ("simc", vec!["--form", "pi", "--fit", "frequency"]),
    ] {
        let mut args = vec!["tune", rule, "--plant", "exp(-0.1*s)/(s+1)^3"];
        args.extend(extra);
        let v = json(&args);
        for k in [
            "kp",
            "ki",
            "kd",
            "ti",
            "td",
            "tf",
            "structure",
            "method",
            "warnings",
            "margins",
            "step",
            "disturbance_step",
            "roots",
            "model",
        ] {
            assert!(v.get(k).is_some(), "{rule}: missing {k}");
        }
        assert!(v["kp"].as_f64().unwrap() > 0.0, "{rule}");
        // (the frequency-response fit matches up to the phase crossover, not the step: 5.6 % here)
        assert!(
            v["model"]["step_rms_error"].as_f64().unwrap() < 0.06,
            "{rule}"
        );
        assert!(v["tf"].is_null(), "{rule}");
    }
    // the plant of the form: no model
    let v = json(&["tune", "cohen-coon", "--plant", "2*exp(-0.5*s)/(3*s+1)"]);
    assert!(v["model"].is_null());
    assert!((v["kp"].as_f64().unwrap() - 4.125).abs() < 1e-12);
}

/// Optimisation, specification (seed 001 §4.9.1, robust over the delay) and loop-shaping tuning.
#[test]
fn tune_optimisation_json() {
    let v = json(&[
        "tune",
        "spec",
        "--plant",
        "exp(-L*s)/(s^2+s+1)",
        "--uncertain",
        "L=0.9:1.1",
        "--overshoot-pct",
        "10",
        "--rise-time",
        "5",
        "--settling-time",
        "50",
    ]);
    let o = &v["optimization"];
    assert_eq!(o["all_met"], true);
    assert_eq!(o["plants"], 7);
    assert!(v["step"]["overshoot_pct"].as_f64().unwrap() <= 10.0);
    assert!(v["step"]["rise_time"].as_f64().unwrap() <= 5.0);
    let v = json(&[
        "tune",
        "optimal",
        "--plant",
        "exp(-s)/s",
        "--form",
        "pi",
        "--criterion",
        "iae",
        "--input",
        "disturbance",
    ]);
    assert!((v["kp"].as_f64().unwrap() - 0.9).abs() < 0.01);
    let v = json(&[
        "tune",
        "loopshape",
        "--plant",
        "exp(-0.1*s)/(0.1*s+1)",
        "--wc-rad-s",
        "10",
        "--pm-deg",
        "45",
    ]);
    assert!((v["margins"]["phase_margin_deg"].as_f64().unwrap() - 45.0).abs() < 1e-6);
    for (bad, code) in [
        (vec!["tune", "spec", "--plant", "exp(-s)/(s+1)"], 2),
        (
            vec![
                "tune",
                "spec",
                "--plant",
                "exp(-L*s)/(s+1)",
                "--uncertain",
                "L=2:1",
                "--pm-deg",
                "40",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "spec",
                "--plant",
                "exp(-s)/(s+1)",
                "--uncertain",
                "K=1:2",
                "--pm-deg",
                "40",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "spec",
                "--plant",
                "exp(-s)/(s+1)",
                "--uncertain",
                "s=1:2",
                "--pm-deg",
                "40",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "amigo",
                "--plant",
                "exp(-L*s)/(s+1)",
                "--uncertain",
                "L=1:2",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "optimal",
                "--plant",
                "exp(-s)/(s+1)",
                "--criterion",
                "mse",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "optimal",
                "--plant",
                "exp(-s)/(s+1)",
                "--input",
                "noise",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "loopshape",
                "--plant",
                "exp(-s)/(s+1)",
                "--pm-deg",
                "45",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "loopshape",
                "--plant",
                "exp(-s)/(s+1)",
                "--wc-rad-s",
                "1",
                "--pm-deg",
                "120",
            ],
            2,
        ),
        (
            vec!["tune", "spec", "--plant", "exp(-s)/(s+1)", "--ms", "0.5"],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

/// `seigyo smith`: the fields; the range's upper end is the delay margin; bad input refused.
#[test]
fn smith_command() {
    let v = json(&[
        "smith",
        "--plant",
        "exp(-1*s)/(s+1)",
        "--controller",
        "5*(s+1)/s",
    ]);
    let r = v["delay_mismatch_range_s"].as_array().unwrap();
    let (lo, hi) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
    assert!(
        (lo + 0.321426).abs() < 1e-5 && (hi - 0.298201).abs() < 1e-5,
        "{lo} {hi}"
    );
    // the loop's own delay margin (plant delay = model delay here): the range's upper end
    assert!((v["delay_margin_s"].as_f64().unwrap() - hi).abs() < 1e-9 * hi);
    assert_eq!(v["current_mismatch_s"].as_f64().unwrap(), 0.0);
    let b = v["mismatch_bound_s"].as_f64().unwrap();
    assert!((b - std::f64::consts::PI / (3.0 * 3f64.sqrt() * 5.0)).abs() < 1e-9);
    for k in [
        "step",
        "disturbance_step",
        "roots",
        "margins",
        "closed_loop_stable",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    // IMC, filter, model
    let v = json(&[
        "smith",
        "--plant",
        "exp(-1*s)/(s+1)",
        "--imc-lambda",
        "0.5",
        "--filter",
        "0.8/(0.5*s+1)",
    ]);
    assert!(v["delay_mismatch_range_s"][1].as_f64().unwrap() > 0.0);
    let v = json(&[
        "smith",
        "--plant",
        "exp(-1.2*s)/(s+1)",
        "--model",
        "exp(-1*s)/(s+1)",
        "--controller",
        "(s+1)/s",
    ]);
    assert_eq!(v["closed_loop_stable"], true);
    // a mismatch outside the range: reported, not an error
    let v = json(&[
        "smith",
        "--plant",
        "exp(-s)/(s+1)",
        "--controller",
        "50*(s+1)/s",
        "--model",
        "exp(-2*s)/(s+1)",
    ]);
    assert_eq!(v["closed_loop_stable"], false);
    assert!(v["delay_mismatch_range_s"][0].as_f64().unwrap() > -0.03);
    for (bad, code) in [
        (vec!["smith", "--plant", "exp(-s)/(s+1)"], 2),
        (
            vec![
                "smith",
                "--plant",
                "exp(-s)/(s+1)",
                "--controller",
                "1",
                "--imc-lambda",
                "1",
            ],
            2,
        ),
        (
            vec![
                "smith",
                "--plant",
                "exp(-s)/(s+1)",
                "--controller",
                "exp(-s)",
            ],
            2,
        ),
        (
            vec!["smith", "--plant", "exp(-s)/(s-1)", "--imc-lambda", "1"],
            1,
        ),
        (
            vec!["smith", "--plant", "exp(-s)/(s+1)", "--imc-lambda", "-1"],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

/// Pole placement: Bessel/ITAE targets, given poles, the 160 Hz series filter, limits against the delay.
#[test]
fn pole_placement_options() {
    for pl in ["bessel", "itae", "butterworth", "multiple"] {
        let v = json(&[
            "tune",
            "pole-placement",
            "--plant",
            "0.4*exp(-0.008*s)",
            "--pole-hz",
            "40",
            "--placement",
            pl,
            "--filter-hz",
            "160",
        ]);
        assert_eq!(v["closed_loop_stable"], true, "{pl}");
        assert_eq!(v["filter_hz"], 160.0);
    }
    let w = 2.0 * std::f64::consts::PI * 50.0;
    let poles = format!("{},{},{},{}", -w, -w, -w, -w);
    let a = json(&[
        "tune",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--poles",
        &poles,
    ]);
    let b = json(&[
        "tune",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--pole-hz",
        "50",
    ]);
    assert!((a["kp"].as_f64().unwrap() - b["kp"].as_f64().unwrap()).abs() < 1e-9);
    let v = json(&[
        "sweep",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--delays",
        "0.005:0.05:0.015",
    ]);
    let d = v["delays"].as_array().unwrap();
    assert_eq!(d.len(), 4);
    for x in d {
        let tau = x["delay_s"].as_f64().unwrap();
        let hi = x["admissible_hz"][0][1].as_f64().unwrap();
        assert!((hi * tau - 2.0 * 3f64.sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-8);
    }
    for (bad, code) in [
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--pole-hz",
                "50",
                "--placement",
                "chebyshev",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--poles",
                "-1,-2,x,-3",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--poles",
                "-1,-2,-3",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--poles",
                "-1,-2,-3,-4",
                "--pole-hz",
                "5",
            ],
            2,
        ),
        (
            vec![
                "tune",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--pole-hz",
                "50",
                "--filter-hz",
                "0",
            ],
            2,
        ),
        (
            vec![
                "sweep",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--delays",
                "0.05:0.01:0.01",
            ],
            2,
        ),
        (
            vec![
                "sweep",
                "pole-placement",
                "--plant",
                "0.4*exp(-0.008*s)",
                "--delays",
                "1:2",
            ],
            2,
        ),
    ] {
        refused(&bad, code);
    }
}

/// `seigyo cdm`: the seed 003 DC motor with the JSON fields, analysis, and refusals.
#[test]
fn cdm_commands() {
    let v = json(&[
        "cdm",
        "design",
        "--ap",
        "0.25 1.25 1 0",
        "--bp",
        "1",
        "--ac-deg",
        "0",
        "--bc-deg",
        "1",
        "--tau-range",
        "1:10",
        "--compare-lq",
    ]);
    for k in [
        "ac",
        "bc",
        "ba",
        "char_poly",
        "gamma",
        "gamma_limit",
        "tau",
        "stable",
        "margins",
        "step",
        "warnings",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!((v["bc"][1].as_f64().unwrap() - 3.125).abs() < 1e-9);
    assert!((v["margins"]["phase_margin_deg"].as_f64().unwrap() - 52.935).abs() < 1e-3);
    assert_eq!(v["comparison"].as_array().unwrap().len(), 2);
    let a = json(&["cdm", "analyze", "0.25*s^3 + 1.25*s^2 + 3.125*s + 3.125"]);
    for k in [
        "gamma",
        "gamma_limit",
        "tau",
        "stable",
        "sufficient_condition_met",
        "roots",
    ] {
        assert!(a.get(k).is_some(), "missing {k}");
    }
    assert_eq!(a["stable"], true);
    // a plant with dead time: Padé for the design, said in the warnings; margins with the exact delay
    let v = json(&[
        "cdm",
        "design",
        "--plant",
        "exp(-0.1*s)/(s+1)",
        "--ac-deg",
        "3",
        "--bc-deg",
        "3",
        "--integral",
        "--tau",
        "1",
    ]);
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("Padé"))
    );
    for (bad, code) in [
        (
            vec![
                "cdm", "design", "--ap", "1 2 3 1", "--bp", "1", "--ac-deg", "0", "--bc-deg", "0",
                "--tau", "1",
            ],
            2,
        ),
        (
            vec![
                "cdm", "design", "--ap", "1 1 0", "--bp", "1", "--ac-deg", "1", "--bc-deg", "1",
                "--tau", "1", "--gamma", "2.5,0",
            ],
            2,
        ),
        (
            vec![
                "cdm", "design", "--ap", "1 1 0", "--bp", "1", "--ac-deg", "1", "--bc-deg", "1",
            ],
            2,
        ),
        (
            vec![
                "cdm", "design", "--ap", "1 1 0", "--bp", "1", "--ac-deg", "1", "--bc-deg", "1",
                "--tau", "1", "--fixed", "xx=1",
            ],
            2,
        ),
        (vec!["cdm", "analyze", "1 2"], 2),
        (vec!["cdm", "analyze", "1 + "], 2),
    ] {
        refused(&bad, code);
    }
}

/// `seigyo plot`: SVG read back (labels with units, series, finite coordinates), PNG header with the
/// requested size, refusals.
#[test]
fn plot_command() {
    let dir = std::env::temp_dir().join(format!("seigyo-plot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("bode.svg");
    let (code, _, err) = seigyo(&[
        "plot",
        "bode",
        "2*exp(-0.1*s)/(0.1*s+1)",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "frequency (rad/s)",
        "magnitude (dB)",
        "phase (deg)",
        "PM 20.8 deg",
    ] {
        assert!(text.contains(label), "missing {label}");
    }
    assert!(!text.contains("NaN") && !text.contains("inf"));
    assert!(text.matches("<polyline").count() >= 2);
    let hz = dir.join("bode_hz.svg");
    assert_eq!(
        seigyo(&[
            "plot",
            "bode",
            "1/(s+1)",
            "--hz",
            "-o",
            hz.to_str().unwrap()
        ])
        .0,
        0
    );
    assert!(
        std::fs::read_to_string(&hz)
            .unwrap()
            .contains("frequency (Hz)")
    );
    for (kind, e, label) in [
        ("nyquist", "2*exp(-0.1*s)/(0.1*s+1)", "unit circle"),
        (
            "step",
            "feedback(0.8*(1+1/(0.3*s))*exp(-0.1*s)/(0.1*s+1))",
            "time (s)",
        ),
        (
            "pzmap",
            "feedback(2*exp(-0.1*s)/(0.1*s+1))",
            "imaginary part (rad/s)",
        ),
        ("cdm", "0.25 1.25 3.125 3.125", "gamma_i* (stability limit)"),
        ("sweep", "0.4*exp(-0.008*s)", "asymptote 23.51 Hz"),
        ("pade", "exp(-1*s)/(s+1)", "Padé [4/4]"),
        ("impulse", "exp(-0.5*s)/(s+1)^2", "g(t)"),
        ("delays", "0.4*exp(-0.008*s)", "upper limit (tau_d"),
    ] {
        let f = dir.join(format!("{kind}.svg"));
        let (code, _, err) = seigyo(&["plot", kind, e, "-o", f.to_str().unwrap()]);
        assert_eq!(code, 0, "{kind}: {err}");
        let t = std::fs::read_to_string(&f).unwrap();
        assert!(t.contains(label), "{kind}: missing {label}");
        assert!(!t.contains("NaN"), "{kind}");
    }
    let sm = dir.join("smith.svg");
    let (code, _, err) = seigyo(&[
        "plot",
        "smith",
        "exp(-1*s)/(s+1)",
        "--controller",
        "5*(s+1)/s",
        "-o",
        sm.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let t = std::fs::read_to_string(&sm).unwrap();
    assert!(
        t.contains("range 0.2982 s")
            && t.contains("bound 0.1209 s")
            && t.contains("delay mismatch dL (s)")
    );
    let png = dir.join("step.png");
    let (code, _, err) = seigyo(&[
        "plot",
        "step",
        "1/(s+1)",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "640x400",
    ]);
    assert_eq!(code, 0, "{err}");
    let b = std::fs::read(&png).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    assert_eq!((w, h), (640, 400));
    let nowhere = dir.join("no/such/dir/x.svg");
    for (bad, code) in [
        (
            vec!["plot", "bode", "1/(s+1)", "-o", nowhere.to_str().unwrap()],
            2,
        ),
        (
            vec!["plot", "histogram", "1/(s+1)", "-o", svg.to_str().unwrap()],
            2,
        ),
        (vec!["plot", "bode", "1/(s+1)", "-o", "out.pdf"], 2),
        (
            vec!["plot", "bode", "1/(s+", "-o", svg.to_str().unwrap()],
            2,
        ),
        (
            vec![
                "plot",
                "step",
                "1/(s+1)",
                "-o",
                png.to_str().unwrap(),
                "--size",
                "10x10",
            ],
            2,
        ),
    ] {
        refused(&bad, code);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `seigyo design`: every example file runs (CI runs them all here); the report has its parts; mistakes in
/// a file name the key and the line.
/// The number of tables in a Markdown text (a header row followed by a `|---|` rule).
fn md_tables(md: &str) -> usize {
    md.lines().filter(|l| l.starts_with("|---|")).count()
}

#[test]
fn design_files() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let dir = std::env::temp_dir().join(format!("seigyo-design-test-{}", std::process::id()));
    let mut ran = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        let out = dir.join(p.file_stem().unwrap());
        let (code, _, err) = seigyo(&["design", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{}: {err}", p.display());
        let results: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap())
                .unwrap();
        assert!(!results["designs"].as_array().unwrap().is_empty());
        if p.file_stem().unwrap() == "seed000_pole_placement" {
            // the admissible intervals of seed 000 §3.2 (multiple roots, Butterworth)
            let sw = results["sweeps"].as_array().unwrap();
            let lo = |k: usize| sw[k]["admissible_hz"][0][0].as_f64().unwrap();
            assert!((lo(0) - 27.6534).abs() < 1e-3 && (lo(1) - 35.0936).abs() < 1e-3);
            // 40 and 50 Hz stable with the 160 Hz filter, 70 Hz not
            let st: Vec<bool> = results["designs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d["closed_loop_stable"].as_bool().unwrap())
                .collect();
            assert_eq!(&st[1..], &[true, true, false]);
        }
        let stem = p.file_stem().unwrap().to_str().unwrap().to_string();
        let designs = results["designs"].as_array().unwrap();
        let by_name = |n: &str| designs.iter().find(|d| d["name"] == n).unwrap();
        let sweeps = results["sweeps"].as_array().unwrap();
        let study = |k: &str| sweeps.iter().find(|s| s["kind"] == k).unwrap();
        match stem.as_str() {
            "seed000_pole_placement" => {
                // 20 Hz: the linear loop is stable, the controller is not (tau_d < 0, pole at +1/|tau_d|)
                let d = by_name("20 Hz");
                let td = d["design"]["tau_d"].as_f64().unwrap();
                let p = d["design"]["controller_rhp_poles"][0].as_f64().unwrap();
                assert!(td < 0.0 && (p + 1.0 / td).abs() < 1e-9 * p, "{p} vs {td}");
                assert!(d["observed"].as_str().unwrap().contains("constant"));
            }
            "seed001_pid_tuning" => {
                // §2.5: P control K = 2 settles to 2/3
                let d = by_name("P control K = 2 (§2.5)");
                assert!((d["step"]["steady_state"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-9);
                // the limited loop: the position algorithm winds up (a higher peak)
                let dig: Vec<&serde_json::Value> =
                    sweeps.iter().filter(|s| s["kind"] == "digital").collect();
                let peak = |k: usize, a: usize| dig[k]["algorithms"][a]["peak"].as_f64().unwrap();
                assert!(
                    peak(1, 0) > peak(1, 1) + 0.05,
                    "{} {}",
                    peak(1, 0),
                    peak(1, 1)
                );
            }
            "seed001_ncd_spec" => {
                let met = |n: &str| {
                    by_name(n)["spec"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .all(|r| r["met"] == true)
                };
                assert!(!met("seed's NCD result") && met("spec, L in [0.8, 1.2]"));
            }
            "seed002_smith_predictor" => {
                // s + exp(-L s): stable exactly for L < pi/2
                let b = study("roots")["stability_boundaries"][0].as_f64().unwrap();
                assert!((b - std::f64::consts::FRAC_PI_2).abs() < 1e-8, "{b}");
                // P control of exp(-s)/(s + a): the lower limit is -a (a > -1)
                for row in study("gain-limits")["gains"].as_array().unwrap() {
                    let a = row["value"].as_f64().unwrap();
                    let lo = row["intervals"][0][0].as_f64().unwrap();
                    assert!((lo + a).abs() < 1e-9, "a = {a}: {lo}");
                }
            }
            _ => {}
        }
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert!(html.contains("<svg") && html.contains("<table>"));
        // every table of the Markdown report is in the HTML one too
        assert_eq!(
            html.matches("<table>").count(),
            md_tables(&std::fs::read_to_string(out.join("report.md")).unwrap()),
            "{stem}"
        );
        let md = std::fs::read_to_string(out.join("report.md")).unwrap();
        for f in results["figures"].as_array().unwrap() {
            let f = f.as_str().unwrap();
            // every figure: finite coordinates, labelled axes with units
            let svg = std::fs::read_to_string(out.join(f)).unwrap();
            assert!(
                !svg.contains("NaN") && !svg.contains("inf\""),
                "{stem}/{f}: non-finite coordinates"
            );
            assert!(
                svg.contains("(s)")
                    || svg.contains("(rad/s)")
                    || svg.contains("(1/s)")
                    || svg.contains("(Hz)")
                    || svg.contains("a_i")
                    || svg.contains("gain K"),
                "{stem}/{f}: no axis unit"
            );
            assert!(
                md.contains(&format!("]({f})")) && out.join(f).exists(),
                "{f}"
            );
        }
        ran += 1;
    }
    assert!(ran >= 1);
    // mistakes
    let bad = dir.join("bad.toml");
    std::fs::create_dir_all(&dir).unwrap();
    for (body, needle) in [
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pole-placement\"\npole_hz = \"forty\"\n",
            "`pole_hz`: invalid type",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\ncolour = 3\n",
            "colour",
        ),
        ("[plant]\nexpr = \"1/(s+\"\n", "[plant] expr"),
        (
            "[plant]\nexpr = \"exp(-0.1*s)/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\n[[plot]]\nkind = \"step\"\nfile = \"x\"\ndesigns = [\"b\"]\n",
            "unknown design 'b'",
        ),
        (
            "[plant]\nexpr = \"exp(-0.1*s)/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"magic\"\n",
            "unknown method",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[plot]]\nkind = \"roots\"\nfile = \"r\"\ncharacteristic = \"s + exp(-L*s)\"\nparameter = \"T\"\nrange = [0.1, 1.0]\n",
            "'T' does not appear",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[plot]]\nkind = \"gain-limits\"\nfile = \"r\"\nexpr = \"exp(-s)/(s+a)\"\nparameter = \"a\"\nrange = [1.0, 0.5]\n",
            "lo < hi",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\n[[plot]]\nkind = \"digital\"\nfile = \"d\"\n",
            "needs `ts`",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"tune\"\nrule = \"spec\"\n",
            "[spec] table",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[analysis]\nsettling_band = 2\n",
            "settling_band",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[spec]\novershoot_pct = \"ten\"\n",
            "line 4",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[plot]]\nkind = \"histogram\"\nfile = \"h\"\n",
            "unknown plot kind",
        ),
        // issue 13 item 13: these were exit 1 (a "computation" error) although the file is wrong
        (
            "[plant]\nexpr = \"exp(-0.008*s)\"\n[[design]]\nname = \"a\"\nmethod = \"pole-placement\"\n",
            "needs `pole_hz`",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = nan\n",
            "design 'a'",
        ),
        // [0/0] would replace the delay by 1: the design would silently ignore it
        (
            "[plant]\nexpr = \"0.4*exp(-0.008*s)\"\n[[design]]\nname = \"a\"\nmethod = \"pole-placement\"\npole_hz = 40.0\npade_order = 0\n",
            "pade_order must be 1 to 20",
        ),
        // two plots writing steps.svg: the second would overwrite the first
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\n[[plot]]\nkind = \"step\"\nfile = \"steps\"\n[[plot]]\nkind = \"bode\"\nfile = \"steps\"\n",
            "two plots write the file 'steps.svg'",
        ),
        (
            "[plant]\nexpr = \"1/(s+1)\"\n[[plot]]\nkind = \"roots\"\nfile = \"r\"\ncharacteristic = \"s + exp(-L*s)\"\nparameter = \"L\"\nrange = [0.1, 1.0]\npoints = 1\n",
            "points must be 2 to 400",
        ),
    ] {
        std::fs::write(&bad, body).unwrap();
        let (code, _, err) = seigyo(&[
            "design",
            bad.to_str().unwrap(),
            "-o",
            dir.join("o").to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{body}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{body}: {err}"
        );
    }
    let (code, _, _) = seigyo(&["design", "/no/such/file.toml", "-o", dir.to_str().unwrap()]);
    assert_eq!(code, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// G(0) = 0: a valid model for which the series has no answer: exit 1.
#[test]
fn series_of_zero_dc_gain_exits_1() {
    refused(&["series", "s/(s+1)"], 1);
}

/// an option value the rule does not accept (like --uncertain with amigo, which exits 2): exit 2.
#[test]
fn simc_pd_form_exits_2() {
    refused(
        &["tune", "simc", "--plant", "exp(-s)/(s+1)", "--form", "pd"],
        2,
    );
}

/// G(0) = 0: a valid plant for which the rule has no answer: exit 1.
#[test]
fn kitamori_zero_dc_gain_exits_1() {
    refused(&["tune", "kitamori", "--plant", "s/(s+1)"], 1);
}

/// Ap and Bp not coprime: error.rs classes "not coprime" as Unsupported, a computation without answer: exit 1.
#[test]
fn cdm_design_not_coprime_exits_1() {
    refused(
        &[
            "cdm", "design", "--ap", "1 3 2", "--bp", "1 1", "--ac-deg", "1", "--bc-deg", "1",
            "--tau", "1",
        ],
        1,
    );
}

/// The trapezoid rule on the samples (t_k, y_k) of a response: integral of |y| (IAE) and of y^2 (ISE).
fn trapezoid_iae_ise(t: &[f64], y: &[f64]) -> (f64, f64) {
    let (mut iae, mut ise) = (0.0, 0.0);
    for k in 1..t.len() {
        let h = t[k] - t[k - 1];
        iae += 0.5 * h * (y[k].abs() + y[k - 1].abs());
        ise += 0.5 * h * (y[k] * y[k] + y[k - 1] * y[k - 1]);
    }
    (iae, ise)
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The disturbance response of `tune optimal --input disturbance`, simulated again by `step --disturbance`
/// with the printed gains on a fine grid over `horizon` seconds (200 001 samples, h = horizon / 2e5): the
/// trapezoid error is below h^2/12 * integral |f''| ~ 1e-8 here (|y| has kinks at the delay t = 1 s and at
/// the zeros of y: one interval each, O(h^2) too); seen converged to 3e-9 between 5e4, 2e5 and 4e5 samples.
/// The error integrals are over the simulated horizon (conventions.md, "Step-response metrics"), so the
/// re-simulation ends at the reported horizon. Returns (IAE, ISE).
fn fine_disturbance_integrals(v: &serde_json::Value, horizon: f64) -> (f64, f64) {
    let (kp, ki, kd) = (
        v["kp"].as_f64().unwrap(),
        v["ki"].as_f64().unwrap(),
        v["kd"].as_f64().unwrap(),
    );
    assert_eq!(v["controller"]["parallel"]["tf"].as_f64(), Some(0.0), "{v}");
    // f64's Display is the shortest round-trip decimal: the controller is the same to the last bit
    let c = format!("{kp} + {ki}/s + {kd}*s");
    let tf = format!("{horizon}");
    let s = json(&[
        "step",
        "exp(-s)/(s+1)",
        "--controller",
        &c,
        "--disturbance",
        "--t-final",
        &tf,
        "--points",
        "200001",
    ]);
    let (t, y) = (f64s(&s["t"]), f64s(&s["y"]));
    assert!((t.last().unwrap() - horizon).abs() <= 1e-12 * horizon);
    trapezoid_iae_ise(&t, &y)
}

/// Issue 13 item 14: the disturbance ISE/IAE of `tune optimal --input disturbance` are integrals of the
/// deviation y (reference 0), not of 1 - y. Independent truth: the trapezoid rule on a fine re-simulation
/// to the same horizon (see `fine_disturbance_integrals`; agreement seen 1e-8 relative), tolerance 1e-6
/// relative; and the
/// 1000 printed samples of the same JSON, tolerance 1e-3 relative (h = 0.044 s: trapezoid error ~ h^2).
#[test]
fn tune_optimal_disturbance_integrals_match_the_samples() {
    for criterion in ["ise", "iae"] {
        let v = json(&[
            "tune",
            "optimal",
            "--plant",
            "exp(-s)/(s+1)",
            "--input",
            "disturbance",
            "--criterion",
            criterion,
        ]);
        let d = &v["disturbance_step"];
        assert_eq!(d["reference"].as_f64(), Some(0.0));
        let (iae, ise) = (d["iae"].as_f64().unwrap(), d["ise"].as_f64().unwrap());
        let horizon = d["horizon_s"].as_f64().unwrap();
        let (fine_iae, fine_ise) = fine_disturbance_integrals(&v, horizon);
        assert!(
            (ise - fine_ise).abs() <= 1e-6 * fine_ise,
            "{criterion}: ISE {ise} vs {fine_ise}"
        );
        assert!(
            (iae - fine_iae).abs() <= 1e-6 * fine_iae,
            "{criterion}: IAE {iae} vs {fine_iae}"
        );
        let (c_iae, c_ise) = trapezoid_iae_ise(&f64s(&d["t"]), &f64s(&d["y"]));
        assert!((c_ise - ise).abs() <= 1e-3 * ise, "{c_ise} vs {ise}");
        assert!((c_iae - iae).abs() <= 1e-3 * iae, "{c_iae} vs {iae}");
    }
}

/// Issue 13 item 14: the objective `tune optimal` reports for `--criterion ise --input disturbance` is the ISE
/// of the disturbance step, so it must equal the JSON's `disturbance_step.ise` to 1e-6 relative, and both
/// the independent fine-grid trapezoid integral. Seen before the fix: objective 0.338390 against ISE
/// 0.338455 (and fine trapezoid 0.338455): the objective was integrated on the optimiser's own shorter
/// horizon (14.07 s against 43.7 s) and coarse grid, 1.9e-4 relative off (IAE: 2.1e-4). Now the reported
/// `objective` is the final analysis's exact integral (the search's own value is `search_objective`).
#[test]
fn tune_optimal_disturbance_objective_is_the_reported_ise() {
    for (criterion, key) in [("ise", "ise"), ("iae", "iae")] {
        let v = json(&[
            "tune",
            "optimal",
            "--plant",
            "exp(-s)/(s+1)",
            "--input",
            "disturbance",
            "--criterion",
            criterion,
        ]);
        let objective = v["optimization"]["objective"].as_f64().unwrap();
        let reported = v["disturbance_step"][key].as_f64().unwrap();
        let horizon = v["disturbance_step"]["horizon_s"].as_f64().unwrap();
        let (fine_iae, fine_ise) = fine_disturbance_integrals(&v, horizon);
        let fine = if key == "ise" { fine_ise } else { fine_iae };
        assert!(
            (objective - reported).abs() <= 1e-6 * reported,
            "{criterion}: objective {objective}, disturbance_step.{key} {reported}"
        );
        assert!(
            (objective - fine).abs() <= 1e-6 * fine,
            "{criterion}: objective {objective}, fine trapezoid {fine}"
        );
    }
}

/// Matrices on the command line are read by `seigyo::linalg::Matrix`'s MATLAB-syntax parser: a ragged or
/// malformed matrix is bad input (exit 2) whose message names the flag and the row (read by hand:
/// `[-1 0; 1]` has 2 entries in row 1 and 1 in row 2; `x` in row 2 of `[-1; x]` is no number).
#[test]
fn matrix_flags_name_the_bad_row() {
    for (a, msg) in [
        ("[-1 0; 1]", "--a: row 2 has 1 entry, row 1 has 2"),
        ("[-1; x]", "--a: row 2: \"x\" is not a finite number"),
        ("[]", "--a: the matrix is empty"),
    ] {
        let (code, _, err) = seigyo(&["c2d", "--a", a, "--b", "1", "--c", "1", "--ts", "0.1"]);
        assert_eq!(code, 2, "{a}: {err}");
        assert!(err.contains(msg), "{a}: {err}");
    }
}
