//! A design file's plant from measured data (`[plant] data = "run.csv"`): the record read (the core's
//! parser, every problem named with its line and column), the frequency response estimated from a periodic
//! experiment (`period_samples`) or by Welch's H1 (`welch_segment`), or the model fitted to the time
//! record by simulation with the exact delay; the fitted model becomes the file's plant. The report shows
//! the FRD with the fitted model on one Bode plot and the relative misfit, and the parameters with their
//! intervals.

use std::path::Path;

use serde_json::{Value, json};

use seigyo::Tf;
use seigyo::ident::data::ReadOptions;
use seigyo::ident::fit::{
    FitOptions, Form, ModelFit, ParamExpr, fit_frd, fit_frd_expr, fit_time, fit_time_expr,
};
use seigyo::ident::frd::{PeriodicOptions, WelchOptions, periodic_frd, welch_frd};
use seigyo::ident::{Frd, Record};

use crate::design::{DesignError, PlantSpec};
use crate::text::fmt;

/// What the data gave: the fitted model (the file's plant from here on) and how it was found.
#[derive(Debug, Clone)]
pub struct Identified {
    /// The data file as written in the design file.
    pub data: String,
    /// `periodic`, `welch` or `time`.
    pub method: &'static str,
    /// The fitted model with its exact delay.
    pub model: Tf,
    /// The estimated frequency response (not for a time-domain fit).
    pub frd: Option<Frd>,
    /// The fit, its parameters and intervals.
    pub fit: ModelFit,
    /// The record's quality warnings (clipped, constant, short).
    pub quality: Vec<String>,
    /// The estimate's own notes and counts (periods used, lines, distortion).
    pub estimate: Value,
    /// The record (time-domain fits: for the figure of measured against simulated output).
    record: Option<(Record, String, String)>,
}

fn input(m: String) -> DesignError {
    DesignError::Input(m)
}

/// Reads the data and fits the model (`dir`: the design file's directory, for a relative path).
pub fn identify(p: &PlantSpec, dir: &Path, origin: &str) -> Result<Identified, DesignError> {
    let data = p.data.clone().unwrap_or_default();
    let at = |m: String| format!("{origin}: [plant] {m}");
    if !p.expr.is_empty() {
        return Err(input(at(
            "gives both expr and data: the plant is either an expression or identified from data"
                .into(),
        )));
    }
    let (Some(u), Some(y)) = (&p.input, &p.output) else {
        return Err(input(at(format!(
            "data = \"{data}\" needs input = \"COLUMN\" and output = \"COLUMN\""
        ))));
    };
    let form_s = p.form.as_deref().unwrap_or("fopdt");
    let form = Form::parse(form_s).map_err(|e| input(at(format!("form: {e}"))))?;
    let expr = match (&p.model, &p.form, &p.start) {
        (Some(_), Some(_), _) => {
            return Err(input(at(
                "gives both form and model: fit a standard form or a free-form model".into(),
            )));
        }
        (None, _, Some(_)) => {
            return Err(input(at(
                "start gives starting values for a free-form model = \"...\"".into(),
            )));
        }
        (Some(m), None, start) => {
            let mut e = ParamExpr::parse(m).map_err(|e| input(at(format!("model: {e}"))))?;
            for (k, v) in start.iter().flatten() {
                e.set_start(k, *v)
                    .map_err(|e| input(at(format!("start: {e}"))))?;
            }
            Some(e)
        }
        (None, _, None) => None,
    };
    let path = dir.join(&data);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| input(at(format!("cannot read data {}: {e}", path.display()))))?;
    let rec = Record::parse(
        &text,
        &ReadOptions {
            time_column: p.time_column.clone(),
            ..Default::default()
        },
    )
    .map_err(|e| input(at(format!("data {}: {e}", path.display()))))?;
    let quality: Vec<String> = rec.quality().iter().map(|q| q.to_string()).collect();
    let opts = FitOptions {
        confidence: p.confidence.unwrap_or(0.95),
        delay_bounds_s: p.delay_bounds_s.map(|b| (b[0], b[1])),
        input_hold: match p.hold {
            Some(crate::design::HoldSpec::Zoh) => seigyo::ident::fit::InputHold::Zoh,
            _ => seigyo::ident::fit::InputHold::Linear,
        },
        ..Default::default()
    };
    // the core says whether a failure is the data's fault (input) or a fit without an answer
    let core = |what: &str, e: seigyo::Error| {
        let m = at(format!("{what}: {e}"));
        if e.is_input_error() {
            DesignError::Input(m)
        } else {
            DesignError::Compute(m)
        }
    };
    let (method, frd, estimate) = match (p.period_samples, p.welch_segment) {
        (Some(_), Some(_)) => {
            return Err(input(at(
                "give period_samples (a periodic experiment) or welch_segment (non-periodic data), not both"
                    .into(),
            )));
        }
        (Some(n), None) => {
            let po = PeriodicOptions {
                period_samples: n,
                lines: None,
                skip_periods: p.skip_periods.unwrap_or(0),
            };
            let e = periodic_frd(&rec, u, y, &po).map_err(|e| core("frequency response", e))?;
            let est = json!({
                "period_samples": n, "periods_used": e.periods_used, "lines": e.lines,
                "distortion": e.distortion, "notes": e.notes,
            });
            ("periodic", Some(e.frd), est)
        }
        (None, Some(seg)) => {
            let wo = WelchOptions {
                segment_samples: seg,
                ..Default::default()
            };
            let f = welch_frd(&rec, u, y, &wo).map_err(|e| core("frequency response", e))?;
            let est = json!({"segment_samples": seg, "notes": f.notes});
            ("welch", Some(f), est)
        }
        (None, None) => ("time", None, json!({})),
    };
    if frd.is_some() && p.hold.is_some() {
        return Err(input(at(
            "hold is for a time fit (no period_samples or welch_segment): an FRD has no input between samples".into(),
        )));
    }
    let fit = match (&frd, &expr) {
        (Some(f), None) => fit_frd(f, form, &opts),
        (None, None) => fit_time(&rec, u, y, form, &opts),
        (Some(f), Some(e)) => fit_frd_expr(f, e, &opts),
        (None, Some(e)) => fit_time_expr(&rec, u, y, e, &opts),
    }
    .map_err(|e| core("fit", e))?;
    Ok(Identified {
        data,
        method,
        model: fit.model.clone(),
        frd,
        fit,
        quality,
        estimate,
        record: (method == "time").then(|| (rec, u.clone(), y.clone())),
    })
}

/// The `identification` entry of `results.json`.
pub fn results(id: &Identified) -> Value {
    let mut v = json!({
        "data": id.data,
        "method": id.method,
        "model": id.model.to_string(),
        "fit": serde_json::to_value(&id.fit).unwrap_or(Value::Null),
        "quality": id.quality,
        "estimate": id.estimate,
    });
    if let Some(f) = &id.frd {
        v["frd"] = serde_json::to_value(f).unwrap_or(Value::Null);
    }
    v
}

/// The figure: the FRD (points) and the fitted model (line) on one Bode plot, and the relative misfit
/// `|G^ - G| / |G|` per frequency; for a time-domain fit, the measured output against the model's.
pub fn figure(id: &Identified, title: &str) -> Result<seigyo_plot::Figure, String> {
    if let Some((rec, u, y)) = &id.record {
        let (Some(us), Some(ys)) = (rec.signal(u), rec.signal(y)) else {
            return Err("the record lost its columns".into());
        };
        let sim = seigyo::time::simulate(
            &id.model,
            &seigyo::time::Input::Samples { t: &rec.t, u: us },
            &rec.t,
            None,
        )
        .map_err(|e| e.to_string())?;
        let mut f = seigyo_plot::step_figure(title, &[], None, vec![]);
        f.panels[0].lines = vec![
            seigyo_plot::Line::new(format!("measured {y}"), rec.t.clone(), ys.to_vec()),
            seigyo_plot::Line::new(format!("model: {}", id.model), rec.t.clone(), sim.y.clone()),
        ];
        f.panels[0].y_label = y.clone();
        f.panels[0].legend = seigyo_plot::LegendAt::LowerRight;
        return Ok(f);
    }
    let Some(frd) = &id.frd else {
        return Err("no frequency response to draw".into());
    };
    let w = &frd.freq_rad_s;
    let data_series = seigyo_plot::BodeSeries {
        label: format!("FRD ({})", id.method),
        w: w.clone(),
        mag_db: frd
            .response
            .iter()
            .map(|g| 20.0 * g.norm().log10())
            .collect(),
        phase_deg: unwrap_deg(frd.response.iter().map(|g| g.arg()).collect()),
    };
    let (w0, w1) = (w[0], w[w.len() - 1]);
    let dense: Vec<f64> = (0..400)
        .map(|i| w0 * (w1 / w0).powf(i as f64 / 399.0))
        .collect();
    let b = seigyo::freq::bode(&id.model, &dense).map_err(|e| e.to_string())?;
    let model_series = seigyo_plot::BodeSeries {
        label: format!("fit: {}", id.model),
        w: dense,
        mag_db: b.mag_db,
        phase_deg: b.phase_deg,
    };
    // the data's phase unwrapped from the model's at the first line (the same branch)
    let mut data_series = data_series;
    if let (Some(p0), Some(m0)) = (
        data_series.phase_deg.first(),
        model_series.phase_deg.first(),
    ) {
        let shift = 360.0 * ((m0 - p0) / 360.0).round();
        data_series.phase_deg.iter_mut().for_each(|p| *p += shift);
    }
    let mut f = seigyo_plot::bode_figure(
        title,
        &[data_series, model_series],
        false,
        &Default::default(),
    );
    for p in &mut f.panels {
        if let Some(l) = p.lines.first_mut() {
            l.points = Some(seigyo_plot::Glyph::Dot);
        }
    }
    let cmp = frd.compare(&id.model);
    let mut misfit = f.panels[0].clone();
    misfit.lines = vec![seigyo_plot::Line::new(
        "|G^ - G| / |G|",
        w.clone(),
        cmp.rel_error.clone(),
    )];
    misfit.hlines.clear();
    misfit.markers.clear();
    misfit.y_label = "relative misfit".into();
    f.panels.push(misfit);
    f.size = (900, 900);
    Ok(f)
}

fn unwrap_deg(rad: Vec<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(rad.len());
    let mut off = 0.0;
    let mut prev: Option<f64> = None;
    for r in rad {
        if let Some(p) = prev {
            let d = r - p;
            off -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        }
        prev = Some(r);
        out.push((r + off).to_degrees());
    }
    out
}

/// The report's paragraph: data, method, model, and each parameter with its interval.
pub fn summary(id: &Identified) -> String {
    let f = &id.fit;
    let mut s = format!(
        "The plant was identified from `{}` ({}): **{}** ({} data, rms residual {}, AIC {}).",
        id.data,
        match id.method {
            "periodic" => "periodic experiment, averaged spectra per excited line",
            "welch" => "Welch H1 estimate",
            _ => "output-error fit by simulation with the exact delay",
        },
        id.model,
        f.n_data,
        fmt(f.rms_residual),
        fmt(f.aic)
    );
    for p in &f.parameters {
        s.push_str(&format!(
            " `{}` = {} (std {}, {} % interval [{}, {}]);",
            p.name,
            fmt(p.value),
            fmt(p.std_err),
            fmt(100.0 * f.confidence),
            fmt(p.ci.0),
            fmt(p.ci.1)
        ));
    }
    if s.ends_with(';') {
        s.pop();
        s.push('.');
    }
    for q in &id.quality {
        s.push_str(&format!(" Warning: {q}."));
    }
    for n in &f.notes {
        s.push_str(&format!(" Note: {n}."));
    }
    s
}
