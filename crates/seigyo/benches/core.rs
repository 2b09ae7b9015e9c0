//! Benchmarks of the foundation: margins of a 4th-order loop with dead time, and a 1000-point frequency
//! response against the bare arithmetic it needs. Run: `cargo bench -p seigyo --bench core`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // benches may unwrap (workspace lints: library code only)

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

fn bench_expm(c: &mut Criterion) {
    // e^A of a dense n x n matrix (norm ~ 3, a few squarings): the plain loops (`expm_small`) against the
    // path `Matrix::expm` takes (faer's blocked kernels from `EXPM_BLOCKED_MIN` = 24 on): the crossover.
    for n in [8usize, 16, 24, 32, 64] {
        let a: Vec<f64> = (0..n * n)
            .map(|k| (((k * 7919) % 1013) as f64 / 1013.0 - 0.5) * 6.0 / (n as f64).sqrt())
            .collect();
        let m = seigyo::linalg::Matrix::from_fn(n, n, |i, j| a[i * n + j]);
        c.bench_function(&format!("expm_small_{n}"), |b| {
            b.iter(|| seigyo::linalg::expm_small(black_box(&a), n).unwrap())
        });
        c.bench_function(&format!("expm_matrix_{n}"), |b| {
            b.iter(|| black_box(&m).expm().unwrap())
        });
    }
}

fn bench_pid(c: &mut Criterion) {
    // A classical rule with its loop analysis (`pid::analyze`: margins, reference and disturbance steps with
    // the exact delay on 1000 points, 6 closed-loop roots) on seed 001's plant.
    let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    let opts = seigyo::time::StepOptions::default();
    use seigyo::pid::{Form, Rule, Structure, analyze, rule, zn_ultimate};
    c.bench_function("zn_ultimate_with_loop_analysis", |b| {
        b.iter(|| {
            let t = zn_ultimate(black_box(&g), Form::Pid).unwrap();
            analyze(&g, &t.pid, Structure::Pid, &opts, 1000).unwrap()
        })
    });
    c.bench_function("simc_pi_with_loop_analysis", |b| {
        b.iter(|| {
            let t = rule(
                black_box(&g),
                Rule::Simc { tau_c: None },
                Form::Pi,
                seigyo::fit::FitMethod::Step,
            )
            .unwrap();
            analyze(&g, &t.pid, Structure::Pid, &opts, 1000).unwrap()
        })
    });
    c.bench_function("amigo_pid_with_loop_analysis", |b| {
        b.iter(|| {
            let t = rule(
                black_box(&g),
                Rule::Amigo,
                Form::Pid,
                seigyo::fit::FitMethod::Step,
            )
            .unwrap();
            analyze(&g, &t.pid, t.structure, &opts, 1000).unwrap()
        })
    });
    // fitting a FOPTD model to a third-order plant by least squares on its exact step response
    let g3 = parse("exp(-0.5*s)/(s+1)^3").unwrap();
    c.bench_function("fit_foptd_step_least_squares", |b| {
        b.iter(|| {
            seigyo::fit::fit(
                black_box(&g3),
                seigyo::fit::ModelKind::Foptd,
                seigyo::fit::FitMethod::Step,
            )
            .unwrap()
        })
    });
    // Smith predictor: the exact mismatch range and the seed 002 bound
    let gs = parse("exp(-1*s)/(s+1)").unwrap();
    let sp = seigyo::smith::SmithPredictor::new(parse("5*(s+1)/s").unwrap(), &gs).unwrap();
    c.bench_function("smith_mismatch_range", |b| {
        b.iter(|| seigyo::smith::mismatch(black_box(&sp)).unwrap())
    });
    // Specification tuning of a PID for a FOPTD plant (overshoot, rise time, PM, Ms), seconds-scale target
    let gf = [parse("exp(-0.5*s)/(2*s+1)").unwrap()];
    let mut group = c.benchmark_group("tuning");
    group.sample_size(10);
    group.bench_function("spec_pid_foptd", |b| {
        b.iter(|| {
            let p = seigyo::pid::Problem {
                plants: &gf,
                form: Form::Pid,
                structure: Structure::Pid,
                n: None,
                criterion: seigyo::pid::Criterion::Iae,
                input: seigyo::pid::StepInput::Reference,
                spec: seigyo::pid::Spec {
                    overshoot_pct: Some(5.0),
                    rise_time: Some(1.0),
                    pm_deg: Some(45.0),
                    ms: Some(1.6),
                    ..Default::default()
                },
                step: opts,
                horizon: None,
                cancel: Default::default(),
            };
            seigyo::pid::optimize(black_box(&p)).unwrap()
        })
    });
    group.finish();
}

fn bench_cdm(c: &mut Criterion) {
    // "Screen optimize" on a 6th-order P(s): Ap = s (s+1)(0.5 s+1)(0.1 s+1), Ac of degree 2 (monic),
    // Bc of degree 2; one coefficient change (rebuild P, diagram, margins, 300-point step) and one target
    // change (re-solve, then the same).
    use seigyo::cdm::{Change, Coef, DesignSpec, Screen};
    let ap = &(&seigyo::Poly::new([1.0, 0.0]) * &seigyo::Poly::new([1.0, 1.0]))
        * &(&seigyo::Poly::new([0.5, 1.0]) * &seigyo::Poly::new([0.1, 1.0]));
    let bp = seigyo::Poly::new([1.0]);
    let spec = DesignSpec {
        ac_deg: 2,
        bc_deg: 3,
        integral: false,
        fixed: vec![],
        gamma: None,
        tau: [2.0, 2.0],
    };
    let mut sc = Screen::new(ap, bp, 0.0, spec, 300).unwrap();
    let k = sc.bc.coeff(0);
    let mut flip = false;
    c.bench_function("cdm_screen_coefficient_change_6th_order", |b| {
        b.iter(|| {
            flip = !flip;
            sc.apply(Change::Coefficient(
                Coef::Bc(0),
                if flip { 1.01 * k } else { k },
            ))
            .unwrap()
        })
    });
    c.bench_function("cdm_screen_tau_change_6th_order", |b| {
        b.iter(|| {
            flip = !flip;
            sc.apply(Change::Tau(if flip { 2.2 } else { 2.0 })).unwrap()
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
                (1.0, 200.0, 0.1),
                2,
                None,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_expm,
    bench_cdm,
    bench,
    bench_time,
    bench_discrete,
    bench_pid,
    bench_sweep
);
criterion_main!(benches);
