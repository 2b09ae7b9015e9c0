//! The matrix-equation and robust-control commands end to end (issue 15 item 9): JSON fields checked
//! against closed forms worked by hand, and refusals with their exit codes.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::process::Command;

fn seigyo(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_seigyo"))
        .args(args)
        .output()
        .expect("run seigyo");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["--json"];
    a.extend_from_slice(args);
    let (code, out, err) = seigyo(&a);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not one JSON object ({e}): {out}"))
}

fn refused(bad: &[&str], want: i32, msg: &str) {
    let (code, _, err) = seigyo(bad);
    assert_eq!(code, want, "{bad:?}: exit {code}, want {want}: {err}");
    assert!(!err.contains("panicked"), "{bad:?}: {err}");
    assert!(err.contains(msg), "{bad:?}: {err} (want {msg:?})");
}

fn mat(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn close(got: &[Vec<f64>], want: &[&[f64]], tol: f64) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{got:?} vs {want:?}");
        for (x, y) in g.iter().zip(w.iter()) {
            assert!((x - y).abs() <= tol, "{got:?} vs {want:?}");
        }
    }
}

/// `lyap`: the controllability Gramian of `x1' = x2, x2' = -2 x1 - 3 x2 + u` is
/// `diag(1/(2 a0 a1), 1/(2 a1)) = diag(1/12, 1/6)` (companion form, `a0 = 2`, `a1 = 3`); `dlyap` of
/// `x[k+1] = x[k]/2 + u[k]` is `sum 4^-k = 4/3`.
#[test]
fn lyap_closed_forms() {
    let v = json(&["lyap", "--a", "0 1; -2 -3", "--q", "0 0; 0 1"]);
    close(
        &mat(&v["x"]),
        &[&[1.0 / 12.0, 0.0], &[0.0, 1.0 / 6.0]],
        1e-15,
    );
    assert_eq!(v["equation"], "A X + X A^T + Q = 0");
    let v = json(&["lyap", "--a", "0.5", "--q", "1", "--discrete"]);
    close(&mat(&v["x"]), &[&[4.0 / 3.0]], 1e-15);
    // text form shows the matrix
    let (code, out, _) = seigyo(&["lyap", "--a", "-1", "--q", "1"]);
    assert_eq!(code, 0);
    assert!(out.contains("X = [0.5]"), "{out}");
}

/// `sylvester`: `diag(1, 2) X + X diag(3, 4) = [4 5; 5 6]` has `x_ij = c_ij / (a_i + b_j) = 1`.
#[test]
fn sylvester_closed_form() {
    let v = json(&[
        "sylvester",
        "--a",
        "1 0; 0 2",
        "--b",
        "3 0; 0 4",
        "--c",
        "4 5; 5 6",
    ]);
    close(&mat(&v["x"]), &[&[1.0, 1.0], &[1.0, 1.0]], 1e-15);
}

/// `care`: the double integrator with `Q = I`, `R = 1` has `X = [sqrt3 1; 1 sqrt3]`, `K = [1 sqrt3]`
/// (from `x12^2 = 1`, `2 x12 = x22^2 - 1`, `x11 = x12 x22`), poles `(-sqrt3 ± j)/2`.
#[test]
fn care_double_integrator() {
    let v = json(&["care", "--a", "0 1; 0 0", "--b", "0; 1", "--q", "1 0; 0 1"]);
    let s3 = 3f64.sqrt();
    close(&mat(&v["x"]), &[&[s3, 1.0], &[1.0, s3]], 1e-13);
    close(&mat(&v["k"]), &[&[1.0, s3]], 1e-13);
    let poles = v["closed_loop_poles"].as_array().unwrap();
    assert_eq!(poles.len(), 2);
    for p in poles {
        assert!((p["re"].as_f64().unwrap() + s3 / 2.0).abs() < 1e-13, "{p}");
        assert!((p["im"].as_f64().unwrap().abs() - 0.5).abs() < 1e-13, "{p}");
    }
    assert!(v["relative_residual"].as_f64().unwrap() < 1e-14);
}

/// Bad input is exit 2 with the flag named; an equation without a (stabilizing, unique) solution is exit 1.
#[test]
fn refusals() {
    refused(
        &["lyap", "--a", "1 2; 3 4", "--q", "1 0 0; 0 1 0; 0 0 1"],
        2,
        "",
    );
    refused(&["lyap", "--a", "1 2 3", "--q", "1"], 2, "");
    refused(&["lyap", "--a", "[1; x]", "--q", "1"], 2, "--a");
    // A = 0: the eigenvalues 0 and 0 add up to zero, no unique solution
    refused(&["lyap", "--a", "0", "--q", "1"], 1, "");
    refused(&["sylvester", "--a", "1", "--b", "-1", "--c", "1"], 1, "");
    // x' = x with no input: unstabilizable
    refused(&["care", "--a", "1", "--b", "0", "--q", "1"], 1, "stabiliz");
    refused(
        &["care", "--a", "1", "--b", "1", "--q", "1", "--r", "-1"],
        2,
        "positive definite",
    );
    refused(
        &["care", "--a", "1", "--b", "1; 1", "--q", "1"],
        2,
        "dimension",
    );
}

/// `dare` and `lqr --ts`: the scalar `x[k+1] = x[k] + u[k]`, `Q = R = 1` gives `x = x - x^2/(1 + x) + 1`,
/// i.e. `x^2 = x + 1`, `x = (1 + sqrt5)/2` (the golden ratio), `K = x/(1 + x) = 1/x`, pole `1 - K`.
#[test]
fn dare_and_dlqr_golden_ratio() {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    for args in [
        vec!["dare", "--a", "1", "--b", "1", "--q", "1"],
        vec!["lqr", "--a", "1", "--b", "1", "--q", "1", "--ts", "0.1"],
    ] {
        let v = json(&args);
        close(&mat(&v["x"]), &[&[phi]], 1e-13);
        close(&mat(&v["k"]), &[&[1.0 / phi]], 1e-13);
        let p = &v["closed_loop_poles"][0];
        assert!(
            (p["re"].as_f64().unwrap() - (1.0 - 1.0 / phi)).abs() < 1e-13,
            "{p}"
        );
    }
    // continuous lqr = care on the double integrator (X = [sqrt3 1; 1 sqrt3])
    let v = json(&[
        "lqr", "--a", "0 1; 0 0", "--b", "0; 1", "--q", "1 0; 0 1", "--r", "1",
    ]);
    let s3 = 3f64.sqrt();
    close(&mat(&v["k"]), &[&[1.0, s3]], 1e-13);
    assert_eq!(v["control_law"], "u = -K x");
}

/// `norm`: `1/(s^2 + 2 z s + 1)` with `z = 0.1` peaks at `w = sqrt(1 - 2 z^2)` with
/// `1/(2 z sqrt(1 - z^2))`; the H2 norm of `1/(s + 1)` is `sqrt(1/2)`; a biproper continuous model has an
/// infinite H2 norm (null with `infinite: true`); the discrete `0.5/(z - 0.5)` peaks at `w = 0` with 1.
#[test]
fn norms_closed_forms() {
    let z: f64 = 0.1;
    let v = json(&["norm", "1/(s^2+0.2*s+1)"]);
    let want = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
    assert!(
        (v["value"].as_f64().unwrap() - want).abs() < 1e-9 * want,
        "{v}"
    );
    let w = v["peak_w_rad_s"].as_f64().unwrap();
    assert!((w - (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-5, "{v}");
    assert_eq!(v["stable"], true);
    let v = json(&["norm", "--a", "-1", "--b", "1", "--c", "1", "--type", "h2"]);
    assert!(
        (v["value"].as_f64().unwrap() - 0.5f64.sqrt()).abs() < 1e-14,
        "{v}"
    );
    let v = json(&["norm", "(s+2)/(s+1)", "--type", "h2"]);
    assert!(v["value"].is_null() && v["infinite"] == true, "{v}");
    let v = json(&["norm", "0.5/(z-0.5)", "--ts", "0.1"]);
    assert!((v["value"].as_f64().unwrap() - 1.0).abs() < 1e-10, "{v}");
    assert!(v["peak_w_rad_s"].as_f64().unwrap().abs() < 1e-6, "{v}");
}

/// `balred`: `G = 1/(s + 1) + 0.01/(s + 10)` to one state. The bound is twice the discarded Hankel
/// singular value; residualization keeps `G(0) = 1.001` (the reduced `d - c a^-1 b`); truncation's error at
/// `s = 0` attains the bound (a sum of first-order lags is a relaxation system, for which the balanced
/// truncation error peaks at `w = 0` with exactly `2 sum sigma_i`), so it is checked to 1e-9 relative
/// against the bound from both sides.
#[test]
fn balred_two_modes() {
    for method in ["truncate", "residualize"] {
        let v = json(&[
            "balred",
            "1/(s+1)+0.01/(s+10)",
            "--order",
            "1",
            "--method",
            method,
        ]);
        assert_eq!(v["order"], 1);
        let hsv: Vec<f64> = v["hankel_singular_values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(hsv.len(), 2);
        assert!(hsv[0] > hsv[1] && hsv[1] > 0.0);
        let bound = v["error_bound"].as_f64().unwrap();
        assert!((bound - 2.0 * hsv[1]).abs() < 1e-15, "{v}");
        let (a, b, c, d) = (
            mat(&v["a"])[0][0],
            mat(&v["b"])[0][0],
            mat(&v["c"])[0][0],
            mat(&v["d"])[0][0],
        );
        let dc = d - c * b / a;
        if method == "residualize" {
            assert!((dc - 1.001).abs() < 1e-12, "{v}");
        } else {
            assert!(((dc - 1.001).abs() - bound).abs() <= 1e-9 * bound, "{v}");
        }
    }
}

#[test]
fn robust_refusals() {
    // an unstable model has no H2 norm and no balanced reduction
    refused(&["norm", "1/(s-1)", "--type", "h2"], 1, "");
    refused(&["balred", "1/(s-1)", "--order", "1"], 1, "");
    refused(&["balred", "1/(s+1)", "--order", "3"], 2, "order");
    refused(&["norm", "1/(s+1)", "--a", "1"], 2, "either EXPR");
    refused(&["norm"], 2, "give a model");
    refused(&["norm", "--a", "-1", "--b", "1"], 2, "--c is required");
    refused(&["norm", "exp(-s)/(s+1)"], 1, "delay");
    refused(&["norm", "1/(s+1)", "--type", "h3"], 2, "");
    refused(&["lqr", "--a", "1", "--b", "0", "--q", "1"], 1, "stabiliz");
    refused(
        &["lqr", "--a", "1", "--b", "1", "--q", "1", "--ts", "-1"],
        2,
        "--ts",
    );
    refused(&["dare", "--a", "1 0; 0 1", "--b", "1", "--q", "1"], 2, "");
}

fn root(p: &str) -> String {
    format!("{}/../../{p}", env!("CARGO_MANIFEST_DIR"))
}

fn seed001() -> serde_json::Value {
    let t =
        std::fs::read_to_string(root("crates/seigyo/tests/fixtures/seed001_pidq.json")).unwrap();
    serde_json::from_str(&t).unwrap()
}

fn nums(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|r| match r.as_array() {
            Some(row) => row.iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>(),
            None => vec![r.as_f64().unwrap()],
        })
        .collect()
}

/// Complex numbers as `{re, im}` objects (the conventions') or `[re, im]` pairs (the fixtures'), sorted.
fn roots(v: &serde_json::Value) -> Vec<(f64, f64)> {
    let mut r: Vec<(f64, f64)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|z| match z.as_array() {
            Some(p) => (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()),
            None => (z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap()),
        })
        .collect();
    r.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    r
}

/// `examples/robust/seed001_crane_pdq.toml` end to end (seed 001 §7): the LQ gain, `K0` and eig(A_K) are the fixture's
/// truths (not the seed's printed `K_q` and eig(A_K), which come from swapped channels: tests/seed001.rs), γ of
/// the regularized (92) brackets the fixture's Riccati optimum, the PD+Q and the 3rd-order reduced loops are
/// stable, the reduced controller keeps the PD's direct part, and the Tustin matrices are in bilin.m's
/// realization; `-o DIR` writes results.json and both figures.
#[test]
fn pidq_crane_example() {
    let f = seed001();
    let dir = std::env::temp_dir().join(format!("seigyo-pidq-crane-{}", std::process::id()));
    let ex = root("examples/robust/seed001_crane_pdq.toml");
    let j = json(&["pidq", &ex, "-o", dir.to_str().unwrap()]);
    let lq = nums(&j["lq"]["k"]);
    for (x, y) in lq
        .iter()
        .zip(nums(&f["crane"]["lq_gain_u_equals_minus_kx"]["value"]))
    {
        assert!((x - y).abs() < 1e-6 * y.abs(), "{lq:?}");
    }
    for (x, y) in nums(&j["k0"])
        .iter()
        .zip(nums(&f["crane"]["k0_true"]["value"]))
    {
        assert!((x - y).abs() < 1e-6 * y.abs());
    }
    let (ev, want) = (
        roots(&j["eig_a_k"]),
        roots(&f["crane"]["eig_ak_true"]["value"]),
    );
    assert_eq!(ev.len(), want.len());
    for (a, b) in ev.iter().zip(&want) {
        assert!((a.0 - b.0).abs() + (a.1 - b.1).abs() < 1e-6 * (1.0 + b.0.abs() + b.1.abs()));
    }
    let p = &j["problem"];
    let g = p["gamma"].as_f64().unwrap();
    let want = f["crane"]["npr_gamma_opt_regularized"]["value"][0]["gamma_opt"]
        .as_f64()
        .unwrap();
    assert!(p["gamma_lower"].as_f64().unwrap() <= want && want <= g && g / want - 1.0 < 1e-4);
    assert!((p["norm_q_zero"].as_f64().unwrap() - 0.7).abs() < 1e-6);
    assert_eq!(j["pidq"]["stable"], true);
    let r = &j["reduced"];
    assert_eq!(
        (r["order"].as_u64(), &r["stable"]),
        (Some(3), &serde_json::json!(true))
    );
    assert!(r["error"].as_f64().unwrap() <= r["error_bound"].as_f64().unwrap());
    let d = nums(&r["controller"]["d"]);
    let k0 = nums(&j["k0"]);
    assert!((d[0] - k0[0]).abs() < 1e-9 * k0[0].abs() && (d[1] - k0[1]).abs() < 1e-9 * k0[1].abs());
    assert_eq!(j["discrete"]["scaling"], "bilin");
    assert_eq!(j["discrete"]["of"], "reduced");
    // bilin.m: D_d = D + (T/2) C M B, the same as c2d's; A_d = M (I + A T/2) is 3x3
    assert_eq!(mat(&j["discrete"]["controller"]["a"]).len(), 3);
    for name in ["results.json", "controller_gains.svg", "problem_sigma.svg"] {
        let t = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(t.len() > 500, "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    // the text form names what was found
    let (code, out, err) = seigyo(&["pidq", &ex]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("reduced: order 3, nominal loop stable") && out.contains("eps = 0.01"),
        "{out}"
    );
}

/// `examples/robust/seed001_manipulator_frsc.toml` (§8): the printed K0 and Q analysed in the FRSC; the norms with
/// Q = 0 and with the printed Q are the fixture's sweeps (its labels swapped, tests/seed001.rs).
#[test]
fn pidq_manipulator_example() {
    let f = seed001();
    let n = &f["manipulator"]["frsc_norms"]["value"];
    let j = json(&[
        "pidq",
        &root("examples/robust/seed001_manipulator_frsc.toml"),
    ]);
    let p = &j["problem"];
    assert_eq!(p["given_q"], true);
    let (q0, qs) = (
        n["q_zero"].as_f64().unwrap(),
        n["q_corrected_sign_flipped"].as_f64().unwrap(),
    );
    assert!((p["norm_q_zero"].as_f64().unwrap() / q0 - 1.0).abs() < 2e-3);
    assert!((p["closed_loop_norm"].as_f64().unwrap() / qs - 1.0).abs() < 2e-3);
    let (ev, want) = (
        roots(&j["eig_a_k"]),
        roots(&f["manipulator"]["eig_ak_k0_printed"]["value"]),
    );
    for (a, b) in ev.iter().zip(&want) {
        assert!((a.0 - b.0).abs() + (a.1 - b.1).abs() < 1e-6 * (1.0 + b.0.abs() + b.1.abs()));
    }
    assert_eq!(j["pidq"]["stable"], true);
}

/// `examples/robust/hinf_sp_2_11_mixsyn.toml`: γ = 0.923430 (RobustAndOptimalControl.jl's value for Skogestad &
/// Postlethwaite Example 2.11 with W_u = 0.1), the loop stable, every plant check passed.
#[test]
fn hinfsyn_mixsyn_example() {
    let dir = std::env::temp_dir().join(format!("seigyo-hinf-{}", std::process::id()));
    let j = json(&[
        "hinfsyn",
        &root("examples/robust/hinf_sp_2_11_mixsyn.toml"),
        "-o",
        dir.to_str().unwrap(),
    ]);
    let g = j["gamma"].as_f64().unwrap();
    assert!((g / 0.923430 - 1.0).abs() < 3e-4, "{g}");
    assert_eq!(j["stable"], true);
    assert!(
        j["checks"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["passed"] == true)
    );
    assert!(j["closed_loop_norm"].as_f64().unwrap() <= g * (1.0 + 1e-6));
    assert!(dir.join("hinf_sigma.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad design files: each a message naming the problem, exit 2 for the file's mistake and 1 for a problem
/// without an answer, no panic.
#[test]
fn pidq_hinfsyn_refusals() {
    let dir = std::env::temp_dir().join(format!("seigyo-pidq-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let crane = std::fs::read_to_string(root("examples/robust/seed001_crane_pdq.toml")).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let cases = [
        // γ below the optimum (0.6999 at eps = 1e-2)
        (write("low.toml", &crane.replace("\neps = 1e-2\n", "\neps = 1e-2\ngamma = 0.5\n")), 2, "below the optimum"),
        // no measurement noise: D21 = 0
        (write("eps0.toml", &crane.replace("\neps = 1e-2\n", "\neps = 0\n")), 2, "set problem.eps > 0"),
        // a PD that does not stabilize: the LQ replaced by destabilizing gains
        (
            write(
                "unstab.toml",
                &crane.replace(
                    "lq = { q = [[100, 0, 0, 0], [0, 100, 0, 0], [0, 0, 10, 0], [0, 0, 0, 10]], r = [[10]] }",
                    "kp = [[-5.18, -3.16]]\nkd = [[-0.378, -0.428]]",
                ),
            ),
            2,
            "does not stabilize",
        ),
        // mismatched matrices
        (write("dims.toml", &crane.replace("b = [[0], [0], [4.1326], [1.5069]]", "b = [[0], [4.1326]]")), 2, "B"),
        // ragged rows
        (write("ragged.toml", &crane.replace("c = [[1, 0, 0, 0], [0, 1, 0, 0]]", "c = [[1, 0, 0, 0], [0, 1]]")), 2, "row"),
        // an unknown key, with its line
        (write("key.toml", &crane.replace("\neps = 1e-2\n", "\nepsilon = 1e-2\n")), 2, "unknown field `epsilon`"),
        // TOML syntax
        (write("syntax.toml", "[plant\na = 1"), 2, "syntax.toml"),
        // (88) on a plant with integrators: no Riccati solution, said why (exit 1: no answer)
        (
            write("mm.toml", &crane.replace("kind = \"npr\"", "kind = \"model-matching\"")),
            1,
            "pole on the imaginary axis",
        ),
        // a weight with a delay
        (
            write("delay.toml", &crane.replace("w = \"2.1*0.005*s/(0.005*s+1) * 100/(s+100)\"", "w = \"exp(-0.1*s)\"")),
            2,
            "a weight must be rational",
        ),
        // a missing file
        (dir.join("none.toml").to_str().unwrap().to_string(), 2, "cannot read"),
    ];
    for (file, code, msg) in &cases {
        refused(&["pidq", file], *code, msg);
    }
    let h = [
        (
            write(
                "h_both.toml",
                "[mixsyn]\ng = \"1/(s+1)\"\nw1 = \"1\"\n[plant]\na = [[-1]]\nb = [[1, 1]]\nc = [[1], [1]]\nd = [[0, 1], [1, 0]]\nnmeas = 1\nncon = 1\n",
            ),
            2,
            "exactly one of",
        ),
        (
            write(
                "h_unstab.toml",
                "[plant]\na = [[1]]\nb = [[1, 0]]\nc = [[1], [1]]\nd = [[0, 1], [1, 0]]\nnmeas = 1\nncon = 1\n",
            ),
            2,
            "not stabilizable",
        ),
        (
            write(
                "h_low.toml",
                "[plant]\na = [[-1]]\nb = [[1, 1]]\nc = [[1], [0], [1]]\nd = [[0, 0], [0, 1], [1, 0]]\nnmeas = 1\nncon = 1\n[options]\ngamma = 0.6\n",
            ),
            2,
            "condition (ii) fails",
        ),
        (
            write(
                "h_nmeas.toml",
                "[plant]\na = [[-1]]\nb = [[1, 1]]\nc = [[1], [1]]\nd = [[0, 1], [1, 0]]\nnmeas = 0\nncon = 1\n",
            ),
            2,
            "nmeas = 0",
        ),
        (
            write("h_expr.toml", "[mixsyn]\ng = \"1/(s+\"\nw1 = \"1\"\n"),
            2,
            "mixsyn.g",
        ),
        (
            write(
                "h_delay.toml",
                "[mixsyn]\ng = \"exp(-s)/(s+1)\"\nw1 = \"1\"\n",
            ),
            2,
            "needs a rational model",
        ),
    ];
    for (file, code, msg) in &h {
        refused(&["hinfsyn", file], *code, msg);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every file in `examples/robust/` runs (`hinf_*` through `hinfsyn`, the others through `pidq`) and gives a
/// stable loop, so that an example added there is exercised even before a test checks its numbers.
#[test]
fn every_robust_example_runs() {
    let mut ran = 0;
    for e in std::fs::read_dir(root("examples/robust")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        let name = p.file_name().unwrap().to_str().unwrap().to_string();
        let cmd = if name.starts_with("hinf_") {
            "hinfsyn"
        } else {
            "pidq"
        };
        let j = json(&[cmd, p.to_str().unwrap()]);
        let stable = if cmd == "hinfsyn" {
            j["stable"] == true
        } else {
            j["pid"]["stable"] == true && j["pidq"]["stable"] != false
        };
        assert!(stable, "{name}");
        ran += 1;
    }
    assert!(ran >= 3, "{ran}");
}
