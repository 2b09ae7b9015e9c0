//! Frequency-response data (FRD): a complex response at a list of frequencies, with its uncertainty.

use num_complex::Complex64;
use serde::Serialize;

/// Frequency-response data: `response[k]` at `freq_rad_s[k]`, with the estimate's standard deviation.
///
/// Serialises to, and deserialises from, the FRD document format of [`super::frd_format`]
/// (`"kind": "frd"`, `"format_version": 1`, these fields): what `seigyo ident frd -o` writes and
/// every command that takes an FRD file reads ([`Frd::read`], validated by [`Frd::validate`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Frd {
    /// Frequencies (rad/s), strictly increasing, positive.
    pub freq_rad_s: Vec<f64>,
    /// The complex response at each frequency (JSON: `[{"re", "im"}, ...]`).
    pub response: Vec<Complex64>,
    /// Standard deviation of each response estimate (of the complex value, `sqrt(E|G^ - G|^2)`), when
    /// known.
    pub std_dev: Option<Vec<f64>>,
    /// Coherence (0..1) or its periodic equivalent, when estimated.
    pub coherence: Option<Vec<f64>>,
    /// How it was obtained (method, periods, averaging, windows), in words.
    pub notes: Vec<String>,
}

use super::data::{Record, Window};
use crate::freq::{Crossings, GainCrossing, PhaseCrossing};
use crate::tf::Tf;
use crate::{Error, Result};
use rustfft::FftPlanner;
use std::f64::consts::PI;

type C = Complex64;

/// Options of [`periodic_frd`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PeriodicOptions {
    /// Samples per period `N` of the periodic excitation.
    pub period_samples: usize,
    /// Excited harmonic indices `k` (frequency `k fs / N`); `None`: detected from the input's averaged
    /// spectrum (lines above -60 dB of the largest and, with two periods or more, above 10 times their
    /// own standard deviation).
    pub lines: Option<Vec<usize>>,
    /// Whole periods dropped at the start (the transient).
    pub skip_periods: usize,
}

impl PeriodicOptions {
    /// Period `N`, lines detected, no period skipped.
    pub fn new(period_samples: usize) -> Self {
        PeriodicOptions {
            period_samples,
            lines: None,
            skip_periods: 0,
        }
    }
}

/// Levels at the non-excited lines inside the excited band (`min(lines)..=max(lines)`), by parity of
/// the harmonic index: with an odd (random-odd) multisine, output at non-excited odd lines is odd
/// nonlinear distortion, at even lines even distortion (Pintelon & Schoukens 2012, §3.4).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Distortion {
    /// Rms of `|Y^_k|` over the non-excited odd lines in band (0 if none).
    pub odd_level: f64,
    /// Rms of `|Y^_k|` over the non-excited even lines in band (0 if none).
    pub even_level: f64,
    /// Rms of the noise standard deviation of `Y^_k` over those lines (0 with a single period).
    pub noise_level: f64,
    /// `odd_level^2 > 4 noise_level^2 + (1e-9 y_excited)^2` (`y_excited`: rms output at excited lines).
    pub odd_detected: bool,
    /// The same for the even lines.
    pub even_detected: bool,
    /// Number of non-excited odd lines in band.
    pub odd_lines: usize,
    /// Number of non-excited even lines in band.
    pub even_lines: usize,
}

/// Result of [`periodic_frd`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PeriodicFrd {
    /// The estimate at the excited lines, with its standard deviation and the periodic coherence.
    pub frd: Frd,
    /// The excited harmonic indices, one per [`Frd::freq_rad_s`] entry.
    pub lines: Vec<usize>,
    /// Standard deviation of the averaged output line `Y^_k` at each excited line (signal units, line
    /// amplitude: a cosine of amplitude `A` is a line of modulus `A`).
    pub noise_std: Vec<f64>,
    /// The same for the averaged input line `U^_k`.
    pub input_noise_std: Vec<f64>,
    /// Averaged output `|Y^_k|` at each excited line.
    pub output_level: Vec<f64>,
    /// Non-excited harmonics `1 <= k < N/2`.
    pub nonexcited_lines: Vec<usize>,
    /// `|Y^_k|` at each non-excited line: nonlinear distortion plus noise.
    pub distortion_level: Vec<f64>,
    /// Standard deviation of `Y^_k` at each non-excited line (`None` with a single period).
    pub nonexcited_noise_std: Option<Vec<f64>>,
    /// Summary by parity inside the excited band.
    pub distortion: Distortion,
    /// Periods averaged.
    pub periods_used: usize,
    /// What was done and found, in words.
    pub notes: Vec<String>,
}

fn signals<'a>(rec: &'a Record, input: &str, output: &str) -> Result<(&'a [f64], &'a [f64], f64)> {
    let get = |name: &str| {
        rec.signal(name).ok_or_else(|| {
            Error::InvalidInput(format!(
                "no signal named '{name}' in the record; it has: {}",
                rec.names.join(", ")
            ))
        })
    };
    let u = get(input)?;
    let y = get(output)?;
    let ts = rec.sample_time().ok_or_else(|| {
        Error::InvalidInput(
            "frequency-response estimation needs uniform samples: resample the record first".into(),
        )
    })?;
    let lo = u.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo == hi {
        return Err(Error::InvalidInput(format!(
            "the input '{input}' is constant ({lo}): it excites nothing"
        )));
    }
    Ok((u, y, 1.0 / ts))
}

/// Frequency response from a periodic excitation, line by line (Pintelon & Schoukens, System
/// Identification, 2nd ed. 2012, §2.5, "FRF measurements using periodic excitations").
///
/// Each of the `M` periods `l` after `skip_periods` is transformed, `U_l[k] = (2/N) sum_n u[n] e^{-j 2 pi
/// k n / N}` (likewise `Y_l`; one FFT plan, buffers allocated once). The spectra are averaged first and
/// then divided, `G^ = Y^ / U^` with `Y^ = mean_l Y_l`, `U^ = mean_l U_l`: this is unbiased with noise on
/// the input too (errors-in-variables), unlike averaging `Y_l / U_l`. The sample (co)variances
/// `s2_Y = sum |Y_l - Y^|^2 / (M-1)`, `s2_U`, `s2_YU = sum (Y_l - Y^)(U_l - U^)^* / (M-1)` give the
/// linearised variance `var G^ = |G^|^2 / M (s2_Y/|Y^|^2 + s2_U/|U^|^2 - 2 Re(s2_YU / (Y^ U^*)))`
/// (ibid.), whose root is [`Frd::std_dev`]. The periodic coherence
/// `|sum_l Y_l U_l^*|^2 / (sum_l |U_l|^2 sum_l |Y_l|^2)` is 1 without noise. Non-excited lines carry
/// nonlinear distortion (and noise): see [`PeriodicFrd::distortion`].
///
/// Refuses: unknown signals, non-uniform samples, a constant input, fewer than `skip_periods + 1`
/// whole periods (with exactly one period left the standard deviation is `None`, with a note), requested
/// lines outside `1..N/2` or not excited by the input (below 1e-6 of its largest line).
pub fn periodic_frd(
    rec: &Record,
    input: &str,
    output: &str,
    opts: &PeriodicOptions,
) -> Result<PeriodicFrd> {
    let (u, y, fs) = signals(rec, input, output)?;
    let n = opts.period_samples;
    if n < 4 {
        return Err(Error::InvalidInput(format!(
            "period of {n} samples: at least 4 are needed"
        )));
    }
    let total = u.len() / n;
    if total < opts.skip_periods + 1 {
        return Err(Error::InvalidInput(format!(
            "the record holds {total} whole period(s) of {n} samples; skipping {} leaves none: at \
             least {} periods are needed ({} for a standard deviation)",
            opts.skip_periods,
            opts.skip_periods + 1,
            opts.skip_periods + 2
        )));
    }
    let m = total - opts.skip_periods;
    let h = n / 2 + 1;
    let fft = FftPlanner::<f64>::new().plan_fft_forward(n);
    let mut buf = vec![C::new(0.0, 0.0); n];
    let mut scratch = vec![C::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut us = vec![C::new(0.0, 0.0); m * h];
    let mut ys = vec![C::new(0.0, 0.0); m * h];
    let scale = 2.0 / n as f64;
    for l in 0..m {
        let start = (opts.skip_periods + l) * n;
        for (sig, dst) in [(u, &mut us), (y, &mut ys)] {
            for (b, &v) in buf.iter_mut().zip(&sig[start..start + n]) {
                *b = C::new(v, 0.0);
            }
            fft.process_with_scratch(&mut buf, &mut scratch);
            for (d, b) in dst[l * h..(l + 1) * h].iter_mut().zip(&buf) {
                *d = b * scale;
            }
        }
    }
    let mf = m as f64;
    let mut um = vec![C::new(0.0, 0.0); h];
    let mut ym = vec![C::new(0.0, 0.0); h];
    for l in 0..m {
        for k in 0..h {
            um[k] += us[l * h + k] / mf;
            ym[k] += ys[l * h + k] / mf;
        }
    }
    // Sample (co)variances of single-period lines.
    let mut s2u = vec![0.0; h];
    let mut s2y = vec![0.0; h];
    let mut s2yu = vec![C::new(0.0, 0.0); h];
    let mut syu = vec![C::new(0.0, 0.0); h];
    let mut suu = vec![0.0; h];
    let mut syy = vec![0.0; h];
    for l in 0..m {
        for k in 0..h {
            let du = us[l * h + k] - um[k];
            let dy = ys[l * h + k] - ym[k];
            s2u[k] += du.norm_sqr();
            s2y[k] += dy.norm_sqr();
            s2yu[k] += dy * du.conj();
            syu[k] += ys[l * h + k] * us[l * h + k].conj();
            suu[k] += us[l * h + k].norm_sqr();
            syy[k] += ys[l * h + k].norm_sqr();
        }
    }
    if m >= 2 {
        let d = mf - 1.0;
        for k in 0..h {
            s2u[k] /= d;
            s2y[k] /= d;
            s2yu[k] /= d;
        }
    }
    let kmax = (n - 1) / 2; // lines 1..=kmax lie strictly below Nyquist
    let top = (1..=kmax).fold(0.0f64, |a, k| a.max(um[k].norm()));
    let mut notes = Vec::new();
    let lines: Vec<usize> = match &opts.lines {
        Some(req) => {
            let outside: Vec<usize> = req
                .iter()
                .copied()
                .filter(|&k| k == 0 || k > kmax)
                .collect();
            if !outside.is_empty() {
                return Err(Error::InvalidInput(format!(
                    "lines {outside:?} are outside 1..={kmax} (below Nyquist for N = {n})"
                )));
            }
            let weak: Vec<usize> = req
                .iter()
                .copied()
                .filter(|&k| !(um[k].norm() > 1e-6 * top))
                .collect();
            if !weak.is_empty() {
                return Err(Error::InvalidInput(format!(
                    "the input '{input}' does not excite lines {weak:?} (below 1e-6 of its largest line): \
                     request only excited lines, or let them be detected"
                )));
            }
            let mut l = req.clone();
            l.sort_unstable();
            l.dedup();
            l
        }
        None => {
            let l: Vec<usize> = (1..=kmax)
                .filter(|&k| {
                    um[k].norm() > 1e-3 * top
                        && (m < 2 || um[k].norm() > 10.0 * (s2u[k] / mf).sqrt())
                })
                .collect();
            notes.push(format!(
                "{} excited lines detected in '{input}' (above -60 dB of the largest{})",
                l.len(),
                if m >= 2 {
                    " and 10 standard deviations"
                } else {
                    ""
                }
            ));
            l
        }
    };
    if lines.is_empty() {
        return Err(Error::InvalidInput(format!(
            "no excited line found in '{input}' with a period of {n} samples: check the period"
        )));
    }
    let mut freq = Vec::with_capacity(lines.len());
    let mut resp = Vec::with_capacity(lines.len());
    let mut std = Vec::with_capacity(lines.len());
    let mut coh = Vec::with_capacity(lines.len());
    let mut noise_std = Vec::with_capacity(lines.len());
    let mut input_noise_std = Vec::with_capacity(lines.len());
    let mut output_level = Vec::with_capacity(lines.len());
    for &k in &lines {
        let g = ym[k] / um[k];
        freq.push(2.0 * PI * k as f64 * fs / n as f64);
        resp.push(g);
        let rel = s2y[k] / ym[k].norm_sqr().max(f64::MIN_POSITIVE) + s2u[k] / um[k].norm_sqr()
            - 2.0 * (s2yu[k] / (ym[k] * um[k].conj())).re;
        let v = if ym[k].norm_sqr() > 0.0 {
            g.norm_sqr() / mf * rel
        } else {
            s2y[k] / (mf * um[k].norm_sqr())
        };
        std.push(v.max(0.0).sqrt());
        coh.push((syu[k].norm_sqr() / (suu[k] * syy[k])).min(1.0));
        noise_std.push((s2y[k] / mf).sqrt());
        input_noise_std.push((s2u[k] / mf).sqrt());
        output_level.push(ym[k].norm());
    }
    let mut excited = vec![false; h];
    for &k in &lines {
        excited[k] = true;
    }
    let nonexcited: Vec<usize> = (1..=kmax).filter(|&k| !excited[k]).collect();
    let distortion_level: Vec<f64> = nonexcited.iter().map(|&k| ym[k].norm()).collect();
    let ne_std: Vec<f64> = nonexcited.iter().map(|&k| (s2y[k] / mf).sqrt()).collect();
    let (lo, hi) = (lines[0], lines[lines.len() - 1]);
    let (mut so, mut se, mut sn, mut no, mut ne) = (0.0, 0.0, 0.0, 0usize, 0usize);
    for (i, &k) in nonexcited.iter().enumerate() {
        if k < lo || k > hi {
            continue;
        }
        if k % 2 == 1 {
            so += distortion_level[i].powi(2);
            no += 1;
        } else {
            se += distortion_level[i].powi(2);
            ne += 1;
        }
        sn += ne_std[i].powi(2);
    }
    let rms = |s: f64, c: usize| if c > 0 { (s / c as f64).sqrt() } else { 0.0 };
    let noise_level = rms(sn, no + ne);
    let y_exc = rms(output_level.iter().map(|v| v * v).sum(), output_level.len());
    let floor = 4.0 * noise_level * noise_level + (1e-9 * y_exc).powi(2);
    let distortion = Distortion {
        odd_level: rms(so, no),
        even_level: rms(se, ne),
        noise_level,
        odd_detected: no > 0 && rms(so, no).powi(2) > floor,
        even_detected: ne > 0 && rms(se, ne).powi(2) > floor,
        odd_lines: no,
        even_lines: ne,
    };
    let trailing = u.len() - total * n;
    notes.insert(
        0,
        format!(
            "periodic FRD: {m} period(s) of N = {n} samples at {fs} Hz averaged ({} skipped, {trailing} \
             trailing samples ignored); averaged U and Y spectra, then divided (errors-in-variables \
             robust, Pintelon & Schoukens 2012 §2.5)",
            opts.skip_periods
        ),
    );
    if m < 2 {
        notes.push("a single period: no standard deviation, coherence or noise level".into());
    }
    if distortion.odd_detected || distortion.even_detected {
        notes.push(format!(
            "nonlinear distortion at non-excited lines in band: odd {} (rms {:.3e}), even {} (rms \
             {:.3e}), noise {:.3e}",
            distortion.odd_detected,
            distortion.odd_level,
            distortion.even_detected,
            distortion.even_level,
            distortion.noise_level
        ));
    }
    let frd = Frd {
        freq_rad_s: freq,
        response: resp,
        std_dev: (m >= 2).then_some(std),
        coherence: (m >= 2).then_some(coh),
        notes: notes.clone(),
    };
    Ok(PeriodicFrd {
        frd,
        lines,
        noise_std,
        input_noise_std,
        output_level,
        nonexcited_lines: nonexcited,
        distortion_level,
        nonexcited_noise_std: (m >= 2).then_some(ne_std),
        distortion,
        periods_used: m,
        notes,
    })
}

/// Options of [`welch_frd`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WelchOptions {
    /// Samples per segment (the frequency resolution is `fs / segment_samples`).
    pub segment_samples: usize,
    /// Overlap of consecutive segments as a fraction, `0 <= overlap < 1`.
    pub overlap: f64,
    /// Window applied to each segment (periodic form).
    pub window: Window,
}

impl Default for WelchOptions {
    /// 256 samples, half overlap, Hann (scipy.signal.csd's defaults).
    fn default() -> Self {
        WelchOptions {
            segment_samples: 256,
            overlap: 0.5,
            window: Window::Hann,
        }
    }
}

/// H1 frequency-response estimate by Welch's averaged periodograms (Bendat & Piersol, Random Data, 4th
/// ed. 2010, §9.2): segments of `segment_samples` with the given overlap, each segment's mean removed and
/// windowed, `S_uu = sum |U|^2`, `S_yy = sum |Y|^2`, `S_uy = sum U^* Y` over the `n_d` segments;
/// `H1 = S_uy / S_uu` at `k fs / segment_samples`, `1 <= k < segment/2`, coherence
/// `gamma^2 = |S_uy|^2 / (S_uu S_yy)`. The standard deviation is Bendat & Piersol's eq. 9.90,
/// `sigma(|H|) / |H| = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))`, for the complex value (magnitude and
/// phase errors alike, eq. 9.91): `sqrt(E|H^ - H|^2) = |H| sqrt(1 - gamma^2) / (|gamma| sqrt(n_eff))`, with
/// overlapping segments counted as `n_eff = n_d / (1 + 2 sum_j (1 - j/n_d) rho_j^2)` independent ones
/// (`rho_j` the window's correlation at a lag of `j` steps; Welch 1967, eq. 16): 50 % Hann gives
/// `n_eff ~ n_d/1.06`, 75 % Hann `n_d/1.92`. Leakage bias (a response longer than a segment) is not in it.
pub fn welch_frd(rec: &Record, input: &str, output: &str, opts: &WelchOptions) -> Result<Frd> {
    let (u, y, fs) = signals(rec, input, output)?;
    let seg = opts.segment_samples;
    if seg < 4 {
        return Err(Error::InvalidInput(format!(
            "segment of {seg} samples: at least 4 are needed"
        )));
    }
    if !(opts.overlap >= 0.0 && opts.overlap < 1.0) {
        return Err(Error::InvalidInput(format!(
            "overlap {}: must be in [0, 1)",
            opts.overlap
        )));
    }
    if u.len() < seg {
        return Err(Error::InvalidInput(format!(
            "the record has {} samples, fewer than one segment of {seg}: shorten the segment",
            u.len()
        )));
    }
    let step = (seg - (opts.overlap * seg as f64).floor() as usize).max(1);
    let nd = (u.len() - seg) / step + 1;
    let win = opts.window.coefficients(seg, true);
    let fft = FftPlanner::<f64>::new().plan_fft_forward(seg);
    let mut scratch = vec![C::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut bu = vec![C::new(0.0, 0.0); seg];
    let mut by = vec![C::new(0.0, 0.0); seg];
    let kmax = (seg - 1) / 2;
    let mut suu = vec![0.0; kmax + 1];
    let mut syy = vec![0.0; kmax + 1];
    let mut suy = vec![C::new(0.0, 0.0); kmax + 1];
    for s in 0..nd {
        let a = s * step;
        for (sig, b) in [(u, &mut bu), (y, &mut by)] {
            let x = &sig[a..a + seg];
            let mean = x.iter().sum::<f64>() / seg as f64;
            for ((bi, &v), w) in b.iter_mut().zip(x).zip(&win) {
                *bi = C::new((v - mean) * w, 0.0);
            }
            fft.process_with_scratch(b, &mut scratch);
        }
        for k in 1..=kmax {
            suu[k] += bu[k].norm_sqr();
            syy[k] += by[k].norm_sqr();
            suy[k] += bu[k].conj() * by[k];
        }
    }
    // the effective number of independent averages (Welch, IEEE Trans. AU-15, 1967, eq. 16; Percival &
    // Walden, Spectral Analysis for Physical Applications, 1993, eq. 292b): overlapping windowed segments
    // are correlated by rho_j = sum_i w_i w_{i + j step} / sum_i w_i^2, and
    // n_eff = n_d / (1 + 2 sum_{j >= 1} (1 - j/n_d) rho_j^2)
    let w2: f64 = win.iter().map(|x| x * x).sum();
    let mut infl = 1.0;
    for j in 1..nd {
        let lag = j * step;
        if lag >= seg {
            break;
        }
        let rho = (0..seg - lag).map(|i| win[i] * win[i + lag]).sum::<f64>() / w2;
        infl += 2.0 * (1.0 - j as f64 / nd as f64) * rho * rho;
    }
    let n_eff = nd as f64 / infl;
    let top = suu.iter().copied().fold(0.0f64, f64::max);
    let mut freq = Vec::with_capacity(kmax);
    let mut resp = Vec::with_capacity(kmax);
    let mut coh = Vec::with_capacity(kmax);
    let mut std = Vec::with_capacity(kmax);
    let mut dropped = 0;
    for k in 1..=kmax {
        if !(suu[k] > 1e-20 * top) {
            dropped += 1;
            continue;
        }
        let hk = suy[k] / suu[k];
        let g2 = if syy[k] > 0.0 {
            (suy[k].norm_sqr() / (suu[k] * syy[k])).min(1.0)
        } else {
            1.0
        };
        freq.push(2.0 * PI * k as f64 * fs / seg as f64);
        resp.push(hk);
        coh.push(g2);
        std.push(hk.norm() * ((1.0 - g2).max(0.0) / (g2.max(f64::MIN_POSITIVE) * n_eff)).sqrt());
    }
    if freq.is_empty() {
        return Err(Error::InvalidInput(format!(
            "the input '{input}' has no power at any frequency of the segments"
        )));
    }
    let mut notes = vec![format!(
        "Welch H1: {nd} segment(s) of {seg} samples at {fs} Hz, overlap {}, {} window (periodic), each \
         segment's mean removed; std from Bendat & Piersol eq. 9.90 (complex: sqrt(1-g2)/(|g| sqrt(n_eff))) with \
         the effective number of averages n_eff = {n_eff:.3} (Welch 1967: the segments' overlap correlation)",
        opts.overlap,
        match opts.window {
            Window::Rect => "rectangular",
            Window::Hann => "Hann",
            Window::Hamming => "Hamming",
            Window::Blackman => "Blackman",
        }
    )];
    if dropped > 0 {
        notes.push(format!("{dropped} frequencies without input power dropped"));
    }
    if nd < 2 {
        notes
            .push("a single segment: coherence is 1 by construction, no standard deviation".into());
    }
    Ok(Frd {
        freq_rad_s: freq,
        response: resp,
        std_dev: (nd >= 2).then_some(std),
        coherence: (nd >= 2).then_some(coh),
        notes,
    })
}

/// Stability margins read from frequency-response data ([`Frd::margins`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrdMargins {
    /// The gain margin closest to 0 dB (ratio), `None` with no phase crossover within the data.
    pub gain_margin: Option<f64>,
    /// The same in dB.
    pub gain_margin_db: Option<f64>,
    /// Its phase crossover frequency (rad/s).
    pub phase_crossover_rad_s: Option<f64>,
    /// The phase margin smallest in magnitude (degrees, in (-180, 180]), `None` with no gain crossover
    /// within the data.
    pub phase_margin_deg: Option<f64>,
    /// Its gain crossover frequency (rad/s).
    pub gain_crossover_rad_s: Option<f64>,
    /// Smallest delay margin over the gain crossovers, `PM / w_c` with the phase margin taken in
    /// `[0, 360)` degrees (s); valid if the closed loop is stable, which data alone cannot tell.
    pub delay_margin_s: Option<f64>,
    /// Every gain crossover found (rad/s).
    pub gain_crossovers_rad_s: Vec<f64>,
    /// Every phase crossover found (rad/s).
    pub phase_crossovers_rad_s: Vec<f64>,
    /// Every crossing with its margin, as [`crate::freq::Margins::crossings`] lists them for a model
    /// (the delay margin of each gain crossover is `PM / w`, `PM` in `[0, 360)` degrees, whatever the
    /// closed loop's stability).
    pub crossings: Crossings,
    /// The measured range `(w_first, w_last)` (rad/s): crossings are only seen inside it.
    pub freq_range_rad_s: (f64, f64),
    /// Caveats, in words.
    pub notes: Vec<String>,
}

/// The closed-loop verdict that frequency-response data allow ([`Frd::closed_loop_stability`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrdStability {
    /// `Some` only when the open loop is declared stable and the data decide the Nyquist count.
    pub closed_loop_stable: Option<bool>,
    /// `"stable"`, `"unstable"`, `"unknown: FRD"` (the open loop's unstable poles are not known: data
    /// have no poles), or `"unknown: "` with the reason the data do not decide.
    pub stability: String,
    /// Net clockwise encirclements of `-1` by `L(jw)`, `w` from `-inf` to `inf`, counted from the data's
    /// crossings of the negative real axis left of `-1` (with the declaration only).
    pub encirclements_cw: Option<i64>,
    /// What was assumed, in words.
    pub notes: Vec<String>,
}

/// One phase crossover in the data: frequency, gain margin `1/|L|`, and the direction of the phase
/// (`+1` decreasing through `-180 (mod 360)`: `L` crosses the negative real axis upwards, clockwise
/// about a point to its right; `-1` increasing).
struct PhaseX {
    w: f64,
    gm: f64,
    dir: i64,
}

/// An FRD against a model ([`Frd::compare`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrdComparison {
    /// The frequencies (rad/s).
    pub freq_rad_s: Vec<f64>,
    /// The model's response `G(jw)`.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub model: Vec<Complex64>,
    /// `|G^ - G|`.
    pub abs_error: Vec<f64>,
    /// `|G^ - G| / |G|`.
    pub rel_error: Vec<f64>,
    /// `|G^ - G| / std` when the FRD has a standard deviation.
    pub normalized_error: Option<Vec<f64>>,
    /// Largest relative error.
    pub max_rel_error: f64,
    /// Fraction of frequencies with `|G^ - G| <= 3 std`, when known.
    pub fraction_within_3_std: Option<f64>,
}

impl Frd {
    /// The FRD of a model: `G(j w)` at each of `freq_rad_s` (positive, finite, strictly increasing).
    pub fn from_model(g: &Tf, freq_rad_s: &[f64]) -> Result<Frd> {
        check_freq(freq_rad_s)?;
        let mut response = Vec::with_capacity(freq_rad_s.len());
        for &w in freq_rad_s {
            let z = g.eval_jw(w);
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "the model {g} is not finite at {w} rad/s (a pole on the imaginary axis)"
                )));
            }
            response.push(z);
        }
        Ok(Frd {
            freq_rad_s: freq_rad_s.to_vec(),
            response,
            std_dev: None,
            coherence: None,
            notes: vec![format!("evaluated from the model {g}")],
        })
    }

    /// The loop `C(s) L` at the same lines: each response multiplied by `C(jw)`, each standard deviation
    /// by `|C(jw)|` (the controller is known exactly), the coherence kept. Refuses a `C` that is not
    /// finite at a measured line (a pole on the imaginary axis there).
    pub fn series(&self, c: &Tf) -> Result<Frd> {
        self.validate()?;
        let mut response = Vec::with_capacity(self.response.len());
        let mut gain = Vec::with_capacity(self.response.len());
        for (&w, &g) in self.freq_rad_s.iter().zip(&self.response) {
            let z = c.eval_jw(w);
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "the controller {c} is not finite at the measured line {w} rad/s (a pole on the \
                     imaginary axis)"
                )));
            }
            response.push(z * g);
            gain.push(z.norm());
        }
        let mut notes = self.notes.clone();
        notes.push(format!(
            "multiplied by C(jw) at the measured lines, C = {c}"
        ));
        Ok(Frd {
            freq_rad_s: self.freq_rad_s.clone(),
            response,
            std_dev: self
                .std_dev
                .as_ref()
                .map(|s| s.iter().zip(&gain).map(|(s, k)| s * k).collect()),
            coherence: self.coherence.clone(),
            notes,
        })
    }

    /// The crossings in the data: magnitude (dB) and unwrapped phase (deg) at each line, the gain
    /// crossovers `(w, phase there)` and the phase crossovers, all interpolated linearly in `ln w`.
    #[allow(clippy::type_complexity)]
    fn crossing_data(&self) -> Result<(Vec<f64>, Vec<f64>, Vec<(f64, f64)>, Vec<PhaseX>)> {
        self.validate()?;
        if self.response.len() < 2 {
            return Err(Error::InvalidInput(format!(
                "margins need at least 2 points ({} given)",
                self.response.len()
            )));
        }
        if let Some(i) = self
            .response
            .iter()
            .position(|z| !(z.norm() > 0.0 && z.norm().is_finite()))
        {
            return Err(Error::InvalidInput(format!(
                "the response at {} rad/s (response[{i}]) is zero or not finite",
                self.freq_rad_s[i]
            )));
        }
        let x: Vec<f64> = self.freq_rad_s.iter().map(|w| w.ln()).collect();
        let db: Vec<f64> = self
            .response
            .iter()
            .map(|z| 20.0 * z.norm().log10())
            .collect();
        let mut ph = Vec::with_capacity(x.len());
        let mut prev = self.response[0].arg();
        ph.push(prev.to_degrees());
        for z in &self.response[1..] {
            let mut a = z.arg();
            a += 2.0 * PI * ((prev - a) / (2.0 * PI)).round();
            ph.push(a.to_degrees());
            prev = a;
        }
        let lerp = |v: &[f64], i: usize, t: f64| v[i] + t * (v[i + 1] - v[i]);
        let mut gains = Vec::new(); // (w, phase)
        let mut phases = Vec::new();
        if db[0] == 0.0 {
            gains.push((self.freq_rad_s[0], ph[0]));
        }
        for i in 0..x.len() - 1 {
            if (db[i] > 0.0 && db[i + 1] <= 0.0) || (db[i] < 0.0 && db[i + 1] >= 0.0) {
                let t = db[i] / (db[i] - db[i + 1]);
                gains.push((lerp(&x, i, t).exp(), lerp(&ph, i, t)));
            }
            // Phase crossings of -180 + 360 j between ph[i] and ph[i+1].
            let (a, b) = (ph[i], ph[i + 1]);
            let (lo, hi) = (a.min(b), a.max(b));
            let j0 = ((lo + 180.0) / 360.0).ceil() as i64;
            let j1 = ((hi + 180.0) / 360.0).floor() as i64;
            for j in j0..=j1 {
                let target = -180.0 + 360.0 * j as f64;
                if a == b || (target == b && i + 1 < x.len() - 1) {
                    continue; // counted at the next interval
                }
                let t = (target - a) / (b - a);
                phases.push(PhaseX {
                    w: lerp(&x, i, t).exp(),
                    gm: 10f64.powf(-lerp(&db, i, t) / 20.0),
                    dir: if b < a { 1 } else { -1 },
                });
            }
        }
        Ok((db, ph, gains, phases))
    }

    /// Gain and phase margins of the loop whose response this is. Crossovers are found between data
    /// points by linear interpolation in `ln w` of the magnitude in dB and of the unwrapped phase
    /// (unwrapped from the first point's principal value, steps below 180 degrees); the gain margin is
    /// the one closest to 0 dB, the phase margin the one smallest in magnitude (as
    /// [`crate::freq::margins`]). Only crossings inside the data are seen: a dense grid covering the
    /// crossovers is needed; the notes say when none was found. Data say nothing of closed-loop
    /// stability: see [`Frd::closed_loop_stability`].
    pub fn margins(&self) -> Result<FrdMargins> {
        let (db, _, gains, phases) = self.crossing_data()?;
        let wrap = |p: f64| {
            let mut q = p + 180.0;
            q -= 360.0 * ((q + 180.0) / 360.0).floor();
            if q <= -180.0 { q + 360.0 } else { q }
        };
        let gain: Vec<GainCrossing> = gains
            .iter()
            .map(|&(w, p)| {
                let pm = wrap(p);
                let pos = if pm < 0.0 { pm + 360.0 } else { pm };
                GainCrossing {
                    w_rad_s: w,
                    phase_margin_deg: pm,
                    delay_margin_s: pos.to_radians() / w,
                }
            })
            .collect();
        let phase: Vec<PhaseCrossing> = phases
            .iter()
            .map(|p| PhaseCrossing {
                w_rad_s: p.w,
                gain_margin: p.gm,
            })
            .collect();
        let head_pm = gain.iter().min_by(|a, b| {
            a.phase_margin_deg
                .abs()
                .total_cmp(&b.phase_margin_deg.abs())
        });
        let head_gm = phase.iter().min_by(|a, b| {
            a.gain_margin
                .ln()
                .abs()
                .total_cmp(&b.gain_margin.ln().abs())
        });
        let dm = gain.iter().map(|g| g.delay_margin_s).reduce(f64::min);
        let (w0, w1) = (
            self.freq_rad_s[0],
            self.freq_rad_s[self.freq_rad_s.len() - 1],
        );
        let mut notes = vec![format!(
            "read from data: crossovers interpolated in log frequency between the measured lines, within \
             {w0} .. {w1} rad/s; the delay margin assumes a stable closed loop"
        )];
        if gain.is_empty() {
            notes.push(format!(
                "no gain crossover within the data (|L| from {:.3} to {:.3} dB)",
                db[0],
                db[db.len() - 1]
            ));
        }
        if phase.is_empty() {
            notes.push("no phase crossover within the data".into());
        }
        Ok(FrdMargins {
            gain_margin: head_gm.map(|p| p.gain_margin),
            gain_margin_db: head_gm.map(|p| 20.0 * p.gain_margin.log10()),
            phase_crossover_rad_s: head_gm.map(|p| p.w_rad_s),
            phase_margin_deg: head_pm.map(|p| p.phase_margin_deg),
            gain_crossover_rad_s: head_pm.map(|p| p.w_rad_s),
            delay_margin_s: dm,
            gain_crossovers_rad_s: gain.iter().map(|g| g.w_rad_s).collect(),
            phase_crossovers_rad_s: phase.iter().map(|p| p.w_rad_s).collect(),
            crossings: Crossings { gain, phase },
            freq_range_rad_s: (w0, w1),
            notes,
        })
    }

    /// Closed-loop stability (unity negative feedback) of the loop whose response this is, as far as
    /// data tell. Data have no poles, so the Nyquist criterion `Z = N + P` lacks `P`, the number of
    /// the open loop's poles in the right half-plane: without `open_loop_stable` the answer is
    /// `"unknown: FRD"`, never a verdict.
    ///
    /// Declared stable (`P = 0`), the closed loop is stable iff `L(jw)` does not encircle `-1`. `N` is
    /// counted from the crossings of the negative real axis left of `-1` (phase crossovers with
    /// `|L| > 1`), each `+1` where the phase decreases through `-180 (mod 360)` degrees and `-1` where
    /// it increases, twice (the mirror image `w < 0` crosses alike). That assumes the response outside
    /// the data does not reach the axis left of `-1`: the verdict is given only when `|L| < 1` at the
    /// highest line and the first line is not left of `-1` (else `"unknown: ..."` says which), and the
    /// grid must be dense enough to resolve each crossing, as for [`Frd::margins`].
    ///
    /// ```
    /// use seigyo::ident::Frd;
    /// let w = seigyo::freq::logspace(1e-2, 1e3, 2000);
    /// let stable = Frd::from_model(&"2*exp(-0.1*s)/(0.1*s+1)".parse()?, &w)?;
    /// assert_eq!(stable.closed_loop_stability(false)?.stability, "unknown: FRD");
    /// assert_eq!(stable.closed_loop_stability(true)?.closed_loop_stable, Some(true));
    /// let unstable = Frd::from_model(&"3*exp(-0.1*s)/(0.1*s+1)".parse()?, &w)?;
    /// let v = unstable.closed_loop_stability(true)?;
    /// assert_eq!((v.closed_loop_stable, v.encirclements_cw), (Some(false), Some(2)));
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn closed_loop_stability(&self, open_loop_stable: bool) -> Result<FrdStability> {
        let (_, _, _, phases) = self.crossing_data()?;
        let unknown = |why: String, notes: Vec<String>| FrdStability {
            closed_loop_stable: None,
            stability: format!("unknown: {why}"),
            encirclements_cw: None,
            notes,
        };
        if !open_loop_stable {
            return Ok(unknown(
                "FRD".into(),
                vec![
                    "a loop formed from frequency-response data has no poles: the Nyquist criterion \
                     needs the number of the open loop's right-half-plane poles, so no verdict is given \
                     unless the open loop is declared stable"
                        .into(),
                ],
            ));
        }
        let n = self.response.len();
        let (first, last) = (self.response[0], self.response[n - 1]);
        let (w0, w1) = (self.freq_rad_s[0], self.freq_rad_s[n - 1]);
        if !(last.norm() < 1.0) {
            return Ok(unknown(
                format!("|L| = {} >= 1 at the highest measured line ({w1} rad/s)", last.norm()),
                vec!["the response beyond the data may still encircle -1: measure up to where |L| < 1".into()],
            ));
        }
        if first.re < -1.0 {
            return Ok(unknown(
                format!(
                    "the data start left of -1 (L = {} {:+}j at {w0} rad/s)",
                    first.re, first.im
                ),
                vec!["the crossings below the lowest measured line are not known".into()],
            ));
        }
        let half: i64 = phases.iter().filter(|p| p.gm < 1.0).map(|p| p.dir).sum();
        let n_cw = 2 * half;
        Ok(FrdStability {
            closed_loop_stable: Some(n_cw == 0),
            stability: if n_cw == 0 { "stable" } else { "unstable" }.into(),
            encirclements_cw: Some(n_cw),
            notes: vec![format!(
                "open loop declared stable (P = 0): N = {n_cw} clockwise encirclements of -1 counted from \
                 the crossings of the negative real axis left of -1 within {w0} .. {w1} rad/s, Z = N; \
                 assumes none outside the data (|L| < 1 above {w1} rad/s, none below {w0} rad/s)"
            )],
        })
    }

    /// This FRD against the model `g` at the same frequencies.
    pub fn compare(&self, g: &Tf) -> FrdComparison {
        let model: Vec<C> = self.freq_rad_s.iter().map(|&w| g.eval_jw(w)).collect();
        let abs_error: Vec<f64> = self
            .response
            .iter()
            .zip(&model)
            .map(|(a, b)| (a - b).norm())
            .collect();
        let rel_error: Vec<f64> = abs_error
            .iter()
            .zip(&model)
            .map(|(e, m)| e / m.norm())
            .collect();
        let normalized_error: Option<Vec<f64>> = self
            .std_dev
            .as_ref()
            .map(|s| abs_error.iter().zip(s).map(|(e, s)| e / s).collect());
        let fraction_within_3_std = normalized_error
            .as_ref()
            .map(|v| v.iter().filter(|&&z| z <= 3.0).count() as f64 / v.len().max(1) as f64);
        FrdComparison {
            freq_rad_s: self.freq_rad_s.clone(),
            model,
            max_rel_error: rel_error.iter().copied().fold(0.0, f64::max),
            abs_error,
            rel_error,
            normalized_error,
            fraction_within_3_std,
        }
    }
}

fn check_freq(w: &[f64]) -> Result<()> {
    if w.is_empty() {
        return Err(Error::InvalidInput("no frequencies given".into()));
    }
    if let Some(i) = w.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::InvalidInput(format!(
            "frequency {} (entry {}) must be positive and finite",
            w[i],
            i + 1
        )));
    }
    if let Some(i) = w.windows(2).position(|p| !(p[1] > p[0])) {
        return Err(Error::InvalidInput(format!(
            "frequencies must increase strictly: {} rad/s (entry {}) after {}",
            w[i + 1],
            i + 2,
            w[i]
        )));
    }
    Ok(())
}
