//! The exit-code contract of every subcommand (README "Exit codes", conventions.md): 0 success, 2 bad
//! input with a message naming the problem, 1 a computation that finds no answer; never a panic. Each case
//! pins its code exactly and a piece of its message; with `--json` the same code and one error object.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::io::Write;
use std::process::{Command, Stdio};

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

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("exit-codes-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Runs every case; collects all failures (so one run shows every wrong code) and fails at the end.
/// A case: the arguments, the exit code, and pieces the message (stderr) must contain (case-insensitive).
fn check_all(cases: &[(Vec<String>, i32, &[&str])]) {
    let mut bad = Vec::new();
    for (args, want, says) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = seigyo(&a);
        let low = err.to_lowercase();
        if code != *want {
            bad.push(format!("{a:?}: exit {code}, want {want}: {}", err.trim()));
        }
        if err.contains("panicked at") {
            bad.push(format!("{a:?}: panicked: {err}"));
        }
        for s in *says {
            if !low.contains(&s.to_lowercase()) {
                bad.push(format!("{a:?}: message lacks \"{s}\": {}", err.trim()));
            }
        }
        if err.to_lowercase().contains("nan") && !a.iter().any(|x| x.to_lowercase().contains("nan"))
        {
            bad.push(format!(
                "{a:?}: NaN in a message about an input without one: {err}"
            ));
        }
        if *want != 0 && !(out.trim().is_empty() || a.contains(&"--json")) && code == *want {
            // an error prints nothing on stdout (a partial result is printed only for unstable steps)
            if !low.contains("unstable") {
                bad.push(format!("{a:?}: stdout on an error: {out}"));
            }
        }
        // with --json: the same code and one object with error.kind and error.message
        if *want != 0 && !a.contains(&"studio") {
            let mut j = vec!["--json"];
            j.extend(a.iter().copied());
            let (code2, out2, _) = seigyo(&j);
            if code2 != code {
                bad.push(format!("{j:?}: exit {code2}, without --json {code}"));
            }
            match serde_json::from_str::<serde_json::Value>(out2.trim()) {
                Ok(v) if v["error"]["message"].is_string() && v["error"]["kind"].is_string() => {}
                _ => bad.push(format!("{j:?}: stdout is not one error object: {out2}")),
            }
        }
    }
    eprintln!("{} cases", cases.len());
    assert!(
        bad.is_empty(),
        "{} failures:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

fn v(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// One bad input per subcommand: exit 2 and a message that names the problem.
#[test]
fn every_subcommand_refuses_bad_input_with_2() {
    let csv_bad = tmp("bad.csv");
    std::fs::write(&csv_bad, "t,u\n0,1\n0,2\n").unwrap();
    let toml_bad = tmp("bad-method.toml");
    std::fs::write(
        &toml_bad,
        "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"a\"\nmethod = \"magic\"\n",
    )
    .unwrap();
    let out_dir = tmp("out").display().to_string();
    let csv = csv_bad.display().to_string();
    let toml = toml_bad.display().to_string();
    let cases: Vec<(Vec<String>, i32, &[&str])> = vec![
        (v(&["model", "1/(s+"]), 2, &["column"]),
        (
            v(&["model", "1/(z-0.5)", "--ts", "-1"]),
            2,
            &["sample time"],
        ),
        (
            v(&["bode", "1/(s+1)", "--w-min", "10", "--w-max", "1"]),
            2,
            &["w-min"],
        ),
        (v(&["nyquist", "1/(s+1)", "--points", "0"]), 2, &["points"]),
        (v(&["margin", "exp(0.1*s)"]), 2, &["prediction"]),
        (
            v(&["sensitivity", "1/(s+1)", "--w-min", "-1"]),
            2,
            &["w-min"],
        ),
        (v(&["routh", "1 x 3"]), 2, &["x"]),
        (
            v(&["step", "1/(s+1)", "--settling-band", "2"]),
            2,
            &["settling"],
        ),
        (v(&["step", "1/(s-1)"]), 2, &["unstable"]),
        (
            v(&["impulse", "1/(s+1)", "--t-final", "-1"]),
            2,
            &["t-final"],
        ),
        (
            v(&["lsim", "1/(s+1)", "--input", &csv]),
            2,
            &["line 3", "does not increase"],
        ),
        (v(&["pade", "--delay", "-1", "--den", "2"]), 2, &["--delay"]),
        (
            v(&["c2d", "1/(s+1)", "--ts", "0.1", "--method", "magic"]),
            2,
            &["magic"],
        ),
        (v(&["d2c", "1/(z-0.5)", "--ts", "0"]), 2, &["sample time"]),
        (v(&["export", "--pid", "1,2", "--ts", "0.1"]), 2, &["--pid"]),
        (
            v(&[
                "pid",
                "--plant",
                "1/(s+1)",
                "--kp",
                "1",
                "--structure",
                "magic",
            ]),
            2,
            &["structure"],
        ),
        (v(&["tune", "magic", "--plant", "1/(s+1)"]), 2, &["magic"]),
        (
            v(&[
                "sweep",
                "pole-placement",
                "--plant",
                "exp(-0.01*s)",
                "--from-hz",
                "5",
                "--to-hz",
                "1",
            ]),
            2,
            &["--from-hz"],
        ),
        (
            v(&["smith", "--plant", "exp(-s)/(s+1)"]),
            2,
            &["controller"],
        ),
        (v(&["cdm", "analyze", "1 x"]), 2, &["x"]),
        (
            v(&[
                "cdm", "design", "--ap", "1 1 0", "--bp", "1", "--ac-deg", "1", "--bc-deg", "1",
                "--tau", "-1",
            ]),
            2,
            &["tau"],
        ),
        (
            v(&[
                "plot",
                "magic",
                "1/(s+1)",
                "-o",
                &format!("{out_dir}/x.svg"),
            ]),
            2,
            &["magic"],
        ),
        (
            v(&["plot", "bode", "1/(s+1)", "-o", &format!("{out_dir}/x.gif")]),
            2,
            &[".svg"],
        ),
        (v(&["studio", "--port", "99999"]), 2, &["99999"]),
        (
            v(&["design", &toml, "-o", &out_dir]),
            2,
            &["unknown method 'magic'"],
        ),
        (v(&["series", "1/(s+1)", "--terms", "0"]), 2, &["--terms"]),
        (
            v(&["roots", "feedback(1/(s+1)", "--count", "3"]),
            2,
            &["column"],
        ),
        (v(&["nosuchcommand"]), 2, &["nosuchcommand"]),
        (v(&["margin"]), 2, &["EXPR"]),
    ];
    check_all(&cases);
}

/// Valid input whose computation finds no answer: exit 1 with the reason.
#[test]
fn computations_without_answer_exit_1() {
    let zn_file = tmp("zn.toml");
    std::fs::write(
        &zn_file,
        "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"zn\"\nmethod = \"tune\"\nrule = \"zn-ultimate\"\n",
    )
    .unwrap();
    let zn = zn_file.display().to_string();
    let out_dir = tmp("zn-out").display().to_string();
    let cases: Vec<(Vec<String>, i32, &[&str])> = vec![
        // an improper loop has no frequency response at infinity to count encirclements with
        (v(&["margin", "s+1"]), 1, &["improper"]),
        // a first-order lag never reaches -180 degrees: there is no ultimate gain to tune from
        (
            v(&["tune", "zn-ultimate", "--plant", "1/(s+1)"]),
            1,
            &["no phase crossover"],
        ),
        // 1e308 (t - 0.5) e^-(t - 0.5) peaks at 3.7e307 (representable), but the simulation overflows
        (
            v(&["impulse", "1e308*exp(-0.5*s)/(s+1)^2"]),
            1,
            &["not finite"],
        ),
        // the same rule in a design file: a valid file whose computation has no answer is 1, not 2
        (
            v(&["design", &zn, "-o", &out_dir]),
            1,
            &["design 'zn'", "no phase crossover"],
        ),
    ];
    check_all(&cases);
}

/// Issue 13 item 10: an expression starting with `-` is an expression, as the positional argument and as an
/// option's value (`--plant -…`, `--plant=-…`), not an unknown flag.
#[test]
fn expressions_may_start_with_minus() {
    // -2 (s + 3)/(s + 1) has DC gain -6 (s = 0) and its only pole at -1: the model command prints both
    let (code, out, err) = seigyo(&["--json", "model", "-2*(s+3)/(s+1)"]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        (m["dc_gain"].as_f64().unwrap() + 6.0).abs() < 1e-12,
        "{out}"
    );
    let (code, _, err) = seigyo(&["margin", "-2*(s+3)/(s+1)"]);
    assert_eq!(code, 0, "{err}");
    for plant in [
        vec!["--plant", "-exp(-s)/(s+1)"],
        vec!["--plant=-exp(-s)/(s+1)"],
    ] {
        let mut a = vec!["pid"];
        a.extend(plant.iter().copied());
        a.extend(["--kp", "-0.5"]);
        let (code, out, err) = seigyo(&a);
        assert_eq!(code, 0, "{a:?}: {err}");
        // the loop (-0.5)(-exp(-s)/(s+1)) = 0.5 exp(-s)/(s+1): |L| < 1 everywhere, stable for every delay
        assert!(out.contains("stable"), "{a:?}: {out}");
    }
    // and the same for the other commands that take an expression
    for a in [
        vec!["routh", "-1 -2 -3"],
        vec!["step", "-1/(s+1)"],
        vec!["bode", "-1/(s+1)", "--points", "5"],
        vec!["pade", "-exp(-s)/(s+1)", "--order", "2"],
        vec!["series", "-1/(s+1)"],
        vec!["roots", "-exp(-s)/(s+1)"],
        vec!["cdm", "analyze", "-1 -3 -3 -1"],
        vec!["step", "1/(s+1)", "--controller", "-(-2)"],
    ] {
        let (code, _, err) = seigyo(&a);
        assert_eq!(code, 0, "{a:?}: {err}");
    }
}

/// Issue 13 item 9: `pade --delay 1e300` printed null coefficients with exit 0. The coefficient of s^k is
/// c_k T^k (c_0 = 1): T^2 = 1e600 overflows f64 (largest 1.8e308), 1e-300^2 underflows to 0.
#[test]
fn pade_delay_outside_f64_is_refused() {
    for t in ["1e300", "1e-300", "1e200"] {
        let (code, out, err) = seigyo(&["pade", "--delay", t, "--den", "2"]);
        assert_eq!(code, 2, "{t}: {out}");
        assert!(
            err.contains("T^2") && err.contains("range of f64"),
            "{t}: {err}"
        );
    }
    // [2/2] of T = 1e100 is representable: T^2 = 1e200; the s^2 coefficient is T^2/12 (c_2 = 1/12)
    let (code, out, err) = seigyo(&["--json", "pade", "--delay", "1e100", "--den", "2"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let den = v["den"].as_array().unwrap();
    let c2 = den[0].as_f64().unwrap();
    assert!((c2 / (1e200 / 12.0) - 1.0).abs() < 1e-12, "{out}");
}

/// Issue 13 item 9: `export` wrote `1e39_f32` (does not compile: f32::MAX = 3.40282347e38) and `5e-51_f32`
/// (0 in f32: the coefficient vanished). Both are refused with the coefficient named.
#[test]
fn export_refuses_coefficients_outside_f32() {
    // Tustin of 1e40/(s+1) at Ts = 0.1: the realization's C = 1e40 * 2 Ts/(2 + Ts) ... = 9.07e38 > f32::MAX
    let (code, _, err) = seigyo(&["export", "1e40/(s+1)", "--ts", "0.1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("C[0]") && err.contains("f32"), "{err}");
    // the same controller in f64 is fine
    let (code, out, err) = seigyo(&["export", "1e40/(s+1)", "--ts", "0.1", "--scalar", "f64"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("e38_f64"), "{out}");
    // H(z) = 1e-50 z/(z - 0.5): C = 1e-50 * 0.5 = 5e-51, below f32::MIN_POSITIVE = 1.17549435e-38
    let (code, _, err) = seigyo(&["export", "1e-50*z/(z-0.5)", "--discrete", "--ts", "0.1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("C[0] = 5e-51"), "{err}");
    // a PID gain beyond f32
    let (code, _, err) = seigyo(&["export", "--pid", "1e39,1,0", "--ts", "0.1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("K = 1e39"), "{err}");
}

/// Issue 13 item 12: the sweep's cost is frequencies x (1 + delays); it was limited factor by factor, so
/// 1e6 frequencies x 1000 delays (1e9 designs) was accepted.
#[test]
fn sweep_limits_the_product() {
    let (code, _, err) = seigyo(&[
        "sweep",
        "pole-placement",
        "--plant",
        "exp(-0.01*s)",
        "--from-hz",
        "1",
        "--to-hz",
        "1000000",
        "--step-hz",
        "1",
        "--delays",
        "0.001:1:0.001",
    ]);
    assert_eq!(code, 2, "{err}");
    // 1e6 frequencies (1, 2, ..., 1e6 Hz) x (1 + 1000 delays)
    assert!(
        err.contains("1.001000e9 designs") && err.contains("at most 200000"),
        "{err}"
    );
    // the default sweep (1 to 200 Hz in 0.1 Hz steps) with seed 000 Fig. 8's ten delays is within the limit
    let (code, _, err) = seigyo(&[
        "sweep",
        "pole-placement",
        "--plant",
        "0.4*exp(-0.008*s)",
        "--delays",
        "0.005:0.05:0.005",
    ]);
    assert_eq!(code, 0, "{err}");
}

/// Issue 13 item 12: `lsim --input /dev/zero` read without end; now at most 64 MiB and 1e6 samples.
#[test]
fn lsim_input_is_bounded() {
    let (code, _, err) = seigyo(&["lsim", "1/(s+1)", "--input", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("64 MiB"), "{err}");
    // a pipe: stdin, 1e6 + 1 rows
    let mut child = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(["lsim", "1/(s+1)", "--input", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let mut s = String::with_capacity(16_000_000);
        for k in 0..=1_000_000u32 {
            s += &format!("{k},1\n");
        }
        let _ = stdin.write_all(s.as_bytes());
    });
    let out = child.wait_with_output().unwrap();
    let _ = writer.join();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("more than 1000000 samples"), "{err}");
}

/// Issue 13 item 12: a design file over 4 MiB is refused before it is parsed.
#[test]
fn design_file_size_is_bounded() {
    let p = tmp("huge.toml");
    let mut body = String::from("[plant]\nexpr = \"1/(s+1)\"\n");
    while body.len() <= 4 * 1024 * 1024 {
        body += "# padding padding padding padding padding padding padding padding padding\n";
    }
    std::fs::write(&p, body).unwrap();
    let out = tmp("huge-out");
    let (code, _, err) = seigyo(&["design", p.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("4 MiB"), "{err}");
    let (code, _, err) = seigyo(&["design", "/dev/zero", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
}

/// Issue 13 item 13: help texts that were wrong.
#[test]
fn help_texts() {
    let (code, top, _) = seigyo(&["--help"]);
    assert_eq!(code, 0);
    let line = |name: &str| {
        top.lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("no {name} in {top}"))
            .to_string()
    };
    assert!(line("design").contains("design file"), "{top}");
    assert!(!line("studio").contains("design file"), "{top}");
    // plot: all ten kinds the command accepts
    let (_, plot, _) = seigyo(&["plot", "--help"]);
    for k in [
        "bode", "nyquist", "step", "impulse", "pade", "pzmap", "cdm", "sweep", "delays", "smith",
    ] {
        assert!(plot.contains(k), "plot --help lacks {k}");
    }
    // tune --uncertain: the parameter is a bare name in the expression, as the parser takes it
    let (_, tune, _) = seigyo(&["tune", "--help"]);
    assert!(!tune.contains("{NAME}"), "{tune}");
    let (code, _, err) = seigyo(&[
        "tune",
        "spec",
        "--plant",
        "exp(-L*s)/(s+1)",
        "--uncertain",
        "L=0.1:0.2",
        "--pm-deg",
        "45",
        "--form",
        "pi",
    ]);
    assert_eq!(code, 0, "the documented form is accepted: {err}");
}

/// Issue 13 item 13: misleading messages.
#[test]
fn messages_say_what_happened() {
    // exp(-1e4 s) (the longest dead time a plant expression takes) at Ts = 1e-27 is 1e31 samples; `as
    // usize` showed it as 18446744073709551615
    let (code, _, err) = seigyo(&["c2d", "exp(-1e4*s)/(s+1)", "--ts", "1e-27"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("1.0000e31 samples") && !err.contains("18446744073709551615"),
        "{err}"
    );
    // impulse of 1e308 exp(-0.5 s)/(s+1)^2 is 1e308 (t-0.5) e^-(t-0.5), at most 3.7e307 — representable,
    // but the simulation overflows: no answer (exit 1), never samples printed as "nan"
    let (code, out, err) = seigyo(&["impulse", "1e308*exp(-0.5*s)/(s+1)^2"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("not finite") && !out.contains("nan"), "{err}");
    // exp(-1e-6 s): the Padé [2/2] model (1 - 5e-7 s + 8.3e-14 s^2)/(1 + 5e-7 s + 8.3e-14 s^2) has no root in
    // common (its roots are complex conjugates with real parts +-3e6 of opposite sign); the equations are
    // singular through the coefficient spread, and the message no longer claims a shared root
    let (code, _, err) = seigyo(&[
        "tune",
        "pole-placement",
        "--plant",
        "exp(-1e-6*s)",
        "--pole-hz",
        "1",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("singular") && !err.contains("plant numerator and denominator share a root"),
        "{err}"
    );
}

/// Issue 18 item 2: `--time-limit` stops a long computation in the core (the IAE optimisation of
/// `e^{-1e4 s}/(s + 1)` takes ~8 s of a debug build): exit 1 with the core's "cancelled" kind and a message
/// that says so, well before the computation would have ended; a limit that is not a positive number is
/// a usage error.
#[test]
fn a_time_limit_stops_the_computation() {
    let t0 = std::time::Instant::now();
    let (code, out, err) = seigyo(&[
        "--time-limit",
        "0.3",
        "tune",
        "optimal",
        "--plant",
        "exp(-1e4*s)/(s+1)",
        "--n",
        "10",
    ]);
    let dt = t0.elapsed();
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("ran past its time limit and was stopped (--time-limit 0.3 s)"),
        "{err}"
    );
    assert!(dt < std::time::Duration::from_secs(5), "{dt:?}");
    // the same design in a design file (its error passes through the report's): the same kind with --json
    let file = tmp("slow.toml");
    std::fs::write(
        &file,
        "[plant]\nexpr = \"exp(-1e4*s)/(s+1)\"\n\n[[design]]\nname = \"IAE\"\nmethod = \"tune\"\nrule = \"optimal\"\ncriterion = \"iae\"\nn = 10\n",
    )
    .unwrap();
    let (code, out, _) = seigyo(&[
        "--json",
        "--time-limit",
        "0.3",
        "design",
        &file.to_string_lossy(),
        "-o",
        &tmp("time-limit").to_string_lossy(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (code, v["error"]["kind"].as_str()),
        (1, Some("cancelled")),
        "{v}"
    );
    for bad in ["0", "-1", "nan", "inf"] {
        let (code, _, err) = seigyo(&["--time-limit", bad, "model", "1/(s+1)"]);
        assert_eq!(code, 2, "{bad}: {err}");
    }
    let (code, _, _) = seigyo(&["--time-limit", "60", "model", "1/(s+1)"]);
    assert_eq!(code, 0);
}
