//! Frequency-domain tuning to a crossover frequency and phase margin (like MATLAB's `pidtune`).

use super::*;

/// Frequency-domain tuning like MATLAB's `pidtune`: the loop crosses over at `wc` (rad/s) with phase margin
/// `pm_deg`. PI: `C(j wc) = e^{j(pm - pi)}/G(j wc)` gives `kp = Re C`, `ki = -wc Im C` directly. PID (ideal
/// derivative) with the ratio `Ti = 4 Td`: with `x = wc Ti`, the controller's phase `phi` needs
/// `x/4 - 1/x = tan(phi)`, so `x = 2 (tan(phi) + sqrt(tan(phi)^2 + 1))`, and `K = |C| cos(phi)`. With a
/// derivative filter (`N`) the two conditions are solved by Newton's method from the ideal solution. The
/// result is checked with the exact delay: stability, the achieved crossover and margin (warnings if the
/// requested crossover is not the loop's only one).
pub fn loopshape(g: &Tf, form: Form, wc: f64, pm_deg: f64, n: Option<f64>) -> Result<Tuning> {
    if !(wc > 0.0 && wc.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the crossover frequency must be positive, got {wc}"
        )));
    }
    if !(pm_deg > 0.0 && pm_deg < 90.0) {
        return Err(Error::InvalidInput(format!(
            "the phase margin must be between 0 and 90 deg, got {pm_deg}"
        )));
    }
    let gw = g.eval_jw(wc);
    if !(gw.norm() > 0.0 && gw.norm().is_finite()) {
        return Err(Error::Unsupported(format!(
            "the plant's response at {wc} rad/s is {gw}: no controller can set the crossover there"
        )));
    }
    let target = crate::linalg::C64::from_polar(1.0, (pm_deg - 180.0).to_radians()) / gw;
    let phi = target.arg();
    let mut warnings = Vec::new();
    let pid = match form {
        Form::Pi => {
            if !(phi < 0.0 && phi > -core::f64::consts::FRAC_PI_2) {
                return Err(Error::Unsupported(format!(
                    "a PI controller has a phase in (-90, 0) deg; the crossover at {wc} rad/s with PM {pm_deg} deg needs {:.2} deg (use PID or another crossover)",
                    phi.to_degrees()
                )));
            }
            Pid::new(target.re, -wc * target.im, 0.0, 0.0)?
        }
        Form::Pid => {
            if !(phi.abs() < core::f64::consts::FRAC_PI_2) {
                return Err(Error::Unsupported(format!(
                    "a PID controller's phase lies in (-90, 90) deg; the crossover at {wc} rad/s with PM {pm_deg} deg needs {:.2} deg",
                    phi.to_degrees()
                )));
            }
            let tp = phi.tan();
            let x = 2.0 * (tp + (tp * tp + 1.0).sqrt());
            let ti = x / wc;
            let k = target.norm() * phi.cos();
            let ideal = Pid::new(k, k / ti, k * ti / 4.0, 0.0)?;
            match n {
                None => ideal,
                Some(nn) => filtered_pid(ideal, nn, wc, target)?,
            }
        }
        _ => {
            return Err(Error::InvalidInput(
                "loop shaping designs PI or PID controllers".into(),
            ));
        }
    };
    let l = pid.tf()?.mul(g)?;
    let m = crate::freq::margins(&l)?;
    if m.crossings.gain.len() > 1 {
        warnings.push(TuningWarning::SeveralCrossovers {
            count: m.crossings.gain.len(),
        });
    }
    let mut t = Tuning::new(
        pid,
        format!(
            "loop shaping (pidtune-like): crossover {wc} rad/s, phase margin {pm_deg} deg, {form:?}{}",
            if form == Form::Pid { ", Ti = 4 Td" } else { "" }
        ),
        warnings,
    );
    t.structure = Structure::Pid;
    // an unstable loop (the exact delay, by the characteristic roots) is an error, not a design
    crate::pid::rules::check_closed_loop(g, t)
}

/// Newton on `(K, Ti)` (with `Td = Ti/4`, `tf = Td/N`) for `C(j wc) = target`.
fn filtered_pid(ideal: Pid, n: f64, wc: f64, target: crate::linalg::C64) -> Result<Pid> {
    if !(n > 0.0 && n.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the filter divisor N must be positive, got {n}"
        )));
    }
    let c_of = |k: f64, ti: f64| -> crate::linalg::C64 {
        let td = ti / 4.0;
        let s = crate::linalg::C64::new(0.0, wc);
        k * (1.0 + 1.0 / (ti * s) + td * s / (td / n * s + 1.0))
    };
    let (mut k, mut ti) = (ideal.kp, ideal.kp / ideal.ki);
    for _ in 0..50 {
        let r = c_of(k, ti) - target;
        if r.norm() <= 1e-13 * target.norm() {
            break;
        }
        let (hk, ht) = (1e-7 * k, 1e-7 * ti);
        let dk = (c_of(k + hk, ti) - c_of(k, ti)) / hk;
        let dt = (c_of(k, ti + ht) - c_of(k, ti)) / ht;
        // 2x2 real system [Re dk, Re dt; Im dk, Im dt] [ak; at] = -[Re r; Im r]
        let det = dk.re * dt.im - dt.re * dk.im;
        if det.abs() < 1e-300 {
            break;
        }
        let ak = (-r.re * dt.im + dt.re * r.im) / det;
        let at = (-dk.re * r.im + r.re * dk.im) / det;
        k += ak;
        ti += at;
        if !(k > 0.0 && ti > 0.0) {
            return Err(Error::Unsupported(
                "with this derivative filter no PID with Ti = 4 Td meets the crossover and margin"
                    .into(),
            ));
        }
    }
    if (c_of(k, ti) - target).norm() > 1e-8 * target.norm() {
        return Err(Error::Numerical(
            "the filtered loop-shaping equations did not converge".into(),
        ));
    }
    let td = ti / 4.0;
    Pid::new(k, k / ti, k * td, td / n)
}
