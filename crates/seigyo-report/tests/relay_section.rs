//! The design file's `[relay]` section (issue 17): the report's limit cycle against the closed forms of a
//! first-order-plus-delay plant under an ideal relay and a relay with hysteresis, the exact ultimate point
//! against its own bisection, the rules from the estimates, `use` making a design, a plant from data, the
//! files written, and every mistake in the section refused with its key named.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo_report::design;
use serde_json::Value;

/// `K e^{-Ls}/(Ts + 1)` with `K = 2`, `L = 0.05`, `T = 0.1`.
const K: f64 = 2.0;
const L: f64 = 0.05;
const T: f64 = 0.1;
const PLANT: &str = "[plant]\nexpr = \"2*exp(-0.05*s)/(0.1*s+1)\"\n";

/// The limit cycle's amplitude and period to this (absolute) tolerance: the core measures at steps of at
/// most period/256 and locates the switches as events; the cycle of this plant is exact after the first
/// switch, so what remains is rounding in the event location and the dense output (the errors measured:
/// 3e-14 and 3e-15 s for the ideal relay, 1.4e-13 and 5e-16 s with hysteresis).
const CYCLE_TOL: f64 = 1e-11;

fn build(body: &str) -> Result<design::Report, design::DesignError> {
    design::build(&format!("{PLANT}{body}"), "relay_test.toml")
}

fn relay(body: &str) -> Value {
    build(body).unwrap_or_else(|e| panic!("{e:?}")).results["relay"].clone()
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64()
        .unwrap_or_else(|| panic!("no number '{k}' in {v}"))
}

/// The phase crossover of `K e^{-Ls}/(Ts + 1)`: `atan(w T) + w L = pi`, by bisection; `(Ku, Tu)`.
fn exact_ultimate_point() -> (f64, f64) {
    let (mut a, mut b) = (1e-9, std::f64::consts::PI / L);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (m * T).atan() + m * L < std::f64::consts::PI {
            a = m
        } else {
            b = m
        }
    }
    let w = 0.5 * (a + b);
    (
        (1.0 + (w * T).powi(2)).sqrt() / K,
        std::f64::consts::TAU / w,
    )
}

/// Ideal relay, `d = 0.5`: amplitude `K d (1 - e^{-L/T})`, half-period `L + T ln(2 - e^{-L/T})` (Åström &
/// Hägglund; derived in `seigyo::ident::relay`), to [`CYCLE_TOL`]; the describing function's `Ku` from that
/// amplitude; the exact ultimate point and the errors against it; the report's table with the same numbers.
#[test]
fn ideal_relay_on_fopdt_matches_the_closed_forms() {
    let d = 0.5;
    let rep = build("[relay]\namplitude = 0.5\n").unwrap_or_else(|e| panic!("{e:?}"));
    let r = &rep.results["relay"];
    let e = (-L / T).exp();
    let amp = K * d * (1.0 - e);
    let half = L + T * (2.0 - e).ln();
    assert!((num(r, "amplitude") - amp).abs() < CYCLE_TOL, "{r}");
    assert!((num(r, "period_s") - 2.0 * half).abs() < CYCLE_TOL, "{r}");
    assert!((num(r, "on_time_s") - half).abs() < CYCLE_TOL, "{r}");
    assert!((num(r, "y_max") - amp).abs() < CYCLE_TOL && (num(r, "y_min") + amp).abs() < CYCLE_TOL);
    assert_eq!(num(r, "tu_s"), num(r, "period_s"));
    // the describing function: 4 d/(pi a)
    let ku_df = 4.0 * d / (std::f64::consts::PI * num(r, "amplitude"));
    assert!((num(r, "ku_describing_function") - ku_df).abs() < 1e-12 * ku_df);
    // the exact ultimate point (the plant's gain margin and phase crossover) and the errors against it
    let (ku, tu) = exact_ultimate_point();
    let x = &r["exact"];
    assert!((num(x, "ku") - ku).abs() < 1e-8 * ku, "{x} vs {ku}");
    assert!((num(x, "tu_s") - tu).abs() < 1e-8 * tu, "{x} vs {tu}");
    let b = &r["bias_pct"];
    let pct = |est: f64, ex: f64| 100.0 * (est / ex - 1.0);
    assert!((num(b, "tu_pct") - pct(num(r, "tu_s"), tu)).abs() < 1e-6);
    assert!((num(b, "ku_pct") - pct(num(r, "ku"), ku)).abs() < 1e-6);
    assert!((num(b, "ku_describing_function_pct") - pct(ku_df, ku)).abs() < 1e-6);
    // the describing function is biased low on this plant; the refined Ku within a few %
    assert!(num(b, "ku_describing_function_pct") < -5.0, "{b}");
    assert!(num(b, "ku_pct").abs() < 5.0, "{b}");
    // the rules: every family by default, from the refined Ku and the measured Tu (ZN PID: 0.6 Ku, Tu/2,
    // Tu/8), each closed loop checked on the plant
    let rules = r["rules"].as_array().unwrap();
    assert_eq!(rules.len(), 7, "{r}");
    let zn = rules
        .iter()
        .find(|t| t["rule"].as_str().unwrap().starts_with("Ziegler") && t["form"] == "pid")
        .unwrap();
    let (ku_r, tu_r) = (num(r, "ku"), num(r, "tu_s"));
    assert!((num(zn, "kp") - 0.6 * ku_r).abs() < 1e-12);
    assert!((num(zn, "ti_s") - 0.5 * tu_r).abs() < 1e-12);
    assert!((num(zn, "td_s") - 0.125 * tu_r).abs() < 1e-12);
    assert!((num(&zn["pid"], "ki") - 0.6 * ku_r / (0.5 * tu_r)).abs() < 1e-9);
    assert!(
        rules
            .iter()
            .all(|t| t["closed_loop"]["stable"].is_boolean())
    );
    // the options it ran with, the record's file, no design without `use`
    assert_eq!(r["options"]["amplitude"], 0.5);
    assert_eq!(r["file"], "relay.csv");
    assert!(r["design"].is_null() && r.get("record").is_none());
    // the report: the section and its table hold the same numbers (6 decimals)
    let md = &rep.markdown;
    assert!(md.contains("## Relay autotuning"), "{md}");
    let row = |name: &str| -> Vec<String> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no row {name} in\n{md}"));
        line.trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let p = row("period P = Tu (s)");
    assert!(
        (p[1].parse::<f64>().unwrap() - 2.0 * half).abs() < 5e-7,
        "{p:?}"
    );
    assert!((p[2].parse::<f64>().unwrap() - tu).abs() < 5e-7, "{p:?}");
    let a = row("amplitude a");
    assert!((a[1].parse::<f64>().unwrap() - amp).abs() < 5e-7, "{a:?}");
    let kx = row("Ku, refined (fundamental)");
    assert!((kx[2].parse::<f64>().unwrap() - ku).abs() < 5e-7, "{kx:?}");
    let w = row("omega = 2 pi/P (rad/s)");
    assert!((w[2].parse::<f64>().unwrap() - std::f64::consts::TAU / tu).abs() < 5e-7);
    assert!(md.contains("| Ziegler-Nichols ultimate sensitivity (1942) | PID | zn-pid |"));
    assert!(rep.html.contains("<h2>Relay autotuning</h2>"));
}

/// Hysteresis `eps`: amplitude `Kd (1 - e^{-L/T}) + eps e^{-L/T}`, half-period
/// `L + T ln(2Kd/(Kd - eps) - e^{-L/T})`, to [`CYCLE_TOL`]; the describing function
/// `4d/(pi sqrt(a^2 - eps^2))`.
#[test]
fn relay_with_hysteresis_matches_the_closed_forms() {
    let (d, eps) = (1.0, 0.2);
    let r = relay("[relay]\namplitude = 1.0\nhysteresis = 0.2\n");
    let e = (-L / T).exp();
    let kd = K * d;
    let amp = kd * (1.0 - e) + eps * e;
    let half = L + T * (2.0 * kd / (kd - eps) - e).ln();
    assert!((num(&r, "amplitude") - amp).abs() < CYCLE_TOL, "{r}");
    assert!((num(&r, "period_s") - 2.0 * half).abs() < CYCLE_TOL, "{r}");
    let a = num(&r, "amplitude");
    let ku_df = 4.0 * d / (std::f64::consts::PI * (a * a - eps * eps).sqrt());
    assert!((num(&r, "ku_describing_function") - ku_df).abs() < 1e-12 * ku_df);
}

/// `rules` keeps the families named; `use` makes that rule's controller a design of the file, analysed as
/// every design (its gains the rule's parallel gains).
#[test]
fn rules_and_use() {
    let rep = build("[relay]\nrules = [\"zn\", \"amigo\"]\nuse = \"amigo-pi\"\n")
        .unwrap_or_else(|e| panic!("{e:?}"));
    let r = &rep.results["relay"];
    let rules = r["rules"].as_array().unwrap();
    assert_eq!(rules.len(), 5, "{r}");
    assert!(
        rules
            .iter()
            .all(|t| !t["rule"].as_str().unwrap().starts_with("Tyreus")),
        "{r}"
    );
    assert_eq!(r["design"], "relay amigo-pi");
    let designs = rep.results["designs"].as_array().unwrap();
    let d = designs
        .iter()
        .find(|d| d["name"] == "relay amigo-pi")
        .unwrap();
    let pi = rules
        .iter()
        .find(|t| t["rule"].as_str().unwrap().starts_with("AMIGO") && t["form"] == "pi")
        .unwrap();
    assert!((num(&d["design"], "kp") - num(&pi["pid"], "kp")).abs() < 1e-15);
    assert!((num(&d["design"], "ki") - num(&pi["pid"], "ki")).abs() < 1e-15);
    assert_eq!(
        d["closed_loop_stable"], pi["closed_loop"]["stable"],
        "{d}\n{pi}"
    );
    assert!(rep.markdown.contains("| relay amigo-pi |"));
    // the design may be plotted by name
    build("[relay]\nuse = \"zn-pid\"\n[[plot]]\nkind = \"step\"\nfile = \"s\"\ndesigns = [\"relay zn-pid\"]\n")
        .unwrap_or_else(|e| panic!("{e:?}"));
}

/// The files: `relay.svg` (added when no plot asks for it), `relay.csv` (the whole run), linked from the
/// report; a `[[plot]] kind = "relay"` takes its title and size.
#[test]
fn figure_and_record_are_written() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("relay-section-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let file = out.join("relay.toml");
    std::fs::write(
        &file,
        format!("{PLANT}[relay]\nhysteresis = 0.1\nbias = 0.2\n"),
    )
    .unwrap();
    let (results, _) = design::run(&file, &out.join("report")).unwrap_or_else(|e| panic!("{e:?}"));
    let dir = out.join("report");
    assert_eq!(results["figures"], serde_json::json!(["relay.svg"]));
    let svg = std::fs::read_to_string(dir.join("relay.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("time (s)") && !svg.contains("NaN"));
    assert!(svg.contains("relay output u") && svg.contains("plant output y"));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("![relay](relay.svg)") && md.contains("`relay.csv`"),
        "{md}"
    );
    let csv = std::fs::read_to_string(dir.join("relay.csv")).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(lines.next(), Some("t,u,y"));
    assert_eq!(lines.count(), 4001);
    // the biased relay's output is bias +- d
    let r = &results["relay"];
    assert!(csv.contains(",1.2,") && csv.contains(",-0.8,"));
    // a biased cycle gives the static gain from its means: K
    assert!((num(r, "static_gain") - K).abs() < 1e-3, "{r}");
    // a plot of kind relay: its own title and size, no second figure added
    let rep = build(
        "[relay]\n[[plot]]\nkind = \"relay\"\nfile = \"cycle\"\ntitle = \"The cycle\"\nsize = [800, 600]\n",
    )
    .unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(rep.figures.len(), 1);
    assert_eq!(rep.figures[0].0, "cycle.svg");
    assert!(rep.figures[0].2.contains("The cycle"));
}

/// A plant from data: the experiment runs on the fitted model (seed 000's record, `K e^{-tau s}`): the cycle
/// of a pure delay under an ideal relay is a square wave of period `2 tau` (the output follows each switch of the
/// relay `tau` later, and the relay switches back at once) and amplitude `K d`.
#[test]
fn plant_from_data_uses_the_fitted_model() {
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let text = "[plant]\ndata = \"data/seed000_valve_multisine.csv\"\ninput = \"r\"\noutput = \"y\"\n\
                form = \"k-delay\"\nperiod_samples = 2000\nskip_periods = 1\n[relay]\namplitude = 0.1\n";
    let rep = design::build(text, &examples.join("relay.toml").to_string_lossy())
        .unwrap_or_else(|e| panic!("{e:?}"));
    let fit = &rep.results["identification"]["fit"]["parameters"];
    let p = |n: &str| {
        fit.as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == n)
            .map(|p| num(p, "value"))
            .unwrap_or_else(|| panic!("no {n} in {fit}"))
    };
    let r = &rep.results["relay"];
    let tau = p("tau_s");
    assert!((num(r, "period_s") - 2.0 * tau).abs() < 1e-8, "{r}");
    assert!((num(r, "amplitude") - p("k") * 0.1).abs() < 1e-8, "{r}");
    assert!((num(&r["exact"], "tu_s") - 2.0 * tau).abs() < 1e-8, "{r}");
}

/// Every mistake in `[relay]` is refused as the file's mistake (exit 2) with its key named; a loop that
/// cannot oscillate is a computation without an answer (exit 1).
#[test]
fn mistakes_name_the_key() {
    for (body, says) in [
        ("[relay]\namplitude = -1.0\n", "amplitude"),
        ("[relay]\namplitude = 0.0\n", "amplitude"),
        ("[relay]\namplitude = nan\n", "amplitude"),
        ("[relay]\namplitude = \"one\"\n", "amplitude"),
        ("[relay]\nhysteresis = -0.1\n", "hysteresis"),
        ("[relay]\nbias = 1.0\n", "bias"),
        ("[relay]\nperiods = 0\n", "periods"),
        ("[relay]\nperiods = -2\n", "periods"),
        ("[relay]\nsettle_rtol = 1.5\n", "settle_rtol"),
        ("[relay]\nmax_time_s = -3.0\n", "max_time_s"),
        ("[relay]\nrecord_points = 1\n", "record_points"),
        ("[relay]\ncolour = 3\n", "unknown field `colour`"),
        ("[relay]\namplitud = 1.0\n", "unknown field `amplitud`"),
        ("[relay]\nrules = [\"magic\"]\n", "unknown variant `magic`"),
        ("[relay]\nrules = []\n", "rules"),
        (
            "[relay]\nuse = \"amigo-pd\"\n",
            "unknown variant `amigo-pd`",
        ),
        (
            "[relay]\nrules = [\"zn\"]\nuse = \"amigo-pid\"\n",
            "use = \"amigo-pid\"",
        ),
        (
            "[relay]\nuse = \"zn-pid\"\n[[design]]\nname = \"relay zn-pid\"\nmethod = \"pid\"\nkp = 1.0\n",
            "two designs are named 'relay zn-pid'",
        ),
        (
            "[[plot]]\nkind = \"relay\"\nfile = \"r\"\n",
            "plot kind relay needs a [relay] section",
        ),
    ] {
        let e = match build(body) {
            Ok(_) => panic!("accepted:\n{body}"),
            Err(e) => e,
        };
        assert!(e.is_input(), "{body}: {e:?}");
        assert!(e.message().contains(says), "{body}: {}", e.message());
        assert!(e.message().contains("relay_test.toml"), "{}", e.message());
    }
    // no plant to run on
    let e = design::build("[relay]\namplitude = 1.0\n", "relay_test.toml").unwrap_err();
    assert!(
        e.is_input() && e.message().contains("[relay] needs a [plant]"),
        "{e:?}"
    );
    // a negative plant gain: the relay in negative feedback does not oscillate (the file's mistake)
    let e = design::build(
        "[plant]\nexpr = \"-exp(-0.1*s)/(s+1)\"\n[relay]\n",
        "relay_test.toml",
    )
    .unwrap_err();
    assert!(e.is_input() && e.message().contains("[relay]"), "{e:?}");
    // hysteresis the output cannot swing past (K d = 2): no cycle, a computation without an answer
    let e = build("[relay]\nhysteresis = 3.0\n").unwrap_err();
    assert!(!e.is_input(), "{e:?}");
    assert!(
        e.message().contains("[relay]") && e.message().contains("no settled limit cycle"),
        "{e:?}"
    );
}
