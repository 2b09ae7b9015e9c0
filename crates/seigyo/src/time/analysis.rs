//! Step analysis: the automatic horizon, the stability verdict and the metrics, behind one request
//! ([`StepRequest`]).

use serde::Serialize;

use super::metrics::{StepInfo, StepOptions, step_info};
use super::simulate::{Input, Response, check_horizon, simulate_refined, time_grid};
use crate::error::{Error, Result};
use crate::tf::Tf;

/// A step analysis: the response, its metrics, and how the horizon was chosen.
#[derive(Clone, Debug, Serialize)]
pub struct StepAnalysis {
    /// Metrics.
    pub info: StepInfo,
    /// The simulated response.
    pub response: Response,
    /// True if the horizon was chosen automatically.
    pub horizon_auto: bool,
    /// Spectral abscissa of the model (largest real part of its characteristic roots).
    pub spectral_abscissa: f64,
}

impl StepAnalysis {
    /// The time window that shows this response's features, for a plot: 1.5 times the later of its
    /// settling time and its peak time (the peak when it lies inside the run; a response returning to its
    /// initial value, a rejected disturbance, settles when it has recovered), at most the simulated
    /// horizon; the horizon itself when the response does not settle within it or has no metrics
    /// (unstable). The simulated horizon follows the slowest characteristic root ([`auto_horizon`]:
    /// `7/|alpha|`), which a nearly cancelled pole makes many times longer than the response takes (14 s
    /// for a loop that settles in 1 s).
    pub fn view_horizon(&self) -> f64 {
        let h = self.response.horizon_s;
        let i = &self.info;
        let Some(ts) = i.settling_time.filter(|t| t.is_finite() && *t <= h) else {
            return h;
        };
        // the peak counts when it is inside the run (a response creeping up to its final value has its
        // "peak" at the end of the horizon)
        let last = i
            .peak_time
            .filter(|t| t.is_finite() && *t < 0.98 * h)
            .map_or(ts, |tp| tp.max(ts));
        if last > 0.0 { (1.5 * last).min(h) } else { h }
    }

    /// The response on `points` equally spaced times over `[0, t_end]` (`t_end` at most the horizon),
    /// read from the simulation's dense output: a window of the response without simulating again.
    pub fn view(&self, t_end: f64, points: usize) -> (Vec<f64>, Vec<f64>) {
        let t_end = t_end.min(self.response.horizon_s).max(0.0);
        let n = points.max(2);
        let t: Vec<f64> = (0..n).map(|k| t_end * k as f64 / (n - 1) as f64).collect();
        let y = t.iter().map(|&x| self.response.eval(x)).collect();
        (t, y)
    }
}

/// A horizon from the dynamics: `7/|alpha|` (the slowest mode decays to 0.1 %) plus twice the largest delay,
/// with `alpha` the spectral abscissa; at least five times the largest delay. For an unstable model, five
/// e-foldings of the fastest-growing mode.
pub fn auto_horizon(g: &Tf, abscissa: f64) -> f64 {
    let tau = g.delays().iter().cloned().fold(0.0, f64::max);
    let t = if abscissa < -1e-9 {
        7.0 / abscissa.abs() + 2.0 * tau
    } else if abscissa > 1e-9 {
        5.0 / abscissa + tau
    } else {
        // A pole on the axis (an integrator): use the other dynamics.
        let f = crate::freq::feature_frequencies(g);
        let lo = f.iter().cloned().fold(f64::INFINITY, f64::min);
        if lo.is_finite() {
            20.0 / lo + 2.0 * tau
        } else {
            10.0 + 2.0 * tau
        }
    };
    t.max(5.0 * tau).max(1e-9)
}

fn check_step_request(t_final: Option<f64>, points: usize, opt: &StepOptions) -> Result<()> {
    if let Some(t) = t_final {
        check_horizon(t, points)?;
    }
    opt.validate()?;
    Ok(())
}

/// The one entry point for step analyses: a request with the model and, optionally, the horizon, the
/// number of output points, the metric options, precomputed characteristic roots, the coarser internal step
/// and further models simulated jointly with the first. [`run`](Self::run) returns the analysis of the model,
/// [`run_all`](Self::run_all) those of every model of the request.
///
/// The horizon is `t_final` or automatic ([`auto_horizon`], doubled up to three times until the first
/// model's response settles); the response is simulated by [`simulate_refined`](super::simulate_refined)
/// with the internal step at most `horizon/500` (`horizon/250` with [`coarse`](Self::coarse)) before
/// refinement, and measured by [`step_info`] against the DC gain when the characteristic roots say the model
/// is stable.
///
/// ```
/// use seigyo::time::{StepOptions, StepRequest};
/// // 1/(s + 1): y = 1 - e^{-t} crosses 10 % at ln(10/9) and 90 % at ln 10, so the rise time is ln 9; it
/// // enters the 2 % band for good at ln 50; no overshoot. IAE = int_0^T e^{-t} dt = 1 - e^{-T} over the
/// // reported horizon T, ISE = (1 - e^{-2T})/2.
/// let a = StepRequest::new(&"1/(s+1)".parse()?).points(200).run()?;
/// let (i, t) = (&a.info, a.info.horizon_s);
/// assert!((i.rise_time.unwrap() - 9f64.ln()).abs() < 1e-7);
/// assert!((i.settling_time.unwrap() - 50f64.ln()).abs() < 1e-7);
/// assert!(i.overshoot_pct.unwrap() < 1e-9 && i.steady_state == Some(1.0));
/// assert!((i.iae.unwrap() - (1.0 - (-t).exp())).abs() < 1e-7);
/// assert!((i.ise.unwrap() - 0.5 * (1.0 - (-2.0 * t).exp())).abs() < 1e-7);
/// // A dead time of 0.3 s shifts the settling time, not the rise time; a 5 % band gives ln 20 + 0.3.
/// let opt = StepOptions { settling_band: 0.05, ..StepOptions::default() };
/// let g = "exp(-0.3*s)/(s+1)".parse()?;
/// let a = StepRequest::new(&g).points(200).options(opt).run()?;
/// assert!((a.info.rise_time.unwrap() - 9f64.ln()).abs() < 1e-7);
/// assert!((a.info.settling_time.unwrap() - (20f64.ln() + 0.3)).abs() < 1e-7);
/// // A fixed horizon of 10 s on 101 points.
/// let a = StepRequest::new(&g).horizon(10.0).points(101).options(opt).run()?;
/// assert_eq!((a.response.t.len(), a.horizon_auto), (101, false));
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct StepRequest<'a> {
    g: &'a Tf,
    t_final: Option<f64>,
    points: usize,
    options: StepOptions,
    roots: Option<&'a crate::stability::CharacteristicRoots>,
    coarse: bool,
    joint: Vec<(&'a Tf, StepOptions)>,
    cancel: crate::cancel::Cancel,
}

impl<'a> StepRequest<'a> {
    /// A step analysis of `g` with the defaults: automatic horizon, 500 points, [`StepOptions::default`].
    pub fn new(g: &'a Tf) -> Self {
        StepRequest {
            g,
            t_final: None,
            points: 500,
            options: StepOptions::default(),
            roots: None,
            coarse: false,
            joint: Vec::new(),
            cancel: crate::cancel::Cancel::never(),
        }
    }

    /// Stops the simulation when `cancel` is cancelled ([`crate::cancel`]): [`run`](Self::run) then
    /// returns [`Error::Cancelled`]. Default: never cancelled.
    pub fn cancel(mut self, cancel: &crate::cancel::Cancel) -> Self {
        self.cancel = cancel.clone();
        self
    }

    /// A fixed horizon (s) instead of the automatic one (`None`: automatic, as by default).
    pub fn horizon(mut self, t_final: impl Into<Option<f64>>) -> Self {
        self.t_final = t_final.into();
        self
    }

    /// The number of output samples.
    pub fn points(mut self, points: usize) -> Self {
        self.points = points;
        self
    }

    /// The metric options (settling band, rise thresholds, reference of the error integrals).
    pub fn options(mut self, options: StepOptions) -> Self {
        self.options = options;
        self
    }

    /// The characteristic roots of `g`'s denominator, already computed (several responses of one loop
    /// share them). Without them, [`run`](Self::run) computes the three rightmost.
    pub fn roots(mut self, roots: &'a crate::stability::CharacteristicRoots) -> Self {
        self.roots = Some(roots);
        self
    }

    /// The internal step at most `horizon/250` instead of `horizon/500`, for analyses that report metrics
    /// (the per-step cubic history makes the error `O(h^4)`; the test `coarse_step_metrics_agree` bounds the
    /// metrics' change by 1e-6, the integrals' by their quadrature error).
    pub fn coarse(mut self) -> Self {
        self.coarse = true;
        self
    }

    /// Another model with the same denominator as `g` (another response of the same loop: disturbance,
    /// control signal), analysed with its own `options` from one joint simulation
    /// ([`simulate_refined`](super::simulate_refined)) on the horizon chosen for `g`. Its analysis comes
    /// out of [`run_all`](Self::run_all), in the order the models were added.
    ///
    /// ```
    /// use seigyo::time::{StepOptions, StepRequest};
    /// // The loop of 1/(s+1) with the integral controller 1/s: reference step y = 1/(s^2+s+1) r and input
    /// // disturbance y = s/(s^2+s+1) d, one denominator. The disturbance is rejected: its output returns
    /// // to 0, with the error integrals of e = -y.
    /// let (r, d) = ("1/(s^2+s+1)".parse()?, "s/(s^2+s+1)".parse()?);
    /// let opt = StepOptions::default();
    /// let v = StepRequest::new(&r).also(&d, opt.for_disturbance()).run_all()?;
    /// assert_eq!(v.len(), 2);
    /// assert_eq!(v[0].response.t, v[1].response.t);
    /// assert_eq!((v[0].info.steady_state, v[1].info.steady_state), (Some(1.0), Some(0.0)));
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn also(mut self, g: &'a Tf, options: StepOptions) -> Self {
        self.joint.push((g, options));
        self
    }

    /// Runs the analysis of `g` (the other models of [`also`](Self::also) are simulated with it).
    pub fn run(&self) -> Result<StepAnalysis> {
        let mut v = self.run_all()?;
        Ok(v.swap_remove(0))
    }

    /// Runs the analyses of `g` and of every model added by [`also`](Self::also), in that order.
    pub fn run_all(&self) -> Result<Vec<StepAnalysis>> {
        self.cancel.run(|| self.run_all_checked())
    }

    fn run_all_checked(&self) -> Result<Vec<StepAnalysis>> {
        let (t, n) = (self.t_final, self.points);
        check_step_request(t, n, &self.options)?;
        for (_, o) in &self.joint {
            check_step_request(t, n, o)?;
        }
        let computed;
        let roots = match self.roots {
            Some(r) => r,
            None => {
                computed = crate::stability::characteristic_roots(self.g.den(), 3)?;
                &computed
            }
        };
        let mut gs = vec![self.g];
        let mut opts = vec![self.options];
        for (g, o) in &self.joint {
            gs.push(*g);
            opts.push(*o);
        }
        let h_div = if self.coarse { 250.0 } else { 500.0 };
        step_analysis_joint(&gs, t, n, &opts, roots, h_div)
    }
}

/// Step analyses of `gs` (one common denominator, whose characteristic roots are `roots`) from one joint
/// simulation; the horizon is chosen (and extended until it settles) for the first; `opts[k]` are the
/// options of `gs[k]` (the last one for the models beyond it).
fn step_analysis_joint(
    gs: &[&Tf],
    t_final: Option<f64>,
    points: usize,
    opts: &[StepOptions],
    roots: &crate::stability::CharacteristicRoots,
    h_div: f64,
) -> Result<Vec<StepAnalysis>> {
    let Some(g) = gs.first().copied() else {
        return Err(Error::InvalidInput("no model to analyse".into()));
    };
    let Some(last) = opts.last().copied() else {
        return Err(Error::InvalidInput("no step options".into()));
    };
    let opt_of = |k: usize| opts.get(k).copied().unwrap_or(last);
    let stable = roots.stable;
    let abscissa = roots.spectral_abscissa;
    let yss: Vec<Option<f64>> = gs
        .iter()
        .map(|gk| if stable { gk.dc_gain() } else { None })
        .collect();
    let mut horizon = t_final.unwrap_or_else(|| auto_horizon(g, abscissa));
    let mut tries = 0;
    loop {
        let resps = simulate_refined(
            gs,
            &Input::Step,
            &time_grid(horizon, points),
            Some(horizon / h_div),
        )?;
        let info0 = step_info(&resps[0], yss[0], stable, &opt_of(0));
        let settled = info0.settling_time.is_some() || !stable || yss[0].is_none();
        if t_final.is_some() || settled || tries >= 3 {
            return Ok(resps
                .into_iter()
                .zip(&yss)
                .enumerate()
                .map(|(k, (response, y))| StepAnalysis {
                    info: if k == 0 {
                        info0.clone()
                    } else {
                        step_info(&response, *y, stable, &opt_of(k))
                    },
                    response,
                    horizon_auto: t_final.is_none(),
                    spectral_abscissa: abscissa,
                })
                .collect());
        }
        horizon *= 2.0;
        tries += 1;
    }
}

#[cfg(test)]
#[path = "analysis_tests.rs"]
mod tests;
