//! A method added to the core alone (issue 14: "adding a method is one variant + one constructor"): the
//! lead-lag design (`seigyo::design::Method::LeadLag`, `seigyo::leadlag`) runs from a design file and shows in
//! `results.json` and the report with no code of its own in this crate.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

#[test]
fn lead_lag_runs_from_a_design_file() {
    // G = e^{-0.1 s}/(s + 1), crossover 5 rad/s with PM 45 deg and a PI lag: the margins of the loop the
    // report analyses (its own crossing search, with the exact delay) must show exactly those two numbers
    let text = "title = \"lead-lag\"\n[plant]\nexpr = \"exp(-0.1*s)/(s+1)\"\n[[design]]\nname = \"LL\"\nmethod = \"lead-lag\"\nwc_rad_s = 5.0\npm_deg = 45.0\nintegral = true\n[[plot]]\nkind = \"step\"\nfile = \"step\"\n";
    let r = seigyo_report::design::build(text, "lead-lag.toml").unwrap_or_else(|e| panic!("{e}"));
    let d = &r.results["designs"][0];
    assert_eq!(d["method"], "lead-lag");
    assert!(
        (d["phase_margin_deg"].as_f64().unwrap() - 45.0).abs() < 1e-9,
        "{d}"
    );
    assert_eq!(d["closed_loop_stable"], true);
    assert!(
        d["design"]["alpha"].as_f64().unwrap() > 1.0,
        "a lag stage: {d}"
    );
    // the PI lag gives zero steady-state error
    assert!(
        d["step"]["steady_state_error"].as_f64().unwrap().abs() < 1e-9,
        "{d}"
    );
    assert!(r.markdown.contains("LL"), "{}", r.markdown);
}

#[test]
fn a_key_of_another_method_is_refused_by_name() {
    let text = "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"x\"\nmethod = \"lead-lag\"\nwc_rad_s = 1.0\npm_deg = 45.0\nkp = 1.0\n";
    let e = seigyo_report::design::build(text, "x.toml").unwrap_err();
    assert!(e.is_input(), "{e}");
    assert!(
        e.message().contains("kp") && e.message().contains("lead-lag"),
        "{e}"
    );
    let text = "[plant]\nexpr = \"1/(s+1)\"\n[[design]]\nname = \"x\"\nmethod = \"pole-placement\"\npole_hz = \"forty\"\n";
    let e = seigyo_report::design::build(text, "x.toml").unwrap_err();
    assert!(e.is_input() && e.message().contains("pole_hz"), "{e}");
    // the design is named (its keys are read after its `method`, so the TOML error points at the table)
    assert!(e.message().contains("design 'x'"), "{e}");
}
