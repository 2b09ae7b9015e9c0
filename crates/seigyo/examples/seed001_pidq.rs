//! Seed 001 §7 (crane lifter) and §8 (two-link manipulator), the linear parts, with every printed number
//! that does not reproduce named and explained (`docs/dev/seed001-pidq.md`; checked in `tests/seed001.rs`).
//! Run with `cargo run -p seigyo --example seed001_pidq`. The whole PD+Q design chain (Q by H∞ synthesis,
//! reduction, Tustin) is `seigyo pidq examples/robust/seed001_crane_pdq.toml` (`robust::pidq_design`).
#![allow(clippy::unwrap_used, clippy::expect_used)] // examples may unwrap (workspace lints: library code only)

use seigyo::C64;
use seigyo::discrete::{BilinearScaling, Method, c2d_ss};
use seigyo::linalg::Matrix;
use seigyo::robust::{PidGains, PidQ, PidStructure, hinfnorm, lqr};
use seigyo::ss::{FeedbackSign, Sampling, StateSpace};

fn m(s: &str) -> Matrix {
    s.parse().unwrap()
}
fn eig(a: &Matrix) -> String {
    let mut ev = a.eigenvalues().unwrap();
    ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    ev.iter()
        .map(|z| {
            if z.im.abs() < 1e-9 {
                format!("{:.5}", z.re)
            } else {
                format!("{:.5}{:+.5}j", z.re, z.im)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}
fn max_re(a: &Matrix) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn main() {
    println!("== Seed 001 §7: crane lifter (L1286-L1482) ==");
    // L1336-1338, x = [θ (wire angle), x (cart position), θ', x'], y = [θ, x]
    let gs = StateSpace::new(
        m("0 0 1 0; 0 0 0 1; -27.408 0 -0.081831 -41.326; -0.34977 0 -0.0015097 -15.069"),
        m("0; 0; 4.1326; 1.5069"),
        m("1 0 0 0; 0 1 0 0"),
        Matrix::zeros(2, 1),
    )
    .unwrap();
    println!("eig(A) = {}", eig(gs.a()));
    let k_lq = lqr(
        gs.a(),
        gs.b(),
        &m("100 0 0 0; 0 100 0 0; 0 0 10 0; 0 0 0 10"),
        &m("10"),
        None,
    )
    .unwrap()
    .k;
    println!("LQ gain (Q = diag(100, 100, 10, 10), R = 10, u = -K x): K = {k_lq}");
    println!("  printed 'LQ gain' K_q (L1348) = [-45.985 42.823 -43.019 37.837]: NOT the LQ gain");
    let tau = 0.01;
    let gains = PidGains::pd_from_state_feedback(&k_lq, tau).unwrap();
    let k0 = gains.k0();
    println!("PD K0 on y_a = [θ, x, θ/(τs+1), x/(τs+1)], τ = {tau} (eq. 75): {k0}");
    println!(
        "  K_q is K0 regrouped per channel, position first: [{:.3} {:.3} {:.3} {:.3}]",
        k0[(0, 1)],
        k0[(0, 3)],
        k0[(0, 0)],
        k0[(0, 2)]
    );
    let pq = PidQ::new(&gs, &gains).unwrap();
    println!("eig(A_K), true K0:   {}", eig(pq.a_k()));
    println!("eig(A_K) printed (L1356): -100.00, -97.162, -16.436, -0.52557, -0.51352±4.9340j");
    let k0_seed = m("-45.985 -43.019 42.823 37.837");
    let pq_seed = PidQ::from_k0(&gs, &k0_seed, tau, PidStructure::Pd).unwrap();
    println!(
        "eig(A_K), K0_seed = K0 with θ and x swapped: {}  <- reproduces the printed values",
        eig(pq_seed.a_k())
    );
    let kpd = pq.pid_controller().unwrap();
    for w in [0.1, 10.0, 1000.0] {
        let v = kpd.eval(C64::new(0.0, w)).unwrap();
        println!(
            "  Fig. 33 PD gain at {w} rad/s: from θ {:.3}, from x {:.3}",
            v[(0, 0)].norm(),
            v[(0, 1)].norm()
        );
    }

    // (92) with Q = 0: ||W1 W2||∞ = 0.7 < γ = 1 (L1373): the weights do not bind
    let w1 = StateSpace::from_tf(&"2.1*0.005*s/(0.005*s+1)".parse().unwrap()).unwrap();
    let w2 = StateSpace::from_tf(&"100/(s+100)".parse().unwrap()).unwrap();
    let npr = pq
        .npr_plant(
            &w1.series(&w2).unwrap(),
            &StateSpace::gain(m("1")).unwrap(),
            0.0,
        )
        .unwrap();
    println!(
        "NPR plant (92): {} states, nw = {}, nu = {}, nz = {}, ny = {}; with Q = 0 the loop is W1 W2 (peak 0.7 at 141.4 rad/s)",
        npr.system().nstates(),
        npr.nw(),
        npr.nu(),
        npr.nz(),
        npr.ny()
    );
    let q0 = StateSpace::gain(Matrix::zeros(1, 4)).unwrap();
    let cl = npr.close(&q0).unwrap();
    println!(
        "  |(1 - V Q T3) W1 W2|(j 141.42) with Q = 0: {:.5}",
        cl.eval(C64::new(0.0, 141.42)).unwrap()[(0, 0)].norm()
    );

    // the reduced controller (L1388) and its two exponent misprints
    let b_c = m("-6.3569 -8.7319; -82.948 -84.283; 247.71 194.55");
    let c_c = m("-18.848 -21.63 9.24");
    let d_c = m("-45.985 -43.019");
    let a_printed = m("-15.681 -52.971 -15.632; 209.20 -81.944 4.699; 104.35 24.616 -11.585");
    let a_fixed = m("-15.681 -52.971 -15.632; 2.0920 -81.944 4.699; 104.35 246.16 -11.585");
    println!("reduced controller (L1388): D_c = {d_c} = K0_seed's direct part (channels swapped)");
    for (lab, a) in [("printed A_c  ", &a_printed), ("corrected A_c", &a_fixed)] {
        let k = StateSpace::new(a.clone(), b_c.clone(), c_c.clone(), d_c.clone()).unwrap();
        let cl = gs
            .feedback_with(&k, &[0], &[0, 1], FeedbackSign::Positive)
            .unwrap();
        println!(
            "  {lab}: eig = {}; loop u = +K y max Re = {:+.4} ({})",
            eig(a),
            max_re(cl.a()),
            if max_re(cl.a()) < 0.0 {
                "stable"
            } else {
                "UNSTABLE"
            }
        );
    }
    // Tustin at Ts = 1/60 in bilin.m's realization (B_d = 2MB, C_d = (T/2)CM) and c2d's (TMB, CM)
    let ts = 1.0 / 60.0;
    let k = StateSpace::new(a_fixed, b_c, c_c, d_c).unwrap();
    let kc = c2d_ss(&k, ts, Method::Tustin, BilinearScaling::ScaledB).unwrap();
    let kb = kc.transform(&(&Matrix::identity(3) * (ts / 2.0))).unwrap();
    println!("Tustin, Ts = 1/60, bilin.m convention (reproduces L1397-1400 to 3e-4):");
    println!(
        "  A_d = {}\n  B_d = {}\n  C_d = {}\n  D_d = {}",
        kb.a(),
        kb.b(),
        kb.c(),
        kb.d()
    );
    println!(
        "  printed B_d = [-6.7654 1.7104; -92.278 -96.041; 273.81 176.53], C_d = [-0.077388 0.010446 0.079787]"
    );
    println!("Tustin, c2d convention: B_d = {}, C_d = {}", kc.b(), kc.c());

    println!("\n== Seed 001 §8: two-link manipulator (L1484-L1640) ==");
    let (m11, m22, d) = (3.68e-3, 2.99e-3, 9.25e-3);
    let a = Matrix::from_rows(&[
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, -d / m11, 0.0],
        [0.0, 0.0, 0.0, -d / m22],
    ])
    .unwrap();
    let (kp, kv) = (1e4, 300.0);
    let k0m = |al: f64| {
        Matrix::from_rows(&[
            [-kp / al, 0.0, -kv / al, 0.0],
            [0.0, -kp / al, 0.0, -kv / al],
        ])
        .unwrap()
    };
    for (al, lab) in [
        (6.89e-2, "Table 1's α = 6.89e-2"),
        (0.068861, "α = 0.068861 (implied by the printed K0)"),
    ] {
        let k0 = k0m(al);
        println!(
            "{lab}: K0 = 1e5 × [{:.4} {:.4}]",
            k0[(0, 0)] / 1e5,
            k0[(0, 2)] / 1e5
        );
    }
    println!("  printed K0 (L1548) = 1e5 × [-1.4522 -0.0436]: reproduces only with α = 0.068861");
    let b = Matrix::from_rows(&[
        [0.0, 0.0],
        [0.0, 0.0],
        [6.89e-2 / m11, 0.0],
        [0.0, 6.89e-2 / m22],
    ])
    .unwrap();
    let ga = StateSpace::new(a, b, Matrix::identity(4), Matrix::zeros(4, 2)).unwrap();
    let pqm = PidQ::from_augmented(&ga, &m("-145220 0 -4360 0; 0 -145220 0 -4360")).unwrap();
    println!("eig(A_K), printed K0: {}", eig(pqm.a_k()));
    println!(
        "reduced Q (L1562): B_c printed 4x2 must be 2x4 (transposed), -3.6011 and 2.5175 lack their e3"
    );
    let q = StateSpace::new(
        m("-12738 0; 0 -12759"),
        m("3596.4 0 -2519.5 0; 0 -3601.1 0 2517.5"),
        m("-4391.1 0; 0 4393.8"),
        Matrix::zeros(2, 4),
    )
    .unwrap();
    let w1 = StateSpace::from_tf(&"1e-5*2.1*1e-4*s/(1e-4*s+1)".parse().unwrap()).unwrap();
    let w = w1.append(&w1);
    for (lab, qq) in [
        ("Q = 0", StateSpace::gain(Matrix::zeros(2, 4)).unwrap()),
        ("printed Q (acts on ŷ − y)", -&q),
    ] {
        let mw = (&pqm.input_loop(&qq).unwrap() * &w).unwrap();
        let peak = hinfnorm(&mw, Sampling::Continuous).unwrap().value;
        println!(
            "  FRSC ‖(T1 − T2 Q T3) W1‖∞ with {lab}: {peak:.4e} (≪ γ = 1: the 1e-5 in W1 makes it vacuous)"
        );
    }
}
