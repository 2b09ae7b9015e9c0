//! Excitation signals and frequency-response estimates: noiseless periodic experiments against
//! `Tf::eval_jw` (delays not a multiple of the sample time), noisy ones against their standard deviation,
//! nonlinear distortion at non-excited lines, Welch H1 against exact discrete responses, FRD margins
//! against `freq::margins`, crest factors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seigyo::C64;
use seigyo::ident::Record;
use seigyo::ident::data::Window;
use seigyo::ident::excite::{
    MultisineSpec, Phases, Sweep, chirp, crest_factor, lines_every, mls_bits, multisine, prbs,
    random_odd_lines, step,
};
use seigyo::ident::frd::{Frd, PeriodicOptions, WelchOptions, periodic_frd, welch_frd};
use seigyo::tf::Tf;
use std::f64::consts::PI;

/// Seeded standard normal samples: xorshift64* uniforms through Box-Muller.
struct Gauss(u64);
impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }
}

/// One period of `u = sum A cos(w_k t + phi_k)` and the exact steady-state `y = sum A |G| cos(w_k t + phi_k
/// + arg G)` through `g`, `phi_k` Schroeder's.
fn steady_state(g: &Tf, lines: &[usize], n: usize, fs: f64) -> (Vec<f64>, Vec<f64>) {
    let kk = lines.len() as f64;
    let mut u = vec![0.0; n];
    let mut y = vec![0.0; n];
    for (i, &k) in lines.iter().enumerate() {
        let phi = -PI * (i as f64 + 1.0) * i as f64 / kk;
        let w = 2.0 * PI * k as f64 * fs / n as f64;
        let gk = g.eval_jw(w);
        for j in 0..n {
            let a = 2.0 * PI * (k * j % n) as f64 / n as f64 + phi;
            u[j] += 0.1 * a.cos();
            y[j] += 0.1 * gk.norm() * (a + gk.arg()).cos();
        }
    }
    (u, y)
}

fn record(u: Vec<f64>, y: Vec<f64>, fs: f64) -> Record {
    let t = (0..u.len()).map(|i| i as f64 / fs).collect();
    Record::new(t, vec!["u".into(), "y".into()], vec![u, y]).unwrap()
}

fn repeat(x: &[f64], p: usize) -> Vec<f64> {
    x.iter().copied().cycle().take(x.len() * p).collect()
}

#[test]
fn noiseless_periodic_frd_is_exact() {
    let fs = 2000.0;
    let (n, lines) = lines_every(1.0, 1.0, 200.0, fs).unwrap();
    assert_eq!((n, lines.len()), (2000, 200));
    for model in ["0.4*exp(-0.00813*s)/(0.002*s+1)", "1.7*exp(-0.008*s)"] {
        let g: Tf = model.parse().unwrap();
        let (u, y) = steady_state(&g, &lines, n, fs);
        let rec = record(repeat(&u, 4), repeat(&y, 4), fs);
        for given in [None, Some(lines.clone())] {
            let opts = PeriodicOptions {
                period_samples: n,
                lines: given,
                skip_periods: 1,
            };
            let r = periodic_frd(&rec, "u", "y", &opts).unwrap();
            assert_eq!(r.lines, lines, "{model}");
            assert_eq!(r.periods_used, 3);
            let mut worst: f64 = 0.0;
            for (w, z) in r.frd.freq_rad_s.iter().zip(&r.frd.response) {
                worst = worst.max((z - g.eval_jw(*w)).norm());
            }
            assert!(worst < 1e-10, "{model}: max |G^ - G| = {worst:e}");
            assert!(
                r.frd
                    .coherence
                    .as_ref()
                    .unwrap()
                    .iter()
                    .all(|c| *c > 1.0 - 1e-12)
            );
            assert!(r.frd.std_dev.as_ref().unwrap().iter().all(|s| *s < 1e-12));
            assert!(!r.distortion.odd_detected && !r.distortion.even_detected);
            let cmp = r.frd.compare(&g);
            assert!(cmp.max_rel_error < 1e-9);
        }
    }
}

#[test]
fn noisy_periodic_frd_std_covers_the_truth_and_is_unbiased() {
    let fs = 2000.0;
    let (n, lines) = lines_every(1.0, 1.0, 200.0, fs).unwrap();
    let g: Tf = "0.4*exp(-0.00813*s)/(0.002*s+1)".parse().unwrap();
    let (u, y) = steady_state(&g, &lines, n, fs);
    let p = 10;
    let sigma = 0.02; // output noise, against output lines of 0.04 .. 0.004
    let (mut inside, mut total) = (0usize, 0usize);
    let (mut sum_e2, mut sum_s2) = (0.0, 0.0);
    for seed in 1..=5u64 {
        let mut rng = Gauss(0x1234_5678 * seed);
        let yn: Vec<f64> = repeat(&y, p)
            .iter()
            .map(|v| v + sigma * rng.next())
            .collect();
        let rec = record(repeat(&u, p), yn, fs);
        let mut opts = PeriodicOptions::new(n);
        opts.lines = Some(lines.clone());
        let r = periodic_frd(&rec, "u", "y", &opts).unwrap();
        let std = r.frd.std_dev.as_ref().unwrap();
        for ((w, z), s) in r.frd.freq_rad_s.iter().zip(&r.frd.response).zip(std) {
            let e = (z - g.eval_jw(*w)).norm();
            inside += (e <= 3.0 * s) as usize;
            total += 1;
            sum_e2 += e * e;
            sum_s2 += s * s;
        }
        // Line noise: white noise of variance sigma^2 gives lines of std sigma * 2 / sqrt(N) per period.
        let expect = sigma * 2.0 / (n as f64).sqrt() / (p as f64).sqrt();
        let mean_noise = r.noise_std.iter().sum::<f64>() / r.noise_std.len() as f64;
        assert!(
            (mean_noise / expect - 1.0).abs() < 0.05,
            "{mean_noise} vs {expect}"
        );
    }
    let frac = inside as f64 / total as f64;
    // |e|^2 / s^2 ~ F(2, 18) for 10 periods: P(> 9) = 2^-9 = 0.2 %.
    assert!(frac >= 0.99, "only {frac} of the lines within 3 std");
    // E|e|^2 = E s^2; over 1000 lines the ratio's spread is ~3.3 %: bound 4.5 of them.
    let ratio = sum_e2 / sum_s2;
    assert!(
        (ratio - 1.0).abs() < 0.15,
        "mean |e|^2 / mean std^2 = {ratio}"
    );
}

#[test]
fn cubic_nonlinearity_shows_at_nonexcited_odd_lines_only() {
    let (n, fs) = (1024usize, 1024.0);
    let lines = random_odd_lines(1, 99, 3, 7);
    // 50 odd lines in 1..99: 16 groups of 3 lose one each, the last 2 are kept.
    assert!(lines.iter().all(|k| k % 2 == 1) && lines.len() == 34);
    let spec = MultisineSpec {
        lines: lines.clone(),
        fs_hz: fs,
        period_samples: n,
        periods: 3,
        amplitude: 1.0,
        phases: Phases::Random { seed: 3 },
    };
    let e = multisine(&spec).unwrap();
    let u = e.record.signal("u").unwrap().to_vec();
    let lin: Vec<f64> = u.iter().map(|v| 2.0 * v).collect();
    let cubic: Vec<f64> = u.iter().map(|v| v + 0.3 * v * v * v).collect();
    let rl = periodic_frd(
        &record(u.clone(), lin, fs),
        "u",
        "y",
        &PeriodicOptions::new(n),
    )
    .unwrap();
    assert_eq!(rl.lines, lines, "lines detected from the input");
    assert!(!rl.distortion.odd_detected && !rl.distortion.even_detected);
    assert!(rl.distortion_level.iter().all(|d| *d < 1e-12));
    let rc = periodic_frd(&record(u, cubic, fs), "u", "y", &PeriodicOptions::new(n)).unwrap();
    let d = &rc.distortion;
    assert!(d.odd_detected && !d.even_detected, "{d:?}");
    assert!(d.odd_level > 1e-3 && d.even_level < 1e-12, "{d:?}");
    assert!(rc.notes.iter().any(|s| s.contains("nonlinear distortion")));
    // With output noise: the linear system raises no false alarm, the cubic one is still seen.
    for (f, expect) in [(2.0, false), (0.3, true)] {
        let mut rng = Gauss(11);
        let ev = multisine(&MultisineSpec {
            periods: 8,
            ..spec.clone()
        })
        .unwrap();
        let u = ev.record.signal("u").unwrap().to_vec();
        let y: Vec<f64> = u
            .iter()
            .map(|v| if expect { v + f * v * v * v } else { f * v } + 0.01 * rng.next())
            .collect();
        let r = periodic_frd(&record(u, y, fs), "u", "y", &PeriodicOptions::new(n)).unwrap();
        assert_eq!(r.distortion.odd_detected, expect, "{:?}", r.distortion);
        assert!(!r.distortion.even_detected, "{:?}", r.distortion);
    }
}

#[test]
fn input_and_output_noise_errors_in_variables() {
    // Noise on both u and y (errors-in-variables): averaging spectra before dividing stays unbiased and
    // the linearised std (with the input variance and the covariance) still covers the truth.
    let fs = 2000.0;
    let (n, lines) = lines_every(1.0, 1.0, 200.0, fs).unwrap();
    let g: Tf = "1.7*exp(-0.008*s)".parse().unwrap();
    let (u, y) = steady_state(&g, &lines, n, fs);
    let p = 10;
    let mut rng = Gauss(77);
    let un: Vec<f64> = repeat(&u, p)
        .iter()
        .map(|v| v + 0.01 * rng.next())
        .collect();
    let yn: Vec<f64> = repeat(&y, p)
        .iter()
        .map(|v| v + 0.01 * rng.next())
        .collect();
    let mut opts = PeriodicOptions::new(n);
    opts.lines = Some(lines);
    let r = periodic_frd(&record(un, yn, fs), "u", "y", &opts).unwrap();
    let c = r.frd.compare(&g);
    let frac = c.fraction_within_3_std.unwrap();
    assert!(frac >= 0.99, "{frac}");
    let mean_input_noise = r.input_noise_std.iter().sum::<f64>() / r.input_noise_std.len() as f64;
    let expect = 0.01 * 2.0 / (n as f64).sqrt() / (p as f64).sqrt();
    assert!((mean_input_noise / expect - 1.0).abs() < 0.05);
}

#[test]
fn periodic_frd_refusals() {
    let fs = 100.0;
    let n = 100;
    let g: Tf = "1/(s+1)".parse().unwrap();
    let (u, y) = steady_state(&g, &[1, 2, 5], n, fs);
    let rec = record(repeat(&u, 3), repeat(&y, 3), fs);
    let mut opts = PeriodicOptions::new(n);
    opts.lines = Some(vec![1, 3, 4]);
    let e = periodic_frd(&rec, "u", "y", &opts).unwrap_err().to_string();
    assert!(e.contains("[3, 4]") && e.contains("does not excite"), "{e}");
    opts.lines = Some(vec![1, 50]);
    assert!(
        periodic_frd(&rec, "u", "y", &opts)
            .unwrap_err()
            .to_string()
            .contains("[50]")
    );
    opts.lines = None;
    opts.skip_periods = 3;
    let e = periodic_frd(&rec, "u", "y", &opts).unwrap_err().to_string();
    assert!(
        e.contains("3 whole period") && e.contains("at least 4"),
        "{e}"
    );
    opts.skip_periods = 2;
    let one = periodic_frd(&rec, "u", "y", &opts).unwrap();
    assert!(one.frd.std_dev.is_none() && one.notes.iter().any(|s| s.contains("single period")));
    assert_eq!(one.lines, [1, 2, 5]);
    let flat = record(vec![1.0; 300], repeat(&y, 3), fs);
    let e = periodic_frd(&flat, "u", "y", &PeriodicOptions::new(n))
        .unwrap_err()
        .to_string();
    assert!(e.contains("constant"), "{e}");
    let e = periodic_frd(&rec, "u", "z", &PeriodicOptions::new(n))
        .unwrap_err()
        .to_string();
    assert!(e.contains("'z'") && e.contains("u, y"), "{e}");
}

/// White noise through `y[n] = sum b_m u[n-m] + a y[n-1]`; the exact response `B(z)/(1 - a z^-1)`.
fn discrete(b: &[f64], a: f64, len: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Gauss(seed);
    let u: Vec<f64> = (0..len).map(|_| rng.next()).collect();
    let mut y = vec![0.0; len];
    for i in 0..len {
        let mut v = if i > 0 { a * y[i - 1] } else { 0.0 };
        for (m, bm) in b.iter().enumerate() {
            if i >= m {
                v += bm * u[i - m];
            }
        }
        y[i] = v;
    }
    (u, y)
}

fn discrete_response(b: &[f64], a: f64, w_rad_s: f64, fs: f64) -> C64 {
    let z1 = C64::from_polar(1.0, -w_rad_s / fs);
    let mut num = C64::new(0.0, 0.0);
    for (m, bm) in b.iter().enumerate() {
        num += bm * z1.powi(m as i32);
    }
    num / (1.0 - a * z1)
}

#[test]
fn welch_h1_matches_exact_discrete_responses() {
    let fs = 1000.0;
    for (b, a) in [(vec![0.5, 0.3, 0.1], 0.0), (vec![0.0, 0.4], 0.6)] {
        let (u, y) = discrete(&b, a, 1 << 16, 99);
        let rec = record(u.clone(), y.clone(), fs);
        let f = welch_frd(&rec, "u", "y", &WelchOptions::default()).unwrap();
        let coh = f.coherence.as_ref().unwrap();
        let min_coh = coh.iter().copied().fold(1.0, f64::min);
        println!("b = {b:?}, a = {a}: noiseless min coherence {min_coh}");
        // Noiseless, coherence falls short of 1 only by leakage (the response outlasting a segment edge):
        // measured 0.99967 (FIR) and 0.9970 (pole 0.6) with 256-sample Hann segments.
        assert!(min_coh > 0.99, "noiseless coherence {min_coh}");
        let worst = f
            .freq_rad_s
            .iter()
            .zip(&f.response)
            .map(|(w, z)| (z - discrete_response(&b, a, *w, fs)).norm())
            .fold(0.0, f64::max);
        println!("  noiseless max |H1 - H| {worst:e}");
        assert!(worst < 0.02, "noiseless H1 error {worst}");
        // Output noise: the truth within 3 std (non-overlapping segments, independent).
        let mut rng = Gauss(5);
        let yn: Vec<f64> = y.iter().map(|v| v + 0.3 * rng.next()).collect();
        let opts = WelchOptions {
            segment_samples: 256,
            overlap: 0.0,
            window: Window::Hann,
        };
        let f = welch_frd(&record(u, yn, fs), "u", "y", &opts).unwrap();
        let std = f.std_dev.as_ref().unwrap();
        let inside = f
            .freq_rad_s
            .iter()
            .zip(&f.response)
            .zip(std)
            .filter(|((w, z), s)| (*z - discrete_response(&b, a, **w, fs)).norm() <= 3.0 * **s)
            .count();
        let frac = inside as f64 / f.freq_rad_s.len() as f64;
        println!("  noisy: {frac} of the lines within 3 std");
        assert!(frac >= 0.98, "{frac} of the Welch lines within 3 std");
    }
}

#[test]
fn frd_margins_agree_with_model_margins() {
    for loop_tf in [
        "0.8*exp(-0.1*s)/(s*(0.5*s+1))",
        "4*exp(-0.05*s)/((s+1)*(0.2*s+1)*(0.1*s+1))",
    ] {
        let l: Tf = loop_tf.parse().unwrap();
        let w = seigyo::freq::logspace(1e-2, 1e3, 4000);
        let f = Frd::from_model(&l, &w).unwrap();
        let fm = f.margins().unwrap();
        let m = seigyo::freq::margins(&l).unwrap();
        let rel = |a: Option<f64>, b: Option<f64>| (a.unwrap() / b.unwrap() - 1.0).abs();
        assert!(
            rel(fm.gain_margin, m.gain_margin) < 1e-4,
            "{loop_tf}: {fm:?} vs {m:?}"
        );
        assert!(rel(fm.phase_crossover_rad_s, m.phase_crossover_rad_s) < 1e-4);
        assert!(rel(fm.gain_crossover_rad_s, m.gain_crossover_rad_s) < 1e-4);
        assert!((fm.phase_margin_deg.unwrap() - m.phase_margin_deg.unwrap()).abs() < 1e-3);
        assert!(rel(fm.delay_margin_s, m.delay_margin_s) < 1e-4);
    }
    // No crossover in the data: said.
    let l: Tf = "0.1/(s+1)".parse().unwrap();
    let fm = Frd::from_model(&l, &seigyo::freq::logspace(1e-2, 1e2, 50))
        .unwrap()
        .margins()
        .unwrap();
    assert!(fm.phase_margin_deg.is_none() && fm.gain_margin.is_none());
    assert!(fm.notes.iter().any(|n| n.contains("no gain crossover")));
    assert!(Frd::from_model(&"1/s".parse().unwrap(), &[0.0, 1.0]).is_err());
    assert!(Frd::from_model(&l, &[2.0, 1.0]).is_err());
}

#[test]
fn frd_compare_against_another_model() {
    let g: Tf = "2/(s+1)".parse().unwrap();
    let h: Tf = "2.2/(s+1)".parse().unwrap();
    let f = Frd::from_model(&g, &[0.1, 1.0, 10.0]).unwrap();
    let c = f.compare(&h);
    for r in &c.rel_error {
        assert!((r - 0.2 / 2.2).abs() < 1e-14);
    }
    assert!(c.normalized_error.is_none() && c.fraction_within_3_std.is_none());
}

#[test]
fn multisine_spectrum_and_crest_factors() {
    let fs = 2000.0;
    let (n, lines) = lines_every(1.0, 1.0, 200.0, fs).unwrap();
    let mk = |phases| {
        multisine(&MultisineSpec {
            lines: lines.clone(),
            fs_hz: fs,
            period_samples: n,
            periods: 1,
            amplitude: 2.0,
            phases,
        })
        .unwrap()
    };
    let sch = mk(Phases::Schroeder);
    let minc = mk(Phases::MinCrest { iterations: 200 });
    let rnd = mk(Phases::Random { seed: 1 });
    println!(
        "crest factors (1..200 Hz, N = 2000): Schroeder {:.4}, min-crest {:.4}, random {:.4}",
        sch.crest_factor, minc.crest_factor, rnd.crest_factor
    );
    assert!(minc.crest_factor < sch.crest_factor - 0.05);
    assert!(sch.crest_factor < rnd.crest_factor);
    assert!(sch.crest_factor < 2.0 && minc.crest_factor > 1.0);
    for e in [&sch, &minc] {
        let u = e.record.signal("u").unwrap();
        let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((peak - 2.0).abs() < 1e-12);
        assert!((crest_factor(u) - e.crest_factor).abs() < 1e-12);
        // Direct DFT: flat at the lines, nothing elsewhere.
        let mut mags = Vec::new();
        for k in 1..n / 2 {
            let mut z = C64::new(0.0, 0.0);
            for (j, v) in u.iter().enumerate() {
                z += v * C64::from_polar(1.0, -2.0 * PI * (k * j % n) as f64 / n as f64);
            }
            mags.push(z.norm() * 2.0 / n as f64);
        }
        let a0 = mags[0];
        for (i, m) in mags.iter().enumerate() {
            if i < 200 {
                assert!((m - a0).abs() < 1e-9 * a0, "line {}", i + 1);
            } else {
                assert!(*m < 1e-10 * a0);
            }
        }
    }
    assert!(
        lines_every(3.0, 1.0, 200.0, fs).is_err(),
        "2000/3 is not an integer"
    );
    let mut bad = MultisineSpec {
        lines: vec![0, 5, 1000],
        fs_hz: fs,
        period_samples: n,
        periods: 1,
        amplitude: 1.0,
        phases: Phases::Schroeder,
    };
    let e = multisine(&bad).unwrap_err().to_string();
    assert!(e.contains("[0, 1000]"), "{e}");
    bad.lines = vec![3, 3];
    assert!(multisine(&bad).is_err());
}

#[test]
fn prbs_is_maximum_length() {
    for order in 2..=12u32 {
        let b = mls_bits(order).unwrap();
        let l = (1usize << order) - 1;
        assert_eq!(b.len(), l);
        let s: Vec<i64> = b.iter().map(|&x| if x { 1 } else { -1 }).collect();
        for tau in 0..l {
            let r: i64 = (0..l).map(|i| s[i] * s[(i + tau) % l]).sum();
            assert_eq!(
                r,
                if tau == 0 { l as i64 } else { -1 },
                "order {order}, lag {tau}"
            );
        }
    }
    for order in 13..=20u32 {
        // The window property, equivalent to maximum length (Golomb, Shift Register Sequences, 1967, ch.
        // III): every nonzero n-bit word appears exactly once among the 2^n - 1 cyclic windows of n bits.
        let b = mls_bits(order).unwrap();
        let l = (1usize << order) - 1;
        assert_eq!(b.len(), l);
        let mut seen = vec![false; l + 1];
        let mask = l; // n ones
        let mut word = 0usize;
        for &x in b.iter().take(order as usize - 1) {
            word = (word << 1 | usize::from(x)) & mask;
        }
        for i in 0..l {
            word = (word << 1 | usize::from(b[(i + order as usize - 1) % l])) & mask;
            assert!(
                word != 0 && !seen[word],
                "order {order}: word {word:#x} at {i}"
            );
            seen[word] = true;
        }
    }
    assert!(mls_bits(1).is_err() && mls_bits(21).is_err());
    let e = prbs(4, 3, 0.5, 100.0, 2).unwrap();
    assert_eq!(e.period_samples, Some(45));
    assert_eq!(e.record.t.len(), 90);
    assert!(
        !e.lines.contains(&15) && e.lines.len() == 21,
        "{:?}",
        e.lines
    );
    assert!((e.crest_factor - 1.0).abs() < 1e-15);
}

#[test]
fn chirp_and_step() {
    let zero_crossings = |u: &[f64]| {
        u.windows(2)
            .filter(|w| w[0] < 0.0 && w[1] >= 0.0 || w[0] >= 0.0 && w[1] < 0.0)
            .count()
    };
    let (fs, t) = (10_000.0, 2.0);
    let lin = chirp(5.0, 100.0, t, fs, 1.5, Sweep::Linear).unwrap();
    let u = lin.record.signal("u").unwrap();
    assert_eq!(u.len(), 20_000);
    assert_eq!(u[0], 0.0);
    // Cycles = integral of f dt: (f0 + f1) T / 2 = 105; two crossings a cycle.
    assert!((zero_crossings(u) as f64 - 210.0).abs() <= 1.0);
    assert!((lin.crest_factor - 2f64.sqrt()).abs() < 0.01);
    let log = chirp(5.0, 100.0, t, fs, 1.0, Sweep::Log).unwrap();
    let cycles = 5.0 * t * 19.0 / 20f64.ln();
    assert!((zero_crossings(log.record.signal("u").unwrap()) as f64 - 2.0 * cycles).abs() <= 1.5);
    assert!(chirp(5.0, 6000.0, t, fs, 1.0, Sweep::Linear).is_err());
    let s = step(2.0, 0.5, 1.0, 10.0).unwrap();
    assert_eq!(
        s.record.signal("u").unwrap(),
        [0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    );
    assert!((s.crest_factor - 2f64.sqrt()).abs() < 1e-12);
}

/// The Welch std with overlapping segments counts them as `n_eff` independent averages (Welch 1967): over
/// 200 seeded records of white noise through an FIR (no leakage) with output noise, the empirical rms error
/// `sqrt(E|H1 - H|^2)` over the lines is the reported std to within 6 % at 0, 50 and 75 % Hann overlap
/// (counting the segments as independent would report 75 % overlap's std 28 % too small: n_d/n_eff = 1.9).
#[test]
fn welch_std_with_overlap_matches_monte_carlo() {
    let (b, a, fs) = (vec![0.5, 0.3, 0.1], 0.0, 1000.0);
    for overlap in [0.0, 0.5, 0.75] {
        let opts = WelchOptions {
            segment_samples: 128,
            overlap,
            window: Window::Hann,
        };
        let (mut err2, mut rep2, mut count) = (0.0, 0.0, 0usize);
        let mut n_eff_note = String::new();
        for trial in 0..200u64 {
            let (u, y) = discrete(&b, a, 1 << 13, 1000 + trial);
            let mut rng = Gauss(7000 + trial);
            let yn: Vec<f64> = y.iter().map(|v| v + 0.5 * rng.next()).collect();
            let f = welch_frd(&record(u, yn, fs), "u", "y", &opts).unwrap();
            let sd = f.std_dev.as_ref().unwrap();
            for ((w, z), s) in f.freq_rad_s.iter().zip(&f.response).zip(sd) {
                err2 += (z - discrete_response(&b, a, *w, fs)).norm_sqr();
                rep2 += s * s;
                count += 1;
            }
            n_eff_note = f.notes[0].clone();
        }
        let ratio = (err2 / rep2).sqrt();
        println!(
            "overlap {overlap}: empirical/reported std {ratio:.4} ({count} line estimates); {n_eff_note}"
        );
        assert!(
            (ratio - 1.0).abs() < 0.06,
            "overlap {overlap}: ratio {ratio}"
        );
    }
}

#[test]
fn frd_loops_with_a_controller_and_their_stability() {
    let w = seigyo::freq::logspace(1e-2, 1e3, 3000);
    let g: Tf = "exp(-0.2*s)/((s+1)*(0.5*s+1))".parse().unwrap();
    let c: Tf = "0.8 + 0.5/s".parse().unwrap();
    let mut f = Frd::from_model(&g, &w).unwrap();
    f.std_dev = Some(vec![0.01; w.len()]);
    let l = f.series(&c).unwrap();
    let exact = Frd::from_model(&(&c * &g), &w).unwrap();
    for (k, (a, b)) in l.response.iter().zip(&exact.response).enumerate() {
        assert!((a - b).norm() <= 1e-14 * b.norm(), "line {k}");
        let sd = l.std_dev.as_ref().unwrap()[k];
        assert!((sd - 0.01 * c.eval_jw(w[k]).norm()).abs() <= 1e-15 * sd.max(1.0));
    }
    let m = seigyo::freq::margins(&(&c * &g)).unwrap();
    let fm = l.margins().unwrap();
    assert!((fm.gain_margin.unwrap() / m.gain_margin.unwrap() - 1.0).abs() < 1e-5);
    assert_eq!(fm.crossings.gain.len(), m.crossings.gain.len());
    assert_eq!(fm.freq_range_rad_s, (1e-2, w[w.len() - 1]));
    // no verdict from data unless the open loop is declared stable; declared, the model's verdict
    let st = l.closed_loop_stability(false).unwrap();
    assert_eq!(
        (st.closed_loop_stable, st.stability.as_str()),
        (None, "unknown: FRD")
    );
    for k in [0.5, 1.0, 2.0, 4.0, 8.0] {
        let kt: Tf = format!("{k}").parse().unwrap();
        let lk = l.series(&kt).unwrap();
        let mk = seigyo::freq::margins(&(&kt * &(&c * &g))).unwrap();
        let st = lk.closed_loop_stability(true).unwrap();
        assert_eq!(
            st.closed_loop_stable,
            Some(mk.closed_loop_stable),
            "k = {k}"
        );
        assert_eq!(
            st.encirclements_cw,
            Some(mk.nyquist.encirclements_cw),
            "k = {k}"
        );
    }
    // a controller with a pole at a measured line is refused
    let f3 = Frd::from_model(&g, &[0.5, 1.0, 2.0]).unwrap();
    let e = f3.series(&"1/(s^2+1)".parse().unwrap()).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("1 rad/s"),
        "{e}"
    );
}
