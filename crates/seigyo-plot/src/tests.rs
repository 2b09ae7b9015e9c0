use super::*;

#[test]
fn scientific_ticks_are_distinct() {
    assert_eq!(sci(1.5e-4), "1.5e-4");
    assert_eq!(sci(2e-4), "2e-4");
    assert_eq!(sci(-2.25e-5), "-2.25e-5");
    assert_eq!(sci(3e7), "3e7");
    assert_eq!(tick(-1e-17, (-1.0, 1.0), false), "0");
    assert_eq!(tick(0.25, (0.0, 1.0), false), "0.25");
}

/// Issue 18 item 6: a log axis has no zero. 1 on an axis from 0.01 to 1e10 was snapped to "0" (within
/// 1e-9 of the range's span, 10).
#[test]
fn log_axis_labels_one_as_one() {
    assert_eq!(tick(1.0, (0.01, 1e10), true), "1");
    assert_eq!(tick(1e-3, (1e-4, 1e10), true), "0.001");
    // the whole figure: a Bode plot over 12 decades labels 1 as 1 and has no "0" frequency label
    let w: Vec<f64> = (0..300)
        .map(|k| 10f64.powf(-2.0 + 12.0 * k as f64 / 299.0))
        .collect();
    let f = bode_figure(
        "wide",
        &[BodeSeries {
            label: String::new(),
            mag_db: w.iter().map(|w| -20.0 * w.log10()).collect(),
            phase_deg: w.iter().map(|_| -90.0).collect(),
            w: w.clone(),
        }],
        false,
        &BodeMarks::default(),
    );
    let svg = render_svg(&f).unwrap();
    let labels = texts(&svg);
    let freq: Vec<&str> = labels
        .iter()
        .map(|(_, t)| t.as_str())
        .filter(|t| t.contains('e') || *t == "1" || *t == "0")
        .collect();
    assert!(freq.contains(&"1"), "{labels:?}");
    // the magnitude axis has a 0 dB label, the frequency axes none: count the "0"s at the frequency axes'
    // height (below the panels' plotting areas) by their y position
    let zero_ys: Vec<f64> = labels
        .iter()
        .filter(|(_, t)| t == "0")
        .map(|(y, _)| *y)
        .collect();
    assert!(zero_ys.len() <= 2, "{zero_ys:?}");
}

/// Issue 18 item 6: log ticks below 1 when the range starts there (the stability limits gamma_i* of a
/// coefficient diagram are often 0.3 to 0.5 and had no label).
#[test]
fn log_ticks_reach_below_one() {
    let t = log_ticks(0.3, 3.0, 6.0);
    assert!(t.iter().any(|x| *x < 1.0) && t.len() >= 3, "{t:?}");
    assert_eq!(t, vec![0.5, 1.0, 2.0]);
    assert_eq!(
        log_ticks(0.01, 1000.0, 8.0),
        vec![0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]
    );
    assert_eq!(log_ticks(0.15, 0.6, 20.0), vec![0.2, 0.3, 0.4, 0.5, 0.6]);
    let many = log_ticks(1e-10, 1e10, 6.0);
    assert!(many.len() <= 7 && many.len() >= 2, "{many:?}");
    // no two labels closer than a slot: 0.7, 0.8, 0.9 are not all labelled on a short axis
    let short = log_ticks(0.38, 2.5, 8.0);
    assert!(
        short
            .windows(2)
            .all(|w| (w[1] / w[0]).log10() >= (2.5f64 / 0.38).log10() / 8.0 * 0.999),
        "{short:?}"
    );
    assert!(short.iter().any(|x| *x < 1.0), "{short:?}");
    // a range within one multiple gets its ends
    assert_eq!(log_ticks(1.1, 1.9, 6.0), vec![1.1, 1.9]);
    // the coefficient diagram's gamma panel: gamma_i* from 0.4 to 0.5 labelled
    let f = coefficient_diagram_figure("cd", &[3.125, 3.125, 1.25, 0.25], &[2.5, 2.0], &[0.4, 0.5]);
    let svg = render_svg(&f).unwrap();
    let labels = texts(&svg);
    assert!(
        labels
            .iter()
            .any(|(_, t)| t.parse::<f64>().is_ok_and(|v| v > 0.0 && v < 1.0)),
        "no gamma label below 1: {labels:?}"
    );
}

/// The `<text>` elements of an SVG: `(y, text)`.
fn texts(svg: &str) -> Vec<(f64, String)> {
    let mut out = Vec::new();
    for part in svg.split("<text").skip(1) {
        let (head, rest) = match part.split_once('>') {
            Some(x) => x,
            None => continue,
        };
        let body = rest
            .split("</text>")
            .next()
            .unwrap_or("")
            .trim()
            .to_string();
        let y = head
            .split(" y=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN);
        out.push((y, body));
    }
    out
}

/// The `<text>` elements with their position and font size: `(x, y, size, text)`.
fn text_boxes(svg: &str) -> Vec<(f64, f64, f64, String)> {
    let attr = |head: &str, name: &str| -> f64 {
        head.split(&format!(" {name}=\""))
            .nth(1)
            .and_then(|r| r.split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    svg.split("<text")
        .skip(1)
        .filter_map(|part| {
            let (head, rest) = part.split_once('>')?;
            let body = rest.split("</text>").next()?.trim().to_string();
            Some((
                attr(head, "x"),
                attr(head, "y"),
                attr(head, "font-size"),
                body,
            ))
        })
        .collect()
}

/// Issue 18 item 6: every text of a figure drawn at its own size is at least 11 px (ticks, axis names,
/// marker and reference-line labels, legends).
#[test]
fn texts_are_at_least_11_px() {
    let mut f = demo();
    f.panels[0].markers.push(Marker {
        label: "PM 50 deg".into(),
        x: 1.0,
        y: -3.0,
    });
    f.panels[1].lines[0].label = "L".into();
    let svg = render_svg(&f).unwrap();
    let boxes = text_boxes(&svg);
    assert!(boxes.len() > 20);
    for (_, _, size, t) in &boxes {
        assert!(*size >= 11.0, "'{t}' at {size} px");
    }
}

/// Issue 18 item 6: marker labels that would overlap are placed apart (three crossovers at nearly one
/// point, a band's two labels).
#[test]
fn marker_labels_do_not_overlap() {
    let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.05).collect();
    let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
    let markers = vec![
        Marker {
            label: "peak 1.010 at 2.444 s".into(),
            x: 2.44,
            y: 0.99,
        },
        Marker {
            label: "settled 1.945 s".into(),
            x: 2.3,
            y: 0.985,
        },
        Marker {
            label: "third label here".into(),
            x: 2.5,
            y: 0.98,
        },
    ];
    let f = step_figure("s", &[("y".into(), t, y)], Some((1.0, 0.02)), markers);
    let svg = render_svg(&f).unwrap();
    let boxes: Vec<(f64, f64, f64, String)> = text_boxes(&svg)
        .into_iter()
        .filter(|b| {
            b.3.contains("peak")
                || b.3.contains("settled")
                || b.3.contains("third")
                || b.3.contains('%')
        })
        .collect();
    assert_eq!(boxes.len(), 4, "{boxes:?}");
    // DejaVu Sans: at most 0.65 em per character
    let rect = |b: &(f64, f64, f64, String)| {
        (
            b.0,
            b.1,
            b.0 + 0.65 * b.2 * b.3.chars().count() as f64,
            b.1 + b.2,
        )
    };
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            let (a, b) = (rect(&boxes[i]), rect(&boxes[j]));
            let apart = a.2 <= b.0 || b.2 <= a.0 || a.3 <= b.1 || b.3 <= a.1;
            assert!(
                apart,
                "'{}' and '{}' overlap: {a:?} {b:?}",
                boxes[i].3, boxes[j].3
            );
        }
    }
}

/// Issue 18 item 6: the phase of a dead time (-w L without bound, here to -1400 deg) is shown down to its
/// region of interest, the crossovers in view.
#[test]
fn dead_time_phase_is_limited_to_the_crossovers() {
    let w: Vec<f64> = (0..300)
        .map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 299.0))
        .collect();
    // L = e^{-s}/s: |L| = 1/w, phase -90 - w (deg from rad)
    let s = BodeSeries {
        label: String::new(),
        mag_db: w.iter().map(|w| -20.0 * w.log10()).collect(),
        phase_deg: w.iter().map(|w| -90.0 - w.to_degrees()).collect(),
        w: w.clone(),
    };
    assert!(s.phase_deg.iter().cloned().fold(0.0, f64::min) < -1400.0);
    let marks = BodeMarks {
        gain_crossovers: vec![(1.0, -90.0 - 1f64.to_degrees(), "PM 32.7 deg".into())],
        phase_crossovers: vec![(1.6, -3.9, "GM 3.9 dB".into())],
    };
    let (lo, hi) = phase_range(std::slice::from_ref(&s), &marks).unwrap();
    assert_eq!(lo, -270.0);
    assert!(hi > -90.0 && hi < 0.0, "{hi}");
    let f = bode_figure("delay", &[s], false, &marks);
    assert_eq!(f.panels[1].y_range, Some((lo, hi)));
    let svg = render_svg(&f).unwrap();
    let low = texts(&svg)
        .into_iter()
        .filter_map(|(_, t)| t.parse::<f64>().ok())
        .fold(0.0, f64::min);
    assert!(low >= -270.0, "a phase label at {low}");
    // a loop whose phase stays above it keeps the data's range
    let mild = BodeSeries {
        label: String::new(),
        mag_db: vec![0.0, -10.0],
        phase_deg: vec![-90.0, -200.0],
        w: vec![1.0, 10.0],
    };
    assert_eq!(phase_range(&[mild], &BodeMarks::default()), None);
}

/// Issue 18 item 6: a root map shows every root whole and the imaginary axis (the report's map cut the
/// roots at its edges and left the axis out).
#[test]
fn root_map_shows_every_root_and_the_axis() {
    let roots = [(-1.886, 0.0), (-1.557, 2.05), (-1.557, -2.05)];
    let ((x0, x1), (y0, y1)) = root_map_ranges(&roots);
    assert!(x1 > 0.0 && x0 < -1.886 - 0.1, "{x0} {x1}");
    assert!(y1 > 2.05 * 1.1 && y0 < -2.05 * 1.1 && (y0 + y1).abs() < 1e-12);
    // real roots only: a visible imaginary extent
    let ((_, _), (a, b)) = root_map_ranges(&[(-2.0, 0.0), (-1.0, 0.0)]);
    assert!(b > 0.5 && a < -0.5);
    let f = pzmap_figure("r", &roots, &[]);
    assert_eq!(f.panels[0].legend, LegendAt::Best);
    assert!(render_svg(&f).is_ok());
}

/// The data model as JSON (what the studio draws): pairs as arrays, gaps as null, grey as -1.
#[test]
fn figure_serialises_for_a_browser() {
    let mut f = step_figure(
        "s",
        &[("y".into(), vec![0.0, 1.0], vec![f64::NAN, 1.0])],
        Some((1.0, 0.02)),
        vec![],
    );
    f.panels[0]
        .lines
        .push(Line::new("", vec![0.0], vec![0.0]).dashed(usize::MAX));
    f.panels[0].x_range = Some((0.0, 2.0));
    let v = serde_json::to_value(&f).unwrap();
    assert_eq!(v["size"], serde_json::json!([900, 500]));
    assert_eq!(v["panels"][0]["lines"][0]["y"][0], serde_json::Value::Null);
    assert_eq!(v["panels"][0]["lines"][1]["color"], serde_json::json!(-1));
    assert_eq!(v["panels"][0]["x_range"], serde_json::json!([0.0, 2.0]));
    assert_eq!(
        v["panels"][0]["hlines"][0][1],
        serde_json::json!("±2 % band")
    );
    assert_eq!(v["panels"][0]["legend"], serde_json::json!("lower_right"));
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
