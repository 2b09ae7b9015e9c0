//! `seigyo design FILE.toml -o DIR`: a design file names a plant, the designs to make, and the plots; the
//! runner calls the core for every computation and writes `results.json`, `report.md` (with the SVGs beside
//! it) and `report.html` (one self-contained file, the SVGs inline).
//!
//! ```toml
//! title = "Seed 000: pole placement for a pneumatic valve"
//! [plant]
//! expr = "0.4*exp(-0.008*s)"
//!
//! [[design]]
//! name = "multiple, 40 Hz"
//! method = "pole-placement"   # pole-placement | pid | tune | cdm
//! placement = "multiple"
//! pole_hz = 40.0
//! filter_hz = 160.0
//!
//! [[plot]]
//! kind = "step"               # step | bode | nyquist | sweep | delays | cdm
//! file = "steps"
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use seigyo::{Poly, Tf};

/// Why a design file gives no results: a mistake in the file (a front end's bad-input exit), or a design
/// or figure the core finds no answer for.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignError {
    /// The file's mistake: an unknown method, a missing or invalid key, a model the core refuses as input.
    Input(String),
    /// A computation without an answer.
    Compute(String),
}

impl DesignError {
    /// The kind of the core's error `e`, with the message `m`.
    pub fn of(e: &seigyo::Error, m: String) -> DesignError {
        if e.is_input_error() {
            DesignError::Input(m)
        } else {
            DesignError::Compute(m)
        }
    }
    /// True for the file's mistakes.
    pub fn is_input(&self) -> bool {
        matches!(self, DesignError::Input(_))
    }
    /// The message.
    pub fn message(&self) -> &str {
        match self {
            DesignError::Input(m) | DesignError::Compute(m) => m,
        }
    }
    /// The same kind with the message changed.
    pub fn map(self, f: impl FnOnce(String) -> String) -> DesignError {
        match self {
            DesignError::Input(m) => DesignError::Input(f(m)),
            DesignError::Compute(m) => DesignError::Compute(f(m)),
        }
    }
}

impl std::fmt::Display for DesignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for DesignError {}

/// The file.
#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct File {
    pub title: Option<String>,
    /// Text (Markdown paragraphs) printed under the title.
    pub notes: Option<String>,
    pub plant: PlantSpec,
    pub analysis: Option<AnalysisSpec>,
    /// Specifications: checked on every design, and the constraints of `rule = "spec"`.
    pub spec: Option<SpecFile>,
    #[serde(default)]
    pub design: Vec<DesignSpec>,
    #[serde(default)]
    pub plot: Vec<PlotSpec>,
}

#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    pub expr: String,
}

/// How the step metrics are defined (conventions.md: `stepinfo`).
#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Settling band (fraction of the step), default 0.02; the seeds use 0.05.
    pub settling_band: Option<f64>,
    /// Rise-time thresholds, default `[0.1, 0.9]`.
    pub rise: Option<[f64; 2]>,
    /// How many closed-loop roots are listed per design (default 6).
    pub roots: Option<usize>,
}

/// The `[spec]` table: the core's specification.
pub type SpecFile = seigyo::pid::Spec;

/// One `[[design]]` table: its name, the plant when it is not `[plant]`, and the method with its keys
/// (the core's [`seigyo::design::Method`]: `method = "NAME"` and that method's keys, unknown keys refused).
#[derive(Debug, Deserialize, Serialize, Clone)]
pub struct DesignSpec {
    pub name: String,
    /// This design's plant, when it is not `[plant]` (a mismatched or perturbed plant).
    pub plant: Option<String>,
    /// What the seed (or an experiment) observed with this design, printed beside the prediction.
    pub observed: Option<String>,
    /// Parameters of the plant expression with their ranges: the design is made for the nominal member (the
    /// midpoints); the robust rules (`optimal`, `spec`) hold on the whole family.
    pub uncertain: Option<BTreeMap<String, [f64; 2]>>,
    #[serde(flatten)]
    pub method: seigyo::design::Method,
}

#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    pub kind: String,
    pub file: String,
    pub designs: Option<Vec<String>>,
    pub placement: Option<String>,
    /// Title (default: from the kind and the plant).
    pub title: Option<String>,
    /// Size `[width, height]` in pixels (default: the kind's own).
    pub size: Option<[u32; 2]>,
    /// Simulation horizon (s) of step, disturbance and digital plots.
    pub horizon: Option<f64>,
    // roots: a characteristic quasi-polynomial in `s` and the parameter
    pub characteristic: Option<String>,
    /// The swept parameter's name (roots, gain-limits).
    pub parameter: Option<String>,
    /// Its range `[lo, hi]`.
    pub range: Option<[f64; 2]>,
    /// Grid points over the range (default 60).
    pub points: Option<usize>,
    /// Roots plotted per value (roots; default 4).
    pub count: Option<usize>,
    /// gain-limits: the plant with the parameter (default the `[plant]` expression).
    pub expr: Option<String>,
    // digital: sample time, output limits, a unit input disturbance from this time (s)
    pub ts: Option<f64>,
    pub limits: Option<[f64; 2]>,
    pub disturbance_at: Option<f64>,
}

/// A designed controller with its loops (delay exact) and its results (`json`, as in `results.json`).
#[derive(Clone, Debug)]
pub struct Designed {
    pub name: String,
    /// The plant this design was made for and is analysed on.
    pub plant: Tf,
    /// A PID design's controller (for digital plots).
    pub pid: Option<(seigyo::pid::Pid, seigyo::pid::Structure)>,
    /// A Smith predictor design (for mismatch plots).
    pub smith: Option<seigyo::smith::SmithPredictor>,
    /// The feedback controller as one rational transfer function `u = -C y` (for runtime code), when it is
    /// one (not for a Smith predictor).
    pub controller: Option<Tf>,
    /// The loop for margins and Bode/Nyquist plots.
    pub open_loop: Tf,
    /// Reference to output.
    pub reference: Tf,
    /// Input disturbance to output.
    pub disturbance: Tf,
    pub json: Value,
}

/// What every design shares: the step definitions, the specification, the plant's expression.
struct Ctx<'a> {
    step: seigyo::time::StepOptions,
    spec: Option<&'a SpecFile>,
    roots: usize,
    plant_expr: &'a str,
}

/// One design, or `(exit code, message)`: a mistake in the file (an unknown method, a missing or invalid
/// key, a model the core refuses as input) is 2, a computation that finds no answer is 1. The plant (and
/// the family of an uncertain plant) is read here; the method's design and analysis are the core's.
fn design_one(g0: &Tf, d: &DesignSpec, ctx: &Ctx<'_>) -> Result<Designed, DesignError> {
    let plant_expr = d.plant.as_deref().unwrap_or(ctx.plant_expr);
    let family = match (&d.plant, &d.uncertain) {
        // an uncertain plant: the nominal member (the midpoints) first, then the vertices and samples
        (_, Some(u)) => {
            let specs: Vec<String> = u
                .iter()
                .map(|(k, [lo, hi])| format!("{k}={lo}:{hi}"))
                .collect();
            crate::text::uncertain_plants(plant_expr, &specs)
                .map_err(|f| DesignError::Input(format!("design '{}': {f}", d.name)))?
        }
        (Some(x), None) => vec![
            seigyo::expr::parse(x)
                .map_err(|e| DesignError::Input(format!("design '{}': plant: {e}", d.name)))?,
        ],
        (None, None) => vec![g0.clone()],
    };
    let cx = seigyo::design::Context {
        plant: &family[0],
        family: &family,
        analysis: seigyo::design::AnalysisOptions {
            step: ctx.step,
            spec: ctx.spec,
            roots: ctx.roots,
        },
    };
    let mut des = d
        .method
        .design(&d.name, &cx)
        .map_err(|e| DesignError::of(&e, e.to_string()))?;
    des.observed = d.observed.clone();
    let json = serde_json::to_value(&des)
        .map_err(|e| DesignError::Compute(format!("design '{}': results: {e}", d.name)))?;
    Ok(Designed {
        name: des.name,
        plant: des.plant,
        pid: des.pid,
        smith: des.lp.smith,
        controller: des.lp.controller,
        open_loop: des.lp.open_loop,
        reference: des.lp.reference,
        disturbance: des.lp.disturbance,
        json,
    })
}

/// `design 'NAME': ` when a `[[design]]` table is what fails to read (its method keys are read once its
/// `method` is known, so the TOML error points at the table, not the key): each table is read again on its
/// own to find which.
fn failing_design(text: &str) -> String {
    let Ok(doc) = text.parse::<toml::Table>() else {
        return String::new();
    };
    let Some(toml::Value::Array(designs)) = doc.get("design") else {
        return String::new();
    };
    for d in designs {
        if DesignSpec::deserialize(d.clone()).is_err() {
            if let Some(name) = d.get("name").and_then(|n| n.as_str()) {
                return format!("design '{name}': ");
            }
        }
    }
    String::new()
}

/// The largest design file read (bytes).
pub const MAX_FILE_BYTES: usize = 4 * 1024 * 1024;

/// Runs a design file; returns the results and a one-line summary, or an error naming the problem.
pub fn run(path: &Path, out: &Path) -> Result<(Value, String), DesignError> {
    use std::io::Read;
    let file = std::fs::File::open(path)
        .map_err(|x| DesignError::Input(format!("cannot read {}: {x}", path.display())))?;
    let mut bytes = Vec::new();
    // a design file is text of a few kB; a pipe or /dev/zero has no length to check beforehand
    file.take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|x| DesignError::Input(format!("cannot read {}: {x}", path.display())))?;
    let text = String::from_utf8(bytes).map_err(|_| {
        DesignError::Input(format!("cannot read {}: not UTF-8 text", path.display()))
    })?;
    let report = build(&text, &path.display().to_string())?;
    report.write(out)?;
    let summary = format!(
        "{} design(s), {} figure(s): {}",
        report.results["designs"].as_array().map_or(0, |d| d.len()),
        report.figures.len(),
        out.join("report.html").display()
    );
    Ok((report.results, summary))
}

/// Where a design file came from, for messages (`path.display()` as for a file on disk).
struct Origin<'a>(&'a str);

impl Origin<'_> {
    fn display(&self) -> &str {
        self.0
    }
}

/// A built report, in memory.
#[derive(Clone, Debug)]
pub struct Report {
    /// `results.json`.
    pub results: Value,
    /// `report.md` (figures referenced as `FILE.svg` beside it).
    pub markdown: String,
    /// `report.html`, self-contained (figures inline).
    pub html: String,
    /// The figures: `(file name, kind, SVG text)`.
    pub figures: Vec<(String, String, String)>,
}

impl Report {
    /// Writes `results.json`, `report.md` with the SVGs and `report.html` into `out` (created).
    pub fn write(&self, out: &Path) -> Result<(), DesignError> {
        std::fs::create_dir_all(out)
            .map_err(|x| DesignError::Input(format!("cannot create {}: {x}", out.display())))?;
        let write = |name: &str, body: &str| -> Result<(), DesignError> {
            std::fs::write(out.join(name), body).map_err(|x| {
                DesignError::Input(format!("cannot write {}: {x}", out.join(name).display()))
            })
        };
        for (file, _, svg) in &self.figures {
            write(file, svg)?;
        }
        write(
            "results.json",
            &serde_json::to_string_pretty(&self.results).unwrap_or_default(),
        )?;
        write("report.md", &self.markdown)?;
        write("report.html", &self.html)
    }
}

/// Builds the report of the design file `text` (`origin` names it in messages); errors are
/// `(exit code, message)`: 2 for a bad file, 1 for a computation that cannot be done.
pub fn build(text: &str, origin: &str) -> Result<Report, DesignError> {
    let path = Origin(origin);
    if text.len() > MAX_FILE_BYTES {
        return Err(DesignError::Input(format!(
            "{}: larger than 4 MiB (the most a design file may be)",
            path.display()
        )));
    }
    let f: File = toml::from_str(text).map_err(|x| {
        DesignError::Input(format!("{}: {}{x}", path.display(), failing_design(text)))
    })?;
    let (g, designs, step) = evaluate(&f, origin)?;
    let ctx = Ctx {
        step,
        spec: f.spec.as_ref(),
        roots: f.analysis.as_ref().and_then(|a| a.roots).unwrap_or(6),
        plant_expr: &f.plant.expr,
    };

    let title = f
        .title
        .clone()
        .unwrap_or_else(|| format!("Design report: {g}"));
    let mut figures: Vec<(String, String, String)> = Vec::new(); // (file, kind, svg)
    let mut sweeps: Vec<Value> = Vec::new();
    let mut files = std::collections::BTreeSet::new();
    for p in &f.plot {
        if p.file.is_empty() || p.file.contains(['/', '\\']) || p.file.starts_with('.') {
            return Err(DesignError::Input(format!(
                "{}: plot file '{}' must be a plain name (written into the output directory)",
                path.display(),
                p.file
            )));
        }
        let chosen: Vec<&Designed> = match &p.designs {
            None => designs.iter().collect(),
            Some(list) => list
                .iter()
                .map(|n| {
                    designs.iter().find(|d| &d.name == n).ok_or_else(|| {
                        DesignError::Input(format!(
                            "{}: plot '{}' names the unknown design '{n}'",
                            path.display(),
                            p.file
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        if !files.insert(p.file.clone()) {
            return Err(DesignError::Input(format!(
                "{}: two plots write the file '{}.svg' (each plot needs its own `file`)",
                path.display(),
                p.file
            )));
        }
        let code = std::cell::Cell::new(true);
        let (mut fig, data) = figure(&g, &f.plant.expr, &ctx, p, &chosen, &code).map_err(|x| {
            let m = format!("{}: plot '{}': {x}", path.display(), p.file);
            if code.get() {
                DesignError::Input(m)
            } else {
                DesignError::Compute(m)
            }
        })?;
        if let Some([w, h]) = p.size {
            if !((200..=4000).contains(&w) && (200..=4000).contains(&h)) {
                return Err(DesignError::Input(format!(
                    "{}: plot '{}': size must be [width, height] between 200 and 4000 pixels, got [{w}, {h}]",
                    path.display(),
                    p.file
                )));
            }
            fig.size = (w, h);
        }
        let svg = seigyo_plot::render_svg(&fig)
            .map_err(|x| DesignError::Compute(format!("plot '{}': {x}", p.file)))?;
        let file = format!("{}.svg", p.file);
        if let Some(mut d) = data {
            d["file"] = json!(file);
            sweeps.push(d);
        }
        figures.push((file, p.kind.clone(), svg));
    }
    let results = json!({
        "title": title, "plant": g.to_string(),
        "designs": designs.iter().map(|d| d.json.clone()).collect::<Vec<_>>(),
        "figures": figures.iter().map(|f| f.0.clone()).collect::<Vec<_>>(),
        "sweeps": sweeps,
    });
    // The report: one list of tables and paragraphs, written as Markdown and as HTML.
    let num = |v: &Value| {
        v.as_f64()
            .map(|x| format!("{x:.4}"))
            .unwrap_or_else(|| "inf".into())
    };
    let mut blocks: Vec<Block> = Vec::new();
    if let Some(n) = &f.notes {
        for para in n.split("\n\n").map(str::trim).filter(|p| !p.is_empty()) {
            blocks.push(Block::Para(para.to_string()));
        }
    }
    let mut rows = Vec::new();
    for d in &designs {
        let j = &d.json;
        let st = |k: &str| {
            j["step"][k]
                .as_f64()
                .map(|x| format!("{x:.4}"))
                .unwrap_or_else(|| "-".into())
        };
        let mut row = vec![
            d.name.clone(),
            j["controller"].as_str().unwrap_or("").to_string(),
            if j["closed_loop_stable"] == true {
                "yes".into()
            } else {
                "NO".into()
            },
            num(&j["gain_margin_db"]),
            num(&j["phase_margin_deg"]),
            st("rise_time"),
            st("settling_time"),
            st("overshoot_pct"),
        ];
        if let Some(sp) = j["spec"].as_array() {
            let failed: Vec<&str> = sp
                .iter()
                .filter(|r| r["met"] != true)
                .filter_map(|r| r["name"].as_str())
                .collect();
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
    if f.spec.is_some() {
        head.push("specification".into());
    }
    blocks.push(Block::Table(head, rows));
    if let Some(sp) = &f.spec {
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
        blocks.push(Block::Para(format!(
            "Specification: {} (rise {}-{} %, settling band {} %).",
            items.join(", "),
            100.0 * ctx.step.rise.0,
            100.0 * ctx.step.rise.1,
            100.0 * ctx.step.settling_band
        )));
    }
    let observed: Vec<Vec<String>> = designs
        .iter()
        .filter_map(|d| {
            d.json["observed"].as_str().map(|o| {
                let j = &d.json;
                let predicted = if j["closed_loop_stable"] == true {
                    format!(
                        "stable; overshoot {} %, settling {} s, delay margin {} s",
                        j["step"]["overshoot_pct"]
                            .as_f64()
                            .map_or("-".into(), |x| format!("{x:.1}")),
                        j["step"]["settling_time"]
                            .as_f64()
                            .map_or("never".into(), |x| format!("{x:.4}")),
                        num(&j["delay_margin_s"])
                    )
                } else {
                    format!(
                        "UNSTABLE: rightmost root {:.1} 1/s",
                        j["spectral_abscissa"].as_f64().unwrap_or(f64::NAN)
                    )
                };
                let mut predicted = predicted;
                if let Some(p) = j["design"]["controller_rhp_poles"].as_array().filter(|p| !p.is_empty()) {
                    predicted += &format!(
                        "; the controller is unstable (pole at +{} 1/s): with a saturating actuator the loop opens and that mode runs away",
                        p.iter().filter_map(|x| x.as_f64()).map(|x| format!("{x:.1}")).collect::<Vec<_>>().join(", +")
                    );
                }
                vec![d.name.clone(), o.to_string(), predicted]
            })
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
    for d in &designs {
        if let Some(cmp) = d.json["design"]["comparison"].as_array() {
            blocks.push(Block::Heading(format!(
                "CDM against the LQ servo with the same tau ('{}', seed 003 Table 7)",
                d.name
            )));
            let rows = cmp
                .iter()
                .map(|r| {
                    vec![
                        r["design"].as_str().unwrap_or("").to_string(),
                        r["controller_degrees"].to_string(),
                        num(&r["gm_db"]),
                        num(&r["pm_deg"]),
                        num(&r["step"]["rise_time"]),
                        num(&r["step"]["overshoot_pct"]),
                        format!(
                            "(1/s)^{} x {}",
                            r["rolloff_order"],
                            num(&r["rolloff_rad_s"])
                        ),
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
        if let Some(o) = d.json["design"]["optimization"].as_object() {
            if let Some(cs) = o
                .get("constraints")
                .and_then(|c| c.as_array())
                .filter(|c| c.len() > 1)
            {
                blocks.push(Block::Heading(format!(
                    "'{}': constraints on the worst of {} plant(s)",
                    d.name, o["plants"]
                )));
                let rows = cs
                    .iter()
                    .map(|c| {
                        vec![
                            c["name"].as_str().unwrap_or("").to_string(),
                            num(&c["limit"]),
                            num(&c["value"]),
                            if c["met"] == true { "met" } else { "VIOLATED" }.to_string(),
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
        }
    }
    for sw in &sweeps {
        let text = match sw["kind"].as_str() {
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
            _ => continue,
        };
        blocks.push(Block::Para(text));
    }
    let plant_line = format!("Plant: `{g}` (delays exact in every analysis).");
    let mut md = format!("# {title}\n\n{plant_line}\n\n");
    let mut html = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{t}</title><style>body{{font-family:sans-serif;max-width:1000px;margin:auto;color:#222}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:left}}th{{background:#f3f3f3}}figure{{margin:1em 0}}</style></head><body>\n<h1>{t}</h1>\n<p>Plant: <code>{p}</code> (delays exact in every analysis).</p>\n",
        t = html_escape(&title),
        p = html_escape(&g.to_string()),
    );
    for b in &blocks {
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
    for (file, kind, svg) in &figures {
        md += &format!("![{kind}]({file})\n\n");
        let body = svg.find("<svg").map(|i| &svg[i..]).unwrap_or(svg);
        html += &format!("<figure>{body}</figure>\n");
    }
    html += "</body></html>\n";
    Ok(Report {
        results,
        markdown: md,
        html,
        figures,
    })
}

/// Every design of a design file (no figures, no report): the controllers, their loops with the exact
/// delays, and their results as in `results.json`. Also returns the file's plant and step definitions.
pub fn evaluate(
    f: &File,
    origin: &str,
) -> Result<(Tf, Vec<Designed>, seigyo::time::StepOptions), DesignError> {
    let path = Origin(origin);
    let g = seigyo::expr::parse(&f.plant.expr)
        .map_err(|x| DesignError::Input(format!("{}: [plant] expr: {x}", path.display())))?;
    let an = f.analysis.clone().unwrap_or_default();
    let band = an.settling_band.unwrap_or(0.02);
    let rise = an.rise.unwrap_or([0.1, 0.9]);
    let step = seigyo::time::StepOptions {
        settling_band: band,
        rise: (rise[0], rise[1]),
        ..Default::default()
    };
    // the core's one check of the step definitions
    step.validate().map_err(|x| {
        DesignError::Input(format!(
            "{}: [analysis] settling_band / rise: {x}",
            path.display()
        ))
    })?;
    let roots = an.roots.unwrap_or(6);
    if !(1..=50).contains(&roots) {
        return Err(DesignError::Input(format!(
            "{}: [analysis] roots must be 1 to 50, got {roots}",
            path.display()
        )));
    }
    let ctx = Ctx {
        step,
        spec: f.spec.as_ref(),
        roots,
        plant_expr: &f.plant.expr,
    };
    let mut designs = Vec::new();
    let mut names = BTreeMap::new();
    for d in &f.design {
        if names.insert(d.name.clone(), ()).is_some() {
            return Err(DesignError::Input(format!(
                "{}: two designs are named '{}'",
                path.display(),
                d.name
            )));
        }
        designs.push(
            design_one(&g, d, &ctx).map_err(|e| e.map(|x| format!("{}: {x}", path.display())))?,
        );
    }
    Ok((g, designs, ctx.step))
}

/// A JSON value with its numbers to 6 significant digits (for the report's text).
fn short(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("[{}]", a.iter().map(short).collect::<Vec<_>>().join(", ")),
        Value::Number(n) => n.as_f64().map_or(n.to_string(), crate::text::fmt),
        other => other.to_string(),
    }
}

/// A piece of the report.
enum Block {
    Para(String),
    Heading(String),
    Table(Vec<String>, Vec<Vec<String>>),
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The grid of a parameter study: `points` values over `range` (both required).
fn param_grid(p: &PlotSpec) -> Result<(String, Vec<f64>), String> {
    let name = p
        .parameter
        .clone()
        .ok_or_else(|| format!("plot kind {} needs `parameter`", p.kind))?;
    let [lo, hi] = p
        .range
        .ok_or_else(|| format!("plot kind {} needs `range = [lo, hi]`", p.kind))?;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(format!(
            "range must be [lo, hi] with lo < hi, got [{lo}, {hi}]"
        ));
    }
    let n = p.points.unwrap_or(60);
    if !(2..=400).contains(&n) {
        return Err(format!("points must be 2 to 400, got {n}"));
    }
    Ok((
        name,
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect(),
    ))
}

/// A parameter name substituted into an expression must occur in it as a name.
fn check_param(expr: &str, name: &str) -> Result<(), String> {
    if crate::text::substitute(expr, name, 1.0) == expr {
        return Err(format!(
            "the parameter '{name}' does not appear in \"{expr}\""
        ));
    }
    Ok(())
}

fn figure(
    g: &Tf,
    plant_expr: &str,
    ctx: &Ctx<'_>,
    p: &PlotSpec,
    ds: &[&Designed],
    // whether the returned message is a mistake in the plot's table (true) or a figure without an answer
    code: &std::cell::Cell<bool>,
) -> Result<(seigyo_plot::Figure, Option<Value>), String> {
    let e = |x: seigyo::Error| {
        if !x.is_input_error() {
            code.set(false);
        }
        x.to_string()
    };
    let kind = p.kind.as_str();
    let title = |default: String| p.title.clone().unwrap_or(default);
    if let Some(h) = p.horizon {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("horizon must be positive, got {h}"));
        }
    }
    let (fig, data) = match kind {
        "sweep" => {
            // the sweep's limits go into the results too (seed 000 §3.2: the admissible interval)
            let placement = p.placement.as_deref().unwrap_or("multiple");
            let (fig, sw) = sweep_figure(g, placement).map_err(e)?;
            let mut data = serde_json::to_value(&sw.limits).map_err(|x| x.to_string())?;
            data["kind"] = json!("sweep");
            data["placement"] = json!(placement);
            (fig, Some(data))
        }
        "step" | "disturbance" => {
            let cls: Vec<(String, &Tf)> = ds
                .iter()
                .map(|d| {
                    (
                        d.name.clone(),
                        if kind == "step" {
                            &d.reference
                        } else {
                            &d.disturbance
                        },
                    )
                })
                .collect();
            let mut analyses = Vec::new();
            let mut horizon: f64 = 0.0;
            // a disturbance step's error integrals are of e = -y (reference 0)
            let step_opts = if kind == "step" {
                ctx.step
            } else {
                ctx.step.for_disturbance()
            };
            for (_, cl) in &cls {
                let a = seigyo::time::StepRequest::new(cl)
                    .horizon(p.horizon)
                    .points(200)
                    .options(step_opts)
                    .run()
                    .ok();
                if let Some(a) = &a {
                    horizon = horizon.max(a.response.horizon_s);
                }
                analyses.push(a);
            }
            if let Some(h) = p.horizon {
                horizon = h;
            }
            if horizon.is_nan() || horizon <= 0.0 {
                horizon = 1.0;
            }
            let mut series = Vec::new();
            for (name, cl) in &cls {
                let r = seigyo::time::step(cl, horizon, 1000).map_err(e)?;
                series.push((name.clone(), r.t, r.y));
            }
            // one design: its metrics marked; the band when every design settles to the same value
            let finals: Vec<Option<f64>> = analyses
                .iter()
                .map(|a| a.as_ref().and_then(|a| a.info.steady_state))
                .collect();
            let band = match finals.first() {
                Some(Some(y0))
                    if kind == "step"
                        && finals.iter().all(|y| {
                            y.is_some_and(|y| (y - y0).abs() <= 1e-6 * y0.abs().max(1.0))
                        }) =>
                {
                    Some((*y0, ctx.step.settling_band))
                }
                _ => None,
            };
            let mut markers = Vec::new();
            if let [Some(a)] = analyses.as_slice() {
                let i = &a.info;
                if let (Some(pk), Some(tp)) = (i.peak, i.peak_time) {
                    markers.push(seigyo_plot::Marker {
                        label: format!("peak {pk:.4} at {tp:.3} s"),
                        x: tp,
                        y: pk,
                    });
                }
                if let Some(ts) = i.settling_time.filter(|t| *t <= horizon) {
                    markers.push(seigyo_plot::Marker {
                        label: format!("settled {ts:.3} s"),
                        x: ts,
                        y: a.response.eval(ts),
                    });
                }
            }
            let default = if kind == "step" {
                format!("Reference steps on {g}")
            } else {
                format!("Unit step disturbances at the input of {g}")
            };
            (
                seigyo_plot::step_figure(&title(default), &series, band, markers),
                None,
            )
        }
        "bode" | "nyquist" => {
            let mut bs = Vec::new();
            let mut ns = Vec::new();
            // one frequency range for all loops: the widest of their picture ranges
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for d in ds {
                let (a, b) = seigyo::freq::plot_range(&d.open_loop);
                lo = lo.min(a);
                hi = hi.max(b);
            }
            let mut marks = seigyo_plot::BodeMarks::default();
            for d in ds {
                let l = d.open_loop.clone();
                let w = seigyo::freq::grid_between(&l, lo, hi);
                let mut label = d.name.clone();
                if kind == "bode" {
                    // several loops: the margins go into the legend, the crossovers are marked unlabelled
                    if let Ok(mut mk) = bode_marks(&l, 1.0) {
                        if ds.len() > 1 {
                            let texts: Vec<String> = mk
                                .gain_crossovers
                                .iter()
                                .take(1)
                                .chain(mk.phase_crossovers.iter())
                                .map(|m| m.2.clone())
                                .collect();
                            if !texts.is_empty() {
                                label = format!("{} ({})", d.name, texts.join(", "));
                            }
                            for m in mk
                                .gain_crossovers
                                .iter_mut()
                                .chain(mk.phase_crossovers.iter_mut())
                            {
                                m.2.clear();
                            }
                        }
                        marks.gain_crossovers.extend(mk.gain_crossovers);
                        marks.phase_crossovers.extend(mk.phase_crossovers);
                    }
                    let b = seigyo::freq::bode(&l, &w).map_err(e)?;
                    bs.push(seigyo_plot::BodeSeries {
                        label,
                        w,
                        mag_db: b.mag_db,
                        phase_deg: b.phase_deg,
                    });
                } else {
                    let n = seigyo::freq::nyquist(&l, &w);
                    ns.push((d.name.clone(), n.re, n.im));
                }
            }
            let t = title(format!("Loops on {g}"));
            (
                if kind == "bode" {
                    seigyo_plot::bode_figure(&t, &bs, false, &marks)
                } else {
                    seigyo_plot::nyquist_figure(&t, &ns)
                },
                None,
            )
        }
        "delays" => {
            let placement = p.placement.as_deref().unwrap_or("multiple");
            let pl = seigyo::pid::Placement::parse(placement).map_err(e)?;
            // the seed's 5..50 ms range
            let taus: Vec<f64> = (1..=10).map(|k| 0.005 * k as f64).collect();
            (delays_figure(g, pl, placement, &taus).map_err(e)?, None)
        }
        "pzmap" => {
            // the rightmost closed-loop characteristic roots of each design, one colour each
            let mut lines = Vec::new();
            for d in ds {
                let r =
                    seigyo::stability::characteristic_roots(d.reference.den(), 12).map_err(e)?;
                lines.push(
                    seigyo_plot::Line::new(
                        d.name.clone(),
                        r.roots.iter().map(|z| z.re).collect(),
                        r.roots.iter().map(|z| z.im).collect(),
                    )
                    .points(seigyo_plot::Glyph::Cross),
                );
            }
            let mut f =
                seigyo_plot::pzmap_figure(&title(format!("Closed-loop roots on {g}")), &[], &[]);
            f.panels[0].lines = lines;
            (f, None)
        }
        "cdm" => {
            let d = ds
                .iter()
                .find(|d| d.json["method"] == "cdm")
                .ok_or_else(|| "a cdm plot needs a cdm design".to_string())?;
            let desc: Vec<f64> = d.json["design"]["diagram_coeffs"]
                .as_array()
                .map(|v| v.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default();
            (
                diagram_figure(
                    &Poly::new(desc),
                    &title(format!("Coefficient diagram of '{}'", d.name)),
                )
                .map_err(e)?,
                None,
            )
        }
        "smith" => {
            let d = ds
                .iter()
                .find(|d| d.smith.is_some())
                .ok_or_else(|| "a smith plot needs a smith design".to_string())?;
            let sp = d.smith.as_ref().ok_or("no smith design")?;
            let mut f = smith_figure(&d.plant, sp).map_err(e)?;
            if let Some(t) = &p.title {
                f.title = t.clone();
            }
            (f, None)
        }
        "pade" => {
            let mut f = pade_figure(g, p.horizon).map_err(e)?;
            if let Some(t) = &p.title {
                f.title = t.clone();
            }
            (f, None)
        }
        "roots" => {
            // seed 002 §2: the rightmost roots of a characteristic equation against a parameter
            let q = p.characteristic.as_deref().ok_or(
                "plot kind roots needs `characteristic` (an expression in s and the parameter)",
            )?;
            let (name, values) = param_grid(p)?;
            check_param(q, &name)?;
            let count = p.count.unwrap_or(3);
            if !(1..=20).contains(&count) {
                return Err(format!("count must be 1 to 20, got {count}"));
            }
            let family = |v: f64| -> seigyo::Result<seigyo::delay::QuasiPoly> {
                let t = seigyo::expr::parse(&crate::text::substitute(q, &name, v))?;
                if t.den().as_poly().is_none_or(|d| d.degree() > 0) {
                    return Err(seigyo::Error::InvalidInput(format!(
                        "the characteristic \"{q}\" must be a quasi-polynomial (no denominator)"
                    )));
                }
                let d0 = t.den().as_poly().map(|d| d.coeffs()[0]).unwrap_or(1.0);
                Ok(t.num().scale(1.0 / d0))
            };
            let st = seigyo::stability::root_study(&family, &values, 2 * count).map_err(e)?;
            let mut lines = Vec::new();
            // one point per real root or conjugate pair (a pair shares its real part)
            let upper: Vec<Vec<f64>> = st
                .roots
                .iter()
                .map(|rs| {
                    rs.iter()
                        .filter(|r| r.im >= -1e-9 * r.re.abs().max(1.0))
                        .map(|r| r.re)
                        .collect()
                })
                .collect();
            for k in 0..count {
                let (mut x, mut y) = (Vec::new(), Vec::new());
                for (i, v) in values.iter().enumerate() {
                    if let Some(re) = upper[i].get(k) {
                        x.push(*v);
                        y.push(*re);
                    }
                }
                if x.is_empty() {
                    continue;
                }
                let label = match k {
                    0 => "rightmost root (or pair)".to_string(),
                    1 => "second".to_string(),
                    2 => "third".to_string(),
                    _ => format!("{}th", k + 1),
                };
                lines.push(seigyo_plot::Line::new(label, x, y).points(seigyo_plot::Glyph::Dot));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!("Roots of {q} = 0 against {name}")),
                &[],
                None,
                vec![],
            );
            let pa = &mut f.panels[0];
            pa.lines = lines;
            pa.x_label = name.clone();
            pa.y_label = "real part of the root (1/s)".into();
            pa.hlines = vec![(0.0, String::new())];
            pa.legend = seigyo_plot::LegendAt::LowerRight;
            for b in &st.boundaries {
                pa.vlines.push((*b, format!("{name} = {b:.6}")));
            }
            let data = json!({
                "kind": "roots", "characteristic": q, "parameter": name,
                "stability_boundaries": st.boundaries,
                "values": st.values, "spectral_abscissa": st.abscissa, "stable": st.stable,
            });
            (f, Some(data))
        }
        "gain-limits" => {
            // seed 002 eq. 12-16: the stabilising P gains of a plant against a parameter
            let expr = p.expr.as_deref().unwrap_or(plant_expr);
            let (name, values) = param_grid(p)?;
            check_param(expr, &name)?;
            let (mut lo, mut hi) = (Vec::new(), Vec::new());
            let mut rows = Vec::new();
            for &v in &values {
                let t = seigyo::expr::parse(&crate::text::substitute(expr, &name, v)).map_err(e)?;
                let sg = seigyo::freq::stable_gains(&t).map_err(e)?;
                // the interval containing small positive gains (or the first)
                let iv = sg
                    .intervals
                    .iter()
                    .find(|iv| iv[1] > 0.0)
                    .or(sg.intervals.first())
                    .copied();
                lo.push(iv.map_or(f64::NAN, |iv| iv[0]));
                hi.push(iv.map_or(f64::NAN, |iv| iv[1]));
                rows.push(json!({"value": v, "intervals": sg.intervals.iter().map(|iv| iv.iter().map(|x| if x.is_finite() { json!(x) } else { Value::Null }).collect::<Vec<_>>()).collect::<Vec<_>>()}));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!("Stabilising P gains of {expr} against {name}")),
                &[
                    ("upper limit".to_string(), values.clone(), hi),
                    ("lower limit".to_string(), values.clone(), lo),
                ],
                None,
                vec![],
            );
            let pa = &mut f.panels[0];
            pa.x_label = name.clone();
            pa.y_label = "proportional gain K".into();
            pa.hlines = vec![(0.0, String::new())];
            pa.legend = seigyo_plot::LegendAt::UpperLeft;
            let data =
                json!({"kind": "gain-limits", "plant": expr, "parameter": name, "gains": rows});
            (f, Some(data))
        }
        "digital" => {
            // seed 001 §3.2: the position and velocity algorithms on the sampled loop
            let ts =
                p.ts.ok_or("plot kind digital needs `ts` (the sample time, s)")?;
            let d = ds
                .iter()
                .find(|d| d.pid.is_some())
                .ok_or("a digital plot needs a pid or tune design")?;
            let (pid, st) = d.pid.ok_or("no pid design")?;
            if pid.kp == 0.0 {
                return Err("a digital plot needs a PID with Kp != 0 (the standard form)".into());
            }
            let sf = pid.standard();
            let (b, c) = st.weights();
            let mut cfg =
                seigyo_runtime::PidConfig::new(sf.k, sf.ti.filter(|t| t.is_finite()), sf.td, ts);
            cfg.b = b;
            cfg.c = c;
            cfg.n = sf.n;
            if let Some([l, h]) = p.limits {
                if l.is_nan() || h.is_nan() || l >= h {
                    return Err(format!(
                        "limits must be [lo, hi] with lo < hi, got [{l}, {h}]"
                    ));
                }
                cfg.limits = (l, h);
            }
            let horizon = match p.horizon {
                Some(h) => h,
                None => seigyo::time::StepRequest::new(&d.reference)
                    .points(200)
                    .options(ctx.step)
                    .run()
                    .map(|a| a.response.horizon_s)
                    .unwrap_or(10.0),
            };
            let dist = p.disturbance_at.map(|t| (t, 1.0));
            let mut ys = Vec::new();
            let mut us = Vec::new();
            let mut rows = Vec::new();
            for alg in [
                seigyo::pid::digital::Algorithm::Position,
                seigyo::pid::digital::Algorithm::Velocity,
            ] {
                let r = seigyo::pid::digital::sampled_step(&d.plant, &cfg, alg, horizon, 1.0, dist)
                    .map_err(e)?;
                let label = format!("{alg:?} algorithm").to_lowercase();
                let peak = r.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                rows.push(json!({"algorithm": alg, "peak": peak, "saturated_samples": r.saturated_samples, "note": r.plant_note}));
                let (tx, uy) = seigyo_plot::stairs(&r.t, &r.u);
                ys.push(seigyo_plot::Line::new(
                    label.clone(),
                    r.t.clone(),
                    r.y.clone(),
                ));
                us.push(seigyo_plot::Line::new(label, tx, uy));
            }
            let mut f = seigyo_plot::step_figure(
                &title(format!(
                    "Digital PID '{}' at T = {ts} s: position against velocity algorithm",
                    d.name
                )),
                &[],
                None,
                vec![],
            );
            f.panels[0].lines = ys;
            f.panels[0].y_label = "output y (at the samples)".into();
            let mut up = f.panels[0].clone();
            up.lines = us;
            up.y_label = "controller output u".into();
            up.hlines = p
                .limits
                .map(|[l, h]| vec![(l, "limit".to_string()), (h, "limit".to_string())])
                .unwrap_or_default();
            up.legend = seigyo_plot::LegendAt::UpperRight;
            f.panels.push(up);
            f.size = (900, 800);
            let data = json!({"kind": "digital", "design": d.name, "ts": ts, "limits": p.limits, "algorithms": rows});
            (f, Some(data))
        }
        other => {
            return Err(format!(
                "unknown plot kind '{other}' (step, disturbance, bode, nyquist, pzmap, sweep, delays, cdm, smith, pade, roots, gain-limits, digital)"
            ));
        }
    };
    Ok((fig, data))
}

/// The pole-placement sweep figure (seed 000 Fig. 7) of `g` (shared by `seigyo plot sweep`).
pub fn sweep_figure(
    g: &Tf,
    placement: &str,
) -> Result<(seigyo_plot::Figure, seigyo::pid::PoleSweep), seigyo::Error> {
    let pl = seigyo::pid::Placement::parse(placement)?;
    let sw = seigyo::pid::pole_placement_sweep(g, pl, (1.0, 200.0, 0.1), 2, None)?;
    let sc = &sw.limits.sign_changes_hz;
    let fig = seigyo_plot::sweep_figure(
        &format!("Pole placement ({placement}) on {g}: gains against the pole frequency"),
        &sw.f_hz,
        [&sw.kp, &sw.ki, &sw.kd, &sw.tau_d],
        [&sc[0], &sc[1], &sc[2], &sc[3]],
        &sw.limits.asymptote_hz,
    );
    Ok((fig, sw))
}

/// The coefficient diagram of `P(s)` (shared by `seigyo plot cdm`).
pub fn diagram_figure(p: &Poly, title: &str) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let a = seigyo::cdm::analyze(p)?;
    let mut asc = a.coeffs.clone();
    asc.reverse();
    Ok(seigyo_plot::coefficient_diagram_figure(
        title,
        &asc,
        &a.gamma,
        &a.gamma_limit,
    ))
}

/// The admissible pole frequencies against the delay (seed 000 Fig. 8), shared by `seigyo plot delays` and
/// design files.
pub fn delays_figure(
    g: &Tf,
    pl: seigyo::pid::Placement,
    placement: &str,
    taus: &[f64],
) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let ls = seigyo::pid::pole_placement_delay_sweep(g, pl, 1.0, 400.0, 0.1, 2, taus)?;
    let pick = |f: &dyn Fn(&seigyo::pid::DelayLimits) -> Option<f64>| -> Vec<f64> {
        ls.iter().map(|l| f(l).unwrap_or(f64::NAN)).collect()
    };
    let lines = vec![
        (
            "asymptote (Ki, Kd, tau_d change sign)".to_string(),
            pick(&|l| l.limits.asymptote_hz.first().copied()),
        ),
        (
            "lower limit (Kp > 0)".to_string(),
            pick(&|l| l.limits.admissible_hz.first().map(|a| a[0])),
        ),
        (
            "upper limit (tau_d > 0)".to_string(),
            pick(&|l| l.limits.admissible_hz.first().map(|a| a[1])),
        ),
    ];
    Ok(seigyo_plot::limits_figure(
        &format!("Pole placement ({placement}): admissible pole frequencies against the delay"),
        taus,
        &lines,
    ))
}

/// The rightmost characteristic root of a Smith predictor loop against the delay mismatch, with the exact
/// stable range and the seed 002 bound marked (shared by `seigyo plot smith` and design files).
pub fn smith_figure(
    g: &Tf,
    sp: &seigyo::smith::SmithPredictor,
) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let mm = seigyo::smith::mismatch(sp)?;
    let [lo, hi] = mm.delay_mismatch_range_s;
    let span = if hi.is_finite() {
        hi.max(-lo)
    } else {
        sp.model_delay.max(1e-3)
    };
    let (a, b) = (
        (-sp.model_delay).max(lo - 0.5 * span),
        if hi.is_finite() {
            hi + 0.5 * span
        } else {
            2.0 * span
        },
    );
    let dl: Vec<f64> = (0..=160).map(|k| a + (b - a) * k as f64 / 160.0).collect();
    let re = seigyo::smith::rightmost_root_against_mismatch(sp, &dl)?;
    let mut fig = seigyo_plot::step_figure(
        &format!("Smith predictor on {g}: stability against the delay mismatch"),
        &[("rightmost root (1/s)".into(), dl, re)],
        None,
        vec![],
    );
    let p = &mut fig.panels[0];
    p.x_label = "delay mismatch dL (s)".into();
    p.y_label = "Re of the rightmost root (1/s)".into();
    p.hlines = vec![(0.0, String::new())];
    for x in [lo, hi] {
        if x.is_finite() && x > -sp.model_delay {
            p.vlines.push((x, format!("range {x:.4} s")));
        }
    }
    if let Some(bd) = mm.mismatch_bound_s.filter(|x| x.is_finite()) {
        p.vlines.push((bd, format!("bound {bd:.4} s")));
        p.vlines.push((-bd, format!("bound -{bd:.4} s")));
    }
    Ok(fig)
}

/// The exact step response of `g` against those of its Padé models of orders 1, 2 and 4 (shared by
/// `seigyo plot pade` and design files).
pub fn pade_figure(g: &Tf, horizon: Option<f64>) -> Result<seigyo_plot::Figure, seigyo::Error> {
    let roots = seigyo::stability::characteristic_roots(g.den(), 3)?;
    let h = horizon.unwrap_or_else(|| seigyo::time::auto_horizon(g, roots.spectral_abscissa));
    let exact = seigyo::time::step(g, h, 1000)?;
    let mut series = vec![("exact delay".to_string(), exact.t.clone(), exact.y)];
    for n in [1usize, 2, 4] {
        let m = seigyo::approx::pade(g, n, None)?.model;
        let r = seigyo::time::step(&m, h, 1000)?;
        series.push((format!("Padé [{n}/{n}]"), r.t, r.y));
    }
    Ok(seigyo_plot::step_figure(
        &format!("Exact delay against Padé models: {g}"),
        &series,
        None,
        vec![],
    ))
}

/// The margins of the loop `l` as Bode marks (frequencies scaled by `k`: 1 for rad/s, `1/(2 pi)` for Hz):
/// every gain crossover with its phase margin, the limiting phase crossover with the gain margin.
pub fn bode_marks(l: &Tf, k: f64) -> Result<seigyo_plot::BodeMarks, seigyo::Error> {
    let m = seigyo::freq::margins(l)?;
    let mut marks = seigyo_plot::BodeMarks::default();
    for c in &m.crossings.gain {
        // the marker sits on the plotted (unwrapped) phase: read it there
        let ph = seigyo::freq::bode(l, &[c.w_rad_s])
            .map(|b| b.phase_deg[0])
            .unwrap_or(c.phase_margin_deg - 180.0);
        marks.gain_crossovers.push((
            c.w_rad_s * k,
            ph,
            format!("PM {:.1} deg", c.phase_margin_deg),
        ));
    }
    if let (Some(wp), Some(gm)) = (m.phase_crossover_rad_s, m.gain_margin_db) {
        marks
            .phase_crossovers
            .push((wp * k, -gm, format!("GM {gm:.1} dB")));
    }
    Ok(marks)
}
