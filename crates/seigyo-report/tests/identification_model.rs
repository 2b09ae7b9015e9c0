//! A design file's plant from data with a free-form model (`[plant] model = "..."`): on seed 000's
//! multisine record the expression `Kv*exp(-tau*s)` gives the `k-delay` form's estimates (truth: the
//! standard form's analytic-Jacobian fit on the same FRD, 1e-7 relative) under the expression's own
//! parameter names, and the key's mistakes are named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use serde_json::Value;

fn build(plant: &str) -> Result<Value, String> {
    let origin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/identified_model.toml");
    let text = format!(
        "[plant]\ndata = \"data/seed000_valve_multisine.csv\"\ninput = \"r\"\noutput = \"y\"\nperiod_samples = 2000\nskip_periods = 1\n{plant}\n"
    );
    seigyo_report::design::build(&text, &origin.to_string_lossy())
        .map(|r| r.results)
        .map_err(|e| e.to_string())
}

fn params(v: &Value) -> Vec<(String, f64)> {
    v["identification"]["fit"]["parameters"]
        .as_array()
        .unwrap_or_else(|| panic!("no parameters: {v}"))
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["value"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn free_form_model_matches_the_standard_form() {
    let std_form = params(&build("form = \"k-delay\"").unwrap());
    let expr = build("model = \"Kv*exp(-tau*s)\"\nstart = { tau = 0.007 }").unwrap();
    assert_eq!(
        expr["identification"]["fit"]["form"]["expression"],
        "Kv*exp(-tau*s)"
    );
    let e = params(&expr);
    assert_eq!(e[0].0, "Kv");
    assert_eq!(e[1].0, "tau");
    for i in 0..2 {
        assert!(
            (e[i].1 - std_form[i].1).abs() <= 1e-7 * std_form[i].1.abs(),
            "{e:?} vs {std_form:?}"
        );
    }
}

#[test]
fn free_form_mistakes_are_named() {
    let e = build("model = \"K*exp(-tau*s\"").unwrap_err();
    assert!(e.contains("model") && e.contains("column"), "{e}");
    let e = build("model = \"K*exp(-tau*s)\"\nform = \"fopdt\"").unwrap_err();
    assert!(e.contains("both form and model"), "{e}");
    let e = build("model = \"K*exp(-tau*s)\"\nstart = { T = 1.0 }").unwrap_err();
    assert!(e.contains("start") && e.contains("no parameter 'T'"), "{e}");
    let e = build("start = { T = 1.0 }").unwrap_err();
    assert!(e.contains("free-form"), "{e}");
}
