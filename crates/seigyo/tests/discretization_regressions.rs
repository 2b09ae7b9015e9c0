//! Issue 13 items 5 and 11: discretization regressions, each against an independent truth.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::C64;
use seigyo::Poly;
use seigyo::discrete::{BilinearScaling, DiscreteTf, FractionalDelay, Method, c2d, c2d_ss, d2c};
use seigyo::expr::parse;
use seigyo::ss::StateSpace;

/// `1/(s+1) + exp(-s)/(s+2)`, `T = 0.1`, zero-order hold. Truth (closed form, each branch by hand:
/// ZOH of `1/(s+a)` is `(1 - e^{-aT})/a / (z - e^{-aT})`, and a delay of 10 samples is `z^-10`):
/// `H(z) = (1 - e^-0.1)/(z - e^-0.1) + z^-10 (1 - e^-0.2)/2/(z - e^-0.2)`. It returned `H(z) = 0`.
#[test]
fn c2d_of_parallel_delayed_branches_is_exact() {
    let g = parse("1/(s+1)+exp(-s)/(s+2)").unwrap();
    let r = c2d(&g, 0.1, Method::Zoh, FractionalDelay::Thiran).unwrap();
    let (e1, e2) = ((-0.1f64).exp(), (-0.2f64).exp());
    for z in [C64::new(0.3, 0.8), C64::new(1.7, -0.2), C64::new(-0.5, 0.1)] {
        let want = (1.0 - e1) / (z - e1) + z.powi(-10) * ((1.0 - e2) / 2.0) / (z - e2);
        let got = r.tf.eval(z);
        assert!(
            (got - want).norm() < 1e-12 * want.norm().max(1.0),
            "{got} vs {want}"
        );
    }
    // A fractional delay on one branch (exp(-0.25 s)) is still exact under zoh: compare with the
    // single-branch c2d of that branch, which is the modified z-transform.
    let g = parse("1/(s+1)+exp(-0.25*s)/(s+2)").unwrap();
    let r = c2d(&g, 0.1, Method::Zoh, FractionalDelay::Thiran).unwrap();
    let b2 = c2d(
        &parse("exp(-0.25*s)/(s+2)").unwrap(),
        0.1,
        Method::Zoh,
        FractionalDelay::Thiran,
    )
    .unwrap();
    let z = C64::new(0.4, 0.7);
    let want = (1.0 - e1) / (z - e1) + b2.tf.eval(z);
    assert!((r.tf.eval(z) - want).norm() < 1e-12);
    // Other methods are refused, with a bad-input error (CLI exit 2), never a wrong answer.
    let g = parse("1/(s+1)+exp(-s)/(s+2)").unwrap();
    let e = c2d(&g, 0.1, Method::Tustin, FractionalDelay::Thiran).unwrap_err();
    assert!(e.is_input_error(), "{e}");
}

/// A prewarp frequency at or above the Nyquist frequency `pi/T` is refused: `1/(s+1)` with `w = pi/T`
/// gave a pole at `z = 1.0005`. Just below, the pole `(k-1)/(k+1)`, `k = w/tan(wT/2) > 0`, stays inside.
#[test]
fn prewarp_at_or_above_nyquist_is_refused() {
    let g = parse("1/(s+1)").unwrap();
    let ts = 0.1;
    let nyq = std::f64::consts::PI / ts;
    for w in [nyq, 1.01 * nyq, 3.0 * nyq] {
        let e = c2d(&g, ts, Method::Prewarp(w), FractionalDelay::Thiran).unwrap_err();
        assert!(e.is_input_error(), "{e}");
        let ss = StateSpace::from_tf(&g).unwrap();
        let e = c2d_ss(&ss, ts, Method::Prewarp(w), BilinearScaling::ScaledB).unwrap_err();
        assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
        let h = DiscreteTf::new(Poly::new([1.0]), Poly::new([1.0, -0.5]), ts).unwrap();
        let e = d2c(&h, Method::Prewarp(w)).map(|_| ()).unwrap_err();
        assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
    }
    let w = 0.99 * nyq;
    let r = c2d(&g, ts, Method::Prewarp(w), FractionalDelay::Thiran).unwrap();
    let k = w / (w * ts / 2.0).tan();
    let pole = (k - 1.0) / (k + 1.0);
    let den = r.tf.den().coeffs();
    assert!((-den[1] / den[0] - pole).abs() < 1e-12);
    assert!(pole.abs() < 1.0);
}

/// A pole at `z = 1e-100` with `T = 0.1` maps to `s = ln(1e-100)/0.1 = -2302.585093` (it came out -679).
/// `H(z) = (1 - p)/(z - p)` is the zoh of `a/(s + a)` with `e^{-aT} = p` (closed form), so d2c must give
/// exactly that first-order model with unit DC gain.
#[test]
fn d2c_zoh_of_a_tiny_pole() {
    let p = 1e-100;
    let h = DiscreteTf::new(Poly::new([1.0 - p]), Poly::new([1.0, -p]), 0.1).unwrap();
    let g = d2c(&h, Method::Zoh).unwrap();
    let poles = g.poles().unwrap();
    let want = (1e-100f64).ln() / 0.1;
    assert_eq!(poles.len(), 1);
    assert!((poles[0].re - want).abs() < 1e-9 * want.abs(), "{poles:?}");
    assert!((g.dc_gain().unwrap() - 1.0).abs() < 1e-12);
    // And a two-pole model round-trips: c2d(zoh) then d2c(zoh) returns (s+3)/((s+1)(s+50)).
    let g0 = parse("(s+3)/((s+1)*(s+50))").unwrap();
    let hd = c2d(&g0, 0.1, Method::Zoh, FractionalDelay::Thiran)
        .unwrap()
        .tf;
    let back = d2c(&hd, Method::Zoh).unwrap();
    for s in [C64::new(0.0, 1.0), C64::new(-0.3, 7.0)] {
        assert!((back.eval(s) - g0.eval(s)).norm() < 1e-9 * g0.eval(s).norm());
    }
}

fn inv2(m: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        [m[1][1] / det, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det],
    ]
}
fn mm(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

/// The `scaled-b` form is MATLAB's. Source: MathWorks, "Continuous-Discrete Conversion Methods", Tustin
/// approximation: the discrete state is `w[k] = x[k] - (T/2)(A x[k] + B u[k])`. With the trapezoidal
/// rule this gives (derived by hand, see `BilinearScaling`) `Ad = (I - T A/2)^-1 (I + T A/2)`,
/// `Bd = T (I - T A/2)^-1 B`, `Cd = C (I - T A/2)^-1`, `Dd = D + (T/2) C (I - T A/2)^-1 B`; for
/// prewarp at `w0`, `T` is replaced by `T' = 2 tan(w0 T/2)/w0` in these formulas. Computed here with an
/// explicit 2x2 inverse, for `A = [0 1; -2 -3]`, `B = [0; 1]`, `C = [1 0.5]`, `D = 0.25`.
#[test]
#[allow(clippy::needless_range_loop)] // matrix entries by index, as in the formulas
fn scaled_b_matches_matlab_tustin_and_prewarp() {
    let a = [[0.0, 1.0], [-2.0, -3.0]];
    let (b, c, d) = ([0.0, 1.0], [1.0, 0.5], 0.25);
    let sys = StateSpace::new(
        seigyo::linalg::Matrix::from_fn(2, 2, |i, j| a[i][j]),
        seigyo::linalg::Matrix::from_fn(2, 1, |i, _| b[i]),
        seigyo::linalg::Matrix::from_fn(1, 2, |_, j| c[j]),
        seigyo::linalg::Matrix::from_fn(1, 1, |_, _| d),
    )
    .unwrap();
    let ts = 0.1;
    let w0 = 5.0;
    for (m, t) in [
        (Method::Tustin, ts),
        (Method::Prewarp(w0), 2.0 * (w0 * ts / 2.0).tan() / w0),
    ] {
        let im = inv2([
            [1.0 - t / 2.0 * a[0][0], -t / 2.0 * a[0][1]],
            [-t / 2.0 * a[1][0], 1.0 - t / 2.0 * a[1][1]],
        ]);
        let ad = mm(
            im,
            [
                [1.0 + t / 2.0 * a[0][0], t / 2.0 * a[0][1]],
                [t / 2.0 * a[1][0], 1.0 + t / 2.0 * a[1][1]],
            ],
        );
        let mb = [
            im[0][0] * b[0] + im[0][1] * b[1],
            im[1][0] * b[0] + im[1][1] * b[1],
        ];
        let bd = [t * mb[0], t * mb[1]];
        let cd = [
            c[0] * im[0][0] + c[1] * im[1][0],
            c[0] * im[0][1] + c[1] * im[1][1],
        ];
        let dd = d + t / 2.0 * (c[0] * mb[0] + c[1] * mb[1]);
        let got = c2d_ss(&sys, ts, m, BilinearScaling::ScaledB).unwrap();
        for i in 0..2 {
            for j in 0..2 {
                assert!((got.a_rows()[i][j] - ad[i][j]).abs() < 1e-14, "{m:?} Ad");
            }
            assert!((got.b_rows()[i][0] - bd[i]).abs() < 1e-14, "{m:?} Bd");
            assert!((got.c_rows()[0][i] - cd[i]).abs() < 1e-14, "{m:?} Cd");
        }
        assert!((got.d_rows()[0][0] - dd).abs() < 1e-14, "{m:?} Dd");
        // The symmetric form is not MATLAB's (its Bd differs by sqrt(T)).
        let sym = c2d_ss(&sys, ts, m, BilinearScaling::Symmetric).unwrap();
        assert!((sym.b_rows()[1][0] - bd[1]).abs() > 1e-3);
    }
}

fn json_mat(v: &serde_json::Value) -> Vec<Vec<f64>> {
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

fn faer_mat(rows: &[Vec<f64>]) -> seigyo::linalg::Matrix {
    seigyo::linalg::Matrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Compares seigyo's `c2d_ss` (Tustin and prewarp, `scaling`) with a fixture made by another tool; returns
/// the number of matrices compared. Tolerance: 1e-13 times (1 + the largest entry of the matrix): the
/// fixtures print 17 significant digits, and both sides solve the same 2x2/3x3 systems (seen <= 4e-15).
fn compare_tustin_fixture(text: &str, scaling: BilinearScaling) -> usize {
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let mut n = 0;
    for case in v["cases"].as_array().unwrap() {
        let sys = StateSpace::new(
            faer_mat(&json_mat(&case["a"])),
            faer_mat(&json_mat(&case["b"])),
            faer_mat(&json_mat(&case["c"])),
            faer_mat(&json_mat(&case["d"])),
        )
        .unwrap();
        let (ts, w) = (case["ts"].as_f64().unwrap(), case["w"].as_f64().unwrap());
        for (key, method) in [("tustin", Method::Tustin), ("prewarp", Method::Prewarp(w))] {
            let got = c2d_ss(&sys, ts, method, scaling).unwrap();
            let rows = [got.a_rows(), got.b_rows(), got.c_rows(), got.d_rows()];
            for (name, ours) in ["a", "b", "c", "d"].into_iter().zip(&rows) {
                let want = json_mat(&case[key][name]);
                assert_eq!((ours.len(), ours[0].len()), (want.len(), want[0].len()));
                let big = want.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                for (i, row) in want.iter().enumerate() {
                    for (j, x) in row.iter().enumerate() {
                        assert!(
                            (ours[i][j] - x).abs() <= 1e-13 * (1.0 + big),
                            "{scaling:?} {key} ts = {ts}: {name}[{i},{j}] = {} vs {x} ({})",
                            ours[i][j],
                            v["source"]
                        );
                    }
                }
                n += 1;
            }
        }
    }
    n
}

/// Issue 13 item 11: `scaled-b` is MATLAB's convention. Truth: `fixtures/tustin_scipy.json`, made by
/// `scripts/fixtures/tustin.py` with scipy's `cont2discrete(method='bilinear')`, whose matrices are the ones
/// MATLAB documents for c2d 'tustin' on a state-space model (the discrete state
/// `w[k] = x[k] - (T/2)(A x[k] + B u[k])`, MathWorks "Continuous-Discrete Conversion Methods",
/// https://www.mathworks.com/help/control/ug/continuous-discrete-conversion-methods.html, quoted in
/// https://dsp.stackexchange.com/questions/76710; prewarp:
/// `T' = 2 tan(w T/2)/w`), for 3 systems (SISO 2 states, SISO 3 states with D != 0, 2x2 MIMO unstable).
#[test]
fn scaled_b_matches_the_scipy_matlab_fixture() {
    let n = compare_tustin_fixture(
        include_str!("fixtures/tustin_scipy.json"),
        BilinearScaling::ScaledB,
    );
    assert_eq!(n, 24);
}

/// Issue 13 item 11: `symmetric` is GNU Octave's (and SLICOT AB04MD's) convention, not MATLAB's. Truth:
/// `fixtures/tustin_octave.json`, made by `scripts/fixtures/tustin.m` with Octave 7.3.0 and its control
/// package 3.4.0 (`c2d(ss(...), T, 'tustin')` and `'prewarp'`), same 3 systems. And Octave's matrices are
/// not the `scaled-b` ones: B differs by the factor sqrt(T) (Octave B = sqrt(T) (I - T A/2)^-1 B).
#[test]
fn symmetric_matches_the_octave_fixture() {
    let text = include_str!("fixtures/tustin_octave.json");
    let n = compare_tustin_fixture(text, BilinearScaling::Symmetric);
    assert_eq!(n, 24);
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let case = &v["cases"][0];
    let sys = StateSpace::new(
        faer_mat(&json_mat(&case["a"])),
        faer_mat(&json_mat(&case["b"])),
        faer_mat(&json_mat(&case["c"])),
        faer_mat(&json_mat(&case["d"])),
    )
    .unwrap();
    let sb = c2d_ss(&sys, 0.1, Method::Tustin, BilinearScaling::ScaledB).unwrap();
    let octave_b = json_mat(&case["tustin"]["b"])[0][0];
    // scaled-b B[0] = T/(1 + T/2) = 0.1/1.05 (A = [-1 0; 1 -2], B = [1; 0]); Octave's: that / sqrt(0.1)
    assert!((sb.b_rows()[0][0] - 0.1 / 1.05).abs() < 1e-15);
    assert!((octave_b - 0.1 / 1.05 / 0.1f64.sqrt()).abs() < 1e-15);
}

/// The Octave fixture itself against a published value: the Altair Compose `c2d` page (SLICOT AB04MD, as
/// Octave) prints for A = [10 5; 5 10], B = [0 -10; 10 0], C = [-10 0; 0 10], D = [10 0; 0 -10], T = 2,
/// prewarp 0.5 rad/s: a = [-1.28904 0.15908; ...], b = [1.17581 2.13639; ...], d = [1.30930 -15.79057; ...]
/// (https://help.altair.com/compose/help/en_us/topics/reference/oml_language/ControlSystem/c2d.htm), to
/// the 5 printed decimals (tolerance 5e-6).
#[test]
fn octave_fixture_matches_the_published_altair_example() {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/tustin_octave.json")).unwrap();
    let p = &v["cases"][2]["prewarp"];
    let printed = [
        ("a", [[-1.28904, 0.15908], [0.15908, -1.28904]]),
        ("b", [[1.17581, 2.13639], [-2.13639, -1.17581]]),
        ("c", [[2.13639, -1.17581], [1.17581, -2.13639]]),
        ("d", [[1.30930, -15.79057], [-15.79057, -18.69070]]),
    ];
    for (name, m) in printed {
        let got = json_mat(&p[name]);
        for (i, (gr, mr)) in got.iter().zip(m).enumerate() {
            for (j, (g, w)) in gr.iter().zip(mr).enumerate() {
                assert!((g - w).abs() < 5e-6, "{name}[{i},{j}]: {g} vs {w}");
            }
        }
    }
}
