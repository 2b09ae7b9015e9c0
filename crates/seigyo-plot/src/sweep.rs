//! Gain sweeps and limits against the delay (seed 000 Figs. 7 and 8).

use crate::figure::{Figure, Line, Panel};

/// The pole-placement sweep (seed 000 Fig. 7): `Kp`, `Ki`, `Kd`, `tau_d` against the pole frequency (Hz),
/// one panel each (their scales differ by decades), zero lines, sign changes and asymptotes marked.
pub fn sweep_figure(
    title: &str,
    f_hz: &[f64],
    gains: [&[f64]; 4],
    sign_changes_hz: [&[f64]; 4],
    asymptote_hz: &[f64],
) -> Figure {
    let names = ["Kp", "Ki (1/s)", "Kd (s)", "tau_d (s)"];
    let panels = (0..4)
        .map(|k| {
            // clip the poles of the asymptote: show the central 96 % of the values
            let mut v: Vec<f64> = gains[k].iter().cloned().filter(|x| x.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            let q = |p: f64| {
                v.get(((v.len().max(1) - 1) as f64 * p) as usize)
                    .copied()
                    .unwrap_or(0.0)
            };
            let (lo, hi) = (q(0.02), q(0.98));
            let pad = 0.1 * (hi - lo).abs().max(1e-12);
            Panel {
                x_label: "pole frequency (Hz)".into(),
                y_label: names[k].into(),
                lines: vec![Line::new(names[k], f_hz.to_vec(), gains[k].to_vec())],
                hlines: vec![(0.0, String::new())],
                vlines: sign_changes_hz[k]
                    .iter()
                    .map(|f| (*f, format!("{f:.2} Hz")))
                    .chain(
                        asymptote_hz
                            .iter()
                            .map(|f| (*f, format!("asymptote {f:.2} Hz"))),
                    )
                    .collect(),
                y_range: Some((lo.min(0.0) - pad, hi.max(0.0) + pad)),
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: title.into(),
        panels,
        size: (900, 1100),
    }
}

/// Limits against the delay (seed 000 Fig. 8): for each limit a line of frequency (Hz) against delay (s).
pub fn limits_figure(title: &str, delay_s: &[f64], limits: &[(String, Vec<f64>)]) -> Figure {
    Figure {
        title: title.into(),
        panels: vec![Panel {
            x_label: "delay (s)".into(),
            y_label: "pole frequency (Hz)".into(),
            log_y: true,
            lines: limits
                .iter()
                .map(|(l, f)| Line::new(l.clone(), delay_s.to_vec(), f.clone()))
                .collect(),
            ..Panel::default()
        }],
        size: (900, 600),
    }
}
