//! Bode plots: magnitude and phase panels, margins marked.

use crate::figure::{Figure, Line, Marker, Panel};

/// One frequency response for [`bode_figure`]: magnitude in dB and unwrapped phase in degrees.
#[derive(Clone, Debug)]
pub struct BodeSeries {
    /// Legend.
    pub label: String,
    /// Frequencies (rad/s, or Hz when the figure says so).
    pub w: Vec<f64>,
    /// Magnitude (dB).
    pub mag_db: Vec<f64>,
    /// Phase (deg).
    pub phase_deg: Vec<f64>,
}

/// Margins to mark on a Bode plot: `(frequency, label)` on the magnitude (gain crossover) and the phase
/// (phase crossover) panels.
#[derive(Clone, Debug, Default)]
pub struct BodeMarks {
    /// Gain crossovers: `(w, phase_deg_there, label)`.
    pub gain_crossovers: Vec<(f64, f64, String)>,
    /// Phase crossovers: `(w, mag_db_there, label)`.
    pub phase_crossovers: Vec<(f64, f64, String)>,
}

/// The phase panel's range when the phase runs far past the region of interest (a dead time's phase
/// falls without bound, `-w L`): from 90 deg below the lowest of -180 deg and the marked crossovers' phases,
/// in steps of 90 deg, to the highest phase; `None` (the data's range) when the phase stays above that.
/// The curve is clipped there, every crossover stays in view.
pub fn phase_range(series: &[BodeSeries], marks: &BodeMarks) -> Option<(f64, f64)> {
    let finite = || {
        series
            .iter()
            .flat_map(|s| s.phase_deg.iter().copied())
            .filter(|v| v.is_finite())
    };
    let lo_data = finite().fold(f64::INFINITY, f64::min);
    let hi_data = finite().fold(f64::NEG_INFINITY, f64::max);
    if !(lo_data.is_finite() && hi_data.is_finite()) {
        return None;
    }
    let lowest_mark = marks
        .gain_crossovers
        .iter()
        .map(|m| m.1)
        .filter(|v| v.is_finite())
        .fold(-180.0f64, f64::min);
    let lo = ((lowest_mark - 90.0) / 90.0).floor() * 90.0;
    if lo_data >= lo {
        return None;
    }
    let hi = hi_data.max(lowest_mark);
    let pad = 0.05 * (hi - lo).max(1.0);
    Some((lo, hi + pad))
}

/// Bode plot: magnitude (dB) over phase (deg), frequency in rad/s or Hz (labelled so), margins marked;
/// the phase of a dead time is shown down to its region of interest ([`phase_range`]).
pub fn bode_figure(title: &str, series: &[BodeSeries], hz: bool, marks: &BodeMarks) -> Figure {
    let unit = if hz {
        "frequency (Hz)"
    } else {
        "frequency (rad/s)"
    };
    let mag = Panel {
        title: String::new(),
        x_label: unit.into(),
        y_label: "magnitude (dB)".into(),
        log_x: true,
        lines: series
            .iter()
            .map(|s| Line::new(s.label.clone(), s.w.clone(), s.mag_db.clone()))
            .collect(),
        hlines: vec![(0.0, "0 dB".into())],
        markers: marks
            .gain_crossovers
            .iter()
            .map(|(w, _, l)| Marker {
                label: l.clone(),
                x: *w,
                y: 0.0,
            })
            .collect(),
        ..Panel::default()
    };
    let phase_y = phase_range(series, marks);
    let phase = Panel {
        x_label: unit.into(),
        y_range: phase_y,
        y_label: "phase (deg)".into(),
        log_x: true,
        lines: series
            .iter()
            .map(|s| Line::new(String::new(), s.w.clone(), s.phase_deg.clone()))
            .collect(),
        hlines: vec![(-180.0, "-180 deg".into())],
        markers: marks
            .gain_crossovers
            .iter()
            .map(|(w, ph, l)| Marker {
                label: l.clone(),
                x: *w,
                y: *ph,
            })
            .chain(marks.phase_crossovers.iter().map(|(w, _, l)| Marker {
                label: l.clone(),
                x: *w,
                y: -180.0,
            }))
            .collect(),
        ..Panel::default()
    };
    Figure {
        title: title.into(),
        panels: vec![mag, phase],
        size: (900, 700),
    }
}

/// Measured frequency-response data for [`bode_data_figure`]: magnitude in dB and unwrapped phase in
/// degrees at each measured line, with an optional band on the magnitude.
#[derive(Clone, Debug)]
pub struct BodeData {
    /// Legend.
    pub label: String,
    /// Frequencies (rad/s, or Hz when the figure says so).
    pub w: Vec<f64>,
    /// Magnitude (dB).
    pub mag_db: Vec<f64>,
    /// Phase (deg).
    pub phase_deg: Vec<f64>,
    /// Lower and upper edges of a band on the magnitude (dB), e.g. `|G| -+ std`; a non-finite value (a
    /// lower edge `|G| - std <= 0`) leaves a gap.
    pub mag_band_db: Option<(Vec<f64>, Vec<f64>)>,
}

/// Data with more lines than this are drawn as a line only (dots would merge into one).
pub(crate) const MAX_DOTS: usize = 300;

/// The lines of measured data in palette colour 0: a thin line through the points and, up to
/// [`MAX_DOTS`] points, a dot at each.
pub(crate) fn data_lines(label: &str, x: &[f64], y: &[f64]) -> Vec<Line> {
    let mut line = Line::new(label, x.to_vec(), y.to_vec());
    line.color = Some(0);
    let mut out = vec![line];
    if x.len() <= MAX_DOTS {
        let mut dots = Line::new(String::new(), x.to_vec(), y.to_vec()).points(crate::Glyph::Dot);
        dots.color = Some(0);
        out.push(dots);
    }
    out
}

/// Bode plot of measured data (an FRD) with models over it: the data as dots joined by a line
/// (colour 0), the band dashed in the same colour, each model a line in the next colours (the models
/// are evaluated at frequencies of the caller's choice, usually the data's). Gain crossovers are
/// marked on both panels as in [`bode_figure`]; a phase crossover is marked on the magnitude panel at
/// its magnitude (`-GM` in dB), where the gain margin is read, since the data's phase may cross
/// `-180 + 360 k` degrees for any `k`.
pub fn bode_data_figure(
    title: &str,
    data: &BodeData,
    models: &[BodeSeries],
    hz: bool,
    marks: &BodeMarks,
) -> Figure {
    let mut fig = bode_figure(title, models, hz, &BodeMarks::default());
    let mut mag = data_lines(&data.label, &data.w, &data.mag_db);
    if let Some((lo, hi)) = &data.mag_band_db {
        mag.push(Line::new("±1 std", data.w.clone(), hi.clone()).dashed(0));
        mag.push(Line::new(String::new(), data.w.clone(), lo.clone()).dashed(0));
    }
    let phase = data_lines("", &data.w, &data.phase_deg);
    for (panel, mut lines) in fig.panels.iter_mut().zip([mag, phase]) {
        for (k, l) in panel.lines.iter_mut().enumerate() {
            l.color = Some(k + 1);
        }
        lines.append(&mut panel.lines);
        panel.lines = lines;
    }
    fig.panels[0].markers = marks
        .gain_crossovers
        .iter()
        .map(|(w, _, l)| Marker {
            label: l.clone(),
            x: *w,
            y: 0.0,
        })
        .chain(marks.phase_crossovers.iter().map(|(w, db, l)| Marker {
            label: l.clone(),
            x: *w,
            y: *db,
        }))
        .collect();
    fig.panels[1].markers = marks
        .gain_crossovers
        .iter()
        .map(|(w, ph, l)| Marker {
            label: l.clone(),
            x: *w,
            y: *ph,
        })
        .collect();
    fig
}
