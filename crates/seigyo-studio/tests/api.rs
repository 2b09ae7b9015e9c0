//! The studio's HTTP API against independent truths: seed 003's DC-motor design (Bc = 2.125 s + 3.125,
//! PM 52.9352 deg), the core called directly for the PID rules and pole placement, a round trip through the
//! exported design file; and its guards (token, Host, Origin, body size, paths, deadlines, versions).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

mod common;

use std::time::Duration;

use common::{Client, raw};
use serde_json::{Value, json};

fn studio(deadline: Duration) -> (seigyo_studio::Running, Client, std::path::PathBuf) {
    studio_with(deadline, None)
}

fn studio_with(
    deadline: Duration,
    workers: Option<usize>,
) -> (seigyo_studio::Running, Client, std::path::PathBuf) {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "seigyo-studio-api-{}-{}",
        std::process::id(),
        N.fetch_add(1, std::sync::atomic::Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let mut cfg = seigyo_studio::Config::new();
    cfg.port = 0;
    cfg.db = dir.join("studio.sqlite3");
    cfg.compute_deadline = deadline;
    cfg.workers = workers;
    let r = seigyo_studio::start(cfg).unwrap();
    let c = Client {
        port: r.port,
        token: r.token.clone(),
    };
    (r, c, dir)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn seed_003_design_save_list_export() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    // calculation optimize: seed 003 Table 6 (gamma 2.5, 2; tau in [1, 10]) gives Bc = 2.125 s + 3.125
    // exactly (the seed prints 3.15: a misprint, its own PM 52.936 belongs to 3.125)
    let ev = c.send("POST", "/api/optimize", &json!({"doc": doc}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    let bc = floats(&ev["doc"]["cdm"]["bc"]);
    assert!(
        (bc[0] - 2.125).abs() < 1e-9 && (bc[1] - 3.125).abs() < 1e-9,
        "{bc:?}"
    );
    assert!((ev["metrics"]["phase_margin_deg"].as_f64().unwrap() - 52.9352).abs() < 1e-3);
    assert!(
        ev["metrics"]["gain_margin_db"].is_null(),
        "infinite GM is null"
    );
    assert!((ev["metrics"]["tau"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // the figures as data (the page draws them): panels of lines with as many x as y values
    for f in ["diagram", "step", "bode", "roots"] {
        let fig = &ev["figures"][f];
        let panels = fig["panels"]
            .as_array()
            .unwrap_or_else(|| panic!("{f}: {fig}"));
        assert!(!panels.is_empty(), "{f}");
        for p in panels {
            for l in p["lines"].as_array().unwrap() {
                assert_eq!(
                    l["x"].as_array().unwrap().len(),
                    l["y"].as_array().unwrap().len()
                );
            }
        }
    }
    // the step panels each span their response (1.5 x the later of settling 1.94 s and the peak at
    // 2.44 s), not the slowest root's horizon
    let xr = floats(&ev["figures"]["step"]["panels"][0]["x_range"]);
    let ts = ev["metrics"]["settling_time"].as_f64().unwrap();
    let tp = ev["metrics"]["peak_time"].as_f64().unwrap();
    assert!((xr[1] - 1.5 * ts.max(tp)).abs() < 1e-4, "{xr:?} {ts} {tp}");
    assert_eq!(ev["metrics"]["margins_meaningful"], true);
    // seed 003's structure (3 unknowns for 4 conditions): tau follows from gamma_1, gamma_2, a result
    let tau = ev["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == "cdm.tau")
        .unwrap();
    assert_eq!(tau["kind"], "result", "{tau}");
    assert!(
        tau["note"].as_str().unwrap().contains("3 unknowns"),
        "{tau}"
    );
    let keys: Vec<&str> = ev["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["key"].as_str().unwrap())
        .collect();
    assert_eq!(
        keys,
        [
            "cdm.ac.0",
            "cdm.bc.0",
            "cdm.bc.1",
            "cdm.gamma.0",
            "cdm.gamma.1",
            "cdm.tau"
        ]
    );
    // a coefficient change (+10 % on k0) is analysed as it is: P = 0.25 s^3 + 1.25 s^2 + 3.125 s + 3.4375
    let doc = ev["doc"].clone();
    let ch = c
        .send(
            "POST",
            "/api/evaluate",
            &json!({"doc": doc, "set": {"key": "cdm.bc.1", "value": 3.4375}}),
        )
        .json();
    let p = floats(&ch["metrics"]["design"]["diagram_coeffs"]);
    let want = [0.25, 1.25, 3.125, 3.4375];
    assert!(
        p.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{p:?}"
    );
    assert_ne!(ch["figures"]["diagram"], ev["figures"]["diagram"]);
    assert_ne!(ch["figures"]["step"], ev["figures"]["step"]);
    // gamma_1 = a1^2/(a0 a2) = 3.125^2/(3.4375 * 1.25)
    let g1 = ch["metrics"]["gamma"][0].as_f64().unwrap();
    assert!((g1 - 3.125f64.powi(2) / (3.4375 * 1.25)).abs() < 1e-12);
    // save, list, fetch, update with its version, a stale version refused, rename, duplicate, delete
    let row = c.send("POST", "/api/designs", &json!({"doc": doc})).json();
    let id = row["id"].as_i64().unwrap();
    assert_eq!(row["version"], 1);
    let list = c.get("/api/designs").json();
    let first = &list["designs"][0];
    assert_eq!(first["id"], id);
    assert!((first["summary"]["phase_margin_deg"].as_f64().unwrap() - 52.9352).abs() < 1e-3);
    let got = c.get(&format!("/api/designs/{id}")).json();
    assert_eq!(got["doc"], doc);
    let up = c.send(
        "PUT",
        &format!("/api/designs/{id}"),
        &json!({"doc": ch["doc"], "version": 1}),
    );
    assert_eq!(up.status, 200, "{}", up.body);
    assert_eq!(up.json()["version"], 2);
    let stale = c.send(
        "PUT",
        &format!("/api/designs/{id}"),
        &json!({"doc": doc, "version": 1}),
    );
    assert_eq!(stale.status, 409, "{}", stale.body);
    assert!(
        stale.json()["error"]["message"]
            .as_str()
            .unwrap()
            .contains("version 2")
    );
    let rn = c.send(
        "PATCH",
        &format!("/api/designs/{id}"),
        &json!({"name": "motor A"}),
    );
    assert_eq!(rn.json()["name"], "motor A");
    let dup = c
        .send("POST", &format!("/api/designs/{id}/duplicate"), &json!({}))
        .json();
    assert_eq!(dup["name"], "motor A (copy)");
    let cmp = c
        .send("POST", "/api/compare", &json!({"a": id, "b": dup["id"]}))
        .json();
    assert_eq!(cmp["a"]["metrics"]["stable"], true);
    assert_eq!(cmp["a"]["doc"]["cdm"], cmp["b"]["doc"]["cdm"]);
    assert_eq!(cmp["b"]["name"], "motor A (copy)");
    // the overlay: both designs in each figure, one legend entry each
    for k in ["step", "disturbance", "bode"] {
        let svg = cmp["overlay"][k].as_str().unwrap();
        assert!(
            svg.contains("A: motor A") && svg.contains("B: motor A (copy)"),
            "{k}"
        );
    }
    // export: the design file runs through `seigyo design`'s builder to the same controller
    let t = c.get(&format!("/api/designs/{id}/export?format=toml"));
    assert_eq!(t.status, 200);
    assert!(
        t.header("content-disposition")
            .unwrap()
            .contains("motor_A.toml")
    );
    let rep = seigyo_report::design::build(&t.body, "export").unwrap();
    let d0 = &rep.results["designs"][0];
    assert_eq!(floats(&d0["design"]["bc"]), [2.125, 3.4375]);
    assert!(rep.figures.iter().any(|f| f.1 == "cdm"));
    let h = c.get(&format!("/api/designs/{id}/export?format=html"));
    assert!(h.body.starts_with("<!DOCTYPE html>") && h.body.contains("<svg"));
    let code = c.get(&format!("/api/designs/{id}/export?format=runtime&ts=0.01"));
    // seed 003's controller differentiates the output (deg Bc > deg Ac): no causal difference equation
    assert_eq!(code.status, 422, "{}", code.body);
    assert!(code.body.contains("improper"), "{}", code.body);
    assert_eq!(
        c.get(&format!("/api/designs/{id}/export?format=pdf"))
            .status,
        400
    );
    assert_eq!(
        c.send("DELETE", &format!("/api/designs/{id}"), &json!({}))
            .status,
        200
    );
    assert_eq!(c.get(&format!("/api/designs/{id}")).status, 404);
    assert_eq!(c.get("/api/health").json()["ok"], true);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pid_pole_placement_and_smith_agree_with_the_core() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let mut doc = c.get("/api/default").json();
    // AMIGO on the FOPTD plant of seed 001
    doc["plant"] = json!({"mode": "expr", "expr": "exp(-0.1*s)/(0.1*s+1)"});
    doc["method"] = json!("pid");
    doc["pid"]["rule"] = json!("amigo");
    let ev = c.send("POST", "/api/optimize", &json!({"doc": doc}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    let g = seigyo::expr::parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    let t = seigyo::pid::rule(
        &g,
        seigyo::pid::Rule::Amigo,
        seigyo::pid::Form::Pid,
        seigyo::fit::FitMethod::Step,
    )
    .unwrap();
    for (k, v) in [("kp", t.pid.kp), ("ki", t.pid.ki), ("kd", t.pid.kd)] {
        assert!(
            (ev["doc"]["pid"][k].as_f64().unwrap() - v).abs() < 1e-12,
            "{k}"
        );
    }
    let code = c.send(
        "POST",
        "/api/export",
        &json!({"doc": ev["doc"], "format": "runtime", "ts": 0.01, "algorithm": "velocity"}),
    );
    assert!(code.body.contains("VelocityPid"), "{}", code.body);
    // AMIGO's PID has an ideal derivative; a filtered one carries N = Td/tf into the runtime
    let mut f = ev["doc"].clone();
    f["pid"]["tf"] = json!(0.002);
    let code = c.send(
        "POST",
        "/api/export",
        &json!({"doc": f, "format": "runtime", "ts": 0.001}),
    );
    let n = t.pid.kd / t.pid.kp / 0.002;
    assert!(
        code.body.contains(&format!("cfg.n = Some({n:e}_f32)")),
        "{n}: {}",
        code.body
    );
    // pole placement at 40 Hz on seed 000's valve, with the 160 Hz filter: stable with the exact delay
    let mut pp = doc.clone();
    pp["plant"] = json!({"mode": "expr", "expr": "0.4*exp(-0.008*s)"});
    pp["method"] = json!("pole-placement");
    pp["pole_placement"] = json!({"placement": "multiple", "pole_hz": 40.0, "filter_hz": 160.0});
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": pp})).json();
    let want = seigyo::pid::pole_placement(
        &seigyo::expr::parse("0.4*exp(-0.008*s)").unwrap(),
        seigyo::pid::Placement::Multiple,
        2.0 * std::f64::consts::PI * 40.0,
        2,
    )
    .unwrap();
    assert!((ev["metrics"]["design"]["kp"].as_f64().unwrap() - want.kp.unwrap()).abs() < 1e-12);
    assert_eq!(ev["metrics"]["stable"], true);
    // the dead time keeps the characteristic equation a quasi-polynomial: the diagram is the Padé
    // model's, and a note says so
    assert!(
        ev["figures"]["diagram"]["title"]
            .as_str()
            .unwrap()
            .contains("Padé [2/2] model of the loop")
    );
    assert!(ev["notes"].to_string().contains("Padé [2/2] model"));
    // 70 Hz: unstable (seed 000's experiment)
    pp["pole_placement"]["pole_hz"] = json!(70.0);
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": pp})).json();
    assert_eq!(ev["metrics"]["stable"], false);
    // its margins are no stability margins: the core says so, a note too
    assert_eq!(ev["metrics"]["margins_meaningful"], false);
    assert!(
        ev["notes"].to_string().contains("not stability margins"),
        "{}",
        ev["notes"]
    );
    // 80 Hz: tau_d < 0, the core's note on the unstable controller (issue 18 item 7)
    pp["pole_placement"]["pole_hz"] = json!(80.0);
    pp["pole_placement"]["filter_hz"] = json!(0.0);
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": pp})).json();
    assert!(ev["metrics"]["design"]["tau_d"].as_f64().unwrap() < 0.0);
    assert!(
        ev["notes"]
            .to_string()
            .contains("derivative-filter constant tau_d"),
        "{}",
        ev["notes"]
    );
    // Smith predictor: calculation optimize puts the IMC PI of the model (T = 1: kp = 1/lambda,
    // ki = 1/lambda for exp(-s)/(s+1))
    let mut sm = doc.clone();
    sm["plant"] = json!({"mode": "expr", "expr": "exp(-1.2*s)/(s+1)"});
    sm["method"] = json!("smith");
    sm["smith"] = json!({"model": "exp(-1*s)/(s+1)", "kp": 1.0, "ki": 1.0, "lambda": 0.5});
    let ev = c.send("POST", "/api/optimize", &json!({"doc": sm}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    assert!((ev["doc"]["smith"]["kp"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert!((ev["doc"]["smith"]["ki"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert_eq!(ev["metrics"]["stable"], true);
    // a Smith predictor has no single rational controller to export
    let code = c.send(
        "POST",
        "/api/export",
        &json!({"doc": ev["doc"], "format": "runtime"}),
    );
    assert_eq!(code.status, 422, "{}", code.body);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_input_is_validated_with_its_field() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let field_of = |a: &common::Answer| -> Vec<String> {
        a.json()["error"]["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["field"].as_str().unwrap().to_string())
            .collect()
    };
    for (path, value, field) in [
        ("/plant/ap", json!("0.25 1.25 x"), "plant.ap"),
        ("/plant/bp", json!("1 2 3 4 5"), "plant.bp"),
        ("/plant/delay", json!(-1.0), "plant.delay"),
        ("/cdm/tau_range", json!([5.0, 1.0]), "cdm.tau_range"),
        ("/cdm/gamma", json!([2.5, -1.0]), "cdm.gamma"),
        ("/method", json!("magic"), "method"),
        ("/settling_band", json!(2.0), "settling_band"),
    ] {
        let mut d = doc.clone();
        *d.pointer_mut(path).unwrap() = value;
        let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
        assert_eq!(a.status, 400, "{path}: {}", a.body);
        assert_eq!(field_of(&a), [field], "{path}");
    }
    let mut d = doc.clone();
    d["plant"] = json!({"mode": "expr", "expr": "exp(0.1*s)/(s+1)"});
    let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
    assert_eq!(field_of(&a), ["plant.expr"], "{}", a.body);
    // unknown fields and wrong types name themselves; nothing panics
    let a = c.send("POST", "/api/evaluate", &json!({"doc": doc, "colour": 3}));
    assert_eq!(a.status, 400);
    assert!(a.body.contains("colour"), "{}", a.body);
    let mut d = doc.clone();
    d["cdm"]["ac_deg"] = json!("one");
    let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
    assert!(a.status == 400 && a.body.contains("ac_deg"), "{}", a.body);
    let a = c.send(
        "POST",
        "/api/evaluate",
        &json!({"doc": doc, "set": {"key": "cdm.nothing", "value": 1.0}}),
    );
    assert_eq!(field_of(&a), ["cdm.nothing"]);
    let h = c.host();
    let a = raw(
        c.port,
        "POST",
        "/api/evaluate",
        &[("Host", &h), ("X-Seigyo-Token", &c.token)],
        b"{not json",
    );
    assert_eq!(a.status, 400);
    assert_eq!(a.json()["error"]["kind"], "bad_request");
    assert_eq!(c.get("/api/designs/abc").status, 400);
    assert_eq!(c.get("/api/designs/999999").status, 404);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn token_host_origin_size_and_paths_are_guarded() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let h = c.host();
    let port = c.port;
    // no token, a wrong token: 401, for the page and the API
    for path in ["/", "/api/designs", "/api/default"] {
        assert_eq!(
            raw(port, "GET", path, &[("Host", &h)], b"").status,
            401,
            "{path}"
        );
        assert_eq!(
            raw(
                port,
                "GET",
                path,
                &[("Host", &h), ("X-Seigyo-Token", "0123456789abcdef")],
                b""
            )
            .status,
            401
        );
    }
    // the first visit with the token: to `/` with the session cookie (security.rs has the details)
    let first = raw(
        port,
        "GET",
        &format!("/?token={}", c.token),
        &[("Host", &h)],
        b"",
    );
    assert_eq!(first.status, 303);
    let cookie = first
        .header("set-cookie")
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .to_string();
    let page = raw(port, "GET", "/", &[("Host", &h), ("Cookie", &cookie)], b"");
    assert_eq!(page.status, 200);
    assert!(page.body.contains("seigyo studio"));
    assert!(
        page.header("content-security-policy")
            .unwrap()
            .contains("default-src 'none'")
    );
    // a foreign Host (DNS rebinding) is refused even with the token
    for host in [
        "evil.example",
        "evil.example:80",
        &format!("127.0.0.2:{port}"),
        "",
    ] {
        let a = raw(
            port,
            "GET",
            "/api/designs",
            &[("Host", host), ("X-Seigyo-Token", &c.token)],
            b"",
        );
        assert_eq!(a.status, 403, "Host {host}");
    }
    assert_eq!(
        raw(
            port,
            "GET",
            "/api/designs",
            &[
                ("Host", &format!("localhost:{port}")),
                ("X-Seigyo-Token", &c.token)
            ],
            b""
        )
        .status,
        200
    );
    // Origin: only the studio's own page
    let evil = raw(
        port,
        "POST",
        "/api/designs",
        &[
            ("Host", &h),
            ("X-Seigyo-Token", &c.token),
            ("Origin", "http://evil.example"),
            ("Content-Type", "application/json"),
        ],
        b"{}",
    );
    assert_eq!(evil.status, 403);
    let own = raw(
        port,
        "GET",
        "/api/designs",
        &[
            ("Host", &h),
            ("X-Seigyo-Token", &c.token),
            ("Origin", &format!("http://{h}")),
        ],
        b"",
    );
    assert_eq!(own.status, 200);
    // bodies over 256 KiB
    let big = vec![b' '; 300 * 1024];
    let a = raw(
        port,
        "POST",
        "/api/evaluate",
        &[("Host", &h), ("X-Seigyo-Token", &c.token)],
        &big,
    );
    assert_eq!(a.status, 413);
    // paths: nothing outside the routes, never a file
    for path in [
        "/../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/api/designs/..%2F..%2Fetc%2Fpasswd",
        "/static/../Cargo.toml",
        "/ui.html",
    ] {
        let a = raw(
            port,
            "GET",
            path,
            &[("Host", &h), ("X-Seigyo-Token", &c.token)],
            b"",
        );
        assert!(a.status == 404 || a.status == 400, "{path}: {}", a.status);
        assert!(!a.body.contains("root:") && !a.body.contains("[package]"));
    }
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_long_computation_answers_with_an_error_and_the_server_keeps_serving() {
    let (running, c, dir) = studio(Duration::from_millis(40));
    let mut doc = c.get("/api/default").json();
    // an IAE optimisation on a 12th-order plant with dead time: far longer than the 40 ms deadline
    doc["plant"] = json!({"mode": "expr", "expr": "exp(-5*s)/(s+1)^12"});
    doc["method"] = json!("pid");
    doc["pid"]["rule"] = json!("optimal");
    let t0 = std::time::Instant::now();
    let a = c.send("POST", "/api/optimize", &json!({"doc": doc}));
    assert_eq!(a.status, 503, "{}", a.body);
    assert_eq!(a.json()["error"]["kind"], "timeout");
    assert!(t0.elapsed() < Duration::from_secs(5));
    // the computation itself was stopped at its deadline: its worker is free (issue 18 item 2: it once
    // kept running for minutes)
    c.wait_running(0, Duration::from_secs(3));
    let h = c.get("/api/health").json();
    assert_eq!(h["computations"]["stopped"], 1, "{h}");
    assert_eq!(c.get("/api/default").status, 200);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_tabs_saving_the_same_version_one_wins() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let row = c.send("POST", "/api/designs", &json!({"doc": doc})).json();
    let id = row["id"].as_i64().unwrap();
    let hs: Vec<_> = (0..2)
        .map(|k| {
            let c = c.clone();
            let mut d = doc.clone();
            d["name"] = json!(format!("tab {k}"));
            std::thread::spawn(move || {
                c.send(
                    "PUT",
                    &format!("/api/designs/{id}"),
                    &json!({"doc": d, "version": 1}),
                )
                .status
            })
        })
        .collect();
    let mut codes: Vec<u16> = hs.into_iter().map(|h| h.join().unwrap()).collect();
    codes.sort();
    assert_eq!(codes, [200, 409]);
    assert_eq!(c.get(&format!("/api/designs/{id}")).json()["version"], 2);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn specifications_are_checked_and_drive_the_spec_rule() {
    let (running, c, dir) = studio(Duration::from_secs(60));
    let mut doc = c.get("/api/default").json();
    // seed 003: overshoot 0.96 % meets <= 5 %, PM 52.9 deg misses >= 60 deg
    doc["spec"] = json!({"overshoot_pct": 5.0, "pm_deg": 60.0});
    let ev = c.send("POST", "/api/optimize", &json!({"doc": doc})).json();
    let rows = ev["metrics"]["spec"].as_array().unwrap();
    let met = |n: &str| {
        rows.iter().find(|r| r["name"] == n).unwrap()["met"]
            .as_bool()
            .unwrap()
    };
    assert!(met("overshoot_pct") && !met("pm_deg"), "{rows:?}");
    // the PID rule "spec" meets its bounds on the seed 001 plant (checked by the design's own analysis)
    let mut p = doc.clone();
    p["plant"] = json!({"mode": "expr", "expr": "exp(-0.1*s)/(0.1*s+1)"});
    p["method"] = json!("pid");
    p["pid"]["rule"] = json!("spec");
    p["spec"] = json!({"overshoot_pct": 5.0, "pm_deg": 60.0});
    let ev = c.send("POST", "/api/optimize", &json!({"doc": p}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    assert!(
        ev["metrics"]["spec"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["met"] == true),
        "{}",
        ev["metrics"]["spec"]
    );
    assert!(ev["metrics"]["overshoot_pct"].as_f64().unwrap() <= 5.0 + 1e-6);
    assert!(ev["metrics"]["phase_margin_deg"].as_f64().unwrap() >= 60.0 - 1e-6);
    // the rule needs a bound; a bound must be sensible
    p["spec"] = json!({});
    let a = c.send("POST", "/api/optimize", &json!({"doc": p}));
    assert_eq!(a.status, 400);
    assert!(a.body.contains("spec.overshoot_pct"), "{}", a.body);
    p["spec"] = json!({"ms": 0.5});
    let a = c.send("POST", "/api/optimize", &json!({"doc": p}));
    assert!(a.status == 400 && a.body.contains("spec.ms"), "{}", a.body);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The page's choice lists come from the core's name tables: every method (the lead-lag design included,
/// added to the core alone), rule, form, structure and placement, with the core's names.
#[test]
fn schema_lists_the_core_tables() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let sc = c.get("/api/schema").json();
    let names = |k: &str| -> Vec<String> {
        sc[k]
            .as_array()
            .unwrap_or_else(|| panic!("{k}: {sc}"))
            .iter()
            .map(|x| x["name"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names("methods"), seigyo::design::MethodKind::NAMES);
    assert!(names("methods").contains(&"lead-lag".to_string()));
    assert_eq!(names("rules"), seigyo::design::TuneRule::NAMES);
    assert_eq!(names("forms"), seigyo::pid::Form::NAMES);
    assert_eq!(names("structures"), seigyo::design::StructureKind::NAMES);
    assert_eq!(names("placements"), seigyo::pid::Placement::NAMES);
    assert!(!names("studio_rules").contains(&"loopshape".to_string()));
    // the methods with their own card (the page builds a generic card for every other one)
    assert_eq!(
        sc["studio_cards"],
        json!(["cdm", "pid", "tune", "pole-placement", "smith"])
    );
    drop((running, dir));
}

/// A core method without a card of its own (lead-lag) is designed through the document's `params`, read by
/// the core's own `Deserialize`: the result is the core's design to the last bit (`seigyo::design::design`
/// on the same method), its numeric keys are design-screen parameters, and a wrong key or value is named.
#[test]
fn a_method_without_its_own_card_is_designed_from_its_params() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let sc = c.get("/api/schema").json();
    // the page builds the card from this schema: the keys with their descriptions
    let props = &sc["params"]["lead-lag"]["properties"];
    assert!(
        props["wc_rad_s"]["description"]
            .as_str()
            .is_some_and(|d| d.contains("crossover")),
        "{props}"
    );
    let mut doc = c.get("/api/default").json();
    doc["plant"] = json!({"mode": "expr", "expr": "exp(-0.1*s)/(s*(s+1))"});
    doc["method"] = json!("lead-lag");
    doc["params"] = json!({"wc_rad_s": 2.0, "pm_deg": 45.0});
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": doc}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    // the core, called directly on the same method
    let g = seigyo::expr::parse("exp(-0.1*s)/(s*(s+1))").unwrap();
    let m: seigyo::design::Method =
        serde_json::from_value(json!({"method": "lead-lag", "wc_rad_s": 2.0, "pm_deg": 45.0}))
            .unwrap();
    let d = m.design("d", &seigyo::design::Context::new(&g)).unwrap();
    assert_eq!(ev["controller"], json!(d.controller));
    let pm = ev["metrics"]["phase_margin_deg"].as_f64().unwrap();
    assert!(
        (pm - 45.0).abs() < 1e-6,
        "phase margin {pm} at the chosen crossover"
    );
    assert_eq!(ev["metrics"]["stable"], true);
    // the numeric keys are the design screen's parameters; setting one redesigns
    let keys: Vec<&str> = ev["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["key"].as_str().unwrap())
        .collect();
    assert_eq!(keys, ["params.pm_deg", "params.wc_rad_s"]);
    let ev2 = c.send(
        "POST",
        "/api/evaluate",
        &json!({"doc": ev["doc"], "set": {"key": "params.pm_deg", "value": 50.0}}),
    );
    assert_eq!(ev2.status, 200, "{}", ev2.body);
    let pm = ev2.json()["metrics"]["phase_margin_deg"].as_f64().unwrap();
    assert!((pm - 50.0).abs() < 1e-6, "{pm}");
    // an unknown key and a wrong type are refused, named
    for (params, needle) in [
        (json!({"wc_rad_s": 2.0, "pm_deg": 45.0, "w": 1}), "w"),
        (json!({"wc_rad_s": "fast", "pm_deg": 45.0}), "fast"),
    ] {
        doc["params"] = params;
        let r = c.send("POST", "/api/evaluate", &json!({"doc": doc}));
        assert_eq!(r.status, 400, "{}", r.body);
        assert!(
            r.body.contains("params") && r.body.contains(needle),
            "{}",
            r.body
        );
    }
    // the studio's own cards stay theirs: `tune` is the pid card's "calculation optimize"
    doc["method"] = json!("tune");
    let r = c.send("POST", "/api/evaluate", &json!({"doc": doc}));
    assert_eq!(r.status, 400, "{}", r.body);
    assert!(r.body.contains("edited as 'pid'"), "{}", r.body);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 18 item 3: a value a field cannot take is refused naming that field, in words (never the
/// parser's wording or its position, "expected f64 at line 1 column 503"); nothing is computed from it.
/// Each body is the default document with one value replaced as a client could send it: `null` (what a
/// browser's JSON makes of NaN or Infinity), text, a literal `1e400`, a fraction where a degree is whole.
#[test]
fn bad_values_are_refused_naming_the_field_in_words() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let h = c.host();
    let post = |path: &str, body: &str| {
        raw(
            c.port,
            "POST",
            path,
            &[
                ("Host", &h),
                ("X-Seigyo-Token", &c.token),
                ("Content-Type", "application/json"),
            ],
            body.as_bytes(),
        )
    };
    // `pointer` set to `literal` (raw JSON text: `1e400` cannot be built as a serde_json value)
    let body = |pointer: &str, literal: &str, set: Option<&str>| -> String {
        let mut d = doc.clone();
        *d.pointer_mut(pointer).unwrap() = json!(987654.25);
        let mut b = json!({"doc": d});
        if let Some(key) = set {
            b["set"] = json!({"key": key, "value": 0.5});
        }
        b.to_string().replacen("987654.25", literal, 1)
    };
    let refused = |a: &common::Answer, field: &str, words: &str| {
        assert_eq!(a.status, 400, "{field}: {}", a.body);
        let j = a.json();
        assert_eq!(j["error"]["kind"], "invalid", "{}", a.body);
        let f = &j["error"]["fields"][0];
        assert_eq!(f["field"], field, "{}", a.body);
        let m = f["message"].as_str().unwrap();
        assert!(m.contains(words), "{field}: '{m}' lacks '{words}'");
        for parser in ["line 1", "column", "f64", "usize", "invalid type"] {
            assert!(!a.body.contains(parser), "{field}: parser text: {}", a.body);
        }
    };
    for (pointer, literal, field, words) in [
        ("/plant/delay", "null", "plant.delay", "a number"),
        (
            "/plant/delay",
            "\"abc\"",
            "plant.delay",
            "not string \"abc\"",
        ),
        ("/plant/delay", "1e400", "plant.delay", "out of range"),
        ("/cdm/ac_deg", "1.5", "cdm.ac_deg", "a whole number"),
        ("/cdm/ac_deg", "-1", "cdm.ac_deg", "not -1"),
        ("/cdm/bc_deg", "null", "cdm.bc_deg", "a whole number"),
        ("/spec/pm_deg", "1e400", "spec.pm_deg", "out of range"),
        (
            "/spec/overshoot_pct",
            "\"5%\"",
            "spec.overshoot_pct",
            "a number",
        ),
        ("/cdm/gamma/1", "null", "cdm.gamma", "entry 2"),
        ("/cdm/tau_range/0", "\"1,5\"", "cdm.tau_range", "entry 1"),
        ("/settling_band", "1e999", "settling_band", "out of range"),
    ] {
        for route in ["/api/evaluate", "/api/optimize", "/api/designs"] {
            let a = post(route, &body(pointer, literal, None));
            refused(&a, field, words);
        }
    }
    // the value of a design-screen change
    let mut b = json!({"doc": doc, "set": {"key": "cdm.tau", "value": 987654.25}}).to_string();
    for (literal, words) in [
        ("null", "a number"),
        ("\"\"", "a number"),
        ("1e400", "out of range"),
    ] {
        let a = post("/api/evaluate", &b.replacen("987654.25", literal, 1));
        refused(&a, "set.value", words);
        b = json!({"doc": doc, "set": {"key": "cdm.tau", "value": 987654.25}}).to_string();
    }
    // nothing was saved from a refused body
    assert_eq!(c.get("/api/designs").json()["designs"], json!([]));
    // the runtime export's sample time: a field of its own, read strictly, positive
    let saved = c.send("POST", "/api/designs", &json!({"doc": doc}));
    assert_eq!(saved.status, 200, "{}", saved.body);
    let id = saved.json()["id"].as_i64().unwrap();
    for (ts, words) in [
        ("0,01", "use a decimal point: 0.01"),
        ("abc", "not a number"),
        ("", "enter a number"),
        ("1e400", "out of range"),
        ("0", "positive"),
        ("-0.01", "positive"),
        ("inf", "not a number"),
        ("NaN", "not a number"),
    ] {
        let a = c.get(&format!(
            "/api/designs/{id}/export?format=runtime&ts={}",
            ts.replace(',', "%2C")
        ));
        refused(&a, "ts", words);
    }
    let a = post(
        "/api/export",
        &json!({"doc": doc, "format": "runtime", "ts": 987654.25})
            .to_string()
            .replacen("987654.25", "\"0.01\"", 1),
    );
    refused(&a, "ts", "a number");
    let a = c.get(&format!("/api/designs/{id}/export?format=runtime&dt=0.01"));
    assert_eq!(a.status, 400);
    assert!(a.body.contains("'dt'"), "{}", a.body);
    // a valid sample time reaches the computation: seed 003's controller is improper, said so (422)
    let a = c.get(&format!("/api/designs/{id}/export?format=runtime&ts=0.005"));
    assert_eq!(a.status, 422, "{}", a.body);
    assert!(a.body.contains("improper"), "{}", a.body);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 18 item 1: the verdict and the roots are those of `P(s) = Ac Ap + Bc Bp`: seed 003's `Ac = 1`,
/// `Bc = -0.5 s + 0.3` gives `P = 0.25 s^3 + 1.25 s^2 + 0.5 s + 0.3` (Hurwitz: `1.25 * 0.5 > 0.25 * 0.3`),
/// three roots, none at `Bc`'s zero `+0.6`; the designed `Bc = 2.125 s + 3.125` three roots, none at
/// `-k0/k1`.
#[test]
fn cdm_verdict_and_roots_are_the_characteristic_polynomials() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let ev = c.send("POST", "/api/optimize", &json!({"doc": doc})).json();
    let ch = &ev["characteristic"];
    assert_eq!(ch["label"], "P(s) = Ac·Ap + Bc·Bp");
    assert_eq!(ch["roots"].as_array().unwrap().len(), 3, "{ch}");
    assert_eq!(ch["complete"], true);
    assert!(ch["roots"].as_array().unwrap().iter().all(|r| {
        let re = r[0].as_f64().unwrap();
        re < 0.0 && (re + 3.125 / 2.125).abs() > 1e-3
    }));
    let mut d = ev["doc"].clone();
    d["cdm"]["ac"] = json!([1.0]);
    d["cdm"]["bc"] = json!([-0.5, 0.3]);
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": d}));
    assert_eq!(ev.status, 200, "{}", ev.body);
    let ev = ev.json();
    assert_eq!(ev["metrics"]["stable"], true, "{}", ev["metrics"]);
    let ch = &ev["characteristic"];
    assert_eq!(
        ch["polynomial"], "0.25*s^3 + 1.25*s^2 + 0.5*s + 0.3",
        "{ch}"
    );
    let roots = ch["roots"].as_array().unwrap();
    assert_eq!(roots.len(), 3, "{ch}");
    let sum: f64 = roots.iter().map(|r| r[0].as_f64().unwrap()).sum();
    assert!(
        (sum + 5.0).abs() < 1e-9,
        "Vieta: the roots sum to -a2/a3 = -5: {ch}"
    );
    assert!(roots.iter().all(|r| r[0].as_f64().unwrap() < 0.0), "{ch}");
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 18 item 7: the messages of the design screen. A CDM target that cannot be met is named beside
/// its field (a gamma list of the wrong length: `cdm.gamma`; a fixed tau with fixed gammas on seed 003's
/// structure: `cdm.tau_range`), with the core's sentence; a generic card's bad value is named beside its
/// key in words (no `expected f64`); a Smith predictor's delay margin is the loop's (2.3485 s next to
/// PM 68.2 deg for `e^{-s}/(s + 1)` with the PI `(s + 1)/s`, the core's test has its independent truth).
#[test]
fn messages_name_their_fields_in_words() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let error = |a: &common::Answer| -> (Vec<String>, String) {
        let j = a.json();
        let f = j["error"]["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["field"].as_str().unwrap().to_string())
            .collect();
        (f, j["error"]["message"].as_str().unwrap_or("").to_string())
    };
    let mut d = doc.clone();
    d["cdm"]["gamma"] = json!([2.5, 2.0, 2.0]);
    let a = c.send("POST", "/api/optimize", &json!({"doc": d}));
    assert_eq!(a.status, 400, "{}", a.body);
    let (f, m) = error(&a);
    assert_eq!(f, ["cdm.gamma"], "{m}");
    assert!(m.contains("give 2 stability indices"), "{m}");
    let mut d = doc.clone();
    d["cdm"]["tau_range"] = json!([1.5, 1.5]);
    let a = c.send("POST", "/api/optimize", &json!({"doc": d}));
    let (f, m) = error(&a);
    assert_eq!(f, ["cdm.tau_range"], "{m}");
    assert!(
        m.contains("3 unknowns") && m.contains("raise deg Ac/Bc"),
        "{m}"
    );
    // the request reader's sentences in words: a range of one entry, a change without its value
    let mut d = doc.clone();
    d["cdm"]["tau_range"] = json!([1.0]);
    let (f, m) = error(&c.send("POST", "/api/evaluate", &json!({"doc": d})));
    assert_eq!(f, ["cdm.tau_range"], "{m}");
    assert!(
        m.contains("2 entries are required, not 1") && !m.contains("invalid length"),
        "{m}"
    );
    let (f, m) = error(&c.send(
        "POST",
        "/api/evaluate",
        &json!({"doc": doc, "set": {"key": "cdm.tau"}}),
    ));
    assert_eq!(f, ["set"], "{m}");
    assert!(m.contains("is required") && !m.contains('`'), "{m}");
    // a generic card (lead-lag): a text where a number goes, an unknown key
    let mut d = doc.clone();
    d["method"] = json!("lead-lag");
    d["plant"] = json!({"mode": "expr", "expr": "exp(-0.1*s)/(s*(s+1))"});
    d["params"] = json!({"wc_rad_s": "abc", "pm_deg": 45.0});
    let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
    let (f, m) = error(&a);
    assert_eq!(f, ["params.wc_rad_s"], "{m}");
    assert!(
        !m.contains("expected f64") && !m.contains("invalid type") && m.contains("a number"),
        "{m}"
    );
    d["params"] = json!({"wc_rad_s": 2.0, "pm_deg": 45.0, "bogus": 1.0});
    let (f, m) = error(&c.send("POST", "/api/evaluate", &json!({"doc": d})));
    assert_eq!(f, ["params"], "{m}");
    assert!(
        m.contains("unknown parameter") && m.contains("wc_rad_s") && !m.contains('`'),
        "{m}"
    );
    // Smith predictor: the delay margin of the loop as it is
    let mut d = doc.clone();
    d["method"] = json!("smith");
    d["plant"] = json!({"mode": "expr", "expr": "exp(-1*s)/(s+1)"});
    d["smith"] = json!({"model": "", "kp": 1.0, "ki": 1.0, "lambda": 0.5});
    let ev = c.send("POST", "/api/evaluate", &json!({"doc": d})).json();
    let m = &ev["metrics"];
    assert!(
        (m["phase_margin_deg"].as_f64().unwrap() - 68.185).abs() < 0.01,
        "{m}"
    );
    assert!(
        (m["delay_margin_s"].as_f64().unwrap() - 2.348451).abs() < 1e-5,
        "{m}"
    );
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The slow design: "IAE-optimal" on `exp(-1e4*s)/(s+1)` (~8 s of a debug build's worker, once
/// ~4 minutes of a release build's before its answer was dropped at the deadline).
fn slow_doc(c: &Client) -> Value {
    let mut doc = c.get("/api/default").json();
    doc["name"] = json!("slow");
    doc["plant"] = json!({"mode": "expr", "expr": "exp(-1e4*s)/(s+1)"});
    doc["method"] = json!("pid");
    doc["pid"]["rule"] = json!("optimal");
    doc
}

/// Starts the slow design from `tab` on a thread; its answer comes out of the handle.
fn start_slow(c: &Client, tab: &str) -> std::thread::JoinHandle<(common::Answer, Duration)> {
    let (c, tab, doc) = (c.clone(), tab.to_string(), slow_doc(c));
    std::thread::spawn(move || {
        let t0 = std::time::Instant::now();
        let a = c.send_tab(&tab, "POST", "/api/optimize", &json!({"doc": doc}));
        (a, t0.elapsed())
    })
}

/// Issue 18 item 2: two slow designs running (the "busy for the whole time"): listing, saving,
/// evaluating and the health check still answer at once; the Cancel request stops each tab's own
/// computation (answered 499 `cancelled`) and frees its worker.
#[test]
fn slow_designs_never_block_storage_and_cancel_frees_their_workers() {
    let (running, c, dir) = studio_with(Duration::from_secs(120), Some(4));
    let slow_a = start_slow(&c, "tab-a");
    let slow_b = start_slow(&c, "tab-b");
    c.wait_running(2, Duration::from_secs(10));
    let prompt = |what: &str, a: &common::Answer, t: Duration| {
        assert_eq!(a.status, 200, "{what}: {}", a.body);
        assert!(t < Duration::from_secs(5), "{what} took {t:?}");
        println!("{what} beside two slow designs: {} ms", t.as_millis());
    };
    let timed = |f: &dyn Fn() -> common::Answer| {
        let t0 = std::time::Instant::now();
        let a = f();
        (a, t0.elapsed())
    };
    let doc = c.get("/api/default").json();
    let (a, t) = timed(&|| c.get("/api/designs"));
    prompt("list", &a, t);
    let (a, t) = timed(&|| c.get("/api/health"));
    prompt("health", &a, t);
    let (a, t) = timed(&|| c.send_tab("tab-c", "POST", "/api/designs", &json!({"doc": doc})));
    prompt("save", &a, t);
    let (a, t) = timed(&|| c.send_tab("tab-c", "POST", "/api/evaluate", &json!({"doc": doc})));
    prompt("evaluate", &a, t);
    // both still running (the check above is meaningful), then tab A's Cancel: only A's stops
    assert_eq!(
        c.running(),
        2,
        "the slow designs ended before the test could use them"
    );
    let cancel = |tab: &str| {
        common::raw(
            c.port,
            "POST",
            "/api/cancel",
            &[
                ("Host", &c.host()),
                ("X-Seigyo-Token", &c.token),
                ("X-Seigyo-Tab", tab),
            ],
            b"",
        )
    };
    let t0 = std::time::Instant::now();
    let r = cancel("tab-a");
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(r.json()["cancelled"], 1);
    let (a, _) = slow_a.join().unwrap();
    assert_eq!(a.status, 499, "{}", a.body);
    assert_eq!(a.json()["error"]["kind"], "cancelled");
    c.wait_running(1, Duration::from_secs(3));
    println!(
        "tab A's worker freed {} ms after Cancel",
        t0.elapsed().as_millis()
    );
    // a tab with nothing running: nothing cancelled; then B's
    assert_eq!(cancel("tab-z").json()["cancelled"], 0);
    assert_eq!(cancel("tab-b").json()["cancelled"], 1);
    let (b, _) = slow_b.join().unwrap();
    assert_eq!(b.status, 499, "{}", b.body);
    c.wait_running(0, Duration::from_secs(3));
    let h = c.get("/api/health").json();
    assert_eq!(h["computations"]["stopped"], 2, "{h}");
    // a cancel names its tab; a malformed tab is refused
    let r = common::raw(
        c.port,
        "POST",
        "/api/cancel",
        &[("Host", &c.host()), ("X-Seigyo-Token", &c.token)],
        b"",
    );
    assert_eq!(r.status, 400, "{}", r.body);
    assert_eq!(cancel("no spaces allowed").status, 400);
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 18 item 2: a newer design request from the same tab cancels the older one (its answer would
/// not be drawn); another tab's request does not.
#[test]
fn a_newer_request_from_the_same_tab_cancels_the_older() {
    let (running, c, dir) = studio_with(Duration::from_secs(120), Some(4));
    let doc = c.get("/api/default").json();
    let slow = start_slow(&c, "tab-a");
    c.wait_running(1, Duration::from_secs(10));
    // another tab: the slow design goes on
    let other = c.send_tab("tab-b", "POST", "/api/evaluate", &json!({"doc": doc}));
    assert_eq!(other.status, 200, "{}", other.body);
    assert_eq!(c.running(), 1, "tab B's request stopped tab A's design");
    // the same tab: the newer request is answered, the older one cancelled
    let t0 = std::time::Instant::now();
    let newer = c.send_tab("tab-a", "POST", "/api/evaluate", &json!({"doc": doc}));
    assert_eq!(newer.status, 200, "{}", newer.body);
    let (old, _) = slow.join().unwrap();
    assert_eq!(old.status, 499, "{}", old.body);
    let e = old.json();
    assert_eq!(e["error"]["kind"], "cancelled");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap()
            .contains("newer request"),
        "{e}"
    );
    c.wait_running(0, Duration::from_secs(3));
    println!(
        "the older design stopped, its worker free, {} ms after the newer request",
        t0.elapsed().as_millis()
    );
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A client that goes away (a closed tab, a reload) cancels its computation: the worker is freed.
#[test]
fn a_client_that_goes_away_frees_its_worker() {
    use std::io::Write;
    let (running, c, dir) = studio_with(Duration::from_secs(120), Some(4));
    let body = json!({"doc": slow_doc(&c)}).to_string();
    let mut s = std::net::TcpStream::connect(("127.0.0.1", c.port)).unwrap();
    write!(
        s,
        "POST /api/optimize HTTP/1.1\r\nHost: {}\r\nX-Seigyo-Token: {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        c.host(),
        c.token,
        body.len()
    )
    .unwrap();
    c.wait_running(1, Duration::from_secs(10));
    drop(s);
    c.wait_running(0, Duration::from_secs(5));
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

/// One dead-time limit, the core's, for both ways of giving the plant: the same values refused with the
/// same message (issue 18 item 2: expressions took `exp(-1e9*s)`, coefficients stopped at 1e4 s).
#[test]
fn one_dead_time_limit_for_expressions_and_coefficients() {
    let (running, c, dir) = studio(Duration::from_secs(30));
    let doc = c.get("/api/default").json();
    let message = |d: &Value, field: &str| -> String {
        let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
        assert_eq!(a.status, 400, "{}", a.body);
        let e = a.json();
        let f = e["error"]["fields"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["field"] == field)
            .unwrap_or_else(|| panic!("no {field} error: {e}"))
            .clone();
        f["message"].as_str().unwrap().to_string()
    };
    for (tau, ok) in [(1e4, true), (1.0001e4, false), (1e9, false)] {
        let mut coeffs = doc.clone();
        coeffs["plant"]["mode"] = json!("coeffs");
        coeffs["plant"]["delay"] = json!(tau);
        let mut expr = doc.clone();
        expr["plant"] =
            json!({"mode": "expr", "expr": format!("exp(-{tau:e}*s)/(0.25*s^3+1.25*s^2+s)")});
        if ok {
            // taken (the CDM design may then refuse for its own reasons, never for the dead time)
            for d in [&coeffs, &expr] {
                let a = c.send("POST", "/api/evaluate", &json!({"doc": d}));
                assert!(!a.body.contains("dead time"), "{tau}: {}", a.body);
            }
            continue;
        }
        let want = seigyo::delay::check_dead_time(tau).unwrap_err().to_string();
        assert_eq!(message(&coeffs, "plant.delay"), want);
        let m = message(&expr, "plant.expr");
        assert!(m.starts_with(&want), "{tau}: '{m}' vs '{want}'");
    }
    running.stop();
    let _ = std::fs::remove_dir_all(&dir);
}
