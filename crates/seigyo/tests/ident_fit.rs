#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(clippy::type_complexity, clippy::too_many_arguments)] // the case tables and the coverage helper
//! Parametric fits with exact delays (issue 17 item 4): noiseless recovery of known models (truth: the
//! generating parameters), seeded Monte Carlo coverage of the confidence intervals (truth: the nominal
//! level, checked from both sides), the delay ambiguity, the time-domain output-error fit, refusals,
//! order selection, and the quantiles against scipy.

use num_complex::Complex64 as C64;
use seigyo::Tf;
use seigyo::ident::fit::{
    FitOptions, Form, ModelFit, ParamExpr, Weighting, fit_frd, fit_frd_expr, fit_time,
    fit_time_expr, select_order, two_sided_quantile,
};
use seigyo::ident::{Frd, Record};
use std::f64::consts::PI;

/// xorshift64* with Box–Muller: a standard normal generator, seeded.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }
}

fn frd_of(g: &Tf, w: &[f64]) -> Frd {
    Frd {
        freq_rad_s: w.to_vec(),
        response: w.iter().map(|&w| g.eval_jw(w)).collect(),
        std_dev: None,
        coherence: None,
        notes: vec![],
    }
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

fn hz_lines(lo: usize, hi: usize) -> Vec<f64> {
    (lo..=hi).map(|k| 2.0 * PI * k as f64).collect()
}

fn value(f: &ModelFit, name: &str) -> f64 {
    f.parameters.iter().find(|p| p.name == name).unwrap().value
}

fn assert_params(f: &ModelFit, truth: &[(&str, f64)], rel: f64) {
    for &(name, v) in truth {
        let got = value(f, name);
        assert!(
            (got - v).abs() <= rel * v.abs().max(1e-300),
            "{}: {name} = {got:.15e}, truth {v:.15e} (rel {:.2e}); notes {:?}",
            f.form,
            (got - v).abs() / v.abs(),
            f.notes
        );
    }
}

#[test]
fn forms_parse_and_display() {
    for s in [
        "k-delay",
        "fopdt",
        "sopdt",
        "ipdt",
        "tf:1/2",
        "tf:0/3:nodelay",
    ] {
        let f = Form::parse(s).unwrap();
        assert_eq!(f.to_string(), s);
        assert_eq!(f.param_names().len(), f.n_params());
    }
    assert_eq!(
        Form::parse("tf:2/3").unwrap().param_names(),
        ["b0", "b1", "b2", "a1", "a2", "a3", "tau_s"]
    );
    for bad in ["foo", "tf:3/2", "tf:1", "tf:a/b", "tf:0/0"] {
        let e = Form::parse(bad).unwrap_err().to_string();
        assert!(
            e.contains("k-delay, fopdt, sopdt, ipdt, tf:N/D"),
            "{bad}: {e}"
        );
    }
}

/// Seed 000 §2.3: `0.4 e^{-0.008 s}` on the 1..200 Hz lines, recovered to 1e-8 (here ~1e-14).
#[test]
fn k_delay_seed000_noiseless() {
    let g: Tf = "0.4*exp(-0.008*s)".parse().unwrap();
    let f = fit_frd(
        &frd_of(&g, &hz_lines(1, 200)),
        Form::KDelay,
        &FitOptions::default(),
    )
    .unwrap();
    assert_params(&f, &[("k", 0.4), ("tau_s", 0.008)], 1e-10);
    assert!(f.cost < 1e-20, "{}", f.cost);
    let (_, _, tau) = f.model.as_rational_delay().unwrap();
    assert!((tau - 0.008).abs() < 1e-12);
}

#[test]
fn structured_forms_noiseless() {
    let w = logspace(-2.0, 1.0, 80);
    let cases: Vec<(&str, Form, Vec<(&str, f64)>)> = vec![
        (
            "2*exp(-0.3*s)/(1.5*s+1)",
            Form::Fopdt,
            vec![("k", 2.0), ("tau_s", 0.3), ("t1_s", 1.5)],
        ),
        (
            "1.2*exp(-0.5*s)/((3*s+1)*(0.7*s+1))",
            Form::Sopdt,
            vec![("k", 1.2), ("tau_s", 0.5), ("t1_s", 3.0), ("t2_s", 0.7)],
        ),
        (
            "0.8*exp(-0.2*s)/s",
            Form::Ipdt,
            vec![("k", 0.8), ("tau_s", 0.2)],
        ),
        (
            "-0.5*exp(-1.7*s)",
            Form::KDelay,
            vec![("k", -0.5), ("tau_s", 1.7)],
        ),
    ];
    for (expr, form, truth) in cases {
        let g: Tf = expr.parse().unwrap();
        for wt in [Weighting::Auto, Weighting::Uniform] {
            let opts = FitOptions {
                weighting: wt,
                ..Default::default()
            };
            let f = fit_frd(&frd_of(&g, &w), form, &opts).unwrap();
            assert_params(&f, &truth, 1e-8);
            // the model built is the one evaluated
            let e = (f.model.eval_jw(1.0) - g.eval_jw(1.0)).norm();
            assert!(e < 1e-8, "{expr}: {e}");
        }
    }
}

/// A 1/2 rational part with a delay: `(0.5 s + 2)/(s^2 + 1.4 s + 3) e^{-0.25 s}`.
#[test]
fn rational_1_2_with_delay_noiseless() {
    let g: Tf = "(0.5*s+2)*exp(-0.25*s)/(s^2+1.4*s+3)".parse().unwrap();
    let w = logspace(-2.0, 1.3, 100);
    let f = fit_frd(
        &frd_of(&g, &w),
        Form::parse("tf:1/2").unwrap(),
        &FitOptions::default(),
    )
    .unwrap();
    assert_params(
        &f,
        &[
            ("b0", 0.5),
            ("b1", 2.0),
            ("a1", 1.4),
            ("a2", 3.0),
            ("tau_s", 0.25),
        ],
        1e-8,
    );
}

/// A 2/3 rational part with a delay: `(0.5 s^2 + 2 s + 3)/(s^3 + 4 s^2 + 6 s + 4) e^{-0.15 s}`.
/// The profile cost over the delay is a needle in a plateau here (nearly cancelling pole-zero pairs at
/// cost ~0.04 away from the true delay, 0 only within ~0.003 s of it): the coarse grid alone ended in a
/// local minimum at tau = 0.183 s; the fine grid around the top lines' group delay finds it.
#[test]
fn rational_2_3_with_delay_noiseless() {
    let g: Tf = "(0.5*s^2+2*s+3)*exp(-0.15*s)/(s^3+4*s^2+6*s+4)"
        .parse()
        .unwrap();
    let w = logspace(-2.0, 1.5, 120);
    let f = fit_frd(
        &frd_of(&g, &w),
        Form::parse("tf:2/3").unwrap(),
        &FitOptions::default(),
    )
    .unwrap();
    assert_params(
        &f,
        &[
            ("b0", 0.5),
            ("b1", 2.0),
            ("b2", 3.0),
            ("a1", 4.0),
            ("a2", 6.0),
            ("a3", 4.0),
            ("tau_s", 0.15),
        ],
        1e-8,
    );
    // without a delay parameter: the same rational part, data de-delayed
}

/// The 2/3 rational part without a delay parameter.
#[test]
fn rational_2_3_no_delay_noiseless() {
    let w = logspace(-2.0, 1.5, 120);
    let g0: Tf = "(0.5*s^2+2*s+3)/(s^3+4*s^2+6*s+4)".parse().unwrap();
    let f = fit_frd(
        &frd_of(&g0, &w),
        Form::parse("tf:2/3:nodelay").unwrap(),
        &FitOptions::default(),
    )
    .unwrap();
    assert_params(
        &f,
        &[
            ("b0", 0.5),
            ("b1", 2.0),
            ("b2", 3.0),
            ("a1", 4.0),
            ("a2", 6.0),
            ("a3", 4.0),
        ],
        1e-8,
    );
}

/// Adds complex Gaussian noise of standard deviation `sd[k]` (E|n|^2 = sd^2) to each line.
fn noisy(frd: &Frd, sd: &[f64], rng: &mut Rng) -> Frd {
    let mut f = frd.clone();
    for (h, s) in f.response.iter_mut().zip(sd) {
        *h += C64::new(rng.normal(), rng.normal()) * (s / 2f64.sqrt());
    }
    f
}

/// Coverage: the fraction of trials whose interval holds the truth, per parameter, and the joint
/// coverage of the ellipsoid `(th - th0)^T C^-1 (th - th0) <= chi2_p(level)`.
fn coverage(
    g: &Tf,
    w: &[f64],
    form: Form,
    truth: &[f64],
    rel_sd: f64,
    known: bool,
    trials: usize,
    seed: u64,
    chi2: f64,
) -> (Vec<f64>, f64) {
    let clean = frd_of(g, w);
    let sd: Vec<f64> = clean.response.iter().map(|h| rel_sd * h.norm()).collect();
    let mut rng = Rng(seed);
    let p = truth.len();
    let mut hits = vec![0usize; p];
    let mut joint = 0usize;
    let opts = FitOptions {
        weighting: if known {
            Weighting::Auto
        } else {
            Weighting::Relative
        },
        ..Default::default()
    };
    for _ in 0..trials {
        let mut f = noisy(&clean, &sd, &mut rng);
        if known {
            f.std_dev = Some(sd.clone());
        }
        let fit = fit_frd(&f, form, &opts).unwrap();
        for i in 0..p {
            let (a, b) = fit.parameters[i].ci;
            if a <= truth[i] && truth[i] <= b {
                hits[i] += 1;
            }
        }
        // joint: d^T C^{-1} d by Gaussian elimination on the small covariance
        let d: Vec<f64> = (0..p).map(|i| fit.parameters[i].value - truth[i]).collect();
        let c = seigyo::linalg::Matrix::from_fn(p, p, |i, j| fit.covariance[i][j]);
        let x = c.solve(&d, 1e-14).unwrap();
        let q: f64 = d.iter().zip(&x).map(|(a, b)| a * b).sum();
        if q <= chi2 {
            joint += 1;
        }
    }
    (
        hits.iter().map(|&h| h as f64 / trials as f64).collect(),
        joint as f64 / trials as f64,
    )
}

/// 300 seeded trials each: the 95 % intervals cover in 93..99 % of them, per parameter and jointly (chi-square
/// ellipsoid, chi2_3(0.95) = 7.814727903251179, chi2_2(0.95) = 5.991464547107979: scipy.stats.chi2.ppf).
#[test]
fn noisy_frd_interval_coverage() {
    // FOPDT, 2 % noise per line, std known (weights 1/std^2, normal quantile)
    let g: Tf = "2*exp(-0.3*s)/(1.5*s+1)".parse().unwrap();
    let w = logspace(-1.5, 1.0, 40);
    let (per, joint) = coverage(
        &g,
        &w,
        Form::Fopdt,
        &[2.0, 0.3, 1.5],
        0.02,
        true,
        300,
        7,
        7.814727903251179,
    );
    eprintln!("fopdt known std: per-parameter coverage {per:?}, joint {joint}");
    for c in per.iter().chain([&joint]) {
        assert!(
            (0.93..=0.99).contains(c),
            "coverage {c}: {per:?} joint {joint}"
        );
    }
    // K e^{-tau s} on seed 000's lines, relative weights, variance estimated (Student's t)
    let g: Tf = "0.4*exp(-0.008*s)".parse().unwrap();
    let w = hz_lines(1, 200);
    let (per, joint) = coverage(
        &g,
        &w,
        Form::KDelay,
        &[0.4, 0.008],
        0.05,
        false,
        300,
        11,
        5.991464547107979,
    );
    eprintln!("k-delay estimated variance: per-parameter coverage {per:?}, joint {joint}");
    for c in per.iter().chain([&joint]) {
        assert!(
            (0.93..=0.99).contains(c),
            "coverage {c}: {per:?} joint {joint}"
        );
    }
}

/// Delays near `2 pi/w_max` (the phase at the top line turns a full circle) and beyond are found; with
/// bounds that exclude the truth the result sits at the bound and says so.
#[test]
fn delay_near_the_ambiguity() {
    let w = hz_lines(1, 200);
    for tau in [
        1.0 / 200.0,
        0.99 / 200.0,
        1.01 / 200.0,
        2.0 / 200.0,
        0.0,
        0.04,
    ] {
        let g = Tf::with_delay(
            seigyo::Poly::constant(0.4),
            seigyo::Poly::constant(1.0),
            tau,
        )
        .unwrap();
        let f = fit_frd(&frd_of(&g, &w), Form::KDelay, &FitOptions::default()).unwrap();
        assert!(
            (value(&f, "tau_s") - tau).abs() < 1e-12,
            "tau {tau}: {}",
            value(&f, "tau_s")
        );
        assert!((value(&f, "k") - 0.4).abs() < 1e-10);
    }
    let g: Tf = "0.4*exp(-0.008*s)".parse().unwrap();
    let opts = FitOptions {
        delay_bounds_s: Some((0.0, 0.006)),
        ..Default::default()
    };
    let f = fit_frd(&frd_of(&g, &w), Form::KDelay, &opts).unwrap();
    assert!(value(&f, "tau_s") <= 0.006 + 1e-15);
    assert!(
        f.notes.iter().any(|n| n.contains("at its bound")),
        "{:?}",
        f.notes
    );
    // a delay range reaching pi/(line gap) is named
    let opts = FitOptions {
        delay_bounds_s: Some((0.0, 0.6)),
        ..Default::default()
    };
    let f = fit_frd(&frd_of(&g, &w), Form::KDelay, &opts).unwrap();
    assert!((value(&f, "tau_s") - 0.008).abs() < 1e-12);
    assert!(
        f.notes.iter().any(|n| n.contains("pi/(largest line gap)")),
        "{:?}",
        f.notes
    );
}

/// Simulated record of `g` for input samples `u` on `t` (linear between samples), plus noise.
fn record(g: &Tf, t: &[f64], u: &[f64], sd: f64, offset: f64, rng: &mut Rng) -> Record {
    let r = seigyo::time::simulate(g, &seigyo::time::Input::Samples { t, u }, t, None).unwrap();
    let y: Vec<f64> = r.y.iter().map(|y| y + offset + sd * rng.normal()).collect();
    Record::new(
        t.to_vec(),
        vec!["u".into(), "y".into()],
        vec![u.to_vec(), y],
    )
    .unwrap()
}

/// FOPDT from a noisy step: K = 2, tau = 0.37 s (not a multiple of the 0.1 s sample time), T = 1.3 s,
/// output offset 0.5, noise 0.01. The truth lies inside the 95 % intervals in 20 seeded records (each
/// parameter at least 17 of 20, so a biased estimate or too narrow intervals fail), and the noiseless
/// record is recovered to 1e-6 (the simulator's accuracy).
#[test]
fn time_fit_fopdt_noisy_step() {
    let g: Tf = "2*exp(-0.37*s)/(1.3*s+1)".parse().unwrap();
    let t: Vec<f64> = (0..=120).map(|i| 0.1 * i as f64).collect();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| if t >= 1.0 { 1.0 } else { 0.0 })
        .collect();
    let mut rng = Rng(3);
    let rec = record(&g, &t, &u, 0.0, 0.5, &mut rng);
    let f = fit_time(&rec, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap();
    assert_params(
        &f,
        &[
            ("k", 2.0),
            ("tau_s", 0.37),
            ("t1_s", 1.3),
            ("y_offset", 0.5),
        ],
        1e-6,
    );
    let truth = [2.0, 0.37, 1.3, 0.5];
    let mut hits = [0usize; 4];
    let trials = 20;
    for _ in 0..trials {
        let rec = record(&g, &t, &u, 0.01, 0.5, &mut rng);
        let f = fit_time(&rec, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap();
        for i in 0..4 {
            let (a, b) = f.parameters[i].ci;
            hits[i] += usize::from(a <= truth[i] && truth[i] <= b);
            assert!(
                f.parameters[i].std_err < 0.05 * truth[i].abs(),
                "{:?}",
                f.parameters[i]
            );
        }
        assert!((f.rms_residual - 0.01).abs() < 0.003, "{}", f.rms_residual);
    }
    eprintln!("time fit coverage {hits:?} of {trials}");
    assert!(hits.iter().all(|&h| h >= 17), "{hits:?}");
}

/// An arbitrary input (random levels, ramps between samples) and a SOPDT.
#[test]
fn time_fit_sopdt_arbitrary_input() {
    let g: Tf = "1.5*exp(-0.23*s)/((2*s+1)*(0.5*s+1))".parse().unwrap();
    let t: Vec<f64> = (0..=300).map(|i| 0.05 * i as f64).collect();
    let mut rng = Rng(5);
    let mut u = vec![0.0; t.len()];
    let mut level = 0.0;
    for (i, ui) in u.iter_mut().enumerate() {
        if i > 0 && i % 40 == 0 {
            level = rng.normal();
        }
        *ui = level;
    }
    let rec = record(&g, &t, &u, 0.0, 0.0, &mut rng);
    let f = fit_time(&rec, "u", "y", Form::Sopdt, &FitOptions::default()).unwrap();
    // the record and the fit are two different exact simulations (delay inside the model vs. a shift of
    // the rational part's dense output), each accurate to ~1e-6 of the peak: 1e-4 on the parameters
    assert_params(
        &f,
        &[("k", 1.5), ("tau_s", 0.23), ("t1_s", 2.0), ("t2_s", 0.5)],
        1e-4,
    );
}

#[test]
fn bad_inputs_refused() {
    let t: Vec<f64> = (0..50).map(|i| 0.1 * i as f64).collect();
    let step: Vec<f64> = t.iter().map(|&t| if t > 1.0 { 1.0 } else { 0.0 }).collect();
    let rec = Record::new(
        t.clone(),
        vec!["u".into(), "y".into()],
        vec![vec![3.0; 50], step.clone()],
    )
    .unwrap();
    let e = fit_time(&rec, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap_err();
    assert!(e.to_string().contains("input 'u' is constant"), "{e}");
    assert!(e.is_input_error());
    let rec = Record::new(
        t.clone(),
        vec!["u".into(), "y".into()],
        vec![step.clone(), step.clone()],
    )
    .unwrap();
    let opts = FitOptions {
        delay_bounds_s: Some((0.0, 10.0)),
        ..Default::default()
    };
    let e = fit_time(&rec, "u", "y", Form::Fopdt, &opts).unwrap_err();
    assert!(e.to_string().contains("longer than the record"), "{e}");
    let e = fit_time(&rec, "u", "v", Form::Fopdt, &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("no output signal 'v'") && e.to_string().contains("u, y"),
        "{e}"
    );
    let short = Record::new(
        vec![0.0, 1.0, 2.0, 3.0],
        vec!["u".into(), "y".into()],
        vec![vec![0.0, 1.0, 1.0, 1.0], vec![0.0, 0.0, 1.0, 1.0]],
    )
    .unwrap();
    let e = fit_time(&short, "u", "y", Form::Sopdt, &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("4 samples for the 5 parameters"),
        "{e}"
    );
    // a NaN in a record built without the checks
    let mut bad = rec.clone();
    bad.columns[1][7] = f64::NAN;
    let e = fit_time(&bad, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("'y' is not finite at sample 8"),
        "{e}"
    );
    // FRD refusals
    let g: Tf = "exp(-0.1*s)/(s+1)".parse().unwrap();
    let mut f = frd_of(&g, &[1.0, 2.0]);
    let e = fit_frd(&f, Form::parse("tf:1/2").unwrap(), &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("2 lines (4 real values) for the 5 parameters"),
        "{e}"
    );
    f.response[1] = C64::new(f64::NAN, 0.0);
    let e = fit_frd(&f, Form::KDelay, &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("line 2") && e.to_string().contains("not finite"),
        "{e}"
    );
    let f = frd_of(&g, &[1.0, 2.0, 3.0]);
    let opts = FitOptions {
        confidence: 1.5,
        ..Default::default()
    };
    let e = fit_frd(&f, Form::KDelay, &opts).unwrap_err();
    assert!(e.to_string().contains("confidence 1.5"), "{e}");
}

/// A clear case: `3 e^{-0.2 s}/(s^2 + 1.2 s + 2)` with 0.5 % noise; AICc picks tf:0/2 among tf:0..1/1..3,
/// and the held-out lines agree.
#[test]
fn aic_selects_the_true_order() {
    let g: Tf = "3*exp(-0.2*s)/(s^2+1.2*s+2)".parse().unwrap();
    let w = logspace(-1.0, 1.0, 64);
    let clean = frd_of(&g, &w);
    let sd: Vec<f64> = clean.response.iter().map(|h| 0.005 * h.norm()).collect();
    let f = noisy(&clean, &sd, &mut Rng(21));
    let sel = select_order(&f, 1, 3, &FitOptions::default()).unwrap();
    for c in &sel.candidates {
        eprintln!(
            "{} cost {:.4e} aicc {:.2} val {:.4e}",
            c.form, c.cost, c.aicc, c.validation_rms
        );
    }
    assert_eq!(sel.chosen.to_string(), "tf:0/2", "{:?}", sel.notes);
    // the held-out lines: the chosen order within 1 % of the best validation error (over-fitted orders tie)
    let vbest = sel
        .candidates
        .iter()
        .map(|c| c.validation_rms)
        .fold(f64::INFINITY, f64::min);
    let vchosen = sel
        .candidates
        .iter()
        .find(|c| c.form == sel.chosen)
        .unwrap()
        .validation_rms;
    assert!(vchosen <= 1.01 * vbest, "{vchosen} {vbest}");
    // too low an order is far worse on them
    assert!(sel.candidates[0].validation_rms > 10.0 * vbest);
    assert_eq!(sel.candidates.len(), 6);
    assert!((value(&sel.fit, "tau_s") - 0.2).abs() < 0.01);
}

/// Quantiles against scipy.stats (tests/fixtures/make_ident_fit_quantiles.py): norm.ppf(0.975),
/// t.ppf(0.975, v) for v = 1, 5, 30, 398, t.ppf(0.995, 10).
#[test]
fn quantiles_match_scipy() {
    let cases = [
        (0.95, None, 1.959963984540054),
        (0.95, Some(1.0), 12.706204736174694),
        (0.95, Some(5.0), 2.5705818356363146),
        (0.95, Some(30.0), 2.0422724563012378),
        (0.95, Some(398.0), 1.9659423239762661),
        (0.99, Some(10.0), 3.16927267261695),
    ];
    for (level, dof, q) in cases {
        let got = two_sided_quantile(level, dof);
        assert!((got - q).abs() < 1e-9 * q, "{level} {dof:?}: {got} vs {q}");
    }
}

/// A noiseless periodic estimate carries std 0: `Weighting::Auto` then weighs relative errors (said in the
/// notes) and recovers the model as without a std; a negative std is refused.
#[test]
fn zero_std_falls_back_to_relative_weights() {
    let g: Tf = "0.4*exp(-0.008*s)".parse().unwrap();
    let mut f = frd_of(&g, &hz_lines(1, 200));
    f.std_dev = Some(vec![0.0; 200]);
    let fit = fit_frd(&f, Form::KDelay, &FitOptions::default()).unwrap();
    assert_params(&fit, &[("k", 0.4), ("tau_s", 0.008)], 1e-8);
    assert!(
        fit.notes.iter().any(|n| n.contains("noiseless")),
        "{:?}",
        fit.notes
    );
    f.std_dev = Some(
        (0..200)
            .map(|k| if k == 7 { -1e-3 } else { 1e-3 })
            .collect(),
    );
    let e = fit_frd(&f, Form::KDelay, &FitOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("line 8") && e.to_string().contains("negative"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------------
// free-form expressions (`seigyo ident fit --model "K*exp(-tau*s)/(T*s+1)"`)

/// The expression `K*exp(-tau*s)/(T*s+1)` is the FOPDT form: on the same noisy FRD both fits reach the
/// same optimum (truth: the standard form's analytic-Jacobian fit), parameters to 1e-7 relative, standard
/// errors to 1e-4 (the expression's Jacobian is by central differences), and the same cost.
#[test]
fn expression_equals_standard_form() {
    let g: Tf = "1.7*exp(-0.013*s)/(0.05*s+1)".parse().unwrap();
    let w = logspace(0.0, 3.0, 60);
    let clean = frd_of(&g, &w);
    let sd: Vec<f64> = clean.response.iter().map(|h| 0.02 * h.norm()).collect();
    let mut rng = Rng(41);
    for known in [false, true] {
        let mut f = noisy(&clean, &sd, &mut rng);
        if known {
            f.std_dev = Some(sd.clone());
        }
        let opts = FitOptions::default();
        let a = fit_frd(&f, Form::Fopdt, &opts).unwrap();
        let m = ParamExpr::parse("K*exp(-tau*s)/(T*s+1)").unwrap();
        let b = fit_frd_expr(&f, &m, &opts).unwrap();
        assert_eq!(b.form.to_string(), "K*exp(-tau*s)/(T*s+1)");
        // fopdt's parameters are k, tau_s, t1_s: the expression's K, tau, T
        for i in 0..3 {
            let (pa, pb) = (&a.parameters[i], &b.parameters[i]);
            assert!(
                (pa.value - pb.value).abs() <= 1e-7 * pa.value.abs(),
                "{known}: {pa:?} vs {pb:?}"
            );
            assert!(
                (pa.std_err - pb.std_err).abs() <= 1e-4 * pa.std_err,
                "{known}: {pa:?} vs {pb:?}"
            );
        }
        assert!(
            (a.cost - b.cost).abs() <= 1e-9 * a.cost,
            "{} {}",
            a.cost,
            b.cost
        );
    }
}

/// Models no standard form covers, recovered from noiseless FRDs without starting values (truth: the
/// generating parameters, 1e-7 relative): an integrator with a lag and a delay, a lag-lead with a delay,
/// and a delay inside a feedback loop (an internal delay: `1/(T s + 1 + K e^{-L s})`).
#[test]
fn expressions_recovered_noiseless() {
    let cases: &[(&str, &[(&str, f64)], Vec<f64>)] = &[
        (
            "K*exp(-L*s)/(s*(T*s+1))",
            &[("K", 3.0), ("L", 0.21), ("T", 0.7)],
            logspace(-1.0, 1.5, 50),
        ),
        (
            "K*(a*s+1)*exp(-L*s)/((T*s+1)*(T2*s+1))",
            &[("K", 0.8), ("a", 0.3), ("L", 0.05), ("T", 2.0), ("T2", 0.1)],
            logspace(-2.0, 2.0, 80),
        ),
        (
            "feedback(K*exp(-L*s)/(T*s+1), 1)",
            &[("K", 0.9), ("L", 0.4), ("T", 1.5)],
            logspace(-2.0, 1.0, 60),
        ),
    ];
    for (text, truth, w) in cases {
        let m = ParamExpr::parse(text).unwrap();
        let vals: Vec<f64> = m
            .names()
            .iter()
            .map(|n| truth.iter().find(|t| t.0 == n).unwrap().1)
            .collect();
        let g = m.model(&vals).unwrap();
        let f = fit_frd_expr(&frd_of(&g, w), &m, &FitOptions::default()).unwrap();
        assert_params(&f, truth, 1e-7);
    }
}

/// Coverage of the expression fit's intervals for the integrating model over 120 seeded noisy FRDs
/// (known std): each parameter's 95 % interval holds the truth in 90..99 % of the trials (binomial
/// standard deviation 2 %).
#[test]
fn expression_interval_coverage() {
    let m = ParamExpr::parse("K*exp(-L*s)/(s*(T*s+1))").unwrap();
    let truth = [3.0, 0.21, 0.7];
    let g = m.model(&truth).unwrap();
    let w = logspace(-1.0, 1.5, 40);
    let clean = frd_of(&g, &w);
    let sd: Vec<f64> = clean.response.iter().map(|h| 0.03 * h.norm()).collect();
    let mut rng = Rng(7);
    let trials = 120;
    let mut hits = [0usize; 3];
    for _ in 0..trials {
        let mut f = noisy(&clean, &sd, &mut rng);
        f.std_dev = Some(sd.clone());
        let fit = fit_frd_expr(&f, &m, &FitOptions::default()).unwrap();
        for i in 0..3 {
            let (a, b) = fit.parameters[i].ci;
            hits[i] += usize::from(a <= truth[i] && truth[i] <= b);
        }
    }
    let cov: Vec<f64> = hits.iter().map(|&h| h as f64 / trials as f64).collect();
    eprintln!("expression coverage {cov:?}");
    assert!(cov.iter().all(|&c| (0.90..=0.99).contains(&c)), "{cov:?}");
}

/// Time domain: the FOPDT expression on the noisy step of `time_fit_fopdt_noisy_step` gives the standard
/// form's estimates (1e-6 relative: both by central differences, from different starts), and an
/// integrating model no form covers is recovered from a noiseless pulse response (1e-6).
#[test]
fn time_expression_fits() {
    let g: Tf = "2*exp(-0.37*s)/(1.3*s+1)".parse().unwrap();
    let t: Vec<f64> = (0..=120).map(|i| 0.1 * i as f64).collect();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| if t >= 1.0 { 1.0 } else { 0.0 })
        .collect();
    let mut rng = Rng(5);
    let rec = record(&g, &t, &u, 0.01, 0.5, &mut rng);
    let a = fit_time(&rec, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap();
    let m = ParamExpr::parse("K*exp(-tau*s)/(T*s+1)").unwrap();
    let b = fit_time_expr(&rec, "u", "y", &m, &FitOptions::default()).unwrap();
    for i in 0..4 {
        let (pa, pb) = (&a.parameters[i], &b.parameters[i]);
        assert!(
            (pa.value - pb.value).abs() <= 1e-6 * pa.value.abs(),
            "{pa:?} vs {pb:?}"
        );
    }
    assert_eq!(b.parameters[3].name, "y_offset");
    // integrator + lag from a pulse (a step would ramp forever); the record is the delay-free response
    // shifted by L exactly (the engine with the delay inside agrees only to ~4e-7 of the output, its steps
    // not aligned with the input's kinks)
    let m = ParamExpr::parse("K*exp(-L*s)/(s*(T*s+1))").unwrap();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| if (1.0..3.0).contains(&t) { 1.0 } else { 0.0 })
        .collect();
    let g0: Tf = "0.5/(s*(0.4*s+1))".parse().unwrap();
    let r = seigyo::time::simulate(
        &g0,
        &seigyo::time::Input::Samples { t: &t, u: &u },
        &t,
        None,
    )
    .unwrap();
    let y: Vec<f64> = t
        .iter()
        .map(|&x| if x > 0.23 { r.eval(x - 0.23) } else { 0.0 })
        .collect();
    let rec = Record::new(t.clone(), vec!["u".into(), "y".into()], vec![u.clone(), y]).unwrap();
    let f = fit_time_expr(&rec, "u", "y", &m, &FitOptions::default()).unwrap();
    assert_params(&f, &[("K", 0.5), ("L", 0.23), ("T", 0.4)], 1e-6);
    // starting values are taken, bad names refused
    let mut m = ParamExpr::parse("K*exp(-y_offset*s)").unwrap();
    m.set_start("K", 2.0).unwrap();
    assert!(
        fit_time_expr(&rec, "u", "y", &m, &FitOptions::default())
            .unwrap_err()
            .to_string()
            .contains("y_offset")
    );
}

/// Generated: 40 seeded random rational parts (orders 1/2, 2/3, 1/3, 2/2; stable poles and minimum-phase
/// zeros of magnitude 0.3..5 rad/s, real or complex) with delays 0.02..1 s, noiseless on 120 lines from
/// 0.01 to 30 rad/s (truth: the generating model's own response). At least 37 of the 40 are recovered
/// exactly (1e-6 relative at every line, the delay to 1e-6 s), and every fit is within 1e-2 of the data.
/// The misses are genuine near-equivalent models: a zero pair moved against a delay about 0.01 s off
/// (`w_max delta = 0.3..0.6`) fits these lines to 1e-3..7e-3 — a local minimum of the joint cost that neither the
/// delay grids nor the group-delay start leave (cases 17, 23, 25 of this seed: before the group-delay
/// start and the fine grid, 11 of 40 missed, some by 90 %).
#[test]
fn random_rational_with_delay_recovered() {
    let mut rng = Rng(2026);
    let w = logspace(-2.0, 1.5, 120);
    let (mut failures, mut misses) = (Vec::new(), Vec::new());
    let orders = [(1usize, 2usize), (2, 3), (1, 3), (2, 2)];
    for case in 0..40 {
        let (m, n) = orders[case % 4];
        // roots: pairs complex with probability 1/2
        let roots = |k: usize, rng: &mut Rng| -> seigyo::Poly {
            let mut p = seigyo::Poly::new(vec![1.0]);
            let mut left = k;
            while left > 0 {
                let r = 0.3 * (5.0f64 / 0.3).powf(rng.uniform());
                if left >= 2 && rng.uniform() < 0.5 {
                    let z = 0.2 + 0.7 * rng.uniform();
                    p = &p * &seigyo::Poly::new(vec![1.0, 2.0 * z * r, r * r]);
                    left -= 2;
                } else {
                    p = &p * &seigyo::Poly::new(vec![1.0, r]);
                    left -= 1;
                }
            }
            p
        };
        let num = roots(m, &mut rng).scale(0.5 + 2.0 * rng.uniform());
        let den = roots(n, &mut rng);
        let tau = 0.02 * 50f64.powf(rng.uniform());
        let g = Tf::with_delay(num, den, tau).unwrap();
        let form = Form::parse(&format!("tf:{m}/{n}")).unwrap();
        match fit_frd(&frd_of(&g, &w), form, &FitOptions::default()) {
            Ok(f) => {
                let worst = w
                    .iter()
                    .map(|&x| ((f.model.eval_jw(x) - g.eval_jw(x)) / g.eval_jw(x)).norm())
                    .fold(0.0f64, f64::max);
                let dt = (value(&f, "tau_s") - tau).abs();
                if !(worst < 1e-6 && dt < 1e-6) {
                    misses.push(format!(
                        "case {case} {g}: worst {worst:.2e}, tau {} vs {tau}",
                        value(&f, "tau_s")
                    ));
                }
                if worst.is_nan() || worst >= 1e-2 {
                    failures.push(format!("case {case} {g}: worst {worst:.2e}"));
                }
            }
            Err(e) => failures.push(format!("case {case} {g}: {e}")),
        }
    }
    eprintln!("{} of 40 not exact:\n{}", misses.len(), misses.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(misses.len() <= 3, "{}", misses.join("\n"));
}

/// Zero-order-hold data (what a DAC drives): the FOPDT `K e^{-tau s}/(T s + 1)` under a held random
/// input, with a delay that is not a multiple of the 0.05 s sample time, computed in closed form (between
/// samples `y0(t) = e^{-(t - t_k)/T} y0(t_k) + K (1 - e^{-(t - t_k)/T}) u_k`, then shifted by tau): the
/// simulator's held input reproduces it to 1e-9, the fit with `InputHold::Zoh` recovers the parameters to
/// 1e-6, and the linear-between-samples reading of the same data is biased by more than 1e-3 in tau (the
/// option matters).
#[test]
fn zoh_input_fit() {
    use seigyo::ident::fit::InputHold;
    let (k, tau, tt) = (1.5, 0.137, 0.4);
    let ts = 0.05;
    let n = 200;
    let t: Vec<f64> = (0..n).map(|i| ts * i as f64).collect();
    let mut rng = Rng(99);
    let mut u = vec![0.0; n];
    for i in 1..n {
        u[i] = if i % 8 == 0 {
            rng.uniform() * 2.0 - 1.0
        } else {
            u[i - 1]
        };
    }
    // y0 at the sample times, then at any time
    let mut y0s = vec![0.0; n];
    for i in 1..n {
        let a = (-ts / tt).exp();
        y0s[i] = a * y0s[i - 1] + k * (1.0 - a) * u[i - 1];
    }
    let y0 = |x: f64| -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let j = ((x / ts).floor() as usize).min(n - 1);
        let d = x - t[j];
        let a = (-d / tt).exp();
        a * y0s[j] + k * (1.0 - a) * u[j]
    };
    // the simulator's held input
    let g: Tf = format!("{k}/({tt}*s+1)").parse().unwrap();
    let r =
        seigyo::time::simulate(&g, &seigyo::time::Input::Held { t: &t, u: &u }, &t, None).unwrap();
    let worst = (0..n)
        .map(|i| (r.y[i] - y0(t[i])).abs())
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-9, "held input: {worst:e}");
    let y: Vec<f64> = t.iter().map(|&x| y0(x - tau)).collect();
    let rec = Record::new(t.clone(), vec!["u".into(), "y".into()], vec![u.clone(), y]).unwrap();
    let zoh = FitOptions {
        input_hold: InputHold::Zoh,
        ..Default::default()
    };
    let f = fit_time(&rec, "u", "y", Form::Fopdt, &zoh).unwrap();
    assert_params(&f, &[("k", k), ("tau_s", tau), ("t1_s", tt)], 1e-6);
    assert!(f.notes[0].contains("zero-order hold"), "{:?}", f.notes);
    let m = ParamExpr::parse("K*exp(-L*s)/(T*s+1)").unwrap();
    let f = fit_time_expr(&rec, "u", "y", &m, &zoh).unwrap();
    assert_params(&f, &[("K", k), ("L", tau), ("T", tt)], 1e-6);
    let lin = fit_time(&rec, "u", "y", Form::Fopdt, &FitOptions::default()).unwrap();
    let dt = (value(&lin, "tau_s") - tau).abs();
    assert!(
        dt > 1e-3,
        "linear reading of held data: tau off by only {dt:e}"
    );
}
