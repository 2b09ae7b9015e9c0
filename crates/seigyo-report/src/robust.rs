//! The robust-control design files: `seigyo pidq FILE.toml` ([`seigyo::robust::PidqSpec`]) and
//! `seigyo hinfsyn FILE.toml` ([`seigyo::robust::HinfSpec`]). The core designs; this module reads the
//! file, writes `results.json` and the figures (SVG and PNG: controller gains as in seed 001 Figs. 33–34, the
//! closed-loop largest singular value against γ) when an output directory is given, and says what was
//! found in a few lines.

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use seigyo::robust::{
    HinfDesign, HinfSpec, LoopOut, PidqDesign, PidqSpec, hinf_design, pidq_design,
};
use seigyo_plot::{Figure, LegendAt, Line, Panel, render_png, render_svg};

use crate::design::{DesignError, MAX_FILE_BYTES};
use crate::text::fmt;

/// Reads a design file of at most [`MAX_FILE_BYTES`] as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String, DesignError> {
    use std::io::Read;
    let file = std::fs::File::open(path)
        .map_err(|x| DesignError::Input(format!("cannot read {}: {x}", path.display())))?;
    let mut bytes = Vec::new();
    // a design file is text of a few kB; a pipe or /dev/zero has no length to check beforehand
    file.take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|x| DesignError::Input(format!("cannot read {}: {x}", path.display())))?;
    if bytes.len() > MAX_FILE_BYTES {
        return Err(DesignError::Input(format!(
            "{}: larger than 4 MiB (the most a design file may be)",
            path.display()
        )));
    }
    String::from_utf8(bytes)
        .map_err(|_| DesignError::Input(format!("cannot read {}: not UTF-8 text", path.display())))
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, origin: &str) -> Result<T, DesignError> {
    toml::from_str(text).map_err(|x| DesignError::Input(format!("{origin}: {x}")))
}

fn to_json<T: Serialize>(v: &T) -> Result<Value, DesignError> {
    serde_json::to_value(v).map_err(|e| DesignError::Compute(format!("results: {e}")))
}

fn write_out(out: &Path, json: &Value, figures: &[(String, Figure)]) -> Result<(), DesignError> {
    std::fs::create_dir_all(out)
        .map_err(|x| DesignError::Input(format!("cannot create {}: {x}", out.display())))?;
    let write = |name: &str, body: &str| -> Result<(), DesignError> {
        std::fs::write(out.join(name), body).map_err(|x| {
            DesignError::Input(format!("cannot write {}: {x}", out.join(name).display()))
        })
    };
    for (name, fig) in figures {
        let svg = render_svg(fig).map_err(|e| DesignError::Compute(format!("{name}: {e}")))?;
        write(&format!("{name}.svg"), &svg)?;
        let png = render_png(fig).map_err(|e| DesignError::Compute(format!("{name}: {e}")))?;
        let path = out.join(format!("{name}.png"));
        std::fs::write(&path, png)
            .map_err(|x| DesignError::Input(format!("cannot write {}: {x}", path.display())))?;
    }
    write(
        "results.json",
        &serde_json::to_string_pretty(json).unwrap_or_default(),
    )
}

fn gain_panel(
    title: &str,
    w: &[f64],
    series: &[(&str, &Vec<Vec<f64>>)],
    inputs: &[String],
) -> Panel {
    let mut lines = Vec::new();
    for (k, (name, g)) in series.iter().enumerate() {
        for (j, gj) in g.iter().enumerate() {
            let label = format!("{name}, from {}", inputs.get(j).map_or("?", String::as_str));
            let db: Vec<f64> = gj.iter().map(|x| 20.0 * x.log10()).collect();
            let mut l = Line::new(label, w.to_vec(), db);
            if j > 0 {
                l = l.dashed(k);
            } else {
                l.color = Some(k);
            }
            lines.push(l);
        }
    }
    Panel {
        title: title.into(),
        x_label: "frequency (rad/s)".into(),
        y_label: "gain (dB)".into(),
        log_x: true,
        lines,
        legend: LegendAt::UpperLeft,
        ..Panel::default()
    }
}

/// The figures of a PID+Q design: the controllers' gains (Figs. 33–34) and, with a problem, `σ̄` of its
/// loop with `Q = 0` and with `Q` against γ.
pub fn pidq_figures(d: &PidqDesign) -> Vec<(String, Figure)> {
    let c = &d.curves;
    let inputs: Vec<String> = (0..c.pid_gain.len())
        .map(|j| format!("y{}", j + 1))
        .collect();
    let mut series: Vec<(&str, &Vec<Vec<f64>>)> = vec![("PID", &c.pid_gain)];
    if let Some(g) = &c.pidq_gain {
        series.push(("PID+Q", g));
    }
    if let Some(g) = &c.reduced_gain {
        series.push(("reduced", g));
    }
    let mut figs = vec![(
        "controller_gains".to_string(),
        Figure {
            title: "Controller gains |K_j(jω)| (solid: first input, dashed: the others)".into(),
            panels: vec![gain_panel("", &c.w_rad_s, &series, &inputs)],
            size: (900, 520),
        },
    )];
    if let (Some(s0), Some(sq), Some(p)) = (&c.sigma_q_zero, &c.sigma_q, &d.problem) {
        let db = |v: &Vec<f64>| v.iter().map(|x| 20.0 * x.log10()).collect::<Vec<_>>();
        let panel = Panel {
            title: String::new(),
            x_label: "frequency (rad/s)".into(),
            y_label: "largest singular value (dB)".into(),
            log_x: true,
            lines: vec![
                Line::new("Q = 0 (the PID alone)", c.w_rad_s.clone(), db(s0)).dashed(usize::MAX),
                Line::new("with the designed Q", c.w_rad_s.clone(), db(sq)),
            ],
            hlines: vec![(20.0 * p.gamma.log10(), format!("γ = {}", fmt(p.gamma)))],
            legend: LegendAt::LowerLeft,
            ..Panel::default()
        };
        figs.push((
            "problem_sigma".to_string(),
            Figure {
                title: format!(
                    "Problem ({}) closed loop: largest singular value against γ",
                    match p.kind {
                        seigyo::robust::PidqProblemKind::Npr =>
                            "eq. 92, nominal performance recovery",
                        seigyo::robust::PidqProblemKind::ModelMatching => "eq. 88, model matching",
                    }
                ),
                panels: vec![panel],
                size: (900, 480),
            },
        ));
    }
    figs
}

fn loop_line(name: &str, l: &LoopOut) -> String {
    format!(
        "{name}: order {}, nominal loop {} (max Re = {})",
        l.order,
        if l.stable { "stable" } else { "UNSTABLE" },
        fmt(l.max_real_pole)
    )
}

/// Runs a PID+Q design file; with `out`, writes `results.json` and the figures there.
pub fn pidq(path: &Path, out: Option<&Path>) -> Result<(Value, String), DesignError> {
    let origin = path.display().to_string();
    let spec: PidqSpec = parse(&read_text(path)?, &origin)?;
    let d = pidq_design(&spec).map_err(|e| DesignError::of(&e, format!("{origin}: {e}")))?;
    let json = to_json(&d)?;
    let mut text = Vec::new();
    if let Some(t) = &d.title {
        text.push(t.clone());
    }
    text.push(format!("K0 (eq. 75) = {}", d.k0));
    text.push(loop_line("PID", &d.pid));
    if let Some(p) = d.problem.as_ref().filter(|p| p.given_q) {
        text.push(format!(
            "given Q: the problem's norm is {} at {} rad/s; Q = 0 gives {}",
            fmt(p.closed_loop_norm),
            fmt(p.peak_w_rad_s),
            fmt(p.norm_q_zero)
        ));
    } else if let Some(p) = &d.problem {
        text.push(format!(
            "H∞ problem: γ = {} (lower bound {}), closed-loop norm {} at {} rad/s; Q = 0 gives {}",
            fmt(p.gamma),
            fmt(p.gamma_lower),
            fmt(p.closed_loop_norm),
            fmt(p.peak_w_rad_s),
            fmt(p.norm_q_zero)
        ));
    }
    if let Some(l) = &d.pidq {
        text.push(loop_line("PID+Q", l));
    }
    if let Some(r) = &d.reduced {
        text.push(format!(
            "{} ({} of the {}): error {} <= bound {}",
            loop_line("reduced", &r.closed),
            r.method,
            r.of,
            fmt(r.error),
            fmt(r.error_bound)
        ));
    }
    if let Some(k) = &d.discrete {
        text.push(format!(
            "Tustin at Ts = {} s ({} convention) of the {} controller",
            fmt(k.ts),
            k.scaling,
            k.of
        ));
    }
    for n in &d.notes {
        text.push(format!("note: {n}"));
    }
    if let Some(out) = out {
        write_out(out, &json, &pidq_figures(&d))?;
        text.push(format!("written: {}", out.join("results.json").display()));
    }
    Ok((json, text.join("\n")))
}

/// The figures of an H∞ design: `σ̄` of the closed loop against γ, and of the controller.
pub fn hinf_figures(d: &HinfDesign) -> Vec<(String, Figure)> {
    let db = |v: &Vec<f64>| v.iter().map(|x| 20.0 * x.log10()).collect::<Vec<_>>();
    let cl = Panel {
        title: "closed loop T_zw".into(),
        x_label: "frequency (rad/s)".into(),
        y_label: "largest singular value (dB)".into(),
        log_x: true,
        lines: vec![Line::new(
            "σ_max(T_zw)",
            d.w_rad_s.clone(),
            db(&d.sigma_closed_loop),
        )],
        hlines: vec![(20.0 * d.gamma.log10(), format!("γ = {}", fmt(d.gamma)))],
        legend: LegendAt::LowerLeft,
        ..Panel::default()
    };
    let k = Panel {
        title: "controller K".into(),
        x_label: "frequency (rad/s)".into(),
        y_label: "largest singular value (dB)".into(),
        log_x: true,
        lines: vec![Line::new(
            "σ_max(K)",
            d.w_rad_s.clone(),
            db(&d.sigma_controller),
        )],
        legend: LegendAt::LowerLeft,
        ..Panel::default()
    };
    vec![(
        "hinf_sigma".to_string(),
        Figure {
            title: "H∞ design: singular values".into(),
            panels: vec![cl, k],
            size: (900, 760),
        },
    )]
}

/// Runs an H∞ design file; with `out`, writes `results.json` and the figure there.
pub fn hinfsyn(path: &Path, out: Option<&Path>) -> Result<(Value, String), DesignError> {
    let origin = path.display().to_string();
    let spec: HinfSpec = parse(&read_text(path)?, &origin)?;
    let d = hinf_design(&spec).map_err(|e| DesignError::of(&e, format!("{origin}: {e}")))?;
    let json = to_json(&d)?;
    let mut text = Vec::new();
    if let Some(t) = &d.title {
        text.push(t.clone());
    }
    text.push(format!(
        "generalized plant: {} states, nw = {}, nu = {}, nz = {}, ny = {}",
        d.plant_order, d.sizes[0], d.sizes[1], d.sizes[2], d.sizes[3]
    ));
    for c in &d.checks {
        if !c.passed {
            text.push(format!("check failed: {}: {}", c.name, c.detail));
        }
    }
    text.push(format!(
        "γ = {} (lower bound {}, {} tests); closed-loop norm {} at {} rad/s, {}",
        fmt(d.gamma),
        fmt(d.gamma_lower),
        d.iterations,
        fmt(d.closed_loop_norm),
        fmt(d.peak_w_rad_s),
        if d.stable { "stable" } else { "UNSTABLE" }
    ));
    text.push(format!("controller order {}", d.controller.a.nrows()));
    if let Some(out) = out {
        write_out(out, &json, &hinf_figures(&d))?;
        text.push(format!("written: {}", out.join("results.json").display()));
    }
    Ok((json, text.join("\n")))
}
