use super::*;

#[test]
fn scientific_ticks_are_distinct() {
    assert_eq!(sci(1.5e-4), "1.5e-4");
    assert_eq!(sci(2e-4), "2e-4");
    assert_eq!(sci(-2.25e-5), "-2.25e-5");
    assert_eq!(sci(3e7), "3e7");
    assert_eq!(tick(-1e-17, (-1.0, 1.0)), "0");
    assert_eq!(tick(0.25, (0.0, 1.0)), "0.25");
}

fn demo() -> Figure {
    let w: Vec<f64> = (0..200)
        .map(|k| 10f64.powf(-1.0 + 3.0 * k as f64 / 199.0))
        .collect();
    let mag: Vec<f64> = w.iter().map(|w| -10.0 * (1.0 + w * w).log10()).collect();
    let ph: Vec<f64> = w
        .iter()
        .map(|w| -w.atan().to_degrees() - 0.1 * w * 57.3)
        .collect();
    bode_figure(
        "G(s) = exp(-0.1 s)/(s + 1)",
        &[BodeSeries {
            label: "G".into(),
            w,
            mag_db: mag,
            phase_deg: ph,
        }],
        false,
        &BodeMarks::default(),
    )
}

#[test]
fn svg_has_labels_series_and_finite_coordinates() {
    let svg = render_svg(&demo()).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    for label in ["frequency (rad/s)", "magnitude (dB)", "phase (deg)"] {
        assert!(svg.contains(label), "missing {label}");
    }
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    assert!(svg.matches("<polyline").count() >= 2);
}

#[test]
fn png_decodes_with_the_requested_size() {
    let mut f = demo();
    f.size = (640, 480);
    let png = render_png(&f).unwrap();
    let dec = png::Decoder::new(std::io::Cursor::new(png));
    let reader = dec.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (640, 480));
}

#[test]
fn bad_data_is_refused() {
    let mut f = demo();
    f.panels[0].lines[0].y.pop();
    let r = render_svg(&f);
    assert!(matches!(r, Err(PlotError::Data(_))), "{:?}", r.map(|_| ()));
    let empty = Figure {
        title: String::new(),
        panels: vec![],
        size: (400, 300),
    };
    let r = render_svg(&empty);
    assert!(matches!(r, Err(PlotError::Data(_))), "{:?}", r.map(|_| ()));
    let mut nan = demo();
    for l in &mut nan.panels[0].lines {
        l.y.iter_mut().for_each(|v| *v = f64::NAN);
    }
    nan.panels[0].hlines.clear();
    let r = render_svg(&nan);
    assert!(matches!(r, Err(PlotError::Data(_))), "{:?}", r.map(|_| ()));
}

/// The legend has one entry per labelled series (and none for unlabelled ones), each series drawn.
#[test]
fn legend_matches_series() {
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.1).collect();
    let series: Vec<(String, Vec<f64>, Vec<f64>)> = ["alpha", "beta", "gamma"]
        .iter()
        .enumerate()
        .map(|(k, n)| {
            (
                n.to_string(),
                t.clone(),
                t.iter().map(|x| (x * (k + 1) as f64).sin()).collect(),
            )
        })
        .collect();
    let mut f = step_figure("three", &series, None, vec![]);
    f.panels[0].lines.push(Line::new("", t.clone(), t.clone()));
    let svg = render_svg(&f).unwrap();
    for n in ["alpha", "beta", "gamma"] {
        assert_eq!(svg.matches(&format!(">\n{n}\n<")).count(), 1, "{n}");
    }
    // each labelled series: its line and its legend swatch in its colour; the unlabelled one: no swatch
    for (c, n) in [
        ("#1F77B4", 2),
        ("#D62728", 2),
        ("#2CA02C", 2),
        ("#9467BD", 1),
    ] {
        assert_eq!(svg.matches(&format!("stroke=\"{c}\"")).count(), n, "{c}");
    }
}

#[test]
fn data_figures_draw_points_band_and_models() {
    let w: Vec<f64> = (0..40)
        .map(|k| 10f64.powf(-1.0 + 2.0 * k as f64 / 39.0))
        .collect();
    let mag: Vec<f64> = w.iter().map(|w| -10.0 * (1.0 + w * w).log10()).collect();
    let ph: Vec<f64> = w.iter().map(|w| -w.atan().to_degrees()).collect();
    let band = (
        mag.iter().map(|m| m - 1.0).collect(),
        mag.iter().map(|m| m + 1.0).collect(),
    );
    let data = BodeData {
        label: "measured".into(),
        w: w.clone(),
        mag_db: mag.clone(),
        phase_deg: ph.clone(),
        mag_band_db: Some(band),
    };
    let model = BodeSeries {
        label: "model".into(),
        w: w.clone(),
        mag_db: mag,
        phase_deg: ph,
    };
    let marks = BodeMarks {
        gain_crossovers: vec![],
        phase_crossovers: vec![(3.0, -6.0, "GM 6.0 dB".into())],
    };
    let f = bode_data_figure("FRD", &data, &[model], false, &marks);
    // data line, dots, two band edges, then the model
    assert_eq!(f.panels[0].lines.len(), 5);
    assert_eq!(f.panels[0].lines[4].color, Some(1));
    assert_eq!(f.panels[0].markers.len(), 1);
    let svg = render_svg(&f).unwrap();
    for label in ["measured", "model", "±1 std", "GM 6.0 dB"] {
        assert!(svg.contains(label), "missing {label}");
    }
    assert!(svg.matches("<circle").count() >= 2 * w.len());
    // Nyquist: the data without a mirror image, the model with one, the unit circle
    let re: Vec<f64> = w.iter().map(|w| 1.0 / (1.0 + w * w)).collect();
    let im: Vec<f64> = w.iter().map(|w| -w / (1.0 + w * w)).collect();
    let n = nyquist_data_figure(
        "FRD",
        &("measured".into(), re.clone(), im.clone()),
        &[("model".into(), re, im)],
    );
    assert_eq!(n.panels[0].lines.len(), 2 + 2 + 1);
    assert!(n.panels[0].lines[0].label.contains("measured"));
    assert!(render_png(&n).is_ok());
}
