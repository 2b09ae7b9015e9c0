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

use seigyo::Tf;

use crate::figures::figure;
use crate::page;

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
    /// The report's title (default: from the plant).
    pub title: Option<String>,
    /// Text (Markdown paragraphs) printed under the title.
    pub notes: Option<String>,
    /// The `[plant]` table (optional for a file that only simulates).
    #[serde(default)]
    pub plant: PlantSpec,
    /// The `[analysis]` table: how the step metrics are defined, how many roots are listed.
    pub analysis: Option<AnalysisSpec>,
    /// Specifications: checked on every design, and the constraints of `rule = "spec"`.
    pub spec: Option<SpecFile>,
    /// The `[[design]]` tables.
    #[serde(default)]
    pub design: Vec<DesignSpec>,
    /// The `[[plot]]` tables.
    #[serde(default)]
    pub plot: Vec<PlotSpec>,
    /// The `[simulation]` section: a block diagram simulated with the hybrid simulator (nonlinear blocks,
    /// sampled controllers, exact delays; [`seigyo::sim::spec`]).
    pub simulation: Option<seigyo::sim::spec::SimSpec>,
    /// The `[relay]` section: relay autotuning on the plant ([`crate::relay`]).
    pub relay: Option<crate::relay::RelaySpec>,
}

#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
/// The `[plant]` table: an expression, or measured data and the model form to fit to them
/// ([`crate::identification`]).
pub struct PlantSpec {
    /// The plant's expression (the grammar of `seigyo::expr`, delays exact).
    #[serde(default)]
    pub expr: String,
    /// A measured record (CSV, TSV or whitespace; a header of names), relative to the design file.
    pub data: Option<String>,
    /// The record's input column.
    pub input: Option<String>,
    /// The record's output column.
    pub output: Option<String>,
    /// The time column (default `t`/`time`, else the first).
    pub time_column: Option<String>,
    /// The model form: `k-delay`, `fopdt` (default), `sopdt`, `ipdt`, `tf:N/D`.
    pub form: Option<String>,
    /// Instead of `form`, a free-form model: an expression whose names other than `s`, `exp`, `feedback`
    /// are the parameters (`"K*exp(-L*s)/(s*(T*s+1))"`; [`seigyo::ident::fit::ParamExpr`]).
    pub model: Option<String>,
    /// Starting values of `model`'s parameters (`{ K = 0.5, L = 0.1 }`; default from where each appears).
    pub start: Option<std::collections::BTreeMap<String, f64>>,
    /// A periodic experiment: samples per period (the FRD is estimated per excited line, then fitted).
    pub period_samples: Option<usize>,
    /// Periods skipped at the start (the transient).
    pub skip_periods: Option<usize>,
    /// Non-periodic data: Welch's H1 estimate with this segment length, then fitted. Without it or
    /// `period_samples`, the model is fitted to the time record by simulation.
    pub welch_segment: Option<usize>,
    /// Confidence level of the parameter intervals (default 0.95).
    pub confidence: Option<f64>,
    /// Bounds of the delay search (s), `[lo, hi]`.
    pub delay_bounds_s: Option<[f64; 2]>,
    /// A time fit's input between samples: `linear` (default) or `zoh` (held, a DAC's output).
    pub hold: Option<HoldSpec>,
}

/// `[plant] hold`: how a time fit reads the input between samples.
#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HoldSpec {
    /// Linear between samples.
    Linear,
    /// Held to the next sample (zero-order hold).
    Zoh,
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
    /// The design's name (unique in the file).
    pub name: String,
    /// This design's plant, when it is not `[plant]` (a mismatched or perturbed plant).
    pub plant: Option<String>,
    /// What the seed (or an experiment) observed with this design, printed beside the prediction.
    pub observed: Option<String>,
    /// Parameters of the plant expression with their ranges: the design is made for the nominal member (the
    /// midpoints); the robust rules (`optimal`, `spec`) hold on the whole family.
    pub uncertain: Option<BTreeMap<String, [f64; 2]>>,
    /// The method and its keys.
    #[serde(flatten)]
    pub method: seigyo::design::Method,
}

#[derive(Debug, Deserialize, Serialize, Default, Clone)]
#[serde(deny_unknown_fields)]
/// One `[[plot]]` table.
pub struct PlotSpec {
    /// step, disturbance, bode, nyquist, pzmap, sweep, delays, cdm, smith, pade, roots, gain-limits, digital.
    pub kind: String,
    /// The SVG's name in the output directory (without `.svg`).
    pub file: String,
    /// The designs shown (default all).
    pub designs: Option<Vec<String>>,
    /// The pole pattern of sweep and delays plots (default `multiple`).
    pub placement: Option<String>,
    /// Title (default: from the kind and the plant).
    pub title: Option<String>,
    /// Size `[width, height]` in pixels (default: the kind's own).
    pub size: Option<[u32; 2]>,
    /// Simulation horizon (s) of step, disturbance and digital plots.
    pub horizon: Option<f64>,
    /// roots: a characteristic quasi-polynomial in `s` and the parameter.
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
    /// digital: the sample time (s).
    pub ts: Option<f64>,
    /// digital: the controller output's limits `[lo, hi]`.
    pub limits: Option<[f64; 2]>,
    /// digital: a unit input disturbance from this time (s).
    pub disturbance_at: Option<f64>,
    /// simulation: the signals drawn (default all recorded, at most 8).
    pub signals: Option<Vec<String>>,
}

/// A designed controller with its loop (delays exact) and its analysis: the core's typed result, whose
/// serialised form is the design's entry of `results.json`.
pub use seigyo::design::Designed;

pub use crate::figures::{
    bode_marks, delays_figure, diagram_figure, pade_figure, smith_figure, step_markers,
    sweep_figure,
};
pub use crate::page::design_warnings;

/// What every design shares: the step definitions, the specification, the plant's expression.
pub(crate) struct Ctx<'a> {
    pub(crate) step: seigyo::time::StepOptions,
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
            responses: None,
        },
        // the caller's token, if any ([`seigyo::cancel::Cancel::scope`] around the file's evaluation)
        cancel: &seigyo::cancel::NEVER,
    };
    let mut des = d
        .method
        .design(&d.name, &cx)
        .map_err(|e| DesignError::of(&e, e.to_string()))?;
    des.observed = d.observed.clone();
    Ok(des)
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
    let text = crate::robust::read_text(path)?;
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

/// Runs a design file's `[simulation]` (an error if it has none) with its designs and writes the report;
/// returns the simulation's results and a summary.
pub fn run_sim(path: &Path, out: &Path) -> Result<(Value, String), DesignError> {
    let text = crate::robust::read_text(path)?;
    let report = build(&text, &path.display().to_string())?;
    let sim = report.results["simulation"].clone();
    if sim.is_null() {
        return Err(DesignError::Input(format!(
            "{}: no [simulation] section (see docs/design-files.md, \"Simulation\")",
            path.display()
        )));
    }
    report.write(out)?;
    let stats = &sim["stats"];
    let summary = format!(
        "simulated {} s: {} steps, {} mode switches, {} signals: {}",
        sim["options"]["horizon_s"],
        stats["steps"],
        stats["events"],
        sim["signals"].as_array().map_or(0, |s| s.len()),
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
    /// Data files written beside `results.json`: `(file name, text)` (the relay experiment's record).
    pub data: Vec<(String, String)>,
}

impl Report {
    /// Writes `results.json`, `report.md` with the SVGs, `report.html` and the data files into `out`
    /// (created).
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
        for (file, text) in &self.data {
            write(file, text)?;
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
    let (f, ident) = resolve_plant(f, origin)?;
    let (g, designs, step, relay) = evaluate_all(&f, origin)?;
    let sim = match &f.simulation {
        Some(spec) => {
            let dir = Path::new(origin).parent().unwrap_or(Path::new("."));
            let plant = (!f.plant.expr.is_empty()).then_some(&g);
            Some(
                crate::simulation::run(spec, plant, &designs, dir)
                    .map_err(|e| e.map(|x| format!("{}: {x}", path.display())))?,
            )
        }
        None => None,
    };
    let mut plots = f.plot.clone();
    if ident.is_some() && !plots.iter().any(|p| p.kind == "identification") {
        plots.insert(
            0,
            PlotSpec {
                kind: "identification".into(),
                file: "identification".into(),
                ..Default::default()
            },
        );
    }
    if relay.is_some()
        && !plots.iter().any(|p| p.kind == "relay")
        && !plots.iter().any(|p| p.file == "relay")
    {
        plots.push(PlotSpec {
            kind: "relay".into(),
            file: "relay".into(),
            ..Default::default()
        });
    }
    if sim.is_some()
        && !plots.iter().any(|p| p.kind == "simulation")
        && !plots.iter().any(|p| p.file == "simulation")
    {
        plots.push(PlotSpec {
            kind: "simulation".into(),
            file: "simulation".into(),
            ..Default::default()
        });
    }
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
    for p in &plots {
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
        if p.kind != "simulation" && f.plant.expr.is_empty() {
            return Err(DesignError::Input(format!(
                "{}: plot '{}' of kind {} needs a [plant]",
                path.display(),
                p.file,
                p.kind
            )));
        }
        let drawn = match (&sim, p.kind.as_str()) {
            (_, "identification") => match &ident {
                Some(id) => crate::identification::figure(
                    id,
                    p.title
                        .as_deref()
                        .unwrap_or("Identification: data and fitted model"),
                )
                .map(|fig| (fig, None)),
                None => Err("plot kind identification needs a [plant] with data".into()),
            },
            (Some(res), "simulation") => crate::simulation::figure(
                res,
                p.signals.as_deref(),
                p.title.as_deref().unwrap_or(&title),
            )
            .map(|fig| (fig, None)),
            (None, "simulation") => Err("plot kind simulation needs a [simulation] section".into()),
            (_, "relay") => match &relay {
                Some(run) => crate::relay::figure(
                    run,
                    p.title
                        .as_deref()
                        .unwrap_or("Relay autotuning: the limit cycle"),
                )
                .map(|fig| (fig, None)),
                None => Err("plot kind relay needs a [relay] section".into()),
            },
            _ => figure(&g, &f.plant.expr, &ctx, p, &chosen, &code),
        };
        let (mut fig, data) = drawn.map_err(|x| {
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
    let design_json = designs
        .iter()
        .map(|d| {
            serde_json::to_value(d).map_err(|e| {
                DesignError::Compute(format!(
                    "{}: design '{}': results: {e}",
                    path.display(),
                    d.name
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut results = json!({
        "title": title, "plant": g.to_string(),
        "designs": design_json,
        "figures": figures.iter().map(|f| f.0.clone()).collect::<Vec<_>>(),
        "sweeps": sweeps,
    });
    if let Some(res) = &sim {
        results["simulation"] = crate::simulation::results(res);
    }
    if let Some(id) = &ident {
        results["identification"] = crate::identification::results(id);
    }
    if let Some(run) = &relay {
        results["relay"] = crate::relay::results(run);
    }
    // The report: one list of tables and paragraphs, written as Markdown and as HTML.
    let mut blocks = page::blocks(
        f.notes.as_deref(),
        f.spec.as_ref(),
        &ctx.step,
        &designs,
        &sweeps,
    );
    if let Some(id) = &ident {
        blocks.insert(0, page::Block::Para(crate::identification::summary(id)));
        blocks.insert(0, page::Block::Heading("Identification".into()));
    }
    if let Some(run) = &relay {
        blocks.extend(crate::relay::blocks(run));
    }
    if let Some(res) = &sim {
        blocks.push(page::Block::Heading("Simulation".into()));
        blocks.push(page::Block::Para(crate::simulation::summary(res)));
    }
    let (md, html) = page::render(&title, &g, &blocks, &figures);
    let data = relay
        .iter()
        .map(|run| {
            (
                crate::relay::RECORD_FILE.to_string(),
                crate::relay::record_csv(run),
            )
        })
        .collect();
    Ok(Report {
        results,
        markdown: md,
        html,
        figures,
        data,
    })
}

/// A plant given by data: identified, and the file's `[plant] expr` set to the fitted model (its `data`
/// cleared), so that everything after reads the plant as an expression.
pub fn resolve_plant(
    f: File,
    origin: &str,
) -> Result<(File, Option<crate::identification::Identified>), DesignError> {
    if f.plant.data.is_none() {
        return Ok((f, None));
    }
    let dir = Path::new(origin).parent().unwrap_or(Path::new("."));
    let id = crate::identification::identify(&f.plant, dir, Origin(origin).display())?;
    let mut f = f;
    f.plant = PlantSpec {
        expr: id.model.to_string(),
        ..Default::default()
    };
    Ok((f, Some(id)))
}

/// Every design of a design file (no figures, no report): the controllers, their loops with the exact
/// delays, and their results as in `results.json`. Also returns the file's plant and step definitions.
pub fn evaluate(
    f: &File,
    origin: &str,
) -> Result<(Tf, Vec<Designed>, seigyo::time::StepOptions), DesignError> {
    evaluate_all(f, origin).map(|(g, d, step, _)| (g, d, step))
}

/// What [`evaluate`] gives, and the `[relay]` experiment (run before the designs: `use` makes one of its
/// controllers a design, appended after the file's).
type Evaluated = (
    Tf,
    Vec<Designed>,
    seigyo::time::StepOptions,
    Option<crate::relay::RelayRun>,
);

fn evaluate_all(f: &File, origin: &str) -> Result<Evaluated, DesignError> {
    let path = Origin(origin);
    if f.plant.data.is_some() {
        // a plant from data: identified first (the front ends call `build`, which does it once)
        let (f, _) = resolve_plant(f.clone(), origin)?;
        return evaluate_all(&f, origin);
    }
    if f.relay.is_some() && f.plant.expr.is_empty() {
        return Err(DesignError::Input(format!(
            "{}: [relay] needs a [plant] (the experiment runs on it)",
            path.display()
        )));
    }
    let g = if f.plant.expr.is_empty() && f.design.is_empty() && f.simulation.is_some() {
        // a file that only simulates: no plant (plots that need one say so)
        Tf::gain(1.0).map_err(|x| DesignError::Compute(x.to_string()))?
    } else {
        seigyo::expr::parse(&f.plant.expr)
            .map_err(|x| DesignError::Input(format!("{}: [plant] expr: {x}", path.display())))?
    };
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
    let at = |e: DesignError| e.map(|x| format!("{}: {x}", path.display()));
    let relay = match &f.relay {
        Some(spec) => {
            let run = crate::relay::run(spec, &g).map_err(at)?;
            let made = crate::relay::design(spec, &run).map_err(at)?;
            Some((run, made))
        }
        None => None,
    };
    let mut designs = Vec::new();
    let mut names = BTreeMap::new();
    let relay_design = relay.as_ref().and_then(|(_, d)| d.as_ref());
    for d in f.design.iter().chain(relay_design) {
        if names.insert(d.name.clone(), ()).is_some() {
            return Err(DesignError::Input(format!(
                "{}: two designs are named '{}'{}",
                path.display(),
                d.name,
                if relay_design.is_some_and(|r| r.name == d.name) {
                    " ([relay] use makes a design of that name)"
                } else {
                    ""
                }
            )));
        }
        designs.push(design_one(&g, d, &ctx).map_err(at)?);
    }
    Ok((g, designs, ctx.step, relay.map(|(run, _)| run)))
}
