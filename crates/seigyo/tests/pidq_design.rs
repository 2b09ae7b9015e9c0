//! The design chains of `robust::pidq_design` and `robust::hinf_design`, the mixed-sensitivity plant
//! `robust::augw` and the frequency-response singular values `robust::sigma`, each against a truth computed
//! another way: the crane's optimal γ of the regularized nominal-performance-recovery problem (92) from
//! `fixtures/seed001_pidq.json` (bisection on the Y-Riccati feasibility test in `make_seed001_pidq.py`, X∞ = 0
//! exactly), dense frequency sweeps, python-control's `augw` plants (`fixtures/hinf_references.json`), the
//! mixed-sensitivity closed loop `[W1 S; W2 K S; W3 T]` in complex arithmetic, and the 2×2 singular values in
//! closed form.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::discrete::{BilinearScaling, Method, c2d_ss};
use seigyo::linalg::Matrix;
use seigyo::robust::{
    HinfSpec, PidqDesign, PidqSpec, SsOut, augw, hinf_design, hinfsyn, pidq_design, sigma,
};
use seigyo::ss::StateSpace;
use seigyo::{C64, Error};
use serde_json::json;

mod common;
use common::cmat::{cadd, ceye, cinv, cmul, creal, tf_at};

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/seed001_pidq.json")).unwrap()
}

fn ss(o: &SsOut) -> StateSpace {
    StateSpace::new(o.a.clone(), o.b.clone(), o.c.clone(), o.d.clone()).unwrap()
}

/// The crane of seed 001 §7 as a design file would give it (`examples/robust/seed001_crane_pdq.toml`).
fn crane_spec(eps: f64, extra: serde_json::Value) -> serde_json::Value {
    let mut s = json!({
        "plant": {
            "a": [[0, 0, 1, 0], [0, 0, 0, 1], [-27.408, 0, -0.081831, -41.326], [-0.34977, 0, -0.0015097, -15.069]],
            "b": [[0], [0], [4.1326], [1.5069]],
            "c": [[1, 0, 0, 0], [0, 1, 0, 0]]
        },
        "pid": {
            "lq": {"q": [[100, 0, 0, 0], [0, 100, 0, 0], [0, 0, 10, 0], [0, 0, 0, 10]], "r": [[10]]},
            "tau": 0.01
        },
        "problem": {"kind": "npr", "w": "2.1*0.005*s/(0.005*s+1) * 100/(s+100)", "eps": eps}
    });
    for (k, v) in extra.as_object().unwrap() {
        s[k] = v.clone();
    }
    s
}

fn design(v: serde_json::Value) -> seigyo::Result<PidqDesign> {
    let spec: PidqSpec = serde_json::from_value(v).unwrap();
    pidq_design(&spec)
}

/// `max σ̄` on a dense log grid, by the real-embedding SVD of [`sigma`]'s independent check below.
fn dense_peak(g: &StateSpace, lo: f64, hi: f64, k: usize) -> f64 {
    let w: Vec<f64> = (0..k)
        .map(|i| lo * (hi / lo).powf(i as f64 / (k - 1) as f64))
        .collect();
    sigma(g, &w)
        .unwrap()
        .iter()
        .map(|s| s[0])
        .fold(0.0, f64::max)
}

/// The crane's (92) with the noise regularization eps = 1e-2, 1e-3, 1e-4: the fixture's γ_opt lies in
/// `[gamma_lower, gamma]` and `gamma` within 1e-4 relative of it (the γ-iteration's tolerance); the problem's
/// closed loop with the designed Q, closed again here from the design's `Q` on an independently built (92)
/// plant, peaks on a dense sweep at the reported norm (to the grid's resolution) and below γ; the assembled
/// PD+Q loop is stable, and so is Q.
#[test]
fn crane_npr_gamma_matches_the_riccati_optimum() {
    let f = fixture();
    for case in f["crane"]["npr_gamma_opt_regularized"]["value"]
        .as_array()
        .unwrap()
    {
        let eps = case["eps_noise"].as_f64().unwrap();
        let want = case["gamma_opt"].as_f64().unwrap();
        let d = design(crane_spec(eps, json!({}))).unwrap();
        let p = d.problem.as_ref().unwrap();
        assert!(
            p.gamma_lower <= want && want <= p.gamma * (1.0 + 1e-9),
            "eps {eps}: [{}, {}] vs {want}",
            p.gamma_lower,
            p.gamma
        );
        assert!(
            p.gamma / want - 1.0 < 1e-4,
            "eps {eps}: {} vs {want}",
            p.gamma
        );
        assert!((p.norm_q_zero - 0.7).abs() < 1e-6, "{}", p.norm_q_zero);
        assert!(p.closed_loop_norm <= p.gamma * (1.0 + 1e-6));
        // independent: (92) built from PidQ, closed with the problem's Q = −Q_(70)
        let q70 = ss(d.q.as_ref().unwrap());
        assert!(q70.poles().unwrap().iter().all(|z| z.re < 0.0));
        let gs = StateSpace::new(
            "0 0 1 0; 0 0 0 1; -27.408 0 -0.081831 -41.326; -0.34977 0 -0.0015097 -15.069"
                .parse()
                .unwrap(),
            "0; 0; 4.1326; 1.5069".parse().unwrap(),
            "1 0 0 0; 0 1 0 0".parse().unwrap(),
            Matrix::zeros(2, 1),
        )
        .unwrap();
        let pq = seigyo::robust::PidQ::from_k0(&gs, &d.k0, 0.01, seigyo::robust::PidStructure::Pd)
            .unwrap();
        let w =
            StateSpace::from_tf(&"2.1*0.005*s/(0.005*s+1) * 100/(s+100)".parse().unwrap()).unwrap();
        let npr = pq
            .npr_plant(&w, &StateSpace::gain(Matrix::identity(1)).unwrap(), eps)
            .unwrap();
        let cl = npr.close(&-&q70).unwrap();
        let peak = dense_peak(&cl, 1e-2, 1e5, 6000);
        assert!(
            peak <= p.gamma * (1.0 + 1e-6) && peak >= p.closed_loop_norm * (1.0 - 2e-3),
            "eps {eps}: sweep {peak} vs norm {} γ {}",
            p.closed_loop_norm,
            p.gamma
        );
        let full = d.pidq.as_ref().unwrap();
        // stable, with Q's slowest poles (-0.0212 at eps = 1e-4) among the closed loop's
        assert!(
            full.stable && full.max_real_pole < -0.01,
            "{}",
            full.max_real_pole
        );
        // the order: A_K (6) + Q (8) + G_p's filter (2)
        assert_eq!((q70.nstates(), full.order), (8, 16));
        assert!(d.notes.iter().any(|n| n.contains("regularized")));
    }
}

/// The rest of §7's chain at eps = 1e-2: balanced truncation to 3rd order keeps the loop stable and keeps
/// `D` (= the PD's direct part `K0[:, 0:2]`, as the seed's `D_c` is K0_seed's), its error lies below the
/// bound `2 Σ σ_i` and agrees with a dense sweep of `K − K_r`; residualization too; and Tustin in the
/// `bilin` convention is `c2d`'s with `B` scaled by `2/T` and `C` by `T/2`. At eps = 1e-3 the same order
/// destabilizes the loop (the seed: the order is chosen so that the loop stays stable), and the design says so.
#[test]
fn crane_reduction_and_tustin() {
    let ts = 1.0 / 60.0;
    let d = design(crane_spec(
        1e-2,
        json!({"reduce": {"order": 3}, "discretize": {"ts": ts, "scaling": "bilin"}}),
    ))
    .unwrap();
    let r = d.reduced.as_ref().unwrap();
    assert!(r.closed.stable, "{}", r.closed.max_real_pole);
    assert_eq!(
        (r.of, r.method, r.closed.order),
        ("controller", "truncate", 3)
    );
    let kr = ss(&r.closed.controller);
    for j in 0..2 {
        assert!((kr.d()[(0, j)] - d.k0[(0, j)]).abs() < 1e-9 * d.k0[(0, j)].abs());
    }
    let k = ss(&d.pidq.as_ref().unwrap().controller);
    assert!(r.error <= r.error_bound * (1.0 + 1e-9));
    let diff = (&k - &kr).unwrap();
    let peak = dense_peak(&diff, 1e-3, 1e5, 8000);
    assert!(
        peak <= r.error * (1.0 + 1e-6) && peak >= r.error * (1.0 - 1e-2),
        "{peak} vs {}",
        r.error
    );
    let disc = d.discrete.as_ref().unwrap();
    assert_eq!((disc.of, disc.scaling), ("reduced", "bilin"));
    let kc = c2d_ss(&kr, ts, Method::Tustin, BilinearScaling::ScaledB).unwrap();
    let kb = ss(&disc.controller);
    let close = |x: &Matrix, y: &Matrix| (x - y).norm_max() <= 1e-12 * (1.0 + y.norm_max());
    assert!(close(kb.a(), kc.a()) && close(kb.d(), kc.d()));
    assert!(close(kb.b(), &(kc.b() * (2.0 / ts))) && close(kb.c(), &(kc.c() * (ts / 2.0))));

    let res = design(crane_spec(
        1e-2,
        json!({"reduce": {"order": 3, "method": "residualize"}}),
    ))
    .unwrap();
    assert!(res.reduced.as_ref().unwrap().closed.stable);
    let bad = design(crane_spec(1e-3, json!({"reduce": {"order": 3}}))).unwrap();
    let rb = bad.reduced.as_ref().unwrap();
    assert!(!rb.closed.stable && rb.error <= rb.error_bound);
    assert!(
        bad.notes.iter().any(|n| n.contains("DESTABILIZES")),
        "{:?}",
        bad.notes
    );
}

fn manipulator_spec(problem: serde_json::Value) -> serde_json::Value {
    let (m11, m22, d, alpha) = (3.68e-3, 2.99e-3, 9.25e-3, 6.89e-2);
    json!({
        "plant": {
            "a": [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -d / m11, 0], [0, 0, 0, -d / m22]],
            "b": [[0, 0], [0, 0], [alpha / m11, 0], [0, alpha / m22]],
            "c": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
            "augmented": true
        },
        "pid": {"k0": [[-145220, 0, -4360, 0], [0, -145220, 0, -4360]]},
        "problem": problem
    })
}

/// §8: the printed reduced Q (corrected, acting on ŷ − y) analysed in the FRSC (88): its norm and that of
/// Q = 0 are the fixture's (dense sweeps by python-control; the fixture's labels are swapped, see
/// tests/seed001.rs), the PD+Q loop stable; and the FRSC cannot be *designed* by Riccati formulas — the
/// plant's integrators are zeros of T2 on the axis — which the design says instead of failing obscurely.
#[test]
fn manipulator_frsc_given_q_and_the_axis_refusal() {
    let f = fixture();
    let n = &f["manipulator"]["frsc_norms"]["value"];
    let w = "1e-5*2.1*1e-4*s/(1e-4*s+1)";
    let d = design(manipulator_spec(json!({
        "kind": "model-matching", "w": w,
        "q": {
            "a": [[-12738, 0], [0, -12759]],
            "b": [[3596.4, 0, -2519.5, 0], [0, -3601.1, 0, 2517.5]],
            "c": [[-4391.1, 0], [0, 4393.8]]
        }
    })))
    .unwrap();
    let p = d.problem.as_ref().unwrap();
    assert!(p.given_q && p.iterations == 0);
    let (q0, qs) = (
        n["q_zero"].as_f64().unwrap(),
        n["q_corrected_sign_flipped"].as_f64().unwrap(),
    );
    assert!(
        (p.norm_q_zero / q0 - 1.0).abs() < 2e-3,
        "{} vs {q0}",
        p.norm_q_zero
    );
    assert!(
        (p.closed_loop_norm / qs - 1.0).abs() < 2e-3,
        "{} vs {qs}",
        p.closed_loop_norm
    );
    assert!(d.pidq.as_ref().unwrap().stable);
    let e = design(manipulator_spec(
        json!({"kind": "model-matching", "w": w, "eps": 1e-6}),
    ))
    .unwrap_err();
    assert!(matches!(e, Error::Unsupported(_)), "{e}");
    assert!(
        e.to_string().contains("pole on the imaginary axis") && e.to_string().contains("L1371"),
        "{e}"
    );
}

/// Bad specifications and problems without an answer: each a typed error whose message names the key or
/// the reason.
#[test]
fn pidq_design_errors() {
    type Case = (serde_json::Value, fn(&Error) -> bool, &'static str);
    let cases: Vec<Case> = vec![
        // a PD that destabilizes the crane (the LQ gain's sign flipped)
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["pid"] = json!({"kp": [[-5.18, -3.16]], "kd": [[-0.378, -0.428]], "tau": 0.01});
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "does not stabilize",
        ),
        // a fixed γ below the optimum (0.6999 at eps = 1e-2)
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["problem"]["gamma"] = json!(0.5);
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "below the optimum",
        ),
        // eps = 0: D21 = 0, the singular problem
        (
            crane_spec(0.0, json!({})),
            |e| matches!(e, Error::InvalidInput(_)),
            "set problem.eps > 0",
        ),
        // two PIDs
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["pid"]["k0"] = json!([[1, 2, 3, 4]]);
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "exactly one of",
        ),
        // mismatched matrices
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["plant"]["b"] = json!([[0], [1]]);
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "",
        ),
        // a weight with the wrong number of channels
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["problem"]["w"] = json!(["1", "2"]);
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "2 expressions for 1 channels",
        ),
        // a weight that is not an expression
        (
            {
                let mut s = crane_spec(1e-2, json!({}));
                s["problem"]["w"] = json!("2*s+");
                s
            },
            |e| e.is_input_error(),
            "problem.w[0]",
        ),
        // reduce without a problem
        (
            {
                let mut s = crane_spec(1e-2, json!({"reduce": {"order": 3}}));
                s.as_object_mut().unwrap().remove("problem");
                s
            },
            |e| matches!(e, Error::InvalidInput(_)),
            "no PID+Q controller to reduce",
        ),
        // an order the controller does not have
        (
            crane_spec(1e-2, json!({"reduce": {"order": 40}})),
            |e| e.is_input_error(),
            "",
        ),
        // an unknown reduction method
        (
            crane_spec(1e-2, json!({"reduce": {"order": 3, "method": "magic"}})),
            |e| matches!(e, Error::InvalidInput(_)),
            "reduce.method",
        ),
    ];
    for (i, (spec, kind, text)) in cases.into_iter().enumerate() {
        let e = design(spec).unwrap_err();
        assert!(kind(&e), "case {i}: {e:?}");
        assert!(e.to_string().contains(text), "case {i}: {e}");
    }
    // an unknown key is refused by the parser
    let mut s = crane_spec(1e-2, json!({}));
    s["problem"]["gama"] = json!(1.0);
    let e = serde_json::from_value::<PidqSpec>(s).unwrap_err();
    assert!(e.to_string().contains("unknown field `gama`"), "{e}");
}

fn mat(v: &serde_json::Value) -> Matrix {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    Matrix::from_rows(&rows).unwrap()
}

/// `augw` against python-control's `augw` (the S&P Example 2.11 plant of `hinf_references.json`, whose
/// realization differs): the same transfer matrix at 40 frequencies to 1e-10 relative, and the same optimal
/// γ (0.923430 from RobustAndOptimalControl.jl; ours is an upper bound within the γ-iteration's tolerance
/// and the verification margin of the slow weight pole at −1e-3, measured 1.7e-4).
#[test]
fn augw_matches_python_control_and_the_published_gamma() {
    let r: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/hinf_references.json")).unwrap();
    let prob = r["problems"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "sp_example_2_11_S_KS_wu_0.1")
        .unwrap();
    let pl = &prob["plant"];
    let theirs =
        StateSpace::new(mat(&pl["a"]), mat(&pl["b"]), mat(&pl["c"]), mat(&pl["d"])).unwrap();
    let tf = |e: &str| StateSpace::from_tf(&e.parse().unwrap()).unwrap();
    let g = tf("200/((10*s+1)*(0.05*s+1)^2)");
    let ours = augw(&g, Some(&tf("(s/1.5+10)/(s+1e-3)")), Some(&tf("0.1")), None).unwrap();
    assert_eq!((ours.nw(), ours.nu(), ours.nz(), ours.ny()), (1, 1, 2, 1));
    for i in 0..40 {
        let w = 1e-4 * 10f64.powf(8.0 * i as f64 / 39.0);
        let (a, b) = (ours.system().eval_jw(w), theirs.eval_jw(w));
        for r in 0..3 {
            for c in 0..2 {
                assert!(
                    (a[(r, c)] - b[(r, c)]).norm() <= 1e-10 * (1.0 + b[(r, c)].norm()),
                    "ω = {w}: ({r}, {c})"
                );
            }
        }
    }
    let s = hinfsyn(ours.system(), 1, 1, &seigyo::robust::HinfOptions::default()).unwrap();
    assert!(
        s.stable && (s.gamma / 0.923430 - 1.0).abs() < 3e-4,
        "{}",
        s.gamma
    );
}

/// `F_l(augw(G, W1, W2, W3), K) = [W1 S; W2 K S; W3 T]`, `S = (I + G K)^-1`, `T = G K S`, evaluated in
/// complex arithmetic at random points, on 200 random MIMO plants (1–3 outputs and inputs, some weights
/// absent) with random static `K` (the identity holds for any `K` where `I + G K` is invertible, stable or
/// not).
#[test]
fn augw_closed_loop_is_the_mixed_sensitivity_stack() {
    let mut state = 0x0a06_77ee_u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let rand_ss = |n: usize, p: usize, m: usize, rnd: &mut dyn FnMut() -> f64| {
        StateSpace::new(
            Matrix::from_fn(n, n, |i, j| rnd() + if i == j { -2.0 } else { 0.0 }),
            Matrix::from_fn(n, m, |_, _| rnd()),
            Matrix::from_fn(p, n, |_, _| rnd()),
            Matrix::from_fn(p, m, |_, _| 0.5 * rnd()),
        )
        .unwrap()
    };
    for trial in 0..200 {
        let (p, m) = (1 + trial % 3, 1 + (trial / 3) % 3);
        let g = rand_ss(1 + trial % 4, p, m, &mut rnd);
        let w1 = (trial % 4 != 1).then(|| rand_ss(1 + trial % 2, p, p, &mut rnd));
        let w2 = (trial % 4 != 2).then(|| rand_ss(trial % 2, 1 + trial % 2, m, &mut rnd));
        let w3 = (trial % 4 != 3).then(|| rand_ss(1, p, p, &mut rnd));
        let pl = augw(&g, w1.as_ref(), w2.as_ref(), w3.as_ref()).unwrap();
        let k = Matrix::from_fn(m, p, |_, _| 0.3 * rnd());
        let cl = pl.close(&StateSpace::gain(k.clone()).unwrap()).unwrap();
        for _ in 0..3 {
            let s = C64::new(0.3 * rnd(), 3.0 * rnd());
            // the truth in the tests' own complex arithmetic (tf_at forms C (sI − A)^-1 B + D itself)
            let gs = tf_at(&g, s);
            let kc = creal(&k);
            let gk = cmul(&gs, &kc);
            let sens = cinv(&cadd(&ceye(p), &gk, 1.0));
            let ks = cmul(&kc, &sens);
            let t = cmul(&gk, &sens);
            let mut want = Vec::new();
            if let Some(w) = &w1 {
                want.push(cmul(&tf_at(w, s), &sens));
            }
            if let Some(w) = &w2 {
                want.push(cmul(&tf_at(w, s), &ks));
            }
            if let Some(w) = &w3 {
                want.push(cmul(&tf_at(w, s), &t));
            }
            let got = tf_at(&cl, s);
            let mut row = 0;
            for blk in &want {
                for i in 0..blk.len() {
                    for j in 0..p {
                        let (x, y) = (got[row + i][j], blk[i][j]);
                        assert!(
                            (x - y).norm() <= 1e-9 * (1.0 + y.norm()),
                            "trial {trial}: {x} vs {y}"
                        );
                    }
                }
                row += blk.len();
            }
            assert_eq!(row, got.len());
        }
    }
}

/// `sigma` against closed forms: `σ1² + σ2² = ‖G‖_F²` and `σ1 σ2 = |det G|` for 2×2, `σ = ‖G‖_2` for a
/// row or column, on 300 random models at random frequencies.
#[test]
fn sigma_closed_forms() {
    let mut state = 0x51_6a_u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for trial in 0..300 {
        let (p, m) = [(2, 2), (1, 3), (3, 1)][trial % 3];
        let n = 1 + trial % 5;
        let g = StateSpace::new(
            Matrix::from_fn(n, n, |i, j| rnd() + if i == j { -1.5 } else { 0.0 }),
            Matrix::from_fn(n, m, |_, _| rnd()),
            Matrix::from_fn(p, n, |_, _| rnd()),
            Matrix::from_fn(p, m, |_, _| rnd()),
        )
        .unwrap();
        let w = 10f64.powf(2.0 * rnd());
        let sv = &sigma(&g, &[w]).unwrap()[0];
        let v = g.eval_jw(w);
        let fro2: f64 = (0..p)
            .flat_map(|i| (0..m).map(move |j| (i, j)))
            .map(|(i, j)| v[(i, j)].norm_sqr())
            .sum();
        if (p, m) == (2, 2) {
            let det = (v[(0, 0)] * v[(1, 1)] - v[(0, 1)] * v[(1, 0)]).norm();
            assert_eq!(sv.len(), 2);
            assert!((sv[0] * sv[0] + sv[1] * sv[1] - fro2).abs() <= 1e-12 * fro2);
            assert!((sv[0] * sv[1] - det).abs() <= 1e-12 * fro2, "trial {trial}");
            assert!(sv[0] >= sv[1]);
        } else {
            assert_eq!(sv.len(), 1);
            assert!((sv[0] - fro2.sqrt()).abs() <= 1e-13 * fro2.sqrt());
        }
    }
}

/// `hinf_design` from a mixed-sensitivity specification (the S&P example) and from a generalized plant's
/// matrices (python-control's `testHinfsyn`, optimum 0), and its refusals: both or neither of
/// `[plant]`/`[mixsyn]`, `nmeas` out of range, a fixed γ below the optimum, an unstabilizable plant.
#[test]
fn hinf_design_specs() {
    let spec = |v: serde_json::Value| serde_json::from_value::<HinfSpec>(v).unwrap();
    let d = hinf_design(&spec(json!({"mixsyn": {
        "g": "200/((10*s+1)*(0.05*s+1)^2)", "w1": "(s/1.5+10)/(s+1e-3)", "w2": "0.1"}})))
    .unwrap();
    assert!(d.stable && (d.gamma / 0.923430 - 1.0).abs() < 3e-4);
    assert!(d.checks.iter().all(|c| c.passed));
    let peak = d.sigma_closed_loop.iter().copied().fold(0.0, f64::max);
    assert!(peak <= d.gamma * (1.0 + 1e-6) && peak > 0.9 * d.gamma);
    let pc = json!({"plant": {"a": [[-1]], "b": [[1, 1]], "c": [[1], [1]], "d": [[0, 1], [1, 0]],
        "nmeas": 1, "ncon": 1}});
    let d = hinf_design(&spec(pc.clone())).unwrap();
    assert!(d.gamma < 1e-7 && d.stable);
    let mut low = pc.clone();
    low["options"] = json!({"gamma": 0.5});
    // the optimum is 0: any γ > 0 is feasible; a problem with a positive optimum instead:
    let d = hinf_design(&spec(low)).unwrap();
    assert!(d.gamma == 0.5);
    let opt = json!({"plant": {"a": [[-1]], "b": [[1, 1]], "c": [[1], [0], [1]],
        "d": [[0, 0], [0, 1], [1, 0]], "nmeas": 1, "ncon": 1}, "options": {"gamma": 0.6}});
    let e = hinf_design(&spec(opt)).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput(_)) && e.to_string().contains("below the optimum"),
        "{e}"
    );
    let unstab = json!({"plant": {"a": [[1]], "b": [[1, 0]], "c": [[1], [1]], "d": [[0, 1], [1, 0]],
        "nmeas": 1, "ncon": 1}});
    let e = hinf_design(&spec(unstab)).unwrap_err();
    assert!(e.to_string().contains("not stabilizable"), "{e}");
    let mut both = pc.clone();
    both["mixsyn"] = json!({"g": "1/(s+1)", "w1": "1"});
    let e = hinf_design(&spec(both)).unwrap_err();
    assert!(e.to_string().contains("exactly one of"), "{e}");
    let mut nm = pc;
    nm["plant"]["nmeas"] = json!(2);
    let e = hinf_design(&spec(nm)).unwrap_err();
    assert!(e.to_string().contains("nmeas = 2"), "{e}");
}
