#!/bin/sh
# Regenerates the README's pictures from the example design files.
set -e
cd "$(dirname "$0")/.."
cargo build --release -q -p seigyo-cli
B=target/release/seigyo
$B design examples/seed000_pole_placement.toml -o target/examples/seed000
$B design examples/seed003_cdm_dc_motor.toml -o target/examples/seed003
cp target/examples/seed000/steps.svg docs/img/seed000_steps.svg
cp target/examples/seed000/sweep.svg docs/img/seed000_sweep.svg
cp target/examples/seed003/coefficient_diagram.svg docs/img/seed003_coefficient_diagram.svg
$B design examples/seed001_pid_tuning.toml -o target/examples/seed001
$B design examples/seed002_smith_predictor.toml -o target/examples/seed002
cp target/examples/seed002/roots_against_L.svg docs/img/seed002_roots.svg
cp target/examples/seed001/digital_limited.svg docs/img/seed001_digital_limited.svg
