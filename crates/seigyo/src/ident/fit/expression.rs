//! Free-form parametric models: a plant expression of the conventions' grammar in which every name other
//! than `s`, `exp` and `feedback` is a parameter (`K*exp(-tau*s)/(T*s+1)`, `K*exp(-L*s)/(s*(T*s+1))`,
//! `feedback(K/(T*s+1), 1)*exp(-tau*s)`), fitted to an FRD ([`fit_frd_expr`]) or to a time-domain record
//! ([`fit_time_expr`]) with the same cost, uncertainty and criteria as the standard forms ([`super`]).
//!
//! # Method
//! The model at a parameter vector is the expression with each name replaced by its value, parsed by
//! [`crate::expr::parse`]: one grammar, one meaning, whatever the user writes. The Jacobian is by central
//! differences (step `1e-6` of the parameter's magnitude, or of its typical scale near 0), so its error is
//! about `1e-10` relative — far below the parameters' statistical uncertainty.
//!
//! **Starting values** that the user does not give ([`ParamExpr::set_start`]) follow the parameter's role,
//! read from where it appears:
//! - **delay** (inside `exp(...)`): for an FRD, a grid of step `pi/(2 w_max)` over `[0, 2 tau0 + 8 pi/w_max]`
//!   (`tau0` from the phase slope, as for the standard forms; the delay bounds when given) — at each point
//!   the other parameters are fitted with the delays held, and the three best local minima are refined with
//!   everything free; in time, `tau0` of the step reading times 0, 0.5, 1, 1.5. Every unset delay takes the
//!   same candidate. Delays are bounded below by 0 (by the delay bounds when given).
//! - **time** (multiplying `s`, `T*s`, `s*T`, `T^2*s^2`): `1/w_s` (`w_s = sqrt(w_min w_max)`) for an FRD,
//!   the step reading's time constant times 0.5, 1, 2 in time; several unset time constants are spread
//!   by factors of 4 about it (equal starts would make their Jacobian columns equal);
//! - **gain** (anything else): 1.
//!
//! Several unset delays share each candidate, so a model with two independent delays may need
//! `set_start` for one of them; the notes say when the optimum sits on a bound.

use serde::Serialize;

use super::{
    FitOptions, Fitted, FittedForm, Lm, ModelFit, TimeData, Weighting, check_frd, check_options,
    finish, levenberg_marquardt, phase_slope_delay, shifted_response, time_fit_note, weight_notes,
    weights,
};
use crate::error::{Error, Result};
use crate::expr::{Tok, tokens};
use crate::ident::{Frd, Record};
use crate::tf::Tf;

/// Names of the grammar that are not parameters.
const RESERVED: [&str; 3] = ["s", "exp", "feedback"];

/// How a parameter enters the expression (it chooses the default starting value).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Inside an `exp(...)`: a delay, bounded below by 0.
    Delay,
    /// Multiplies `s` (a time constant).
    Time,
    /// Anything else.
    Gain,
}

/// A plant expression with named parameters (see the [module documentation](self)).
///
/// ```
/// use seigyo::ident::fit::ParamExpr;
/// let m = ParamExpr::parse("K*exp(-tau*s)/(T*s + 1)")?;
/// assert_eq!(m.names(), ["K", "tau", "T"]);
/// let g = m.model(&[0.4, 0.008, 0.1])?;
/// assert_eq!(g.delays(), vec![0.008]);
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct ParamExpr {
    text: String,
    chars: Vec<char>,
    /// Each occurrence of a parameter: (first char index, length in chars, parameter index).
    spans: Vec<(usize, usize, usize)>,
    names: Vec<String>,
    roles: Vec<Role>,
    start: Vec<Option<f64>>,
}

impl ParamExpr {
    /// Reads the expression; every name but `s`, `exp` and `feedback` is a parameter. Errors name the
    /// column (of the text as written).
    pub fn parse(text: &str) -> Result<ParamExpr> {
        let chars: Vec<char> = text.chars().collect();
        let toks = tokens(&chars).map_err(|(column, message)| Error::Parse {
            message,
            column,
            input: text.into(),
        })?;
        let mut names: Vec<String> = Vec::new();
        let mut roles: Vec<Role> = Vec::new();
        let mut spans = Vec::new();
        let (mut depth, mut exp_at): (usize, Vec<usize>) = (0, Vec::new());
        let is_s = |t: Option<&(Tok, usize)>| matches!(t, Some((Tok::Ident(x), _)) if x == "s");
        for (i, (t, col)) in toks.iter().enumerate() {
            match t {
                Tok::LParen => {
                    depth += 1;
                    if i > 0 && matches!(&toks[i - 1].0, Tok::Ident(x) if x == "exp") {
                        exp_at.push(depth);
                    }
                }
                Tok::RParen => {
                    if exp_at.last() == Some(&depth) {
                        exp_at.pop();
                    }
                    depth = depth.saturating_sub(1);
                }
                Tok::Ident(name) if !RESERVED.contains(&name.as_str()) => {
                    let role = if !exp_at.is_empty() {
                        Role::Delay
                    } else {
                        // s before (`s*T`, `s T`) or after (`T*s`, `T^2*s^2`, `T s`)
                        let before = match i.checked_sub(1).map(|k| &toks[k].0) {
                            Some(Tok::Star) => i >= 2 && is_s(toks.get(i - 2)),
                            _ => i >= 1 && is_s(toks.get(i - 1)),
                        };
                        let mut k = i + 1;
                        if matches!(toks.get(k), Some((Tok::Caret, _))) {
                            k += 1;
                            if matches!(toks.get(k), Some((Tok::Plus | Tok::Minus, _))) {
                                k += 1;
                            }
                            k += 1; // the exponent
                        }
                        if matches!(toks.get(k), Some((Tok::Star, _))) {
                            k += 1;
                        }
                        if before || is_s(toks.get(k)) {
                            Role::Time
                        } else {
                            Role::Gain
                        }
                    };
                    let idx = match names.iter().position(|n| n == name) {
                        Some(j) => j,
                        None => {
                            names.push(name.clone());
                            roles.push(Role::Gain);
                            names.len() - 1
                        }
                    };
                    // delay > time > gain over the occurrences
                    roles[idx] = match (roles[idx], role) {
                        (Role::Delay, _) | (_, Role::Delay) => Role::Delay,
                        (Role::Time, _) | (_, Role::Time) => Role::Time,
                        _ => Role::Gain,
                    };
                    spans.push((col - 1, name.chars().count(), idx));
                }
                _ => {}
            }
        }
        if names.is_empty() {
            return Err(Error::InvalidInput(format!(
                "the model \"{text}\" has no parameters to fit: name them, e.g. K*exp(-tau*s)/(T*s+1)"
            )));
        }
        let start = vec![None; names.len()];
        let m = ParamExpr {
            text: text.into(),
            chars,
            spans,
            names,
            roles,
            start,
        };
        // the grammar, checked once with every parameter at 1 (errors in the columns of the text as written)
        let (sub, cols) = m.substitute(&vec![1.0; m.names.len()]);
        match crate::expr::parse(&sub) {
            Err(Error::Parse {
                message, column, ..
            }) => Err(Error::Parse {
                message,
                column: cols
                    .get(column.saturating_sub(1))
                    .copied()
                    .unwrap_or(m.chars.len() + 1),
                input: text.into(),
            }),
            _ => Ok(m),
        }
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The parameters, in order of first appearance.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Each parameter's role (see [`Role`]).
    pub fn roles(&self) -> &[Role] {
        &self.roles
    }

    /// Sets a parameter's starting value.
    pub fn set_start(&mut self, name: &str, value: f64) -> Result<()> {
        let Some(i) = self.names.iter().position(|n| n == name) else {
            return Err(Error::InvalidInput(format!(
                "the model \"{}\" has no parameter '{name}' (its parameters: {})",
                self.text,
                self.names.join(", ")
            )));
        };
        if !value.is_finite() || (self.roles[i] == Role::Delay && value < 0.0) {
            return Err(Error::InvalidInput(format!(
                "start value {value} of '{name}' is not {}",
                if self.roles[i] == Role::Delay {
                    "a finite delay >= 0"
                } else {
                    "finite"
                }
            )));
        }
        self.start[i] = Some(value);
        Ok(())
    }

    /// The text with each parameter replaced by `(value)`, and for each of its characters the 1-based
    /// column of the original text it comes from.
    fn substitute(&self, values: &[f64]) -> (String, Vec<usize>) {
        let mut out = String::with_capacity(self.chars.len() + 16 * self.spans.len());
        let mut cols = Vec::with_capacity(out.capacity());
        let mut i = 0;
        let push = |out: &mut String, cols: &mut Vec<usize>, s: &str, col: usize| {
            for c in s.chars() {
                out.push(c);
                cols.push(col);
            }
        };
        for &(at, len, k) in &self.spans {
            for (j, c) in self.chars[i..at].iter().enumerate() {
                out.push(*c);
                cols.push(i + j + 1);
            }
            push(&mut out, &mut cols, &format!("({:?})", values[k]), at + 1);
            i = at + len;
        }
        for (j, c) in self.chars[i..].iter().enumerate() {
            out.push(*c);
            cols.push(i + j + 1);
        }
        (out, cols)
    }

    /// The model at parameter values (in the order of [`ParamExpr::names`]).
    pub fn model(&self, values: &[f64]) -> Result<Tf> {
        if values.len() != self.names.len() {
            return Err(Error::InvalidInput(format!(
                "{} values for the {} parameters of \"{}\"",
                values.len(),
                self.names.len(),
                self.text
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "parameter '{}' is not finite ({})",
                self.names[k], values[k]
            )));
        }
        crate::expr::parse(&self.substitute(values).0)
    }

    /// Lower and upper bounds: delays within the delay bounds (default `>= 0`).
    fn bounds(&self, opts: &FitOptions) -> (Vec<f64>, Vec<f64>) {
        let (dlo, dhi) = opts.delay_bounds_s.unwrap_or((0.0, f64::INFINITY));
        self.roles
            .iter()
            .map(|r| match r {
                Role::Delay => (dlo, dhi),
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            })
            .unzip()
    }

    /// Spread factors of the unset time constants: `4^(j - (m-1)/2)` for the `j`-th of `m` (identical
    /// starts would make their Jacobian columns equal); 1 for every other parameter.
    fn time_spread(&self) -> Vec<f64> {
        let unset: Vec<usize> = (0..self.names.len())
            .filter(|&i| self.roles[i] == Role::Time && self.start[i].is_none())
            .collect();
        let m = unset.len() as f64;
        let mut f = vec![1.0; self.names.len()];
        for (j, &i) in unset.iter().enumerate() {
            f[i] = 4f64.powf(j as f64 - (m - 1.0) / 2.0);
        }
        f
    }

    /// The unset delays' indices.
    fn free_delays(&self) -> Vec<usize> {
        (0..self.names.len())
            .filter(|&i| self.roles[i] == Role::Delay && self.start[i].is_none())
            .collect()
    }
}

/// Central-difference Jacobian of `f` (`n` residuals) at `th` into `jac` (`n x p`, row-major); `typ` the
/// parameters' typical magnitudes (the step near 0); one-sided at a bound.
#[allow(clippy::too_many_arguments)]
fn fd_jacobian<F>(
    f: &F,
    th: &[f64],
    typ: &[f64],
    lo: &[f64],
    hi: &[f64],
    n: usize,
    jac: &mut [f64],
    (rp, rm): (&mut [f64], &mut [f64]),
) -> Result<()>
where
    F: Fn(&[f64], &mut [f64]) -> Result<()>,
{
    let p = th.len();
    let mut tp = th.to_vec();
    for k in 0..p {
        let h = 1e-6 * th[k].abs().max(typ[k]);
        let (a, b) = ((th[k] + h).min(hi[k]), (th[k] - h).max(lo[k]));
        tp[k] = a;
        f(&tp, rp)?;
        tp[k] = b;
        f(&tp, rm)?;
        tp[k] = th[k];
        for i in 0..n {
            jac[i * p + k] = (rp[i] - rm[i]) / (a - b);
        }
    }
    Ok(())
}

/// Levenberg–Marquardt on the residual `f` with the central-difference Jacobian.
fn refine<F>(
    f: &F,
    th0: &[f64],
    typ: &[f64],
    lo: &[f64],
    hi: &[f64],
    n: usize,
    iters: usize,
) -> Result<Lm>
where
    F: Fn(&[f64], &mut [f64]) -> Result<()>,
{
    let mut rp = vec![0.0; n];
    let mut rm = vec![0.0; n];
    levenberg_marquardt(th0, lo, hi, n, iters, |th, r, jac| {
        f(th, r)?;
        if let Some(j) = jac {
            fd_jacobian(f, th, typ, lo, hi, n, j, (&mut rp, &mut rm))?;
        }
        Ok(())
    })
}

/// Fits a parametric expression to frequency-response data by the weighted complex least squares of
/// [`super::fit_frd`] (same weights, uncertainty and criteria; starting values in the
/// [module documentation](self)).
///
/// ```
/// use seigyo::ident::Frd;
/// use seigyo::ident::fit::{FitOptions, ParamExpr, fit_frd_expr};
/// let g: seigyo::Tf = "0.4*exp(-0.008*s)/(0.002*s + 1)".parse()?;
/// let w: Vec<f64> = (1..=200).map(|k| 2.0 * std::f64::consts::PI * k as f64).collect();
/// let frd = Frd { response: w.iter().map(|&w| g.eval_jw(w)).collect(), freq_rad_s: w,
///                 std_dev: None, coherence: None, notes: vec![] };
/// let m = ParamExpr::parse("K*exp(-tau*s)/(T*s + 1)")?;
/// let fit = fit_frd_expr(&frd, &m, &FitOptions::default())?;
/// let v: Vec<f64> = fit.parameters.iter().map(|p| p.value).collect();
/// assert!((v[0] - 0.4).abs() < 1e-8 && (v[1] - 0.008).abs() < 1e-10 && (v[2] - 0.002).abs() < 1e-10);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn fit_frd_expr(frd: &Frd, model: &ParamExpr, opts: &FitOptions) -> Result<ModelFit> {
    check_options(opts)?;
    check_frd(frd)?;
    let p = model.names.len();
    let nl = frd.freq_rad_s.len();
    if 2 * nl <= p {
        return Err(Error::InvalidInput(format!(
            "the FRD has {nl} lines ({} real values) for the {p} parameters of \"{}\": use more lines or fewer parameters",
            2 * nl,
            model.text
        )));
    }
    let (w, known) = weights(frd, opts.weighting)?;
    let mut notes = weight_notes(frd, opts, known);
    let (wmin, wmax) = (frd.freq_rad_s[0], frd.freq_rad_s[nl - 1]);
    let ws = (wmin * wmax).sqrt();
    let tau0 = phase_slope_delay(&frd.freq_rad_s, &frd.response);
    let typ: Vec<f64> = (0..p)
        .map(|i| {
            let t = match model.roles[i] {
                Role::Delay => tau0.max(1.0 / wmax),
                Role::Time => 1.0 / ws,
                Role::Gain => 1.0,
            };
            model.start[i].map_or(t, |s| s.abs().max(1e-3 * t))
        })
        .collect();
    let spread = model.time_spread();
    let base: Vec<f64> = (0..p)
        .map(|i| {
            model.start[i].unwrap_or(match model.roles[i] {
                Role::Delay => tau0,
                Role::Time => spread[i] / ws,
                Role::Gain => 1.0,
            })
        })
        .collect();
    let (lo, hi) = model.bounds(opts);
    let resid = |sw: &[f64]| {
        let sw = sw.to_vec();
        move |th: &[f64], r: &mut [f64]| -> Result<()> {
            let g = model.model(th)?;
            for k in 0..nl {
                let e = (g.eval_jw(frd.freq_rad_s[k]) - frd.response[k]) * sw[k];
                if !(e.re.is_finite() && e.im.is_finite()) {
                    return Err(Error::Numerical(format!(
                        "the model is not finite at {} rad/s",
                        frd.freq_rad_s[k]
                    )));
                }
                r[2 * k] = e.re;
                r[2 * k + 1] = e.im;
            }
            Ok(())
        }
    };
    let mut sw: Vec<f64> = w.iter().map(|x| x.sqrt()).collect();
    let f = resid(&sw);
    let n = 2 * nl;
    let free = model.free_delays();
    let mut starts: Vec<Vec<f64>> = Vec::new();
    if free.is_empty() {
        starts.push(base.clone());
    } else {
        let (a, b) = match opts.delay_bounds_s {
            Some(bd) => bd,
            None => (0.0, 2.0 * tau0 + 8.0 * core::f64::consts::PI / wmax),
        };
        let step = core::f64::consts::PI / (2.0 * wmax);
        let ngrid = (((b - a) / step).ceil() as usize).clamp(1, 120);
        let mut grid: Vec<(f64, Vec<f64>)> = Vec::with_capacity(ngrid + 1);
        for i in 0..=ngrid {
            let c = a + (b - a) * i as f64 / ngrid as f64;
            let mut th = base.clone();
            let (mut l2, mut h2) = (lo.clone(), hi.clone());
            for &d in &free {
                th[d] = c;
                (l2[d], h2[d]) = (c, c);
            }
            if let Ok(r) = refine(&f, &th, &typ, &l2, &h2, n, 12) {
                grid.push((r.cost, r.th));
            }
        }
        let mut mins: Vec<usize> = (0..grid.len())
            .filter(|&i| {
                (i == 0 || grid[i].0 <= grid[i - 1].0)
                    && (i + 1 == grid.len() || grid[i].0 <= grid[i + 1].0)
            })
            .collect();
        mins.sort_by(|&x, &y| grid[x].0.total_cmp(&grid[y].0));
        starts.extend(mins.iter().take(3).map(|&i| grid[i].1.clone()));
    }
    let mut best: Option<Lm> = None;
    let mut last_err = None;
    for th in &starts {
        match refine(&f, th, &typ, &lo, &hi, n, opts.max_iterations) {
            Ok(r) if best.as_ref().is_none_or(|b| r.cost < b.cost) => best = Some(r),
            Ok(_) => {}
            Err(e) => last_err = Some(e),
        }
    }
    let Some(mut best) = best else {
        return Err(last_err.unwrap_or_else(|| {
            Error::Numerical(format!(
                "no start of \"{}\" could be evaluated on the FRD (give starting values)",
                model.text
            ))
        }));
    };
    if !known && opts.weighting != Weighting::Uniform {
        // relative weights from the fitted model, as in fit_frd
        for _ in 0..2 {
            let g = model.model(&best.th)?;
            let m: Vec<f64> = frd
                .freq_rad_s
                .iter()
                .map(|&w| g.eval_jw(w).norm())
                .collect();
            if !m.iter().all(|x| *x > 0.0 && x.is_finite()) {
                break;
            }
            sw = m.iter().map(|x| 1.0 / x).collect();
            best = refine(
                &resid(&sw),
                &best.th,
                &typ,
                &lo,
                &hi,
                n,
                opts.max_iterations,
            )?;
        }
    }
    bound_notes(model, &best.th, &lo, &hi, opts, &mut notes);
    let fitted = Fitted {
        form: FittedForm::Expression(model.text.clone()),
        names: model.names.clone(),
        model: model.model(&best.th)?,
    };
    finish(fitted, &best, &vec![1.0; p], n, known, opts, notes, |r| {
        let re: Vec<f64> = (0..nl).map(|k| r[2 * k]).collect();
        let im: Vec<f64> = (0..nl).map(|k| r[2 * k + 1]).collect();
        (re, Some(im))
    })
}

/// Notes for delays at their bounds.
fn bound_notes(
    model: &ParamExpr,
    th: &[f64],
    lo: &[f64],
    hi: &[f64],
    opts: &FitOptions,
    notes: &mut Vec<String>,
) {
    for i in 0..model.names.len() {
        if model.roles[i] != Role::Delay {
            continue;
        }
        let tol = 1e-9 * (th[i].abs() + hi[i].min(1e300).abs() + 1e-300);
        let name = &model.names[i];
        if opts.delay_bounds_s.is_some()
            && ((th[i] - lo[i]).abs() <= tol || (th[i] - hi[i]).abs() <= tol)
        {
            notes.push(format!(
                "the delay {name} = {:.9e} s is at its bound ({}, {}) s: widen delay_bounds_s",
                th[i], lo[i], hi[i]
            ));
        } else if th[i] <= 0.0 {
            notes.push(format!(
                "the delay {name} is at 0: the data show no dead time (or the model's lags absorb it)"
            ));
        }
    }
}

/// Fits a parametric expression to a time-domain record by the output-error method of
/// [`super::fit_time`] (the input linear between samples or held, [`super::InputHold`]; a fitted output offset `y_offset` as the last
/// parameter). A model whose delays are one input–output delay is simulated without it and shifted
/// exactly; other delays (inside a `feedback`, several branches) are simulated by the exact-delay engine.
pub fn fit_time_expr(
    rec: &Record,
    input: &str,
    output: &str,
    model: &ParamExpr,
    opts: &FitOptions,
) -> Result<ModelFit> {
    check_options(opts)?;
    if model.names.iter().any(|n| n == "y_offset") {
        return Err(Error::InvalidInput(
            "'y_offset' is the time fit's output offset: rename that parameter of the model".into(),
        ));
    }
    let np = model.names.len();
    let p = np + 1;
    let td = TimeData::new(rec, input, output, p, &format!("\"{}\"", model.text), opts)?;
    let n = td.n;
    let (ts, du) = (&td.ts, &td.du);
    let model_out = |th: &[f64], out: &mut [f64]| -> Result<()> {
        let g = model.model(&th[..np])?;
        match g.as_rational_delay() {
            Some((num, den, tau)) => {
                let r = Tf::rational(num.clone(), den.clone())?;
                shifted_response(&r, (tau, opts.input_hold), ts, du, th[np], out)
            }
            None => shifted_response(&g, (0.0, opts.input_hold), ts, du, th[np], out),
        }
    };
    let f = |th: &[f64], r: &mut [f64]| -> Result<()> {
        model_out(th, r)?;
        for (ri, yi) in r.iter_mut().zip(td.y) {
            *ri -= yi;
        }
        Ok(())
    };
    let (mut lo, mut hi) = model.bounds(opts);
    if opts.delay_bounds_s.is_none() {
        for i in 0..np {
            if model.roles[i] == Role::Delay {
                hi[i] = td.horizon;
            }
        }
    }
    lo.push(f64::NEG_INFINITY);
    hi.push(f64::INFINITY);
    let mut typ: Vec<f64> = (0..np)
        .map(|i| {
            let t = match model.roles[i] {
                Role::Delay => td.tau0.max(td.horizon / 100.0),
                Role::Time => td.tc,
                Role::Gain => 1.0,
            };
            model.start[i].map_or(t, |s| s.abs().max(1e-3 * t))
        })
        .collect();
    typ.push(td.y0.abs().max(1e-3));
    let free = model.free_delays();
    let free_t: Vec<usize> = (0..np)
        .filter(|&i| model.roles[i] == Role::Time && model.start[i].is_none())
        .collect();
    let spread = model.time_spread();
    let base = |fd: f64, ft: f64| -> Vec<f64> {
        let mut v: Vec<f64> = (0..np)
            .map(|i| {
                model.start[i].unwrap_or(match model.roles[i] {
                    Role::Delay => (td.tau0 * fd).clamp(lo[i], hi[i]),
                    Role::Time => td.tc * ft * spread[i],
                    Role::Gain => 1.0,
                })
            })
            .collect();
        v.push(td.y0);
        v
    };
    let fds: &[f64] = if free.is_empty() {
        &[1.0]
    } else {
        &[0.0, 0.5, 1.0, 1.5]
    };
    let fts: &[f64] = if free_t.is_empty() {
        &[1.0]
    } else {
        &[0.5, 1.0, 2.0]
    };
    let mut th0: Option<(f64, Vec<f64>)> = None;
    for &fd in fds {
        for &ft in fts {
            let th = base(fd, ft);
            let (mut l2, mut h2) = (lo.clone(), hi.clone());
            for &d in &free {
                (l2[d], h2[d]) = (th[d], th[d]);
            }
            if let Ok(r) = refine(&f, &th, &typ, &l2, &h2, n, 3)
                && th0.as_ref().is_none_or(|b| r.cost < b.0)
            {
                th0 = Some((r.cost, r.th));
            }
        }
    }
    let Some((_, th0)) = th0 else {
        return Err(Error::Numerical(format!(
            "\"{}\" could not be simulated at any start (give starting values)",
            model.text
        )));
    };
    let best = refine(&f, &th0, &typ, &lo, &hi, n, opts.max_iterations)?;
    let mut notes = vec![time_fit_note(opts.input_hold)];
    for i in 0..np {
        if model.roles[i] == Role::Delay {
            td.delay_note(best.th[i], opts, &mut notes);
        }
    }
    if model.model(&best.th[..np])?.as_rational_delay().is_none() {
        notes.push(
            "the model's delays are not one input-output delay: it is simulated by the exact-delay engine, whose step grid follows the delays (the Jacobian by central differences is then less smooth)"
                .into(),
        );
    }
    let mut names = model.names.clone();
    names.push("y_offset".into());
    let fitted = Fitted {
        form: FittedForm::Expression(model.text.clone()),
        names,
        model: model.model(&best.th[..np])?,
    };
    finish(fitted, &best, &vec![1.0; p], n, false, opts, notes, |r| {
        (r.to_vec(), None)
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn roles_and_names() {
        let m = ParamExpr::parse("K*exp(-L*s)/(s*(T*s+1)) + a/(s^2*T2^2 + 2*z*T2*s + 1)").unwrap();
        assert_eq!(m.names(), ["K", "L", "T", "a", "T2", "z"]);
        use Role::*;
        assert_eq!(m.roles(), [Gain, Delay, Time, Gain, Time, Gain]);
    }

    #[test]
    fn substitution_keeps_meaning() {
        let m = ParamExpr::parse("2K exp(-tau s)/(T s+1)").unwrap();
        let g = m.model(&[0.5, 0.1, -2.0]).unwrap();
        let h: Tf = "1*exp(-0.1*s)/(-2*s+1)".parse().unwrap();
        for w in [0.1, 1.0, 10.0] {
            assert!((g.eval_jw(w) - h.eval_jw(w)).norm() <= 1e-15);
        }
    }

    #[test]
    fn errors_name_the_column_as_written() {
        let e = ParamExpr::parse("Kgain*exp(-tau*s)/(T*s+1").unwrap_err();
        let Error::Parse { column, .. } = e else {
            panic!("{e}")
        };
        assert_eq!(column, 25, "end of the text as written");
        let e = ParamExpr::parse("Kgain*exp(-tau*s)/(T*s+1))").unwrap_err();
        let Error::Parse { column, .. } = e else {
            panic!("{e}")
        };
        assert_eq!(column, 26);
        assert!(
            ParamExpr::parse("exp(-0.1*s)/(s+1)").is_err(),
            "no parameters"
        );
        let mut m = ParamExpr::parse("K*exp(-tau*s)").unwrap();
        assert!(
            m.set_start("T", 1.0)
                .unwrap_err()
                .to_string()
                .contains("K, tau")
        );
        assert!(m.set_start("tau", -1.0).is_err());
        assert!(m.set_start("K", f64::NAN).is_err());
    }
}
