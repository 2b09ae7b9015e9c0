//! Digital PID loops (seed 001 §3.2): the runtime's position and velocity algorithms — the very code that
//! runs on a controller — closed around the exact zero-order-hold model of the plant, delay included.

use serde::Serialize;

use seigyo_runtime::{PidConfig, PositionPid, VelocityPid};

use crate::discrete::{FractionalDelay, Method, c2d};
use crate::error::{Error, Result};
use crate::tf::Tf;

/// Which digital algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// The total (position) algorithm, seed 001 eq. (25): trapezoidal integral, backward-difference
    /// derivative, set-point weights `b`, `c`, optional anti-windup.
    Position,
    /// The incremental (velocity) algorithm, seed 001 eq. (26)-(33): `u[k] = u[k-1] + du[k]` with P and D
    /// acting on the measurement, so a reference step enters through the integral only (no kick), and a
    /// limited output never winds up.
    Velocity,
}

/// A sampled loop's step response: the plant output and the controller output at the sampling instants.
#[derive(Clone, Debug, Serialize)]
pub struct SampledStep {
    /// Sampling instants `k T` (s).
    pub t: Vec<f64>,
    /// Plant output at the instants.
    pub y: Vec<f64>,
    /// Controller output held over `[k T, (k+1) T)`.
    pub u: Vec<f64>,
    /// Samples at which the controller output was at a limit.
    pub saturated_samples: usize,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// How the plant was discretized.
    pub plant_note: String,
}

/// The sampled loop `u[k] = PID(r[k], y[k])`, `y = ZOH(G) u`, for a reference step of `r` and, from
/// `disturbance_at` (s), a step `d` added to the plant input. `G` is discretized exactly by the zero-order
/// hold (the delay's fractional part by the modified z-transform), so the plant output is exact at the
/// sampling instants. Runs `ceil(horizon / T)` samples (at most `1e6`).
pub fn sampled_step(
    g: &Tf,
    cfg: &PidConfig<f64>,
    algorithm: Algorithm,
    horizon: f64,
    r: f64,
    disturbance: Option<(f64, f64)>,
) -> Result<SampledStep> {
    let ts = cfg.theta;
    if !(ts > 0.0 && ts.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the sample time must be positive, got {ts}"
        )));
    }
    if !(horizon > 0.0 && horizon.is_finite()) || horizon / ts > 1e6 {
        return Err(Error::InvalidInput(format!(
            "the horizon must be positive and at most 1e6 samples, got {horizon} s at {ts} s"
        )));
    }
    let plant = c2d(g, ts, Method::Zoh, FractionalDelay::Thiran)?;
    let a = plant.tf.den.coeffs().to_vec();
    let n = a.len();
    let mut b = vec![0.0; n - plant.tf.num.coeffs().len().min(n)];
    b.extend_from_slice(plant.tf.num.coeffs());
    if b[0] != 0.0 {
        return Err(Error::Unsupported(
            "the sampled plant has direct feedthrough (a biproper plant): the loop is algebraic"
                .into(),
        ));
    }
    let steps = (horizon / ts).ceil() as usize + 1;
    let mut out = SampledStep {
        t: Vec::with_capacity(steps),
        y: Vec::with_capacity(steps),
        u: Vec::with_capacity(steps),
        saturated_samples: 0,
        algorithm,
        plant_note: format!(
            "plant discretized by zero-order hold at T = {ts} s ({} samples of delay)",
            plant.delay_samples
        ),
    };
    enum Ctl {
        P(PositionPid<f64>),
        V(VelocityPid<f64>),
    }
    let mut ctl = match algorithm {
        Algorithm::Position => Ctl::P(PositionPid::new(*cfg)),
        Algorithm::Velocity => Ctl::V(VelocityPid::new(cfg).ok_or_else(|| {
            Error::InvalidInput("the velocity algorithm needs integral action (Ti > 0)".into())
        })?),
    };
    // plant histories, newest first: u[k-1..k-n], y[k-1..k-n]
    let mut uh = vec![0.0; n];
    let mut yh = vec![0.0; n];
    for k in 0..steps {
        let t = k as f64 * ts;
        // y[k] = (sum_{i>=1} b_i u[k-i] - sum_{i>=1} a_i y[k-i]) / a_0
        let mut acc = 0.0;
        for i in 1..n {
            acc += b[i] * uh[i - 1] - a[i] * yh[i - 1];
        }
        let y = acc / a[0];
        let (u, st) = match &mut ctl {
            Ctl::P(p) => p.update(r, y, 0.0),
            Ctl::V(v) => v.update(r, y, 0.0),
        };
        if st.saturated {
            out.saturated_samples += 1;
        }
        let d = match disturbance {
            Some((t0, dv)) if t >= t0 - 1e-12 * ts => dv,
            _ => 0.0,
        };
        uh.rotate_right(1);
        uh[0] = u + d;
        yh.rotate_right(1);
        yh[0] = y;
        out.t.push(t);
        out.y.push(y);
        out.u.push(u);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse;

    /// Independent truth: the position algorithm without limits is the LTI controller
    /// `C(z) = K [1 + (T/Ti)(z+1)/(2(z-1)) + (Td/T)(z-1)/z]`; the loop's sampled step is then
    /// `C P/(1 + C P)` simulated by its difference equation.
    #[test]
    fn position_loop_equals_the_closed_loop_transfer_function() {
        let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
        let (k, ti, td, ts) = (0.8, 1.0, 0.1, 0.01);
        let cfg = PidConfig::new(k, Some(ti), td, ts);
        let s = sampled_step(&g, &cfg, Algorithm::Position, 20.0, 1.0, None).unwrap();
        let p = c2d(&g, ts, Method::Zoh, FractionalDelay::Thiran)
            .unwrap()
            .tf;
        // C = K [2 z (z-1) + (T/Ti) z (z+1) + 2 (Td/T)(z-1)^2] / (2 z (z-1))
        let (a, bb) = (ts / ti, td / ts);
        let cn = crate::Poly::new(vec![
            k * (2.0 + a + 2.0 * bb),
            k * (-2.0 + a - 4.0 * bb),
            k * 2.0 * bb,
        ]);
        let cd = crate::Poly::new(vec![2.0, -2.0, 0.0]);
        let ln = &cn * &p.num;
        let ld = &cd * &p.den;
        let cl = crate::discrete::DiscreteTf::new(ln.clone(), &ld + &ln, ts).unwrap();
        let want = cl.step(s.y.len());
        for (i, (y, w)) in s.y.iter().zip(&want).enumerate() {
            assert!((y - w).abs() < 1e-10, "k={i}: {y} vs {w}");
        }
        assert_eq!(s.saturated_samples, 0);
        assert!(
            (s.y.last().unwrap() - 1.0).abs() < 1e-3,
            "{:?}",
            &s.y[s.y.len() - 5..]
        );
    }

    /// Unsaturated, both algorithms reject an input disturbance identically once the reference has been
    /// constant for two samples (the seed's equivalence, eq. 26-33), but the velocity algorithm has no
    /// proportional or derivative kick at the reference step. With an output limit the position algorithm
    /// winds up and overshoots more.
    #[test]
    fn velocity_against_position() {
        let g = parse("exp(-0.2*s)/(s+1)").unwrap();
        let cfg = PidConfig::new(2.0, Some(0.6), 0.05, 0.05);
        let p = sampled_step(&g, &cfg, Algorithm::Position, 8.0, 0.0, Some((1.0, 1.0))).unwrap();
        let v = sampled_step(&g, &cfg, Algorithm::Velocity, 8.0, 0.0, Some((1.0, 1.0))).unwrap();
        for k in 0..p.y.len() {
            assert!((p.y[k] - v.y[k]).abs() < 1e-12, "k={k}");
        }
        let p = sampled_step(&g, &cfg, Algorithm::Position, 8.0, 1.0, None).unwrap();
        let v = sampled_step(&g, &cfg, Algorithm::Velocity, 8.0, 1.0, None).unwrap();
        // first output: K (1 + T/(2 Ti) + Td/T) for the position algorithm, K T/Ti for the velocity one
        assert!(
            (p.u[0] - 2.0 * (1.0 + 0.05 / 1.2 + 1.0)).abs() < 1e-12,
            "{}",
            p.u[0]
        );
        assert!((v.u[0] - 2.0 * 0.05 / 0.6).abs() < 1e-12, "{}", v.u[0]);
        let mut lim = cfg;
        lim.limits = (-1.2, 1.2);
        let pl = sampled_step(&g, &lim, Algorithm::Position, 8.0, 1.0, None).unwrap();
        let vl = sampled_step(&g, &lim, Algorithm::Velocity, 8.0, 1.0, None).unwrap();
        let peak = |s: &SampledStep| s.y.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            peak(&pl) > peak(&vl) + 0.05,
            "{} vs {}",
            peak(&pl),
            peak(&vl)
        );
        assert!(pl.saturated_samples > 0 && pl.u.iter().all(|u| u.abs() <= 1.2 + 1e-12));
        let _ = (p, v);
    }

    #[test]
    fn bad_input() {
        let g = parse("1/(s+1)").unwrap();
        let cfg = PidConfig::new(1.0, None, 0.0, 0.01);
        let e = sampled_step(&g, &cfg, Algorithm::Velocity, 1.0, 1.0, None).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("integral action")),
            "{e:?}"
        );
        let e = sampled_step(&g, &cfg, Algorithm::Position, 1e9, 1.0, None).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("horizon")),
            "{e:?}"
        );
        let bad = PidConfig::new(1.0, Some(1.0), 0.0, -0.01);
        let e = sampled_step(&g, &bad, Algorithm::Position, 1.0, 1.0, None).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("sample time")),
            "{e:?}"
        );
    }
}
