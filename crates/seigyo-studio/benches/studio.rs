//! What one change on the design screen costs (the server's work for a redraw: the design analysed with the
//! exact delay and the four figures rendered): `cargo bench -p seigyo-studio`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use seigyo_studio::compute::{evaluate, set_param};
use seigyo_studio::model::Doc;

fn bench(c: &mut Criterion) {
    let doc = evaluate(&Doc::default(), true).unwrap().doc;
    let mut g = c.benchmark_group("studio");
    g.sample_size(20);
    g.bench_function("cdm_dc_motor_coefficient_change", |b| {
        let mut k = 0u32;
        b.iter(|| {
            let mut d = doc.clone();
            k = k.wrapping_add(1);
            set_param(&mut d, "cdm.bc.1", 3.0 + 0.001 * (k % 100) as f64).unwrap();
            black_box(evaluate(&d, false).unwrap())
        })
    });
    let pid = Doc {
        method: "pid".into(),
        plant: seigyo_studio::model::PlantDoc {
            mode: "expr".into(),
            expr: "exp(-0.1*s)/(0.1*s+1)".into(),
            ..Default::default()
        },
        ..Default::default()
    };
    g.bench_function("pid_foptd_gain_change", |b| {
        b.iter(|| black_box(evaluate(&pid, false).unwrap()))
    });
    let mut pp = pid.clone();
    pp.method = "pole-placement".into();
    pp.plant.expr = "0.4*exp(-0.008*s)".into();
    pp.pole_placement.filter_hz = 160.0;
    g.bench_function("pole_placement_40hz_filtered", |b| {
        b.iter(|| black_box(evaluate(&pp, false).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
