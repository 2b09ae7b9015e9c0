use super::*;
use seigyo::design::{Context, Method, PidParams};

fn p_design(kp: f64) -> Designed {
    let g = seigyo::expr::parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    let m = Method::Pid(PidParams {
        kp: Some(kp),
        ..Default::default()
    });
    m.design("p", &Context::new(&g)).unwrap()
}

/// The phase crossover of `e^{-0.1 s}/(0.1 s + 1)` by bisection on `x + atan x = pi` (`x = 0.1 w`),
/// independent of the core's margins: the ultimate gain is `sqrt(1 + x^2)`.
fn ultimate_gain() -> f64 {
    let (mut lo, mut hi) = (0.0f64, 10.0f64);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m + m.atan() < std::f64::consts::PI {
            lo = m
        } else {
            hi = m
        }
    }
    (1.0 + lo * lo).sqrt()
}

/// The summary row reads the typed analysis: a P controller `kp = 1` on `e^{-0.1 s}/(0.1 s + 1)` is
/// stable with the gain margin `20 log10(Ku / 1)` (Ku = 2.2618 by bisection), and the row shows it to the
/// table's 4 decimals; the step's final value is `kp G(0)/(1 + kp G(0)) = 1/2`, which the row does not show.
#[test]
fn summary_row_from_the_typed_design() {
    let d = p_design(1.0);
    let Block::Table(head, rows) = summary(std::slice::from_ref(&d), false) else {
        panic!("not a table")
    };
    assert_eq!(head.len(), 8);
    assert_eq!(rows[0][0], "p");
    assert_eq!(rows[0][1], d.controller);
    assert_eq!(rows[0][2], "yes");
    let gm = 20.0 * ultimate_gain().log10();
    assert_eq!(rows[0][3], format!("{gm:.4}"));
    // no spec column without a spec
    assert_eq!(rows[0].len(), 8);
}

/// Above the ultimate gain (kp = 3 > 2.2618) the loop is unstable: the predicted column says so and
/// gives the rightmost root's real part, which is positive.
#[test]
fn predicted_for_an_unstable_loop() {
    let d = p_design(3.0);
    let p = predicted(&d);
    assert!(p.starts_with("UNSTABLE: rightmost root "), "{p}");
    let re: f64 = p
        .trim_start_matches("UNSTABLE: rightmost root ")
        .trim_end_matches(" 1/s")
        .parse()
        .unwrap();
    assert!(re > 0.0, "{p}");
    let d = p_design(1.0);
    assert!(predicted(&d).starts_with("stable; overshoot "));
}

/// Markdown cells escape `|`; HTML escapes `<`, `>` and `&`; figures are linked in Markdown and inline
/// (from `<svg`) in HTML.
#[test]
fn render_escapes_and_links() {
    let g = seigyo::expr::parse("1/(s+1)").unwrap();
    let blocks = vec![
        Block::Heading("a & b".into()),
        Block::Table(vec!["x|y".into()], vec![vec!["<1>".into()]]),
    ];
    let figs = vec![(
        "f.svg".to_string(),
        "step".to_string(),
        "<?xml?><svg>z</svg>".to_string(),
    )];
    let (md, html) = render("T", &g, &blocks, &figs);
    assert!(md.contains("## a & b\n"), "{md}");
    assert!(md.contains("| x\\|y |\n|---|\n| <1> |\n"), "{md}");
    assert!(md.contains("![step](f.svg)"), "{md}");
    assert!(html.contains("<h2>a &amp; b</h2>"), "{html}");
    assert!(html.contains("<td>&lt;1&gt;</td>"), "{html}");
    assert!(html.contains("<figure><svg>z</svg></figure>"), "{html}");
    assert!(!html.contains("<?xml?>"));
}

/// `num` writes an absent or infinite number as `inf` (an infinite margin), others to 4 decimals;
/// `short` writes numbers to 6 significant digits; an unknown figure kind has no sentence.
#[test]
fn number_helpers() {
    assert_eq!(num(None), "inf");
    assert_eq!(num(Some(f64::INFINITY)), "inf");
    assert_eq!(num(Some(1.23456)), "1.2346");
    assert_eq!(short(&serde_json::json!([1.0, 2.5])), "[1, 2.5]");
    assert_eq!(sweep_text(&serde_json::json!({"kind": "step"})), None);
}

/// Issue 18 item 7: the margins of an unstable loop are marked as not meaningful (the figure kept), and
/// the design's notes say why; a stable loop's margins are plain numbers.
#[test]
fn unstable_margins_are_marked() {
    let d = p_design(3.0);
    let Block::Table(_, rows) = summary(std::slice::from_ref(&d), false) else {
        panic!("not a table")
    };
    assert_eq!(rows[0][2], "NO");
    let gm = 20.0 * (ultimate_gain() / 3.0).log10();
    assert_eq!(rows[0][3], format!("— (unstable: {gm:.4})"));
    assert!(rows[0][4].starts_with("— (unstable: "), "{}", rows[0][4]);
    let n = design_notes(&d).unwrap();
    assert!(n.contains("not stability margins"), "{n}");
    let ok = p_design(1.0);
    assert!(design_notes(&ok).is_none());
    let Block::Table(_, rows) = summary(std::slice::from_ref(&ok), false) else {
        panic!()
    };
    assert!(!rows[0][3].contains("unstable"));
}
