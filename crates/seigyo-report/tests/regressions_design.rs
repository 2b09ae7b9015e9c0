//! Issue 13 regressions of design files: the closed-loop roots are those of the characteristic
//! (quasi-)polynomial `Ac Ap + Bc Bp e^{-Ls}` (item 4), and a Smith predictor's verdict includes its hidden
//! modes, with the delay margin of the loop as it is (items 8 and 15).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use serde_json::Value;

fn designs(text: &str) -> Vec<Value> {
    let r = seigyo_report::design::build(text, "test.toml").unwrap_or_else(|e| panic!("{e:?}"));
    r.results["designs"].as_array().unwrap().clone()
}

fn roots(d: &Value) -> Vec<(f64, f64)> {
    d["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r[0].as_f64().unwrap(), r[1].as_f64().unwrap()))
        .collect()
}

/// `|P(z)|` for descending real coefficients at a complex point.
fn eval(p: &[f64], (re, im): (f64, f64)) -> f64 {
    let (mut a, mut b) = (0.0f64, 0.0f64);
    for c in p {
        (a, b) = (a * re - b * im + c, a * im + b * re);
    }
    a.hypot(b)
}

/// Item 4. `Ac = 1`, `Bc = -0.5 s + 0.3` on the DC motor `Ap = 0.25 s^3 + 1.25 s^2 + s`, `Bp = 1`:
/// `P = 0.25 s^3 + 1.25 s^2 + 0.5 s + 0.3`. By Routh (all coefficients positive and
/// `a2 a1 - a3 a0 = 1.25 * 0.5 - 0.25 * 0.3 = 0.55 > 0`) it is stable, with exactly three roots; the zero
/// of `Bc` (`s = 0.6`) is not a closed-loop root. Each listed root is checked on `P` itself.
#[test]
fn cdm_given_controller_roots_are_those_of_p() {
    let d = designs(
        "[plant]\nexpr = \"1/(0.25*s^3 + 1.25*s^2 + s)\"\n[[design]]\nname = \"given\"\nmethod = \"cdm\"\nac = [1.0]\nbc = [-0.5, 0.3]\n",
    );
    let p = [0.25, 1.25, 0.5, 0.3];
    let r = roots(&d[0]);
    assert_eq!(d[0]["closed_loop_stable"], true, "{}", d[0]);
    assert_eq!(r.len(), 3, "{r:?}");
    for z in &r {
        assert!(eval(&p, *z) < 1e-10, "{z:?} is not a root of P");
        assert!(z.0 < 0.0);
        assert!((z.0 - 0.6).abs() > 1e-3, "the zero of Bc listed as a root");
    }
    assert!(d[0]["spectral_abscissa"].as_f64().unwrap() < 0.0);
}

/// Item 4, seed 003: the designed `Bc = 2.125 s + 3.125` gives the cubic
/// `P = 0.25 s^3 + 1.25 s^2 + 3.125 s + 3.125` (seed 003 §4, by hand in `cdm::tests::seed_003_dc_motor`):
/// three roots, none at `-k0/k1 = -1.4706`.
#[test]
fn seed_003_design_lists_the_roots_of_p() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/seed003_cdm_dc_motor.toml"),
    )
    .unwrap();
    let d = designs(&text);
    let r = roots(&d[0]);
    assert_eq!(r.len(), 3, "{r:?}");
    let p = [0.25, 1.25, 3.125, 3.125];
    for z in &r {
        assert!(eval(&p, *z) < 1e-9, "{z:?}");
        assert!((z.0 + 3.125 / 2.125).abs() > 1e-3 || z.1.abs() > 1e-3);
    }
    assert_eq!(d[0]["closed_loop_stable"], true);
}

/// Item 8. A Smith predictor around `e^{-s}/(s - 1)` (controller 2) or `e^{-s}/s` (controller 1) keeps
/// the plant pole (1, resp. 0) as a hidden mode: not (asymptotically) stable, so no delay margin and no
/// step metrics; the hidden pole is among the listed roots.
#[test]
fn smith_around_unstable_or_integrating_plants_is_not_stable() {
    for (plant, gc, pole) in [("exp(-s)/(s-1)", "2", 1.0), ("exp(-s)/s", "1", 0.0)] {
        let d = designs(&format!(
            "[plant]\nexpr = \"{plant}\"\n[[design]]\nname = \"smith\"\nmethod = \"smith\"\ncontroller = \"{gc}\"\n"
        ));
        let d = &d[0];
        assert_eq!(d["closed_loop_stable"], false, "{plant}: {d}");
        assert!(d["delay_margin_s"].is_null(), "{plant}");
        assert!(
            d.get("step").is_none() && d.get("step_error").is_some(),
            "{plant}"
        );
        assert!(
            roots(d)
                .iter()
                .any(|z| (z.0 - pole).abs() < 1e-12 && z.1 == 0.0),
            "{plant}: {:?}",
            roots(d)
        );
        assert!(d["spectral_abscissa"].as_f64().unwrap() >= pole);
    }
}

/// Items 8 and 15, the shipped seed 002 example: both Smith designs are stable and their delay margins
/// are those of `smith::verdict` (nonzero). Independent check: for the perfect model (plant
/// `e^{-1.2 s}/(s + 1)`) the margin equals the upper end of the exact mismatch range, and for the 1 s model
/// it is `1 + hi - 1.2` with `hi` that model's range end (the crossing delays do not depend on which
/// delay the plant has).
#[test]
fn seed_002_smith_delay_margins() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/seed002_smith_predictor.toml"),
    )
    .unwrap();
    let d = designs(&text);
    let by = |n: &str| d.iter().find(|x| x["name"] == n).unwrap().clone();
    let gc = seigyo::expr::parse("2*(s+1)/s").unwrap();
    let range_hi = |m: &str| {
        let sp = seigyo::smith::SmithPredictor::new(gc.clone(), &seigyo::expr::parse(m).unwrap())
            .unwrap();
        seigyo::smith::mismatch(&sp).unwrap().delay_mismatch_range_s[1]
    };
    let perfect = by("Smith, perfect model");
    let dm = perfect["delay_margin_s"].as_f64().unwrap();
    let hi = range_hi("exp(-1.2*s)/(s+1)");
    assert!(dm > 0.1 && (dm - hi).abs() < 1e-7, "{dm} vs {hi}");
    let one = by("Smith, model delay 1.0 s");
    let dm = one["delay_margin_s"].as_f64().unwrap();
    let want = 1.0 + range_hi("exp(-1*s)/(s+1)") - 1.2;
    assert!(dm > 0.1 && (dm - want).abs() < 1e-7, "{dm} vs {want}");
    for x in [&perfect, &one] {
        assert_eq!(x["closed_loop_stable"], true);
        assert!((x["design"]["current_mismatch_s"].as_f64().unwrap()).abs() <= 0.2 + 1e-12);
    }
}
