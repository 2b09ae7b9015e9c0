//! `seigyo excite`, `seigyo ident frd|fit|rls` and `seigyo relay`: a multisine written, passed through
//! `0.4 e^{-0.008 s}` exactly (a 16-sample shift of the periodic signal at 2 kHz), its FRD equal to the
//! model at every line, the fit giving K and tau back; ARX by RLS on a known difference equation; the relay
//! against the closed form of its limit cycle; and bad data refused with the problem named (exit 2).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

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

fn json(args: &[&str]) -> Value {
    let mut a = vec!["--json"];
    a.extend_from_slice(args);
    let (code, out, err) = seigyo(&a);
    assert_eq!(code, 0, "{args:?}: {out}{err}");
    serde_json::from_str(&out).unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ident-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Reads the excitation CSV written by `excite` (t, u).
fn read_tu(p: &Path) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap().trim(), "t,u");
    lines
        .map(|l| {
            let mut f = l.split(',').map(|x| x.trim().parse::<f64>().unwrap());
            (f.next().unwrap(), f.next().unwrap())
        })
        .unzip()
}

#[test]
fn multisine_frd_and_fit_recover_the_seed000_model() {
    let d = dir("ms");
    let u_csv = d.join("u.csv");
    let e = json(&[
        "excite",
        "multisine",
        "--lines",
        "1:200",
        "--fs",
        "2000",
        "--periods",
        "3",
        "--amplitude",
        "0.5",
        "-o",
        u_csv.to_str().unwrap(),
    ]);
    assert_eq!(e["samples"], 6000);
    assert_eq!(e["period_samples"], 2000);
    assert_eq!(e["lines"].as_array().unwrap().len(), 200);
    let cf = e["crest_factor"].as_f64().unwrap();
    assert!(cf > 1.0 && cf < 2.5, "Schroeder crest factor {cf}");
    // y(t) = 0.4 u(t - 0.008): 16 samples, circular (the signal is periodic)
    let (t, u) = read_tu(&u_csv);
    let n = u.len();
    let mut csv = String::from("t,u,y\n");
    for i in 0..n {
        csv.push_str(&format!(
            "{:e},{:e},{:e}\n",
            t[i],
            u[i],
            0.4 * u[(i + n - 16) % n]
        ));
    }
    let data = d.join("uy.csv");
    std::fs::write(&data, csv).unwrap();
    let frd_json = d.join("frd.json");
    let f = json(&[
        "ident",
        "frd",
        data.to_str().unwrap(),
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "3",
        "--lines",
        "1:200",
        "-o",
        frd_json.to_str().unwrap(),
    ]);
    let w = f["freq_rad_s"].as_array().unwrap();
    assert_eq!(w.len(), 200);
    for (i, (wi, g)) in w.iter().zip(f["response"].as_array().unwrap()).enumerate() {
        let w = wi.as_f64().unwrap();
        assert!((w - std::f64::consts::TAU * (i + 1) as f64).abs() < 1e-9);
        let (re, im) = (g["re"].as_f64().unwrap(), g["im"].as_f64().unwrap());
        let (er, ei) = (0.4 * (-0.008 * w).cos(), 0.4 * (-0.008 * w).sin());
        // the FFT of a 16-sample shift is e^{-j w 0.008} exactly, to rounding
        assert!(
            (re - er).abs() < 1e-12 && (im - ei).abs() < 1e-12,
            "line {}: {re} {im}",
            i + 1
        );
    }
    let fit = json(&[
        "ident",
        "fit",
        frd_json.to_str().unwrap(),
        "--form",
        "k-delay",
    ]);
    let p = fit["parameters"].as_array().unwrap();
    let val = |name: &str| {
        p.iter()
            .find(|x| x["name"].as_str().unwrap().starts_with(name))
            .unwrap_or_else(|| panic!("no parameter {name}: {p:?}"))["value"]
            .as_f64()
            .unwrap()
    };
    assert!((val("k") - 0.4).abs() < 1e-9, "{fit}");
    assert!((val("tau") - 0.008).abs() < 1e-11, "{fit}");
    assert!(fit["model_expr"].as_str().unwrap().contains("exp"));
    // the text form names the parameters with their intervals
    let (code, text, _) = seigyo(&[
        "ident",
        "fit",
        frd_json.to_str().unwrap(),
        "--form",
        "k-delay",
    ]);
    assert_eq!(code, 0);
    assert!(text.contains("interval"), "{text}");
    // the same model written as a free-form expression, with and without starting values
    for extra in [&[][..], &["--start", "tau=0.0075, Kv=0.5"][..]] {
        let mut args = vec![
            "ident",
            "fit",
            frd_json.to_str().unwrap(),
            "--model",
            "Kv*exp(-tau*s)",
        ];
        args.extend_from_slice(extra);
        let fit = json(&args);
        assert_eq!(fit["form"]["kind"], "expression", "{fit}");
        assert_eq!(fit["form"]["expression"], "Kv*exp(-tau*s)");
        assert!((val_of(&fit, "Kv") - 0.4).abs() < 1e-9, "{fit}");
        assert!((val_of(&fit, "tau") - 0.008).abs() < 1e-11, "{fit}");
    }
    // its mistakes are named: a bad expression (column), an unknown start, --form with --model
    let (code, _, err) = seigyo(&[
        "ident",
        "fit",
        frd_json.to_str().unwrap(),
        "--model",
        "K*exp(-tau*s",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("column"), "{err}");
    let (code, _, err) = seigyo(&[
        "ident",
        "fit",
        frd_json.to_str().unwrap(),
        "--model",
        "K*exp(-tau*s)",
        "--start",
        "T=1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("no parameter 'T'") && err.contains("K, tau"),
        "{err}"
    );
    let (code, _, err) = seigyo(&[
        "ident",
        "fit",
        frd_json.to_str().unwrap(),
        "--model",
        "K*exp(-tau*s)",
        "--form",
        "fopdt",
    ]);
    assert_eq!(code, 2, "{err}");
}

fn val_of(fit: &Value, name: &str) -> f64 {
    fit["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == name)
        .unwrap_or_else(|| panic!("no parameter {name}: {fit}"))["value"]
        .as_f64()
        .unwrap()
}

#[test]
fn arx_by_rls_recovers_a_difference_equation() {
    // y[k] = 0.8 y[k-1] + 0.5 u[k-1], u a deterministic pseudo-random +-1 sequence, no noise
    let mut s = 12345u64;
    let mut u = Vec::new();
    for _ in 0..400 {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        u.push(if s >> 63 == 1 { 1.0 } else { -1.0 });
    }
    let mut y = vec![0.0; 400];
    for k in 1..400 {
        y[k] = 0.8 * y[k - 1] + 0.5 * u[k - 1];
    }
    let mut csv = String::from("t,u,y\n");
    for k in 0..400 {
        csv.push_str(&format!("{},{},{:e}\n", k as f64 * 0.01, u[k], y[k]));
    }
    let d = dir("arx");
    let data = d.join("arx.csv");
    std::fs::write(&data, csv).unwrap();
    let track = d.join("track.csv");
    let v = json(&[
        "ident",
        "rls",
        data.to_str().unwrap(),
        "--input",
        "u",
        "--output",
        "y",
        "--arx",
        "1,1,1",
        "-o",
        track.to_str().unwrap(),
    ]);
    let th: Vec<f64> = v["theta"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // theta = [a1, b1] with A(q) = 1 + a1 q^-1: a1 = -0.8; the RLS prior P0 = 1e6 I biases by ~1e-6 / N
    assert!(
        (th[0] + 0.8).abs() < 1e-6 && (th[1] - 0.5).abs() < 1e-6,
        "{th:?}"
    );
    assert!((v["ts"].as_f64().unwrap() - 0.01).abs() < 1e-15);
    let tr = std::fs::read_to_string(&track).unwrap();
    assert!(
        tr.starts_with("t,theta1,theta2"),
        "{}",
        &tr[..40.min(tr.len())]
    );
}

#[test]
fn relay_limit_cycle_matches_its_closed_form() {
    // ideal relay d = 1 on K e^{-Ls}/(Ts+1), K = 2, L = 0.5, T = 1: amplitude K d (1 - e^{-L/T}),
    // half-period L + T ln(2 - e^{-L/T})
    let v = json(&[
        "relay",
        "--plant",
        "2*exp(-0.5*s)/(s+1)",
        "--amplitude",
        "1",
    ]);
    let e = (-0.5f64).exp();
    let amp = 2.0 * (1.0 - e);
    let period = 2.0 * (0.5 + (2.0 - e).ln());
    assert!((v["amplitude"].as_f64().unwrap() - amp).abs() < 1e-7, "{v}");
    assert!(
        (v["period_s"].as_f64().unwrap() - period).abs() < 1e-7,
        "{v}"
    );
    for key in ["ku", "tu_s", "ku_describing_function", "rules"] {
        assert!(!v[key].is_null(), "{key} missing: {v}");
    }
    assert!(v["rules"].as_array().unwrap().len() >= 3);
}

/// A design file's `[relay]` section through `seigyo design`: the same cycle and the same JSON names as
/// `seigyo relay --json` on the plant, `relay.svg` and `relay.csv` written; a mistake in the section is exit
/// 2 with the key named, a relay the output cannot swing past exit 1.
#[test]
fn design_file_relay_section() {
    let d = dir("relay-design");
    let file = d.join("relay.toml");
    let plant = "2*exp(-0.5*s)/(s+1)";
    std::fs::write(
        &file,
        format!("[plant]\nexpr = \"{plant}\"\n[relay]\namplitude = 1.0\nuse = \"zn-pid\"\n"),
    )
    .unwrap();
    let out = d.join("out");
    let (code, stdout, err) = seigyo(&[
        "--json",
        "design",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let r = &v["relay"];
    let cli = json(&["relay", "--plant", plant, "--amplitude", "1"]);
    for key in [
        "period_s",
        "amplitude",
        "ku",
        "ku_describing_function",
        "tu_s",
    ] {
        assert_eq!(r[key], cli[key], "{key}");
    }
    assert_eq!(r["exact"], cli["exact"]);
    assert_eq!(r["rules"], cli["rules"]);
    assert_eq!(v["designs"][0]["name"], "relay zn-pid");
    assert!(out.join("relay.svg").exists() && out.join("relay.csv").exists());
    for (body, code_wanted, needle) in [
        ("[relay]\namplitude = -1.0\n", 2, "amplitude"),
        ("[relay]\nhysteresis = -1.0\n", 2, "hysteresis"),
        (
            "[relay]\namplitude = 1.0\nperiod = 3\n",
            2,
            "unknown field `period`",
        ),
        ("[relay]\nhysteresis = 5.0\n", 1, "no settled limit cycle"),
    ] {
        std::fs::write(&file, format!("[plant]\nexpr = \"{plant}\"\n{body}")).unwrap();
        let (code, _, err) = seigyo(&[
            "design",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, code_wanted, "{body}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{body}: {err}"
        );
    }
}

#[test]
fn bad_data_is_refused_with_the_problem_named() {
    let d = dir("bad");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    // a non-numeric field: line and column named
    let p = write("letters.csv", "t,u,y\n0,1,2\n0.1,abc,3\n0.2,1,2\n");
    let (code, _, err) = seigyo(&["ident", "fit", &p, "--input", "u", "--output", "y"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 3") && err.contains("abc"), "{err}");
    // time going backwards
    let p = write("back.csv", "t,u,y\n0,1,2\n0.2,1,3\n0.1,1,2\n");
    let (code, _, err) = seigyo(&[
        "ident",
        "frd",
        &p,
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "1",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 4"), "{err}");
    // an all-constant input excites nothing
    let mut csv = String::from("t,u,y\n");
    for k in 0..40 {
        csv.push_str(&format!("{},1,{}\n", k as f64 * 0.01, (k as f64).sin()));
    }
    let p = write("constant.csv", &csv);
    let (code, _, err) = seigyo(&[
        "ident",
        "frd",
        &p,
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "2",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("constant"), "{err}");
    let (code, _, err) = seigyo(&["ident", "fit", &p, "--input", "u", "--output", "y"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("constant"), "{err}");
    // an unknown column is named with the ones there are
    let (code, _, err) = seigyo(&["ident", "fit", &p, "--input", "v", "--output", "y"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("'v'") && err.contains("u, y"), "{err}");
    // a delay bound longer than the record
    let (code, _, err) = seigyo(&[
        "ident",
        "fit",
        &write(
            "ok.csv",
            &csv.replace(",1,", ",0.5,").replacen("0,0.5,", "0,1,", 1),
        ),
        "--input",
        "u",
        "--output",
        "y",
        "--delay-bounds",
        "1,5",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("delay") || err.contains("record"), "{err}");
    // a relay on a plant that cannot oscillate under an ideal relay
    let (code, _, err) = seigyo(&["relay", "--plant", "1/(s+1)"]);
    assert_ne!(code, 0, "{err}");
    assert!(!err.is_empty());
    // lines the input does not excite
    let e = d.join("u.csv");
    json(&[
        "excite",
        "multisine",
        "--lines",
        "1:10",
        "--fs",
        "100",
        "--periods",
        "2",
        "-o",
        e.to_str().unwrap(),
    ]);
    let (t, u) = read_tu(&e);
    let mut csv = String::from("t,u,y\n");
    for i in 0..t.len() {
        csv.push_str(&format!("{:e},{:e},{:e}\n", t[i], u[i], 2.0 * u[i]));
    }
    let p = write("ms.csv", &csv);
    let (code, _, err) = seigyo(&[
        "ident",
        "frd",
        &p,
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "2",
        "--lines",
        "1:20",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("does not excite"), "{err}");
}
