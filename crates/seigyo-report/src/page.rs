//! The report's page: one list of tables and paragraphs from the typed designs
//! ([`seigyo::design::Designed`]), written as Markdown (`report.md`) and as self-contained HTML
//! (`report.html`).

use serde_json::Value;

use seigyo::Tf;
use seigyo::design::{Designed, Extras};

/// A piece of the report.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Block {
    Para(String),
    Heading(String),
    Table(Vec<String>, Vec<Vec<String>>),
}

/// A number to 4 decimals, `inf` when absent or not finite (an infinite margin is `None`, as in the JSON,
/// where a non-finite number is `null`).
fn num(x: Option<f64>) -> String {
    x.filter(|v| v.is_finite())
        .map(|v| format!("{v:.4}"))
        .unwrap_or_else(|| "inf".into())
}

/// A JSON value with its numbers to 6 significant digits (for the report's text).
pub(crate) fn short(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("[{}]", a.iter().map(short).collect::<Vec<_>>().join(", ")),
        Value::Number(n) => n.as_f64().map_or(n.to_string(), crate::text::fmt),
        other => other.to_string(),
    }
}

pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The summary table: one row per design (stability, margins, step metrics, the specification's verdict).
pub(crate) fn summary(designs: &[Designed], with_spec: bool) -> Block {
    let mut rows = Vec::new();
    for d in designs {
        let a = &d.analysis;
        let st = |f: fn(&seigyo::time::StepInfo) -> Option<f64>| {
            a.step
                .as_ref()
                .and_then(f)
                .filter(|x| x.is_finite())
                .map(|x| format!("{x:.4}"))
                .unwrap_or_else(|| "-".into())
        };
        // the margins of an unstable closed loop are no stability margins: marked, the figure kept
        let margin = |x: Option<f64>| {
            if a.margins_meaningful() {
                num(x)
            } else {
                format!("— (unstable: {})", num(x))
            }
        };
        let mut row = vec![
            d.name.clone(),
            d.controller.clone(),
            if a.closed_loop_stable { "yes" } else { "NO" }.into(),
            margin(a.gain_margin_db),
            margin(a.phase_margin_deg),
            st(|s| s.rise_time),
            st(|s| s.settling_time),
            st(|s| s.overshoot_pct),
        ];
        if let Some(sp) = &a.spec {
            let failed: Vec<&str> = sp.iter().filter(|r| !r.met).map(|r| r.name).collect();
            row.push(if failed.is_empty() {
                "all met".into()
            } else {
                format!("not met: {}", failed.join(", "))
            });
        }
        rows.push(row);
    }
    let mut head: Vec<String> = [
        "design",
        "controller",
        "stable",
        "GM (dB)",
        "PM (deg)",
        "rise (s)",
        "settling (s)",
        "overshoot (%)",
    ]
    .iter()
    .map(|x| x.to_string())
    .collect();
    if with_spec {
        head.push("specification".into());
    }
    Block::Table(head, rows)
}

/// The specification in words, with the step definitions it is read with.
pub(crate) fn spec_line(sp: &seigyo::pid::Spec, step: &seigyo::time::StepOptions) -> Block {
    let mut items = Vec::new();
    let mut add = |n: &str, v: Option<f64>, unit: &str| {
        if let Some(v) = v {
            items.push(format!("{n} {v}{unit}"));
        }
    };
    add("overshoot <=", sp.overshoot_pct, " %");
    add("rise time <=", sp.rise_time, " s");
    add("settling time <=", sp.settling_time, " s");
    add("phase margin >=", sp.pm_deg, " deg");
    add("gain margin >=", sp.gm_db, " dB");
    add("Ms <=", sp.ms, "");
    add("|u| <=", sp.u_max, " (rule spec only)");
    Block::Para(format!(
        "Specification: {} (rise {}-{} %, settling band {} %).",
        items.join(", "),
        100.0 * step.rise.0,
        100.0 * step.rise.1,
        100.0 * step.settling_band
    ))
}

/// What the linear model with the exact delay predicts for a design, beside what was observed.
pub(crate) fn predicted(d: &Designed) -> String {
    let a = &d.analysis;
    let mut p = if a.closed_loop_stable {
        let step = a.step.as_ref();
        let fin = |f: fn(&seigyo::time::StepInfo) -> Option<f64>| {
            step.and_then(f).filter(|x| x.is_finite())
        };
        format!(
            "stable; overshoot {} %, settling {} s, delay margin {} s",
            fin(|s| s.overshoot_pct).map_or("-".into(), |x| format!("{x:.1}")),
            fin(|s| s.settling_time).map_or("never".into(), |x| format!("{x:.4}")),
            num(a.delay_margin_s)
        )
    } else {
        let sa = if a.spectral_abscissa.is_finite() {
            a.spectral_abscissa
        } else {
            f64::NAN
        };
        format!("UNSTABLE: rightmost root {sa:.1} 1/s")
    };
    if let Extras::PolePlacement {
        controller_rhp_poles,
        ..
    } = &d.design
    {
        let poles: Vec<String> = controller_rhp_poles
            .iter()
            .filter(|x| x.is_finite())
            .map(|x| format!("{x:.1}"))
            .collect();
        if !controller_rhp_poles.is_empty() {
            p += &format!(
                "; the controller is unstable (pole at +{} 1/s): with a saturating actuator the loop opens and that mode runs away",
                poles.join(", +")
            );
        }
    }
    p
}

/// A design's own warnings, as sentences: its method's (a CDM target not met, a tuning rule's limits, a
/// pole-placement controller with a negative derivative filter or poles in the right half-plane).
pub fn design_warnings(d: &Designed) -> Vec<String> {
    match &d.design {
        Extras::Cdm { warnings, .. } => warnings.iter().map(|w| w.to_string()).collect(),
        Extras::Tune { warnings, .. } => warnings.iter().map(|w| w.to_string()).collect(),
        Extras::PolePlacement { warnings, .. } => warnings.iter().map(|w| w.to_string()).collect(),
        _ => vec![],
    }
}

/// A design's notes for the report ([`design_warnings`] and, for an unstable loop, why its margins are
/// marked); `None` when there are none.
pub(crate) fn design_notes(d: &Designed) -> Option<String> {
    let mut notes = design_warnings(d);
    if !d.analysis.margins_meaningful() {
        notes.push(
            "the closed loop is unstable: its gain and phase margins are crossing figures of L(jw), not stability margins (marked in the table)"
                .into(),
        );
    }
    (!notes.is_empty()).then(|| format!("Notes on '{}': {}.", d.name, notes.join("; ")))
}

/// The tables a design adds below the summary: CDM against the LQ servo, the constraints of a robust
/// rule on the worst plant.
pub(crate) fn design_tables(d: &Designed, blocks: &mut Vec<Block>) {
    match &d.design {
        Extras::Cdm {
            comparison: Some(cmp),
            ..
        } => {
            blocks.push(Block::Heading(format!(
                "CDM against the LQ servo with the same tau ('{}', seed 003 Table 7)",
                d.name
            )));
            let rows = cmp
                .iter()
                .map(|r| {
                    let [a, b] = r.controller_degrees;
                    vec![
                        r.design.to_string(),
                        format!("[{a},{b}]"),
                        num(r.gm_db),
                        num(r.pm_deg),
                        num(r.step.rise_time),
                        num(r.step.overshoot_pct),
                        format!("(1/s)^{} x {}", r.rolloff_order, num(Some(r.rolloff_rad_s))),
                    ]
                })
                .collect();
            blocks.push(Block::Table(
                [
                    "design",
                    "deg Ac, Bc",
                    "GM (dB)",
                    "PM (deg)",
                    "rise (s)",
                    "overshoot (%)",
                    "roll-off",
                ]
                .iter()
                .map(|x| x.to_string())
                .collect(),
                rows,
            ));
        }
        Extras::Tune {
            optimization: Some(o),
            ..
        } if o.constraints.len() > 1 => {
            blocks.push(Block::Heading(format!(
                "'{}': constraints on the worst of {} plant(s)",
                d.name, o.plants
            )));
            let rows = o
                .constraints
                .iter()
                .map(|c| {
                    vec![
                        c.name.to_string(),
                        num(Some(c.limit)),
                        num(c.value),
                        if c.met { "met" } else { "VIOLATED" }.to_string(),
                    ]
                })
                .collect();
            blocks.push(Block::Table(
                vec![
                    "constraint".into(),
                    "limit".into(),
                    "value".into(),
                    "".into(),
                ],
                rows,
            ));
        }
        _ => {}
    }
}

/// The sentence of a figure's data (`sweep`, `roots`, `gain-limits`, `digital`); none for other kinds.
pub(crate) fn sweep_text(sw: &Value) -> Option<String> {
    let num = |v: &Value| num(v.as_f64());
    Some(match sw["kind"].as_str() {
        Some("sweep") => format!(
            "Pole-placement sweep ({}): all gains positive for pole frequencies in {} Hz; asymptote at {} Hz.",
            sw["placement"].as_str().unwrap_or(""),
            short(&sw["admissible_hz"]),
            short(&sw["asymptote_hz"])
        ),
        Some("roots") => format!(
            "Roots of {} = 0: the stability verdict changes at {} = {}.",
            sw["characteristic"].as_str().unwrap_or(""),
            sw["parameter"].as_str().unwrap_or(""),
            short(&sw["stability_boundaries"])
        ),
        Some("gain-limits") => format!(
            "Stabilising P gains of {} against {}: see {} (the intervals are in results.json).",
            sw["plant"].as_str().unwrap_or(""),
            sw["parameter"].as_str().unwrap_or(""),
            sw["file"].as_str().unwrap_or("")
        ),
        Some("digital") => format!(
            "Digital PID '{}' at T = {} s: {}.",
            sw["design"].as_str().unwrap_or(""),
            sw["ts"],
            sw["algorithms"]
                .as_array()
                .map(|a| a
                    .iter()
                    .map(|r| format!(
                        "{} algorithm peak {}, {} saturated samples",
                        r["algorithm"].as_str().unwrap_or(""),
                        num(&r["peak"]),
                        r["saturated_samples"]
                    ))
                    .collect::<Vec<_>>()
                    .join("; "))
                .unwrap_or_default()
        ),
        _ => return None,
    })
}

/// Every block of the report: the file's notes, the summary, the specification, observed against
/// predicted, each design's tables, the figures' sentences.
pub(crate) fn blocks(
    notes: Option<&str>,
    spec: Option<&seigyo::pid::Spec>,
    step: &seigyo::time::StepOptions,
    designs: &[Designed],
    sweeps: &[Value],
) -> Vec<Block> {
    let mut blocks: Vec<Block> = Vec::new();
    if let Some(n) = notes {
        for para in n.split("\n\n").map(str::trim).filter(|p| !p.is_empty()) {
            blocks.push(Block::Para(para.to_string()));
        }
    }
    blocks.push(summary(designs, spec.is_some()));
    if let Some(sp) = spec {
        blocks.push(spec_line(sp, step));
    }
    let observed: Vec<Vec<String>> = designs
        .iter()
        .filter_map(|d| {
            d.observed
                .as_ref()
                .map(|o| vec![d.name.clone(), o.clone(), predicted(d)])
        })
        .collect();
    if !observed.is_empty() {
        blocks.push(Block::Heading("Observed against predicted".into()));
        blocks.push(Block::Table(
            vec![
                "design".into(),
                "observed (seed)".into(),
                "predicted by the linear model, exact delay".into(),
            ],
            observed,
        ));
    }
    for d in designs {
        if let Some(n) = design_notes(d) {
            blocks.push(Block::Para(n));
        }
        design_tables(d, &mut blocks);
    }
    blocks.extend(sweeps.iter().filter_map(sweep_text).map(Block::Para));
    blocks
}

/// The report as Markdown and as HTML: title, plant, the blocks, then the figures (`(file, kind, svg)`;
/// Markdown links them, HTML holds them inline).
pub(crate) fn render(
    title: &str,
    g: &Tf,
    blocks: &[Block],
    figures: &[(String, String, String)],
) -> (String, String) {
    let plant_line = format!("Plant: `{g}` (delays exact in every analysis).");
    let mut md = format!("# {title}\n\n{plant_line}\n\n");
    let mut html = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{t}</title><style>body{{font-family:sans-serif;max-width:1000px;margin:auto;color:#222}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:left}}th{{background:#f3f3f3}}figure{{margin:1em 0}}</style></head><body>\n<h1>{t}</h1>\n<p>Plant: <code>{p}</code> (delays exact in every analysis).</p>\n",
        t = html_escape(title),
        p = html_escape(&g.to_string()),
    );
    for b in blocks {
        match b {
            Block::Para(t) => {
                md += &format!("{t}\n\n");
                html += &format!("<p>{}</p>\n", html_escape(t));
            }
            Block::Heading(t) => {
                md += &format!("## {t}\n\n");
                html += &format!("<h2>{}</h2>\n", html_escape(t));
            }
            Block::Table(head, rows) => {
                let cell = |c: &str| c.replace('|', "\\|");
                md += &format!(
                    "| {} |\n|{}\n",
                    head.iter().map(|h| cell(h)).collect::<Vec<_>>().join(" | "),
                    "---|".repeat(head.len())
                );
                html += "<table><tr>";
                for h in head {
                    html += &format!("<th>{}</th>", html_escape(h));
                }
                html += "</tr>\n";
                for r in rows {
                    md += &format!(
                        "| {} |\n",
                        r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
                    );
                    html += "<tr>";
                    for c in r {
                        html += &format!("<td>{}</td>", html_escape(c));
                    }
                    html += "</tr>\n";
                }
                md += "\n";
                html += "</table>\n";
            }
        }
    }
    for (file, kind, svg) in figures {
        md += &format!("![{kind}]({file})\n\n");
        let body = svg.find("<svg").map(|i| &svg[i..]).unwrap_or(svg);
        html += &format!("<figure>{body}</figure>\n");
    }
    html += "</body></html>\n";
    (md, html)
}

#[cfg(test)]
mod tests;
