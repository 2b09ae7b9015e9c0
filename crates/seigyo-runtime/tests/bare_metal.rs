//! The crate builds for a bare-metal target (no std, no allocation): `thumbv7em-none-eabihf`.
//!
//! Ignored by `cargo test --workspace` (a fresh machine need not have the target): it needs
//! `rustup target add thumbv7em-none-eabihf`, and `.ci/run` installs the target and runs it explicitly with
//! `cargo test -p seigyo-runtime --test bare_metal -- --ignored`. Run that way it fails when the target is
//! missing; it never passes without building.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::path::Path;
use std::process::Command;

const TARGET: &str = "thumbv7em-none-eabihf";

#[test]
#[ignore = "needs the thumbv7em-none-eabihf target (rustup target add thumbv7em-none-eabihf); .ci/run runs it"]
fn builds_for_bare_metal() {
    let listed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .expect("run rustup (the bare-metal target is installed with rustup)");
    let installed = String::from_utf8_lossy(&listed.stdout)
        .lines()
        .any(|l| l.trim() == TARGET);
    assert!(
        installed,
        "{TARGET} is not installed: rustup target add {TARGET}"
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let dir = env!("CARGO_MANIFEST_DIR");
    let target_dir = Path::new(dir).join("../../target/thumbv7em-check");
    let out = Command::new(cargo)
        .args([
            "build",
            "-p",
            "seigyo-runtime",
            "--target",
            TARGET,
            "--release",
        ])
        .env("CARGO_TARGET_DIR", &target_dir)
        .current_dir(dir)
        .output()
        .expect("run cargo");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "bare-metal build failed:\n{err}");
    // the library was really built for the target (not a cached success of another target)
    let rlib = target_dir
        .join(TARGET)
        .join("release/libseigyo_runtime.rlib");
    assert!(rlib.exists(), "{} missing after the build", rlib.display());
}
