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

/// `hold = "zoh"`: a record of `2 e^{-0.13 s}/(0.4 s + 1)` under a held input (closed form between the
/// 0.05 s samples, the delay not a multiple of them) is fitted with the input held: K, tau, T to 1e-6.
#[test]
fn held_input_record() {
    let (k, tau, tt, ts, n) = (2.0, 0.13, 0.4, 0.05, 160usize);
    let t: Vec<f64> = (0..n).map(|i| ts * i as f64).collect();
    let u: Vec<f64> = (0..n)
        .map(|i| [0.0, 1.0, -0.5, 0.7][(i / 12) % 4])
        .collect();
    let a = (-ts / tt).exp();
    let mut y0s = vec![0.0; n];
    for i in 1..n {
        y0s[i] = a * y0s[i - 1] + k * (1.0 - a) * u[i - 1];
    }
    let y0 = |x: f64| {
        if x <= 0.0 {
            return 0.0;
        }
        let j = ((x / ts).floor() as usize).min(n - 1);
        let e = (-(x - t[j]) / tt).exp();
        e * y0s[j] + k * (1.0 - e) * u[j]
    };
    let mut csv = String::from("t,u,y\n");
    for i in 0..n {
        csv.push_str(&format!("{:e},{:e},{:e}\n", t[i], u[i], y0(t[i] - tau)));
    }
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("held_fopdt.csv");
    std::fs::write(&path, csv).unwrap();
    let text = format!(
        "[plant]\ndata = \"{}\"\ninput = \"u\"\noutput = \"y\"\nform = \"fopdt\"\nhold = \"zoh\"\n",
        path.display()
    );
    let r = seigyo_report::design::build(&text, "held.toml")
        .unwrap()
        .results;
    let p = params(&r);
    for (i, v) in [k, tau, tt].iter().enumerate() {
        assert!((p[i].1 - v).abs() <= 1e-6 * v, "{p:?}");
    }
    let bad = text.replace("hold = \"zoh\"", "hold = \"zero\"");
    let e = seigyo_report::design::build(&bad, "held.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("hold") || e.contains("zero"), "{e}");
}
