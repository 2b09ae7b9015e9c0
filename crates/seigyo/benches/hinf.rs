//! Benchmarks of H∞ synthesis (issue 15: the crane problem <= 50 ms). Run:
//! `cargo bench -p seigyo --bench hinf`. The plants are the fixture's (`tests/fixtures/hinf_python_control.json`,
//! made by `make_hinf_python_control.py`): the crane lifter of seed 001 §7 in a 14-state S/KS/T
//! mixed-sensitivity problem, and Skogestad & Postlethwaite's Example 2.11 (4 states); and the seed's own crane
//! problem, the nominal performance recovery (92) of `examples/robust/seed001_crane_pdq.toml` (eps = 1e-2,
//! 10 states), alone and as the whole `pidq_design` chain (LQ, Q by hinfsyn, reduction, Tustin, curves).
#![allow(clippy::unwrap_used, clippy::expect_used)] // benches may unwrap (workspace lints: library code only)

use criterion::{Criterion, criterion_group, criterion_main};
use seigyo::linalg::Matrix;
use seigyo::robust::{HinfOptions, PidqSpec, hinfsyn, pidq_design};
use seigyo::ss::StateSpace;
use std::hint::black_box;

fn mat(v: &serde_json::Value) -> Matrix {
    let rows = v.as_array().unwrap();
    let m = rows[0].as_array().unwrap().len();
    Matrix::from_fn(rows.len(), m, |i, j| rows[i][j].as_f64().unwrap())
}

fn case(name: &str) -> (StateSpace, usize, usize) {
    let f: serde_json::Value =
        serde_json::from_str(include_str!("../tests/fixtures/hinf_python_control.json")).unwrap();
    let c = f["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap();
    let p = StateSpace::new(mat(&c["a"]), mat(&c["b"]), mat(&c["c"]), mat(&c["d"])).unwrap();
    (
        p,
        c["nmeas"].as_u64().unwrap() as usize,
        c["ncon"].as_u64().unwrap() as usize,
    )
}

fn bench(c: &mut Criterion) {
    let opts = HinfOptions::default();
    for (name, label) in [
        ("crane_mixed_sensitivity_15", "hinfsyn_crane_14_states"),
        ("sp_2_11_S_KS", "hinfsyn_sp_2_11_4_states"),
    ] {
        let (p, nmeas, ncon) = case(name);
        let s = hinfsyn(&p, nmeas, ncon, &opts).unwrap();
        eprintln!(
            "{label}: γ = {}, {} γ tests, closed-loop norm {}",
            s.gamma, s.iterations, s.closed_loop_norm
        );
        c.bench_function(label, |bb| {
            bb.iter(|| hinfsyn(black_box(&p), nmeas, ncon, &opts).unwrap())
        });
        let fixed = HinfOptions {
            gamma: Some(s.gamma), // one γ test at the γ found (1.1 γ hits a J∞ misclassification on the crane)
            ..HinfOptions::default()
        };
        c.bench_function(&format!("{label}_fixed_gamma"), |bb| {
            bb.iter(|| hinfsyn(black_box(&p), nmeas, ncon, &fixed).unwrap())
        });
    }
}

fn crane_npr(c: &mut Criterion) {
    let spec: PidqSpec = serde_json::from_value(serde_json::json!({
        "plant": {
            "a": [[0, 0, 1, 0], [0, 0, 0, 1], [-27.408, 0, -0.081831, -41.326], [-0.34977, 0, -0.0015097, -15.069]],
            "b": [[0], [0], [4.1326], [1.5069]],
            "c": [[1, 0, 0, 0], [0, 1, 0, 0]]
        },
        "pid": {"lq": {"q": [[100, 0, 0, 0], [0, 100, 0, 0], [0, 0, 10, 0], [0, 0, 0, 10]], "r": [[10]]}, "tau": 0.01},
        "problem": {"kind": "npr", "w": "2.1*0.005*s/(0.005*s+1) * 100/(s+100)", "eps": 1e-2},
        "reduce": {"order": 3},
        "discretize": {"ts": 1.0 / 60.0, "scaling": "bilin"}
    }))
    .unwrap();
    let d = pidq_design(&spec).unwrap();
    eprintln!("pidq crane: γ = {}", d.problem.as_ref().unwrap().gamma);
    c.bench_function("pidq_design_crane_npr_chain", |bb| {
        bb.iter(|| pidq_design(black_box(&spec)).unwrap())
    });
    // the synthesis alone, on the same (92) plant
    let gs = StateSpace::new(
        spec.plant.model.a.clone(),
        spec.plant.model.b.clone(),
        spec.plant.model.c.clone(),
        Matrix::zeros(2, 1),
    )
    .unwrap();
    let pq =
        seigyo::robust::PidQ::from_k0(&gs, &d.k0, 0.01, seigyo::robust::PidStructure::Pd).unwrap();
    let w = StateSpace::from_tf(&"2.1*0.005*s/(0.005*s+1) * 100/(s+100)".parse().unwrap()).unwrap();
    let npr = pq
        .npr_plant(&w, &StateSpace::gain(Matrix::identity(1)).unwrap(), 1e-2)
        .unwrap();
    let opts = HinfOptions::default();
    c.bench_function("hinfsyn_crane_npr_10_states", |bb| {
        bb.iter(|| hinfsyn(black_box(npr.system()), npr.ny(), npr.nu(), &opts).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench, crane_npr
}
criterion_main!(benches);
