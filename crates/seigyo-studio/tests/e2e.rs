//! The studio in a real headless browser: `e2e/studio.mjs` (playwright-core driving Debian's Chromium)
//! walks seed 003's design through the three screens and saves screenshots of them into
//! `target/tmp/studio-screenshots/`.
//!
//! Ignored by `cargo test --workspace` (a fresh clone has no browser): it needs `node`, `e2e/node_modules`
//! (`npm ci` in `crates/seigyo-studio/e2e`) and `/usr/bin/chromium` (or `$CHROMIUM`). `.ci/run` installs
//! them and runs it explicitly with `cargo test -p seigyo-studio --test e2e -- --ignored`; run that way it
//! fails when something is missing. It never passes without running the browser.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
#[ignore = "needs node, chromium and e2e/node_modules (npm ci in crates/seigyo-studio/e2e); .ci/run runs it"]
fn browser_end_to_end() {
    let e2e = Path::new(env!("CARGO_MANIFEST_DIR")).join("e2e");
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let node = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let missing: Vec<&str> = [
        (!node).then_some("node"),
        (!e2e.join("node_modules/playwright-core").exists())
            .then_some("e2e/node_modules (run `npm ci` in crates/seigyo-studio/e2e)"),
        (!Path::new(&chromium).exists()).then_some("chromium (apt-get install chromium)"),
    ]
    .into_iter()
    .flatten()
    .collect();
    assert!(
        missing.is_empty(),
        "the browser test cannot run: missing {}",
        missing.join(", ")
    );
    let dir = std::env::temp_dir().join(format!("seigyo-studio-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("studio-screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    let mut cfg = seigyo_studio::Config::new();
    cfg.port = 0;
    cfg.db = dir.join("studio.sqlite3");
    let running = seigyo_studio::start(cfg).unwrap();
    let mut child = Command::new("node")
        .arg(e2e.join("studio.mjs"))
        .arg(running.url())
        .arg(&shots)
        .env("CHROMIUM", &chromium)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(240) {
            let _ = child.kill();
            panic!("the browser test did not finish in 240 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    running.stop();
    assert!(status.success(), "e2e failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("e2e ok"), "{stdout}");
    for f in [
        "studio-parameters.png",
        "studio-design.png",
        "studio-results.png",
        "studio-tuning.png",
        "studio-dead-time.png",
        "studio-design-1024.png",
        "studio-unstable.png",
    ] {
        let bytes = std::fs::read(shots.join(f)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000, "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
