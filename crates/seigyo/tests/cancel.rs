//! Issue 18 item 2: every long computation of the core stops when its token is cancelled — the optimiser,
//! the design layer around it, the sweeps, the root searches, the Nyquist count and the simulations.
//!
//! Each case is one that runs long uncancelled (measured on the development machine, debug build: the
//! IAE optimisation of `e^{-1e4 s}/(s + 1)` ~8 s and ~10 000 checks, the pole-placement sweep ~200 000
//! checks, the root study ~200 000). What is asserted is not a speed but where the computation stops,
//! counted in checks: a token that cancels itself at its `k`-th check ([`Cancel::after_checks`]) must
//! come back as [`Error::Cancelled`] at once, having made at most one more check (the entry point's own) —
//! no work goes on after the cancellation. A deadline in the past stops a computation before it starts;
//! a deadline of 200 ms stops the 8-second optimisation, under a generous bound of 5 s.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::time::{Duration, Instant};

use seigyo::cancel::{Cancel, CancelReason};
use seigyo::design::{Context, Method, TuneParams, TuneRule};
use seigyo::expr::parse;
use seigyo::pid::{self, Criterion, Form, StepInput, Structure};
use seigyo::{Error, Tf};

const REQUESTED: Error = Error::Cancelled(CancelReason::Requested);

fn slow_plant() -> Tf {
    parse("exp(-1e4*s)/(s+1)").unwrap()
}

fn iae_problem(plants: &[Tf], cancel: Cancel) -> pid::Problem<'_> {
    pid::Problem {
        plants,
        form: Form::Pid,
        structure: Structure::Pid,
        n: Some(10.0),
        criterion: Criterion::Iae,
        input: StepInput::Reference,
        spec: Default::default(),
        step: Default::default(),
        horizon: None,
        cancel,
    }
}

/// `k` checks, then cancelled: the computation returns the cancellation and made at most `k + 1` checks.
fn stops_at<T: std::fmt::Debug>(k: u64, what: &str, f: impl FnOnce(&Cancel) -> seigyo::Result<T>) {
    let c = Cancel::after_checks(k);
    let t0 = Instant::now();
    let r = f(&c);
    assert_eq!(r.unwrap_err(), REQUESTED, "{what}");
    assert!(
        (k..=k + 1).contains(&c.checks()),
        "{what}: cancelled at check {k}, {} checks made",
        c.checks()
    );
    println!(
        "{what}: stopped at check {k} after {:.3} s",
        t0.elapsed().as_secs_f64()
    );
}

#[test]
fn the_optimiser_stops_where_it_is_cancelled() {
    let plants = [slow_plant()];
    // the full search makes ~10 000 checks (each evaluation: a Nyquist count and a simulation)
    for k in [1, 40, 400] {
        stops_at(k, &format!("IAE optimisation, check {k}"), |c| {
            pid::optimize(&iae_problem(&plants, c.clone()))
        });
    }
}

#[test]
fn a_deadline_stops_the_optimiser() {
    let plants = [slow_plant()];
    // a deadline already passed: nothing is computed
    let c = Cancel::with_deadline(Instant::now());
    let e = pid::optimize(&iae_problem(&plants, c.clone())).unwrap_err();
    assert_eq!(e, Error::Cancelled(CancelReason::Deadline));
    assert_eq!(c.checks(), 1);
    // 200 ms into a search of ~8 s
    let t0 = Instant::now();
    let e = pid::optimize(&iae_problem(
        &plants,
        Cancel::after(Duration::from_millis(200)),
    ))
    .unwrap_err();
    let dt = t0.elapsed();
    assert_eq!(e, Error::Cancelled(CancelReason::Deadline));
    assert!(dt < Duration::from_secs(5), "stopped after {dt:?}");
    assert!(!e.is_input_error() && e.kind() == "cancelled");
    assert_eq!(
        e.to_string(),
        "the computation ran past its time limit and was stopped"
    );
}

#[test]
fn the_design_layer_passes_its_token_down() {
    // the studio's "calculation optimize" of an IAE-optimal PID (issue 18: it kept a worker ~4 minutes)
    let g = slow_plant();
    let m = Method::Tune(TuneParams {
        criterion: Some(Criterion::Iae),
        n: Some(10.0),
        ..TuneParams::new(TuneRule::Optimal)
    });
    for k in [1, 25, 250] {
        stops_at(k, &format!("design 'IAE', check {k}"), |c| {
            let mut cx = Context::new(&g);
            cx.cancel = c;
            m.design("IAE", &cx)
        });
    }
    // cancelled from another thread while it runs
    let c = Cancel::new();
    let c2 = c.clone();
    let stopper = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        c2.cancel();
    });
    let mut cx = Context::new(&g);
    cx.cancel = &c;
    let t0 = Instant::now();
    assert_eq!(m.design("IAE", &cx).unwrap_err(), REQUESTED);
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    stopper.join().unwrap();
    // never cancelled: a design as before (a fast plant)
    let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    assert!(m.design("IAE", &Context::new(&g)).is_ok());
}

#[test]
fn sweeps_stop_where_they_are_cancelled() {
    // seed 000's pole-placement sweep at 1 mHz steps from 1 to 200 Hz: ~200 000 designs and verdicts
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    for k in [1, 1000] {
        stops_at(k, &format!("pole-placement sweep, check {k}"), |c| {
            c.run(|| {
                pid::pole_placement_sweep(
                    &g,
                    pid::Placement::Multiple,
                    (1.0, 200.0, 0.001),
                    2,
                    None,
                )
            })
        });
    }
    // seed 002's root study of s + e^{-Ls} over 2000 delays
    let family = |l: f64| Ok(parse(&format!("1/(s+exp(-{l}*s))"))?.den().clone());
    let values: Vec<f64> = (0..2000).map(|i| 0.1 + 0.01 * i as f64).collect();
    for k in [1, 1000] {
        stops_at(k, &format!("root study, check {k}"), |c| {
            c.run(|| seigyo::stability::root_study(&family, &values, 6))
        });
    }
}

#[test]
fn root_searches_and_nyquist_counts_stop_where_they_are_cancelled() {
    // 200 roots of a quasi-polynomial with three delays: ~90 checks (Padé candidates, Newton)
    let q = parse("1/(s+1+exp(-s)+exp(-2.3*s)+exp(-3.7*s))")
        .unwrap()
        .den()
        .clone();
    for k in [1, 20] {
        stops_at(k, &format!("200 characteristic roots, check {k}"), |c| {
            c.run(|| seigyo::stability::characteristic_roots(&q, 200))
        });
    }
    assert!(
        Cancel::new()
            .run(|| seigyo::stability::characteristic_roots(&q, 3))
            .is_ok()
    );
    // the argument integration of a loop with a 1e4 s delay and fast dynamics: ~1000 checks of 4096 steps
    let l = parse("exp(-1e4*s)*(s+1)^4/(0.001*s+1)^5").unwrap();
    for k in [1, 100] {
        stops_at(k, &format!("Nyquist count, check {k}"), |c| {
            c.run(|| seigyo::freq::nyquist_stability(&l))
        });
    }
}

#[test]
fn simulations_stop_where_they_are_cancelled() {
    // 1e6 steps of 1 ms (one check per 1024 steps)
    let g = parse("exp(-0.5*s)/(s+1)").unwrap();
    let t = seigyo::time::time_grid(1000.0, 1001);
    for k in [1, 100] {
        stops_at(k, &format!("simulation, check {k}"), |c| {
            c.run(|| seigyo::time::simulate(&g, &seigyo::time::Input::Step, &t, Some(1e-3)))
        });
    }
    // the step analysis takes its token explicitly
    let c = Cancel::new();
    c.cancel();
    let e = seigyo::time::StepRequest::new(&g)
        .horizon(1000.0)
        .cancel(&c)
        .run()
        .unwrap_err();
    assert_eq!(e, REQUESTED);
    assert!(
        seigyo::time::StepRequest::new(&g)
            .cancel(&Cancel::new())
            .run()
            .is_ok()
    );
}
