//! Benchmarks of system norms and balanced reduction (issue 15): the H∞ norm of a 20-state system
//! (target ≤ 1 ms) and balanced truncation 50 → 10 states (target ≤ 2 ms; python-control with slycot
//! about 2.2 ms). Run: `cargo bench -p seigyo --bench robust_norms`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // benches may unwrap (workspace lints: library code only)

use criterion::{Criterion, criterion_group, criterion_main};
use seigyo::linalg::Matrix;
use seigyo::robust::{BalredMethod, balred, h2norm, hinfnorm, hsvd};
use seigyo::ss::{Sampling, StateSpace};
use std::hint::black_box;

/// A seeded stable system with `n` states: poles -10^U(-1, 1) ± j 10^U(-1, 1) with damping 0.05..0.5
/// (pairs) hidden by the similarity `I + 0.3 N`, `B`, `C` from the same generator.
fn system(n: usize, m: usize, p: usize, seed: u64) -> StateSpace {
    let mut s = seed;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    let mut a = Matrix::zeros(n, n);
    let mut i = 0;
    while i < n {
        let w = 10f64.powf(2.0 * u() - 1.0);
        if i + 1 < n {
            let z = 0.05 + 0.45 * u();
            a[(i, i)] = -z * w;
            a[(i + 1, i + 1)] = -z * w;
            a[(i, i + 1)] = w;
            a[(i + 1, i)] = -w;
            i += 2;
        } else {
            a[(i, i)] = -w;
            i += 1;
        }
    }
    let v = Matrix::from_fn(n, n, |i, j| {
        (if i == j { 1.0 } else { 0.0 }) + 0.3 * (2.0 * u() - 1.0)
    });
    let vi = v.inverse(1e-10).unwrap();
    let a = &(&v * &a) * &vi;
    let b = Matrix::from_fn(n, m, |_, _| 2.0 * u() - 1.0);
    let c = Matrix::from_fn(p, n, |_, _| 2.0 * u() - 1.0);
    StateSpace::new(a, b, c, Matrix::zeros(p, m)).unwrap()
}

fn bench(c: &mut Criterion) {
    let g20 = system(20, 1, 1, 1);
    c.bench_function("hinfnorm_20_states_siso", |b| {
        b.iter(|| hinfnorm(black_box(&g20), Sampling::Continuous).unwrap())
    });
    let g20m = system(20, 2, 2, 2);
    c.bench_function("hinfnorm_20_states_2x2", |b| {
        b.iter(|| hinfnorm(black_box(&g20m), Sampling::Continuous).unwrap())
    });
    c.bench_function("h2norm_20_states_2x2", |b| {
        b.iter(|| h2norm(black_box(&g20m), Sampling::Continuous).unwrap())
    });
    let g50 = system(50, 2, 2, 3);
    // the real Schur form both Gramians share (Francis double-shift QR, linalg/schur.rs)
    c.bench_function("schur_50x50", |b| {
        b.iter(|| seigyo::linalg::schur(black_box(g50.a())).unwrap())
    });
    c.bench_function("hsvd_50_states", |b| {
        b.iter(|| hsvd(black_box(&g50), Sampling::Continuous).unwrap())
    });
    c.bench_function("balred_truncate_50_to_10", |b| {
        b.iter(|| {
            balred(
                black_box(&g50),
                Sampling::Continuous,
                10,
                BalredMethod::Truncate,
            )
            .unwrap()
        })
    });
    c.bench_function("balred_residualize_50_to_10", |b| {
        b.iter(|| {
            balred(
                black_box(&g50),
                Sampling::Continuous,
                10,
                BalredMethod::Residualize,
            )
            .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
