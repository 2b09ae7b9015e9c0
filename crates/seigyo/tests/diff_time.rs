//! Differential tests of the exact-delay simulator and the step metrics (issue 13, items 6 and 7).
//!
//! Simulation reference (independent of the simulator: no interpolation, no breakpoints). For the unity
//! feedback loop of `L(s) = e^{-tau s} G(s)` with `G` rational (biproper `G` gives a neutral loop; the series
//! below needs nothing else), `L/(1+L) = sum_{k>=1} (-1)^{k+1} L^k`, and on any bounded horizon only the
//! terms with `k tau < t` are nonzero: `y(t) = sum_{k tau < t} (-1)^{k+1} S_k(t - k tau)` with `S_k` the step
//! response of `G^k`. That is the method of steps in closed form. All `S_k` are the block outputs of one chain
//! `G -> G -> ... -> G` driven by a unit step, propagated *exactly* on a uniform grid by one matrix
//! exponential (Taylor series with scaling and squaring, written here), so the reference is exact to
//! rounding.
//!
//! Case counts are printed; `SEIGYO_DIFF_CASES` multiplies them.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::expr::parse;
use seigyo::time::{StepOptions, StepRequest};

/// Small deterministic RNG (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn log_range(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.next()).exp()
    }
}

fn cases(base: usize) -> usize {
    let m = std::env::var("SEIGYO_DIFF_CASES")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(1);
    base * m.max(1)
}

/// Dense square matrix, row-major.
#[derive(Clone)]
struct M {
    n: usize,
    a: Vec<f64>,
}
impl M {
    fn zeros(n: usize) -> M {
        M {
            n,
            a: vec![0.0; n * n],
        }
    }
    fn eye(n: usize) -> M {
        let mut m = M::zeros(n);
        for i in 0..n {
            m.a[i * n + i] = 1.0;
        }
        m
    }
    fn mul(&self, o: &M) -> M {
        let n = self.n;
        let mut r = M::zeros(n);
        for i in 0..n {
            for k in 0..n {
                let v = self.a[i * n + k];
                if v != 0.0 {
                    for j in 0..n {
                        r.a[i * n + j] += v * o.a[k * n + j];
                    }
                }
            }
        }
        r
    }
    fn mulv(&self, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        (0..n)
            .map(|i| (0..n).map(|j| self.a[i * n + j] * x[j]).sum())
            .collect()
    }
    /// `e^{self}` by scaling to norm <= 1/8, a degree-20 Taylor series, and squaring.
    fn expm(&self) -> M {
        let n = self.n;
        let norm = (0..n)
            .map(|i| (0..n).map(|j| self.a[i * n + j].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut sq = 0;
        let mut scale = 1.0;
        while norm * scale > 0.125 {
            scale *= 0.5;
            sq += 1;
        }
        let mut x = self.clone();
        for v in &mut x.a {
            *v *= scale;
        }
        let mut sum = M::eye(n);
        let mut term = M::eye(n);
        for k in 1..=20 {
            term = term.mul(&x);
            for v in &mut term.a {
                *v /= k as f64;
            }
            for (s, t) in sum.a.iter_mut().zip(&term.a) {
                *s += t;
            }
        }
        for _ in 0..sq {
            sum = sum.mul(&sum);
        }
        sum
    }
}

/// A rational `G = num/den` (coefficients highest power first, `den` monic, `deg num <= deg den`) in
/// controllable canonical form.
struct Ss {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
}

fn realize(num: &[f64], den: &[f64]) -> Ss {
    let n = den.len() - 1;
    let mut nm = vec![0.0; n + 1 - num.len()];
    nm.extend_from_slice(num);
    let d = nm[0];
    // companion: x1' = x2, ..., xn' = -a_n x1 - ... - a_1 xn + u; y = sum (b_i - d a_i) x
    let mut a = vec![vec![0.0; n]; n];
    for i in 0..n.saturating_sub(1) {
        a[i][i + 1] = 1.0;
    }
    for j in 0..n {
        a[n - 1][j] = -den[n - j];
    }
    let mut b = vec![0.0; n];
    b[n - 1] = 1.0;
    let c = (0..n).map(|j| nm[n - j] - d * den[n - j]).collect();
    Ss { a, b, c, d }
}

/// Step response of the unity-feedback loop of `e^{-tau s} G` at `t_j = (j + 1/2) dt`, `j < count`, with
/// `tau = m dt`, by the delay-operator series (see the module comment).
fn reference(g: &Ss, tau_steps: usize, dt: f64, count: usize) -> Vec<f64> {
    let n = g.a.len();
    let kmax = count.div_ceil(tau_steps) + 1; // terms with k tau < t_max
    let dim = kmax * n + 1;
    let u = kmax * n; // the constant-1 state
    let mut a = M::zeros(dim);
    for blk in 0..kmax {
        let o = blk * n;
        for i in 0..n {
            for j in 0..n {
                a.a[(o + i) * dim + o + j] = g.a[i][j];
            }
            // input of block blk: output of block blk-1, y_{blk-1} = C x_{blk-1} + D y_{blk-2}, y_{-1} = 1
            // expand recursively: y_{b} = sum_{q<=b} D^{b-q} C x_q + D^{b+1}
            if blk == 0 {
                a.a[(o + i) * dim + u] += g.b[i];
            } else {
                let mut dp = 1.0;
                for q in (0..blk).rev() {
                    for j in 0..n {
                        a.a[(o + i) * dim + q * n + j] += g.b[i] * dp * g.c[j];
                    }
                    dp *= g.d;
                }
                a.a[(o + i) * dim + u] += g.b[i] * dp;
            }
        }
    }
    let scaled = |h: f64| {
        let mut m = a.clone();
        for v in &mut m.a {
            *v *= h;
        }
        m.expm()
    };
    let e_half = scaled(0.5 * dt);
    let e_full = scaled(dt);
    let mut x = vec![0.0; dim];
    x[u] = 1.0;
    x = e_half.mulv(&x);
    // s_k[i] = S_k((i + 1/2) dt)
    let mut s: Vec<Vec<f64>> = vec![Vec::with_capacity(count); kmax];
    for _ in 0..count {
        let mut yprev = 1.0;
        for (blk, sk) in s.iter_mut().enumerate() {
            let yb: f64 = (0..n).map(|j| g.c[j] * x[blk * n + j]).sum::<f64>() + g.d * yprev;
            sk.push(yb);
            yprev = yb;
        }
        x = e_full.mulv(&x);
    }
    (0..count)
        .map(|j| {
            let mut y = 0.0;
            for k in 1..=kmax {
                if k * tau_steps > j {
                    break;
                }
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                y += sign * s[k - 1][j - k * tau_steps];
            }
            y
        })
        .collect()
}

fn poly_str(c: &[f64]) -> String {
    let n = c.len() - 1;
    let mut s = String::from("(");
    for (i, v) in c.iter().enumerate() {
        if i > 0 {
            s.push_str(" + ");
        }
        s.push_str(&format!("({v:e})*s^{}", n - i));
    }
    s.push(')');
    s
}

fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}

/// A random loop `e^{-tau s} K N/D`: stable real poles and complex pairs (magnitudes 0.3..20), real zeros
/// (possibly right-half-plane), strictly proper or (neutral) biproper with `|G(inf)| < 0.8`.
fn random_loop(rng: &mut Rng) -> (Vec<f64>, Vec<f64>, f64) {
    let order = 1 + (rng.next() * 3.0) as usize;
    let mut den = vec![1.0];
    let mut k = 0;
    while k < order {
        if order - k >= 2 && rng.next() < 0.4 {
            let w = rng.log_range(0.3, 20.0);
            let z = rng.range(0.15, 0.9);
            den = poly_mul(&den, &[1.0, 2.0 * z * w, w * w]);
            k += 2;
        } else {
            den = poly_mul(&den, &[1.0, rng.log_range(0.3, 20.0)]);
            k += 1;
        }
    }
    let biproper = rng.next() < 0.35;
    let nz = if biproper {
        order
    } else {
        (rng.next() * order as f64) as usize
    };
    let mut num = vec![1.0];
    for _ in 0..nz {
        let z = rng.log_range(0.3, 20.0) * if rng.next() < 0.3 { -1.0 } else { 1.0 };
        num = poly_mul(&num, &[1.0, z]);
    }
    // scale: DC loop gain in (0.2, 2) (sign random for strictly proper), high-frequency gain < 0.8
    let dc = num[num.len() - 1] / den[den.len() - 1];
    let mut kk = rng.range(0.2, 2.0) / dc.abs();
    if biproper {
        kk = kk.min(rng.range(0.1, 0.8) / num[0].abs());
    }
    for v in &mut num {
        *v *= kk;
    }
    let tau = rng.log_range(0.05, 1.0);
    (num, den, tau)
}

/// Item 7: the simulated step response (default settings of `StepRequest`: automatic horizon, its
/// internal step) against the series reference on random retarded and neutral loops, every sample within
/// `1e-9` of the response's peak.
#[test]
fn simulation_matches_method_of_steps_reference() {
    let mut rng = Rng(0x0005_eed7);
    let n = cases(25);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    let mut worst_ratio: f64 = 0.0;
    for case in 0..n {
        let (num, den, tau) = random_loop(&mut rng);
        let expr = format!(
            "feedback(exp(-{tau:e}*s)*{}/{})",
            poly_str(&num),
            poly_str(&den)
        );
        let cl = parse(&expr).unwrap();
        let a = match StepRequest::new(&cl).points(1000).run() {
            Ok(a) => a,
            Err(e) => panic!("case {case} {expr}: {e}"),
        };
        let horizon = a.response.horizon_s;
        // reference grid: tau = m dt, (j + 1/2) dt up to the horizon
        let m = ((tau / horizon * 400.0).ceil() as usize).max(1);
        let dt = tau / m as f64;
        let count = ((horizon / dt) as usize).saturating_sub(1).min(4000);
        let g = realize(&num, &den);
        let want = reference(&g, m, dt, count);
        let peak = want.iter().fold(0.0f64, |p, v| p.max(v.abs()));
        if !(peak.is_finite() && peak < 1e6) {
            continue;
        }
        let mut err: f64 = 0.0;
        let mut at = 0.0;
        for (j, w) in want.iter().enumerate() {
            let t = (j as f64 + 0.5) * dt;
            let e = (a.response.eval(t) - w).abs();
            if e > err {
                err = e;
                at = t;
            }
        }
        let rel = err / peak;
        worst = worst.max(rel);
        checked += 1;
        // the reported estimate is honest: the true error (at any time, not only at the samples) is below it
        // (or at rounding level)
        let est = a.response.error_estimate.unwrap_or(0.0);
        worst_ratio = worst_ratio.max(err / est.max(1e-13 * peak));
        assert!(
            rel <= 1e-9 && err <= est.max(1e-12 * peak),
            "case {case}: {expr}: error {err:e} at t = {at} (peak {peak}, rel {rel:e}, estimate {est:e}), horizon {horizon}"
        );
    }
    eprintln!(
        "simulation vs method-of-steps reference: {checked} loops, worst error/peak {worst:e}, worst error/estimate {worst_ratio:.3}"
    );
}

fn rel_close(what: &str, case: &str, got: Option<f64>, want: f64, tol: f64) {
    let g = got.unwrap_or_else(|| panic!("{case}: {what} missing (want {want})"));
    assert!(
        (g - want).abs() <= tol * want.abs().max(1e-300),
        "{case}: {what} {g} vs {want} (rel {:.2e})",
        (g - want) / want
    );
}

/// Item 6: first order with delay `K e^{-Ls}/(tau s + 1)`, random parameters, automatic horizon: rise
/// `tau ln 9`, settling `L + tau ln(1/band)` (band 2 % and 5 %), no overshoot; for `K = 1` the integrals of
/// `e = 1 - y = 1` before `L` and `e^{-(t-L)/tau}` after, over the horizon `H`:
/// `IAE = L + tau (1 - e^{-(H-L)/tau})`, `ISE = L + tau/2 (1 - e^{-2(H-L)/tau})`,
/// `ITAE = L^2/2 + tau ((L + tau) - e^{-(H-L)/tau} (H + tau))`.
#[test]
fn first_order_with_delay_closed_forms() {
    let mut rng = Rng(0xf0_97d);
    let n = cases(20);
    for case in 0..n {
        let tau = rng.log_range(0.01, 10.0);
        let l = rng.range(0.0, 3.0) * tau;
        let k = if case % 2 == 0 {
            1.0
        } else {
            rng.range(0.5, 3.0) * if rng.next() < 0.3 { -1.0 } else { 1.0 }
        };
        let band = if case % 3 == 0 { 0.05 } else { 0.02 };
        let expr = format!("({k:e})*exp(-({l:e})*s)/(({tau:e})*s+1)");
        let opt = StepOptions {
            settling_band: band,
            ..StepOptions::default()
        };
        let i = StepRequest::new(&parse(&expr).unwrap())
            .points(1000)
            .options(opt)
            .run()
            .unwrap()
            .info;
        rel_close("rise", &expr, i.rise_time, tau * 9f64.ln(), 1e-7);
        rel_close(
            "settling",
            &expr,
            i.settling_time,
            l + tau * (1.0 / band).ln(),
            1e-7,
        );
        assert!(
            i.overshoot_pct.unwrap() <= 1e-7,
            "{expr}: {:?}",
            i.overshoot_pct
        );
        if k == 1.0 {
            let h = i.horizon_s;
            let x = (-(h - l) / tau).exp();
            rel_close("iae", &expr, i.iae, l + tau * (1.0 - x), 1e-7);
            rel_close("ise", &expr, i.ise, l + tau / 2.0 * (1.0 - x * x), 1e-7);
            rel_close(
                "itae",
                &expr,
                i.itae,
                l * l / 2.0 + tau * ((l + tau) - x * (h + tau)),
                1e-7,
            );
        }
    }
    eprintln!("first order with delay against closed forms: {n} cases");
}

/// Item 6: second order with delay `wn^2 e^{-Ls}/(s^2 + 2 zeta wn s + wn^2)`, random parameters: overshoot
/// `100 exp(-zeta pi / sqrt(1 - zeta^2))`, peak time `L + pi/wd`, `wd = wn sqrt(1 - zeta^2)`. (The peak is
/// flat: a value error `e` moves its time by ~`sqrt(e/y'')`, hence the looser bound on the time.)
#[test]
fn second_order_with_delay_closed_forms() {
    let mut rng = Rng(0x2d_0de);
    let n = cases(20);
    for _ in 0..n {
        let zeta = rng.range(0.1, 0.9);
        let wn = rng.log_range(0.1, 10.0);
        let l = rng.range(0.0, 2.0) / wn;
        let expr = format!(
            "({:e})*exp(-({l:e})*s)/(s^2 + ({:e})*s + ({:e}))",
            wn * wn,
            2.0 * zeta * wn,
            wn * wn
        );
        let i = StepRequest::new(&parse(&expr).unwrap())
            .points(1000)
            .run()
            .unwrap()
            .info;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let os = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        rel_close("overshoot", &expr, i.overshoot_pct, os, 1e-6);
        rel_close("peak", &expr, i.peak, 1.0 + os / 100.0, 1e-8);
        rel_close(
            "peak time",
            &expr,
            i.peak_time,
            l + std::f64::consts::PI / wd,
            1e-4,
        );
        assert_eq!(i.undershoot_pct, Some(0.0), "{expr}");
    }
    eprintln!("second order with delay against closed forms: {n} cases");
}

/// Item 6: metrics of random stable loops do not change when the horizon is doubled or multiplied by 10,
/// or the number of output points changed, once the response has settled. The integrals are taken against
/// the final value (`StepOptions::reference = yss`), so that they converge.
#[test]
fn metrics_invariant_under_horizon_and_points() {
    let mut rng = Rng(0x1_4a21);
    let n = cases(8);
    let mut checked = 0;
    for _ in 0..4 * n {
        if checked >= n {
            break;
        }
        let (num, den, tau) = random_loop(&mut rng);
        let expr = format!(
            "feedback(exp(-{tau:e}*s)*{}/{})",
            poly_str(&num),
            poly_str(&den)
        );
        let cl = parse(&expr).unwrap();
        let Some(yss) = cl.dc_gain() else { continue };
        let opt = StepOptions {
            reference: yss,
            ..StepOptions::default()
        };
        let base = StepRequest::new(&cl)
            .points(1000)
            .options(opt)
            .run()
            .unwrap();
        if !base.info.stable || base.info.settling_time.is_none() {
            continue;
        }
        let h = base.response.horizon_s;
        checked += 1;
        // The automatic horizon leaves e^{-7} ~ 1e-3 of the slowest mode: a later overshoot of that size is
        // real and beyond it, so the peak and the overshoot of the base horizon are compared to 1e-3 of the
        // move, and the integrals to 5e-3; from 2H on, the crossing times and integrals to 1e-6.
        let long = StepRequest::new(&cl)
            .horizon(2.0 * h)
            .points(1000)
            .options(opt)
            .run()
            .unwrap()
            .info;
        for (t_final, points, loose) in [
            (h, 1000, true),
            (10.0 * h, 1000, false),
            (2.0 * h, 301, false),
        ] {
            let o = if loose {
                base.info.clone()
            } else {
                StepRequest::new(&cl)
                    .horizon(t_final)
                    .points(points)
                    .options(opt)
                    .run()
                    .unwrap()
                    .info
            };
            let b = &long;
            let case = format!(
                "{expr} at horizon {t_final} ({points} points) vs {}",
                2.0 * h
            );
            // (from 2H the slowest mode's residue is e^{-14} ~ 1e-6 of the move: the peak to 1e-5)
            let peak_tol = if loose { 1e-3 } else { 1e-5 };
            let pct_tol = if loose { 1e-1 } else { 1e-3 };
            // the integrals' tail beyond H: ~1e-3 of the move times the slowest time constant
            let int_tol = if loose { 5e-3 } else { 1e-6 };
            for (what, x, y, tol, floor) in [
                ("rise", o.rise_time, b.rise_time, 1e-6, 1e-3),
                ("settling", o.settling_time, b.settling_time, 1e-6, 1e-3),
                ("peak", o.peak, b.peak, peak_tol, yss.abs()),
                ("overshoot", o.overshoot_pct, b.overshoot_pct, pct_tol, 1.0),
                ("undershoot", o.undershoot_pct, b.undershoot_pct, 1e-5, 1.0),
                ("iae", o.iae, b.iae, int_tol, 1e-3),
                ("ise", o.ise, b.ise, int_tol, 1e-3),
            ] {
                match (x, y) {
                    (Some(x), Some(y)) => assert!(
                        (x - y).abs() <= tol * y.abs().max(floor),
                        "{case}: {what} {x} vs {y}"
                    ),
                    (None, None) => {}
                    _ => panic!("{case}: {what} {x:?} vs {y:?}"),
                }
            }
            // the peak time only of a real overshoot (an approach to yss from one side peaks at the horizon)
            if !loose && b.overshoot_pct.unwrap_or(0.0) > 0.1 {
                let (x, y) = (o.peak_time.unwrap(), b.peak_time.unwrap());
                assert!(
                    (x - y).abs() <= 1e-4 * y.max(1e-3),
                    "{case}: peak time {x} vs {y}"
                );
            }
        }
    }
    eprintln!("step metrics under horizon x2, x10 and 301 points: {checked} loops");
}

/// Item 7 regression: the README's loop `feedback(2 e^{-0.1 s}/(0.1 s + 1))` at the default settings of
/// `StepRequest` (automatic horizon, 1000 points) was off by up to 4.6e-6 whatever `--points`; against
/// the delay-operator series every sample and the dense output are within 1e-9 of the peak, and the
/// reported `error_estimate` is below 1e-8 and above the true error.
#[test]
fn readme_loop_within_1e9_of_the_peak() {
    let cl = parse("feedback(2*exp(-0.1*s)/(0.1*s+1))").unwrap();
    let a = StepRequest::new(&cl).points(1000).run().unwrap();
    let g = realize(&[20.0], &[1.0, 10.0]);
    let horizon = a.response.horizon_s;
    let m = 50;
    let dt = 0.1 / m as f64;
    // The series' terms grow like |G(0)|^k = 2^k: compared on t <= 1.5 s (k <= 15, terms <= 3.3e4, rounding
    // ~1e-11), which holds the peak and the whole transient (the automatic horizon is ~2.4 s).
    let count = ((horizon.min(1.5)) / dt) as usize - 1;
    let want = reference(&g, m, dt, count);
    let peak = want.iter().fold(0.0f64, |p, v| p.max(v.abs()));
    let err = want
        .iter()
        .enumerate()
        .map(|(j, w)| (a.response.eval((j as f64 + 0.5) * dt) - w).abs())
        .fold(0.0f64, f64::max);
    let est = a.response.error_estimate.unwrap();
    eprintln!("README loop: error {err:e}, estimate {est:e}, peak {peak}, {count} times");
    assert!(err <= 1e-9 * peak, "error {err:e} (peak {peak})");
    assert!(
        est <= 1e-8 * peak && err <= est,
        "estimate {est:e} vs error {err:e}"
    );
}
