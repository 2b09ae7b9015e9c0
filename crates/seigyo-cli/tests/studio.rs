//! `seigyo studio` as a process: a bounded load test on loopback (50 clients changing parameters for
//! `SEIGYO_STUDIO_LOAD_SECONDS`, 30 by default; no errors; p50/p99 reported) and the database after a
//! `kill -9` in the middle of saves (intact, every acknowledged save there, every row complete).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests may unwrap (workspace lints: library code only)

// the server is in the CLI only with its default `studio` feature
#![cfg(feature = "studio")]

#[path = "../../seigyo-studio/tests/common/mod.rs"]
mod common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::Client;
use serde_json::{Value, json};

fn spawn_studio(db: &std::path::Path) -> (Child, Client) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(["studio", "--port", "0", "--no-open", "--json", "--db"])
        .arg(db)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let v: Value = serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line}"));
    let c = Client {
        port: v["port"].as_u64().unwrap() as u16,
        token: v["token"].as_str().unwrap().to_string(),
    };
    (child, c)
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("seigyo-studio-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

#[test]
fn load_50_clients_changing_parameters() {
    let secs: u64 = std::env::var("SEIGYO_STUDIO_LOAD_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let dir = tmp("load");
    let (mut child, c) = spawn_studio(&dir.join("studio.sqlite3"));
    let doc = c.get("/api/default").json();
    let doc = c.send("POST", "/api/optimize", &json!({"doc": doc})).json()["doc"].clone();
    let deadline = Instant::now() + Duration::from_secs(secs);
    let errors = Arc::new(AtomicUsize::new(0));
    let threads: Vec<_> = (0..50u64)
        .map(|k| {
            let (c, doc, errors) = (c.clone(), doc.clone(), errors.clone());
            std::thread::spawn(move || {
                let keys = [("cdm.bc.0", 2.125), ("cdm.bc.1", 3.125), ("cdm.ac.0", 1.0)];
                let mut lat = Vec::new();
                let mut seed = 0x9e3779b97f4a7c15u64 ^ k;
                let mut first_error: Option<String> = None;
                while Instant::now() < deadline {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let (key, base) = keys[(seed >> 33) as usize % keys.len()];
                    let f = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4;
                    let body = json!({"doc": doc, "set": {"key": key, "value": base * (1.0 + f)}});
                    let t0 = Instant::now();
                    let a = c.send("POST", "/api/evaluate", &body);
                    lat.push(t0.elapsed().as_secs_f64() * 1e3);
                    if a.status != 200 {
                        errors.fetch_add(1, Ordering::SeqCst);
                        first_error.get_or_insert(format!("{} {}", a.status, a.body));
                    }
                }
                (lat, first_error)
            })
        })
        .collect();
    let mut all = Vec::new();
    let mut first_error = None;
    for t in threads {
        let (l, e) = t.join().unwrap();
        all.extend(l);
        if first_error.is_none() {
            first_error = e;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    all.sort_by(|a, b| a.total_cmp(b));
    let report = json!({
        "clients": 50, "seconds": secs, "requests": all.len(),
        "throughput_per_s": all.len() as f64 / secs as f64,
        "p50_ms": percentile(&all, 50.0), "p90_ms": percentile(&all, 90.0),
        "p99_ms": percentile(&all, 99.0), "max_ms": all.last().copied(),
        "errors": errors.load(Ordering::SeqCst),
        "build": if cfg!(debug_assertions) { "debug" } else { "release" },
    });
    println!("studio load test: {report}");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("studio-load.json");
    let _ = std::fs::write(&out, serde_json::to_string_pretty(&report).unwrap());
    assert_eq!(
        errors.load(Ordering::SeqCst),
        0,
        "first error: {first_error:?}"
    );
    assert!(all.len() >= 50, "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn database_survives_kill_9_during_saves() {
    let dir = tmp("kill");
    let db = dir.join("studio.sqlite3");
    let (mut child, c) = spawn_studio(&db);
    let doc = c.get("/api/default").json();
    let doc = c.send("POST", "/api/optimize", &json!({"doc": doc})).json()["doc"].clone();
    let stop = Arc::new(AtomicBool::new(false));
    let acked = Arc::new(AtomicUsize::new(0));
    let threads: Vec<_> = (0..8)
        .map(|k| {
            let (c, doc, stop, acked) = (c.clone(), doc.clone(), stop.clone(), acked.clone());
            std::thread::spawn(move || {
                let mut i = 0;
                while !stop.load(Ordering::SeqCst) {
                    let mut d = doc.clone();
                    d["name"] = json!(format!("save {k}-{i}"));
                    // after the kill the connection fails: the client sees no answer, which is fine
                    let r = c.try_send("POST", "/api/designs", &json!({"doc": d}));
                    if r.is_ok_and(|a| a.status == 200) {
                        acked.fetch_add(1, Ordering::SeqCst);
                    }
                    i += 1;
                }
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(1500));
    child.kill().unwrap(); // SIGKILL
    let _ = child.wait();
    stop.store(true, Ordering::SeqCst);
    for t in threads {
        let _ = t.join();
    }
    let acked = acked.load(Ordering::SeqCst);
    assert!(acked > 0, "no save was acknowledged before the kill");
    // the file: intact, every acknowledged save present, every row complete
    let store = seigyo_studio::db::Store::open(&db).unwrap();
    assert_eq!(store.integrity().unwrap(), "ok");
    let rows = store.list().unwrap();
    assert!(
        rows.len() >= acked,
        "{} rows for {acked} acknowledged saves",
        rows.len()
    );
    for r in &rows {
        let s = store.get(r.id).unwrap();
        assert!(s.doc.name.starts_with("save "), "{}", s.doc.name);
        assert_eq!(s.doc.cdm.bc.len(), 2);
        assert!(r.summary["phase_margin_deg"].is_number());
    }
    drop(store);
    // and the studio opens it again
    let (mut child, c) = spawn_studio(&db);
    let list = c.get("/api/designs").json();
    assert_eq!(list["designs"].as_array().unwrap().len(), rows.len());
    let _ = child.kill();
    let _ = child.wait();
    println!(
        "kill -9 during saves: {acked} acknowledged, {} rows, integrity ok",
        rows.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn studio_refuses_a_bad_database_path_and_a_busy_port() {
    let out = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args([
            "studio",
            "--port",
            "0",
            "--no-open",
            "--db",
            "/proc/no-such-dir/studio.sqlite3",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/proc/no-such-dir"));
    let dir = tmp("busy");
    let (mut child, c) = spawn_studio(&dir.join("a.sqlite3"));
    let out = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(["studio", "--no-open", "--port", &c.port.to_string(), "--db"])
        .arg(dir.join("b.sqlite3"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot listen"));
    let _ = child.kill();
    let _ = child.wait();
    let _ = std::fs::remove_dir_all(&dir);
}
