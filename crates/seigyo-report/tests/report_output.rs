//! Unit tests of the report crate's presentation: the Markdown and HTML of a built report (their numbers
//! against closed forms and against `results.json`), the generated runtime code (parsed back: its
//! coefficients, its syntax, its transfer function), and the design-file schema errors.
//!
//! Errors are read through `Debug` only, so these tests do not depend on the error type's shape.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo_report::{codegen, design};

/// The loop of every report test: `P` control `K = 2` of `e^{-0.1 s}/(0.1 s + 1)`.
const FILE: &str = r#"title = "Report unit test"
notes = "A note for the report."
[plant]
expr = "exp(-0.1*s)/(0.1*s+1)"
[[design]]
name = "P control K = 2"
method = "pid"
kp = 2.0
[[plot]]
kind = "step"
file = "step"
"#;

/// Margins of `L = 2 e^{-0.1 s}/(0.1 s + 1)` in closed form (by hand). Gain crossover: `|L| = 1` at
/// `0.1 w = sqrt 3`, phase `-atan(sqrt 3) - sqrt 3 rad`, so `PM = 120 deg - sqrt(3) rad`. Phase crossover
/// `w u`: `atan(0.1 w) + 0.1 w = pi`, solved by bisection; `GM = sqrt(1 + (0.1 w)^2)/2`.
fn closed_form_margins() -> (f64, f64) {
    let pm = 120.0 - 3f64.sqrt().to_degrees();
    let (mut a, mut b) = (1.0f64, 3.0f64); // in x = 0.1 w: atan(1) + 1 < pi < atan(3) + 3
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if m.atan() + m < std::f64::consts::PI {
            a = m
        } else {
            b = m
        }
    }
    let x = 0.5 * (a + b);
    let gm_db = 20.0 * ((1.0 + x * x).sqrt() / 2.0).log10();
    (gm_db, pm)
}

fn report() -> design::Report {
    design::build(FILE, "test.toml").unwrap_or_else(|e| panic!("{e:?}"))
}

/// The cells of the first table row that starts with `| name |`.
fn table_row(md: &str, name: &str) -> Vec<String> {
    let line = md
        .lines()
        .find(|l| l.starts_with(&format!("| {name} |")))
        .unwrap_or_else(|| panic!("no row for {name} in\n{md}"));
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

/// Markdown: title, plant, notes, the summary table with the closed-form margins (the table prints 4
/// decimals: tolerance 5e-5), the same numbers as `results.json`, and a link to the figure.
#[test]
fn markdown_holds_the_results() {
    let r = report();
    let md = &r.markdown;
    assert!(md.starts_with("# Report unit test\n"), "{md}");
    assert!(md.contains("exp(-0.1*s)/(0.1*s + 1)"), "{md}");
    assert!(md.contains("A note for the report."), "{md}");
    assert!(
        md.contains("| design | controller | stable | GM (dB) | PM (deg) |"),
        "{md}"
    );
    let row = table_row(md, "P control K = 2");
    assert_eq!(row[2], "yes");
    let (gm_db, pm) = closed_form_margins();
    let gm_md: f64 = row[3].parse().unwrap();
    let pm_md: f64 = row[4].parse().unwrap();
    assert!((gm_md - gm_db).abs() < 5e-5, "GM {gm_md} vs {gm_db}");
    assert!((pm_md - pm).abs() < 5e-5, "PM {pm_md} vs {pm}");
    let d = &r.results["designs"][0];
    assert!((d["gain_margin_db"].as_f64().unwrap() - gm_db).abs() < 1e-9);
    assert!((d["phase_margin_deg"].as_f64().unwrap() - pm).abs() < 1e-9);
    assert_eq!(d["closed_loop_stable"], true);
    // the step metrics of the table are those of results.json, rounded
    let step = &d["step"];
    for (cell, key) in [(5, "rise_time"), (6, "settling_time"), (7, "overshoot_pct")] {
        let shown: f64 = row[cell].parse().unwrap();
        let json = step[key].as_f64().unwrap();
        assert!(
            (shown - json).abs() <= 5e-5 * json.abs().max(1.0),
            "{key}: {shown} vs {json}"
        );
    }
    // the figure is written beside report.md and referenced from it
    assert_eq!(r.figures.len(), 1);
    let (file, kind, svg) = &r.figures[0];
    assert_eq!(kind, "step");
    assert!(svg.contains("<svg"), "{}", &svg[..80.min(svg.len())]);
    assert!(md.contains(file.as_str()), "{file} not referenced in\n{md}");
}

/// HTML: one self-contained document (the figure inline, nothing loaded from elsewhere) with the same
/// title, plant, notes and numbers as the Markdown.
#[test]
fn html_is_self_contained_with_the_same_numbers() {
    let r = report();
    let h = &r.html;
    let lower = h.to_lowercase();
    assert!(
        lower.trim_start().starts_with("<!doctype html"),
        "{}",
        &h[..80.min(h.len())]
    );
    assert!(lower.trim_end().ends_with("</html>"));
    assert!(h.contains("Report unit test") && h.contains("A note for the report."));
    assert!(h.contains("<svg"), "figure not inline");
    for attr in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "<link ",
        "<script src",
    ] {
        assert!(!lower.contains(attr), "external resource {attr:?}");
    }
    let row = table_row(&r.markdown, "P control K = 2");
    for cell in &row[2..5] {
        assert!(h.contains(cell.as_str()), "{cell} missing from the HTML");
    }
    // balanced table markup
    assert_eq!(
        lower.matches("<table").count(),
        lower.matches("</table>").count()
    );
    assert_eq!(lower.matches("<tr").count(), lower.matches("</tr>").count());
}

/// The numbers in a Rust snippet: every `LITERAL_f32`/`_f64` token, in order.
fn literals(src: &str, scalar: &str) -> Vec<f64> {
    let suffix = format!("_{scalar}");
    src.split(|c: char| {
        !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+' || c == '_')
    })
    .filter_map(|tok| tok.strip_suffix(suffix.as_str()))
    .map(|num| num.parse::<f64>().unwrap_or_else(|e| panic!("{num}: {e}")))
    .collect()
}

/// `rustfmt` parses the snippet (a syntax check without a compiler run; `rustfmt` ships with every rustup
/// toolchain — the test fails, it does not pass, if it is missing).
fn parses_as_rust(src: &str) {
    use std::io::Write;
    let mut child = std::process::Command::new("rustfmt")
        .args(["--edition", "2021", "--emit", "stdout"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("rustfmt (rustup component add rustfmt) is needed to check the generated syntax");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(src.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "not valid Rust:\n{src}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The PID snippet: valid Rust, and its literals are K, Ti, Td, Ts (then N and the limits) exactly, in
/// both scalars (f32 literals are the f64 values printed with `{:e}`: parsed back, equal to 1 ulp of f64).
#[test]
fn pid_snippet_holds_the_coefficients() {
    let (k, ti, td, ts, n) = (1.25, 0.8, 0.05, 0.01, 8.0);
    for sc in ["f64", "f32"] {
        let g = codegen::pid(k, ti, td, Some(n), ts, "position", Some((-2.0, 3.5)), sc).unwrap();
        parses_as_rust(&g.snippet);
        assert!(
            g.snippet.contains(&format!("PositionPid<{sc}>")),
            "{}",
            g.snippet
        );
        assert_eq!(
            literals(&g.snippet, sc),
            vec![k, ti, td, ts, n, -2.0, 3.5],
            "{}",
            g.snippet
        );
        assert_eq!(g.data["k"], k);
        assert_eq!(g.data["scalar"], sc);
    }
    let v = codegen::pid(2.0, f64::INFINITY, 0.0, None, 0.1, "position", None, "f64").unwrap();
    parses_as_rust(&v.snippet);
    assert!(v.snippet.contains("None"), "no integral action: Ti = None");
    assert!(v.data["ti"].is_null());
    let v = codegen::pid(2.0, 1.0, 0.0, None, 0.1, "velocity", None, "f64").unwrap();
    parses_as_rust(&v.snippet);
    assert!(v.snippet.contains("VelocityPid"));
}

/// The state-space snippet realises H(z): its literals, read back as A (row by row), B, C, D, give
/// `C (zI - A)^-1 B + D = num(z)/den(z)` at test points (2 states, solved by Cramer's rule), to 1e-12.
/// `H(z) = (0.5 z^2 - 0.2 z + 0.1)/(z^2 - 1.2 z + 0.35)` (poles 0.5 and 0.7).
#[test]
fn state_space_snippet_realises_the_transfer_function() {
    use seigyo::C64;
    let h = seigyo::discrete::DiscreteTf::new(
        seigyo::Poly::new([0.5, -0.2, 0.1]),
        seigyo::Poly::new([1.0, -1.2, 0.35]),
        0.01,
    )
    .unwrap();
    let g = codegen::state_space(&h, "f64").unwrap();
    parses_as_rust(&g.snippet);
    assert!(
        g.snippet.contains("StateSpaceController<f64, 2>"),
        "{}",
        g.snippet
    );
    let x = literals(&g.snippet, "f64");
    assert_eq!(x.len(), 4 + 2 + 2 + 1, "{}", g.snippet);
    let (a, b, c, d) = (
        [[x[0], x[1]], [x[2], x[3]]],
        [x[4], x[5]],
        [x[6], x[7]],
        x[8],
    );
    for z in [C64::new(0.3, 0.9), C64::new(-1.5, 0.2), C64::new(2.0, 0.0)] {
        // (zI - A)^-1 B by Cramer's rule
        let m = [
            [z - a[0][0], C64::from(-a[0][1])],
            [C64::from(-a[1][0]), z - a[1][1]],
        ];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let v0 = (m[1][1] * b[0] - m[0][1] * b[1]) / det;
        let v1 = (m[0][0] * b[1] - m[1][0] * b[0]) / det;
        let ours = v0 * c[0] + v1 * c[1] + d;
        let want = (0.5 * z * z - 0.2 * z + 0.1) / (z * z - 1.2 * z + 0.35);
        assert!(
            (ours - want).norm() < 1e-12 * want.norm(),
            "{z}: {ours} vs {want}"
        );
    }
    // coefficients an f32 cannot hold are refused, with the coefficient named
    let big = seigyo::discrete::DiscreteTf::new(
        seigyo::Poly::new([1e39]),
        seigyo::Poly::new([1.0, -0.5]),
        0.01,
    )
    .unwrap();
    let e = format!("{:?}", codegen::state_space(&big, "f32").unwrap_err());
    assert!(e.contains("f32") && e.contains("1e39"), "{e}");
    let e = format!("{:?}", codegen::state_space(&h, "f16").unwrap_err());
    assert!(e.contains("f16"), "{e}");
}

/// Schema errors of a design file: refused with a message that names the key or value (issue 13 item 13).
#[test]
fn schema_errors_name_the_problem() {
    let plant = "[plant]\nexpr = \"exp(-0.1*s)/(0.1*s+1)\"\n";
    for (body, says) in [
        (
            "[[design]]\nname = \"a\"\nmethod = \"magic\"\n",
            "unknown method 'magic'",
        ),
        (
            "[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = nan\n",
            "kp must be finite",
        ),
        (
            "[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\ncolour = 3\n",
            "unknown field `colour`",
        ),
        (
            "[[design]]\nname = \"a\"\nmethod = \"pole-placement\"\n",
            "needs `pole_hz`",
        ),
        (
            "[[design]]\nname = \"a\"\nmethod = \"pid\"\nkp = 1.0\n[[plot]]\nkind = \"step\"\nfile = \"x\"\n[[plot]]\nkind = \"bode\"\nfile = \"x\"\n",
            "two plots write the file 'x.svg'",
        ),
        ("[[design]\nname = \"a\"\n", "line 3, column 10"),
    ] {
        let text = format!("{plant}{body}");
        let e = match design::build(&text, "test.toml") {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => format!("{e:?}"),
        };
        assert!(e.contains(says), "{body}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let huge = format!("{plant}# {}\n", "x".repeat(5 << 20));
    let e = format!(
        "{:?}",
        design::build(&huge, "test.toml").map(|_| ()).unwrap_err()
    );
    assert!(e.contains("4 MiB"), "{e}");
}

/// The numbers among an SVG's texts.
fn svg_numbers(svg: &str) -> Vec<f64> {
    svg.split("<text")
        .skip(1)
        .filter_map(|p| p.split_once('>'))
        .filter_map(|(_, rest)| rest.split("</text>").next())
        .filter_map(|t| t.trim().parse::<f64>().ok())
        .collect()
}

fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|p| p.split_once('>'))
        .filter_map(|(_, rest)| rest.split("</text>").next())
        .map(|t| t.trim().to_string())
        .collect()
}

/// Issue 18 item 6: step figures span their responses, not the slowest root's horizon. The PI
/// `(100 s + 10)/s` on `1/(s + 1)` closes `s^2 + 101 s + 10` (roots -100.9 and -0.0991) with the zero
/// -0.1 almost on the slow root (its residue in the step is 0.9 %, inside the 2 % band): the reference
/// step settles within 0.1 s while `7/0.0991 = 71 s` is its simulated horizon; the disturbance step
/// `s/((s + 1)(s^2 + 101 s + 10))` keeps the slow root and recovers over tens of seconds. Each figure's time axis ends near 1.5 times its own settling time. The
/// disturbance panel marks its largest deviation and its recovery, not the reference's "peak" and
/// "settled"; the root map shows the imaginary axis.
#[test]
fn step_figures_span_their_responses() {
    let file = r#"[plant]
expr = "1/(s+1)"
[[design]]
name = "PI"
method = "pid"
kp = 100.0
ki = 10.0
[[plot]]
kind = "step"
file = "step"
[[plot]]
kind = "disturbance"
file = "dist"
[[plot]]
kind = "pzmap"
file = "roots"
"#;
    let r = design::build(file, "t.toml").unwrap_or_else(|e| panic!("{e:?}"));
    let d = &r.results["designs"][0]["step"];
    let (ts, h) = (
        d["settling_time"].as_f64().unwrap(),
        d["horizon_s"].as_f64().unwrap(),
    );
    assert!(ts < 0.1 && h > 50.0, "{ts} {h}");
    let svg = |name: &str| &r.figures.iter().find(|f| f.0 == name).unwrap().2;
    let step_max = svg_numbers(svg("step.svg")).into_iter().fold(0.0, f64::max);
    assert!(
        step_max < 3.0 * ts.max(0.5),
        "the step's time axis reaches {step_max} s"
    );
    let dist = svg("dist.svg");
    let dist_max = svg_numbers(dist).into_iter().fold(0.0, f64::max);
    assert!(
        dist_max > 10.0 && dist_max < h,
        "the disturbance's time axis reaches {dist_max} s"
    );
    let texts = svg_texts(dist);
    assert!(
        texts.iter().any(|t| t.starts_with("largest deviation ")),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t.starts_with("recovered ")),
        "{texts:?}"
    );
    assert!(
        !texts
            .iter()
            .any(|t| t.starts_with("peak ") || t.starts_with("settled ")),
        "{texts:?}"
    );
    // the root map: both roots and the imaginary axis (0 among the real-part labels, past the roots)
    let roots = svg_numbers(svg("roots.svg"));
    assert!(
        roots.iter().any(|x| *x >= 0.0) && roots.iter().any(|x| *x <= -100.0),
        "{roots:?}"
    );
}
