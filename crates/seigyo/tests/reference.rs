//! Margins against reference values computed once with python-control 0.10.2 (`stability_margins`), stored
//! in `fixtures/margins_python_control.json` with the script that made them (`fixtures/make_margins.py`).

use seigyo::freq::margins;
use seigyo::{Poly, Tf};

#[test]
fn margins_match_python_control() {
    let text = include_str!("fixtures/margins_python_control.json");
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let loops = v["loops"].as_array().unwrap();
    assert!(loops.len() >= 8);
    for l in loops {
        let f = |k: &str| -> Vec<f64> {
            l[k].as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let g = Tf::rational(Poly::new(f("num")), Poly::new(f("den"))).unwrap();
        let m = margins(&g).unwrap();
        let cmp = |ours: Option<f64>, key: &str| match (ours, l[key].as_f64()) {
            (Some(a), Some(b)) => assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                "{g}: {key} {a} vs {b}"
            ),
            (None, None) => {}
            (a, _) => panic!("{g}: {key}: ours {a:?}, python-control {}", l[key]),
        };
        cmp(m.gain_margin, "gm");
        cmp(m.phase_crossover_rad_s, "wpc");
        cmp(m.phase_margin_deg, "pm");
        cmp(m.gain_crossover_rad_s, "wgc");
        assert_eq!(
            m.closed_loop_stable,
            l["closed_loop_stable"].as_bool().unwrap(),
            "{g}"
        );
    }
}
