//! An FRD file where a command takes a model (issue 17): `margin FRD.json` and `plot bode|nyquist
//! FRD.json`. The independent truth is the model the data were made from: an FRD written from
//! `Frd::from_model` on a dense grid gives the model's own margins (from `seigyo margin EXPR`, exact
//! crossings) to 1e-5 relative, the closed-loop verdict (declared stable open loop) agrees with the
//! model's Nyquist test, and a multisine passed through `2.5 exp(-0.008 s)` exactly, estimated by `ident
//! frd -o`, has the gain margin 1/2.5 at `pi/0.008` rad/s. Malformed files are refused with exit code 2 and
//! the problem named, by every command that reads them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use seigyo::Tf;
use seigyo::ident::Frd;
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
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("frd-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The FRD of `expr` at `n` lines from `lo` to `hi` rad/s, written as the core serialises it.
fn write_model_frd(d: &Path, name: &str, expr: &str, (lo, hi, n): (f64, f64, usize)) -> String {
    let g: Tf = expr.parse().unwrap();
    let mut f = Frd::from_model(&g, &seigyo::freq::logspace(lo, hi, n)).unwrap();
    f.std_dev = Some(f.response.iter().map(|z| 0.05 * z.norm()).collect());
    let p = d.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&f).unwrap()).unwrap();
    p.display().to_string()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn margins_of_an_frd_agree_with_the_models_margins() {
    let d = dir("margins");
    // (loop or plant, controller): a delay loop, a third-order lag with delay, a PI around a plant
    for (expr, controller) in [
        ("2*exp(-0.1*s)/(0.1*s+1)", None),
        ("4*exp(-0.05*s)/((s+1)*(0.2*s+1)*(0.1*s+1))", None),
        ("exp(-0.2*s)/((s+1)*(0.5*s+1))", Some("0.8 + 0.5/s")),
    ] {
        let file = write_model_frd(&d, "l.json", expr, (1e-2, 1e3, 4000));
        let mut args = vec!["margin", file.as_str()];
        let mut model_args = vec!["margin", expr];
        if let Some(c) = controller {
            args.extend(["--controller", c]);
            model_args.extend(["--controller", c]);
        }
        let f = json(&args);
        let m = json(&model_args);
        let rel = |k: &str| (num(&f[k]) / num(&m[k]) - 1.0).abs();
        for k in [
            "gain_margin",
            "phase_crossover_rad_s",
            "gain_crossover_rad_s",
            "delay_margin_s",
        ] {
            assert!(rel(k) < 1e-5, "{expr}: {k} {} vs {}", f[k], m[k]);
        }
        assert!((num(&f["gain_margin_db"]) - num(&m["gain_margin_db"])).abs() < 1e-4);
        assert!((num(&f["phase_margin_deg"]) - num(&m["phase_margin_deg"])).abs() < 1e-4);
        // every crossing the model lists below the data's top is found, with its margin
        let fg = f["crossings"]["gain"].as_array().unwrap();
        assert_eq!(fg.len(), m["crossings"]["gain"].as_array().unwrap().len());
        for (a, b) in f["crossings"]["phase"]
            .as_array()
            .unwrap()
            .iter()
            .zip(m["crossings"]["phase"].as_array().unwrap())
        {
            assert!((num(&a["w_rad_s"]) / num(&b["w_rad_s"]) - 1.0).abs() < 1e-5);
            assert!((num(&a["gain_margin"]) / num(&b["gain_margin"]) - 1.0).abs() < 1e-5);
        }
        // read from data: said, with the range; no stability verdict without a declaration
        assert_eq!(f["source"], "frd");
        assert_eq!(f["method"], "interpolated");
        assert_eq!(f["points"], 4000);
        assert!((num(&f["freq_range_rad_s"][0]) - 1e-2).abs() < 1e-15);
        assert!((num(&f["freq_range_rad_s"][1]) - 1e3).abs() < 1e-9);
        assert!(f["closed_loop_stable"].is_null(), "{f}");
        assert_eq!(f["stability"], "unknown: FRD");
        let notes = f["notes"].to_string();
        assert!(
            notes.contains("interpolated") && notes.contains("no poles"),
            "{notes}"
        );
        // declared stable: the Nyquist count of the data agrees with the model's
        args.push("--open-loop-stable");
        let s = json(&args);
        assert_eq!(s["closed_loop_stable"], m["closed_loop_stable"], "{expr}");
        assert_eq!(s["closed_loop_stable"], true);
        assert_eq!(s["encirclements_cw"], 0);
    }
    // an unstable loop: the count finds the two encirclements, the delay margin is 0 as for a model
    let file = write_model_frd(&d, "u.json", "3*exp(-0.1*s)/(0.1*s+1)", (1e-2, 1e3, 4000));
    let s = json(&["margin", &file, "--open-loop-stable"]);
    let m = json(&["margin", "3*exp(-0.1*s)/(0.1*s+1)"]);
    assert_eq!(m["closed_loop_stable"], false);
    assert_eq!(s["closed_loop_stable"], false);
    assert_eq!(s["stability"], "unstable");
    assert_eq!(s["encirclements_cw"], 2);
    assert_eq!(
        s["encirclements_cw"], m["nyquist"]["encirclements_cw"],
        "{m}"
    );
    assert_eq!(num(&s["delay_margin_s"]), 0.0);
    // data that stop where |L| > 1: no verdict even when declared
    let file = write_model_frd(
        &d,
        "short.json",
        "2*exp(-0.1*s)/(0.1*s+1)",
        (1e-2, 5.0, 200),
    );
    let s = json(&["margin", &file, "--open-loop-stable"]);
    assert!(s["closed_loop_stable"].is_null());
    assert!(
        s["stability"].as_str().unwrap().starts_with("unknown: |L|"),
        "{s}"
    );
    assert!(s["gain_margin"].is_null() && s["phase_margin_deg"].is_null());
    // the text says where the numbers come from
    let (code, text, _) = seigyo(&["margin", &file]);
    assert_eq!(code, 0);
    assert!(
        text.contains("FRD") && text.contains("unknown: FRD"),
        "{text}"
    );
    assert!(text.contains("interpolated"), "{text}");
}

/// Reads the excitation CSV written by `excite` (t, u).
fn read_tu(p: &Path) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(p).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let mut f = l.split(',').map(|x| x.trim().parse::<f64>().unwrap());
            (f.next().unwrap(), f.next().unwrap())
        })
        .unzip()
}

#[test]
fn what_ident_frd_writes_is_read_by_margin_and_plot() {
    let d = dir("ident");
    let u_csv = d.join("u.csv");
    json(&[
        "excite",
        "multisine",
        "--lines",
        "1:200",
        "--fs",
        "2000",
        "--periods",
        "2",
        "-o",
        u_csv.to_str().unwrap(),
    ]);
    // y(t) = 2.5 u(t - 0.008): a 16-sample circular shift at 2 kHz
    let (t, u) = read_tu(&u_csv);
    let n = u.len();
    let mut csv = String::from("t,u,y\n");
    for i in 0..n {
        csv.push_str(&format!(
            "{:e},{:e},{:e}\n",
            t[i],
            u[i],
            2.5 * u[(i + n - 16) % n]
        ));
    }
    let data = d.join("uy.csv");
    std::fs::write(&data, csv).unwrap();
    let frd = d.join("frd.json");
    let e = json(&[
        "ident",
        "frd",
        data.to_str().unwrap(),
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "2",
        "-o",
        frd.to_str().unwrap(),
    ]);
    assert_eq!(e["kind"], "frd");
    assert_eq!(e["format_version"], 1);
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&frd).unwrap()).unwrap();
    assert_eq!(written["kind"], "frd");
    assert_eq!(written["freq_rad_s"].as_array().unwrap().len(), 200);
    let frd = frd.to_str().unwrap();
    // |L| = 2.5 at every line: no gain crossover; the phase -0.008 w reaches -180 deg at pi/0.008 rad/s
    let m = json(&["margin", frd]);
    assert!((num(&m["gain_margin"]) - 0.4).abs() < 1e-9, "{m}");
    let wp = num(&m["phase_crossover_rad_s"]);
    assert!((wp - std::f64::consts::PI / 0.008).abs() < 0.2, "{wp}");
    assert!(m["phase_margin_deg"].is_null() && m["delay_margin_s"].is_null());
    // C = 0.3: L = 0.75 exp(-0.008 s), GM 1/0.75
    let m = json(&["margin", frd, "--controller", "0.3"]);
    assert!((num(&m["gain_margin"]) - 1.0 / 0.75).abs() < 1e-9, "{m}");
    assert_eq!(m["controller"], "0.3");
    let svg = d.join("ident.svg");
    let p = json(&[
        "plot",
        "bode",
        frd,
        "-o",
        svg.to_str().unwrap(),
        "--compare",
        "2.5*exp(-0.008*s)",
    ]);
    assert_eq!(p["points"], 200);
    assert!(num(&p["comparison"][0]["max_rel_error"]) < 1e-9, "{p}");
}

#[test]
fn plots_of_an_frd_are_valid_svg_and_png() {
    let d = dir("plot");
    let file = write_model_frd(&d, "g.json", "2*exp(-0.1*s)/(0.1*s+1)", (0.1, 100.0, 41));
    for kind in ["bode", "nyquist"] {
        for ext in ["svg", "png"] {
            let out = d.join(format!("{kind}.{ext}"));
            let v = json(&[
                "plot",
                kind,
                &file,
                "-o",
                out.to_str().unwrap(),
                "--compare",
                "2*exp(-0.1*s)/(0.1*s+1)",
                "--compare",
                "2/(0.1*s+1)",
            ]);
            assert_eq!(v["kind"], kind);
            assert_eq!(v["format"], ext);
            assert_eq!(v["source"], "frd");
            assert_eq!(v["points"], 41);
            assert_eq!(v["std_band"], kind == "bode");
            let cmp = v["comparison"].as_array().unwrap();
            assert_eq!(cmp.len(), 2);
            // the model the data came from agrees at every line, the delay-free one does not
            assert!(num(&cmp[0]["max_rel_error"]) < 1e-12, "{v}");
            assert_eq!(cmp[0]["fraction_within_3_std"], 1.0);
            assert!(num(&cmp[1]["max_rel_error"]) > 0.5);
            let bytes = std::fs::read(&out).unwrap();
            assert_eq!(v["bytes"], bytes.len());
            if ext == "svg" {
                let s = String::from_utf8(bytes).unwrap();
                assert!(s.contains("<svg") && s.trim_end().ends_with("</svg>"));
                assert!(s.contains("FRD g.json"), "the data's legend");
                assert!(
                    s.contains("model 2/(0.1*s + 1)"),
                    "a compared model's legend"
                );
                assert!(s.matches("<circle").count() >= 41, "a dot per line");
                assert!(!s.contains("NaN"));
            } else {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
                // IHDR: width and height, big-endian
                let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
                let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
                assert_eq!(serde_json::json!([w, h]), v["size"]);
            }
        }
    }
    // the text form
    let out = d.join("b.svg");
    let (code, text, err) = seigyo(&["plot", "bode", &file, "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("41 measured lines") && text.contains("std"),
        "{text}"
    );
    // a model plot takes --compare too
    let v = json(&[
        "plot",
        "bode",
        "1/(s+1)",
        "-o",
        out.to_str().unwrap(),
        "--compare",
        "2/(s+1)",
    ]);
    assert_eq!(v["kind"], "bode");
    assert!(v.get("source").is_none());
}

#[test]
fn malformed_frd_files_are_refused_with_the_problem_named() {
    let d = dir("bad");
    let ok_resp = r#"[{"re": 1, "im": 0}, {"re": 0.5, "im": -0.5}, {"re": 0.1, "im": -0.3}]"#;
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unequal.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2], "response": RESP}"#.replace("RESP", ok_resp),
            "response has 3 entries and freq_rad_s 2",
        ),
        (
            "std_unequal.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2, 3], "response": RESP, "std_dev": [0.1]}"#
                .replace("RESP", ok_resp),
            "std_dev has 1 entries",
        ),
        (
            "null.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2, 3], "response": [{"re": 1, "im": 0}, {"re": null, "im": 0}, {"re": 1, "im": 0}]}"#
                .into(),
            "response[1].re",
        ),
        (
            "nan.json",
            r#"{"kind": "frd", "freq_rad_s": [1, NaN, 3], "response": RESP}"#.replace("RESP", ok_resp),
            "line 1 column",
        ),
        (
            "nan_freq.json",
            r#"{"kind": "frd", "freq_rad_s": [1, null, 3], "response": RESP}"#.replace("RESP", ok_resp),
            "freq_rad_s[1] is null",
        ),
        (
            "decreasing.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 3, 2], "response": RESP}"#.replace("RESP", ok_resp),
            "freq_rad_s[2] = 2 does not exceed freq_rad_s[1] = 3",
        ),
        (
            "negative.json",
            r#"{"kind": "frd", "freq_rad_s": [-1, 2, 3], "response": RESP}"#.replace("RESP", ok_resp),
            "freq_rad_s[0] is -1",
        ),
        (
            "kind.json",
            r#"{"kind": "tf", "freq_rad_s": [1, 2, 3], "response": RESP}"#.replace("RESP", ok_resp),
            r#""kind" is "tf""#,
        ),
        (
            "no_kind.json",
            r#"{"freq_rad_s": [1, 2, 3], "response": RESP}"#.replace("RESP", ok_resp),
            r#"no "kind" field"#,
        ),
        (
            "no_response.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2, 3]}"#.into(),
            r#"no "response" field"#,
        ),
        (
            "no_im.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2], "response": [{"re": 1, "im": 0}, {"re": 1}]}"#
                .into(),
            "response[1].im",
        ),
        (
            "type.json",
            r#"{"kind": "frd", "freq_rad_s": [1, "two", 3], "response": RESP}"#
                .replace("RESP", ok_resp),
            "freq_rad_s[1]",
        ),
        (
            "coherence.json",
            r#"{"kind": "frd", "freq_rad_s": [1, 2, 3], "response": RESP, "coherence": [1, 1.5, 1]}"#
                .replace("RESP", ok_resp),
            "coherence[1] is 1.5",
        ),
        (
            "version.json",
            r#"{"kind": "frd", "format_version": 2, "freq_rad_s": [1, 2, 3], "response": RESP}"#
                .replace("RESP", ok_resp),
            "format_version",
        ),
        ("not_json.json", "freq_rad_s = [1, 2]".into(), "not a valid FRD file"),
        (
            "trailing.json",
            r#"{"kind": "frd", "freq_rad_s": [1], "response": [{"re": 1, "im": 0}]} x"#.into(),
            "trailing",
        ),
    ];
    let svg = d.join("x.svg").display().to_string();
    for (name, text, expect) in &cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let p = p.display().to_string();
        for args in [
            vec!["margin", p.as_str()],
            vec!["plot", "bode", p.as_str(), "-o", svg.as_str()],
            vec!["plot", "nyquist", p.as_str(), "-o", svg.as_str()],
        ] {
            let (code, out, err) = seigyo(&args);
            assert_eq!(code, 2, "{args:?}: {out}{err}");
            assert!(
                err.contains(expect),
                "{name}: expected '{expect}' in: {err}"
            );
            assert!(err.contains(name), "{name}: the file is named: {err}");
            assert!(!err.contains("panicked"), "{err}");
        }
        // --json: the error object, with the core's kind
        let (code, out, _) = seigyo(&["--json", "margin", &p]);
        assert_eq!(code, 2);
        let v: Value = serde_json::from_str(&out).unwrap();
        assert!(
            v["error"]["message"].as_str().unwrap().contains(expect),
            "{v}"
        );
    }
    // a file that does not exist, a file that is no FRD file name, an FRD where a model is needed
    let (code, _, err) = seigyo(&["margin", "/nonexistent/frd.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read the FRD file"), "{err}");
    let txt = d.join("data.txt");
    std::fs::write(&txt, "1 2 3\n").unwrap();
    let (code, _, err) = seigyo(&["margin", txt.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("is a file but neither an FRD file") && err.contains(".json"),
        "{err}"
    );
    let good = write_model_frd(&d, "good.json", "1/(s+1)", (0.1, 10.0, 20));
    for args in [
        vec!["step", good.as_str()],
        vec!["plot", "step", good.as_str(), "-o", svg.as_str()],
        vec!["margin", good.as_str(), "--ts", "0.1"],
        vec![
            "plot",
            "bode",
            good.as_str(),
            "-o",
            svg.as_str(),
            "--w-max",
            "5",
        ],
        vec!["margin", "1/(s+1)", "--open-loop-stable"],
        vec![
            "plot",
            "step",
            "1/(s+1)",
            "-o",
            svg.as_str(),
            "--compare",
            "1/s",
        ],
    ] {
        let (code, _, err) = seigyo(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.is_empty() && !err.contains("panicked"), "{err}");
    }
    let (_, _, err) = seigyo(&["step", &good]);
    assert!(err.contains("names an FRD file"), "{err}");
}
