//! Benchmarks of the foundation: margins of a 4th-order loop with dead time, and a 1000-point frequency
//! response against the bare arithmetic it needs. Run: `cargo bench -p seigyo --bench core`.

use criterion::{Criterion, criterion_group, criterion_main};
use seigyo::C64;
use seigyo::expr::parse;
use seigyo::freq::{freqresp, logspace, margins};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    // 4th-order loop with dead time (a PI controller on a 3rd-order lag with 0.1 s delay).
    let l = parse("0.8*(s+1)*exp(-0.1*s)/(s*(0.5*s+1)*(0.2*s+1)*(0.1*s+1))").unwrap();
    c.bench_function("margin_4th_order_with_delay", |b| {
        b.iter(|| margins(black_box(&l)).unwrap())
    });
    c.bench_function("nyquist_stability_4th_order_with_delay", |b| {
        b.iter(|| seigyo::freq::nyquist_stability(black_box(&l)).unwrap())
    });
    let d = seigyo::Poly::new([0.01, 0.17, 0.8, 1.0, 0.0]);
    c.bench_function("roots_degree_4", |b| {
        b.iter(|| black_box(&d).roots().unwrap())
    });
    let r = parse("(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)").unwrap();
    c.bench_function("margin_seed003_rational", |b| {
        b.iter(|| margins(black_box(&r)).unwrap())
    });

    // 1000-point frequency response of a 4th-order model with delay...
    let g = parse("(s+1)*exp(-0.1*s)/(s^4 + 2*s^3 + 3*s^2 + 4*s + 5)").unwrap();
    let w = logspace(1e-2, 1e3, 1000);
    c.bench_function("freqresp_1000_4th_order_delay", |b| {
        b.iter(|| freqresp(black_box(&g), black_box(&w)))
    });
    // ... against the arithmetic it needs, hand-inlined: two Horner evaluations at jw, one sin_cos, one divide.
    let num = [1.0, 1.0];
    let den = [1.0, 2.0, 3.0, 4.0, 5.0];
    c.bench_function("freqresp_1000_bare_arithmetic", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(w.len());
            for &wi in black_box(&w) {
                let s = C64::new(0.0, wi);
                let n = num.iter().fold(C64::new(0.0, 0.0), |a, &c| a * s + c);
                let d = den.iter().fold(C64::new(0.0, 0.0), |a, &c| a * s + c);
                let (sn, cs) = (0.1 * wi).sin_cos();
                out.push(n * C64::new(cs, -sn) / d);
            }
            out
        })
    });
}

fn bench_time(c: &mut Criterion) {
    // PI control (Kp = 0.8, Ti = 1) of exp(-0.1 s)/(0.1 s + 1): the closed-loop step, exact delay,
    // 2000 output points over 5 s.
    let cl = parse("feedback((0.8*s + 0.8)/s * exp(-0.1*s)/(0.1*s+1))").unwrap();
    c.bench_function("step_pi_foptd_2000_points", |b| {
        b.iter(|| seigyo::time::step(black_box(&cl), 5.0, 2000).unwrap())
    });
    // The rightmost 10 characteristic roots of a 4th-order loop with one delay.
    let l = parse("feedback(0.8*(s+1)*exp(-0.1*s)/(s*(0.5*s+1)*(0.2*s+1)*(0.1*s+1)))").unwrap();
    c.bench_function("roots_10_rightmost_4th_order_delay", |b| {
        b.iter(|| seigyo::stability::characteristic_roots(black_box(l.den()), 10).unwrap())
    });
}

fn bench_discrete(c: &mut Criterion) {
    // c2d of a 6th-order system by zero-order hold (transfer function in, transfer function out).
    let g = parse("(s^2 + 3*s + 5)/((s+1)*(s+2)*(s^2+0.4*s+4)*(0.1*s+1)*(0.05*s+1))").unwrap();
    c.bench_function("c2d_zoh_6th_order_tf", |b| {
        b.iter(|| {
            seigyo::discrete::c2d(
                black_box(&g),
                0.01,
                seigyo::discrete::Method::Zoh,
                Default::default(),
            )
            .unwrap()
        })
    });
    let ss = seigyo::ss::StateSpace::from_tf(&g).unwrap();
    c.bench_function("c2d_zoh_6th_order_ss", |b| {
        b.iter(|| {
            seigyo::discrete::c2d_ss(
                black_box(&ss),
                0.01,
                seigyo::discrete::Method::Zoh,
                Default::default(),
            )
            .unwrap()
        })
    });
}

fn bench_pid(c: &mut Criterion) {
    // A classical rule with its loop analysis: ZN ultimate sensitivity on seed 001's plant, then margins,
    // reference and disturbance steps (exact delay, 1000 points) and the closed-loop roots.
    let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    let opts = seigyo::time::StepOptions::default();
    c.bench_function("zn_ultimate_with_loop_analysis", |b| {
        b.iter(|| {
            let t = seigyo::pid::zn_ultimate(black_box(&g), seigyo::pid::Form::Pid).unwrap();
            let lp = seigyo::pid::loops(&g, &t.pid, seigyo::pid::Structure::Pid).unwrap();
            let m = seigyo::freq::margins(&lp.open_loop).unwrap();
            let r = seigyo::time::step_analysis(&lp.reference, None, 1000, &opts).unwrap();
            let d = seigyo::time::step_analysis(
                &lp.disturbance,
                Some(r.response.horizon_s),
                1000,
                &opts,
            )
            .unwrap();
            let roots = seigyo::stability::characteristic_roots(lp.reference.den(), 6).unwrap();
            (m, r.info.rise_time, d.info.iae, roots.stable)
        })
    });
}

fn bench_sweep(c: &mut Criterion) {
    // Seed 000's full sweep: 1-200 Hz at 0.1 Hz, every design with its exact-delay stability.
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("pole_placement_sweep_1_200hz_0p1", |b| {
        b.iter(|| {
            seigyo::pid::pole_placement_sweep(
                black_box(&g),
                seigyo::pid::Placement::Multiple,
                1.0,
                200.0,
                0.1,
                2,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench,
    bench_time,
    bench_discrete,
    bench_pid,
    bench_sweep
);
criterion_main!(benches);
