//! Each method's design: its controller, its [`Loop`] (built by one constructor) and its
//! [`Extras`], then the analysis ([`Method::design`]).

use super::method::{
    CdmParams, Context, LeadLagParams, Method, PidParams, PolePlacementParams, SmithParams,
    TuneParams, TuneRule,
};
use super::{Designed, Extras, Loop};
use crate::error::{Error, Result};
use crate::fit::FitMethod;
use crate::pid::{Criterion, Form, Placement, StepInput};
use crate::poly::Poly;
use crate::tf::Tf;

/// An input error of design `name`.
fn bad(name: &str, msg: impl std::fmt::Display) -> Error {
    Error::InvalidInput(format!("design '{name}': {msg}"))
}

/// The core's error with the design's name in front, its kind kept.
fn within(name: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| e.context(&format!("design '{name}'"))
}

fn pade_order(name: &str, k: Option<usize>) -> Result<usize> {
    match k {
        // 0 would replace the delay by 1 (the [0/0] approximant): the design would ignore it
        Some(k) if !(1..=20).contains(&k) => Err(bad(
            name,
            format!("pade_order must be 1 to 20 (the order of the delay's Padé model), got {k}"),
        )),
        k => Ok(k.unwrap_or(2)),
    }
}

/// A polynomial for reading (coefficients to 12 significant digits: `3.124999999999999` shows as 3.125).
pub fn rounded_poly(desc: &[f64]) -> String {
    let r: Vec<f64> = desc
        .iter()
        .map(|&c| {
            if c == 0.0 || !c.is_finite() {
                c
            } else {
                let e = 11 - c.abs().log10().floor() as i32;
                let k = 10f64.powi(e.clamp(-300, 300));
                (c * k).round() / k
            }
        })
        .collect();
    Poly::new(r).to_string()
}

/// A method's result before the analysis: the loop, what to show, the extras.
struct Made {
    lp: Loop,
    shown: String,
    extras: Extras,
    pid: Option<(crate::pid::Pid, crate::pid::Structure)>,
}

impl Method {
    /// Designs the controller of this method for `cx.plant`, builds its loop and analyses it (delays
    /// exact). Errors carry the design's name and their kind: an input error ([`Error::is_input_error`])
    /// is a mistake in the parameters, any other a computation without an answer. A design whose
    /// [`Context::cancel`] is cancelled before it is done returns [`Error::Cancelled`].
    pub fn design(&self, name: &str, cx: &Context<'_>) -> Result<Designed> {
        cx.cancel.run(|| self.design_checked(name, cx))
    }

    fn design_checked(&self, name: &str, cx: &Context<'_>) -> Result<Designed> {
        let g = cx.plant;
        let made = match self {
            Method::PolePlacement(p) => pole_placement(name, g, p),
            Method::Pid(p) => pid(name, g, p),
            Method::Tune(p) => tune(name, cx, p),
            Method::Cdm(p) => cdm(name, g, p),
            Method::Smith(p) => smith(name, g, p),
            Method::LeadLag(p) => lead_lag(name, g, p),
        }?;
        let analysis = made.lp.analyze(&cx.analysis).map_err(within(name))?;
        Ok(Designed {
            name: name.to_string(),
            method: self.kind(),
            controller: made.shown,
            plant: g.clone(),
            design: made.extras,
            analysis,
            observed: None,
            lp: made.lp,
            pid: made.pid,
        })
    }
}

fn need(name: &str, method: &str, x: Option<f64>, key: &str) -> Result<f64> {
    x.ok_or_else(|| bad(name, format!("method {method} needs `{key}`")))
}

fn pole_placement(name: &str, g: &Tf, p: &PolePlacementParams) -> Result<Made> {
    let e = within(name);
    let order = pade_order(name, p.pade_order)?;
    let hz = need(name, "pole-placement", p.pole_hz, "pole_hz")?;
    let pl = p.placement.unwrap_or(Placement::Multiple);
    let pp =
        crate::pid::pole_placement(g, pl, 2.0 * std::f64::consts::PI * hz, order).map_err(&e)?;
    let c0 = Tf::rational(Poly::new(pp.num.clone()), Poly::new(pp.den.clone())).map_err(&e)?;
    let mut c = c0.clone();
    if let Some(f) = p.filter_hz {
        c = c.mul(&crate::pid::lowpass2(f).map_err(&e)?).map_err(&e)?;
    }
    let lp = Loop::unity(g, &c).map_err(&e)?;
    let shown = match (pp.kp, pp.ki, pp.kd, pp.tau_d) {
        (Some(kp), Some(ki), Some(kd), Some(td)) => format!(
            "Kp {kp:.4}, Ki {ki:.4}, Kd {kd:.4e}, tau_d {td:.4e}{}",
            p.filter_hz
                .map(|f| format!(" + {f} Hz low-pass"))
                .unwrap_or_default()
        ),
        _ => c0.to_string(),
    };
    // a controller pole in the right half-plane (tau_d < 0) matters once an actuator saturates
    let rhp: Vec<f64> = match c0.den().as_poly() {
        Some(d) => d.roots().map_err(&e)?,
        None => vec![],
    }
    .iter()
    .filter(|z| z.re > 0.0)
    .map(|z| z.re)
    .collect();
    let mut warnings = Vec::new();
    match pp.tau_d {
        Some(td) if td < 0.0 => {
            warnings.push(crate::pid::PlacementWarning::NegativeFilter { tau_d: td })
        }
        _ if !rhp.is_empty() => {
            warnings.push(crate::pid::PlacementWarning::UnstableController { poles: rhp.clone() })
        }
        _ => {}
    }
    Ok(Made {
        lp,
        shown,
        extras: Extras::PolePlacement {
            kp: pp.kp,
            ki: pp.ki,
            kd: pp.kd,
            tau_d: pp.tau_d,
            pole_hz: hz,
            controller_rhp_poles: rhp,
            warnings,
        },
        pid: None,
    })
}

fn pid(name: &str, g: &Tf, p: &PidParams) -> Result<Made> {
    let e = within(name);
    let pid = crate::pid::Pid::new(
        need(name, "pid", p.kp, "kp")?,
        p.ki.unwrap_or(0.0),
        p.kd.unwrap_or(0.0),
        p.tf.unwrap_or(0.0),
    )
    .map_err(&e)?;
    let kind = p.structure.unwrap_or_default();
    let st = kind.with_weights(p.b, p.c);
    let lp = Loop::pid(g, &pid, st).map_err(&e)?;
    let sname = kind.name();
    Ok(Made {
        lp,
        shown: format!(
            "kp {:.4}, ki {:.4}, kd {:.4}, tf {:.4} ({sname})",
            pid.kp, pid.ki, pid.kd, pid.tf
        ),
        extras: Extras::Pid {
            kp: pid.kp,
            ki: pid.ki,
            kd: pid.kd,
            tf: pid.tf,
            structure: sname,
        },
        pid: Some((pid, st)),
    })
}

fn tune(name: &str, cx: &Context<'_>, p: &TuneParams) -> Result<Made> {
    use crate::pid::Rule;
    let e = within(name);
    let g = cx.plant;
    let form = p.form.unwrap_or(Form::Pid);
    let fit = p.fit.unwrap_or(FitMethod::Step);
    let structure = p.structure.map(|k| k.with_weights(p.b, p.c));
    let t = match p.rule {
        TuneRule::ZnUltimate => crate::pid::zn_ultimate(g, form),
        TuneRule::ZnStep => crate::pid::rule(g, Rule::ZnStep, form, fit),
        TuneRule::Takahashi => crate::pid::rule(g, Rule::Takahashi, form, fit),
        TuneRule::CohenCoon => crate::pid::rule(g, Rule::CohenCoon, form, fit),
        TuneRule::Amigo => crate::pid::rule(g, Rule::Amigo, form, fit),
        TuneRule::Simc => crate::pid::rule(g, Rule::Simc { tau_c: p.tau_c }, form, fit),
        TuneRule::Imc => crate::pid::rule(g, Rule::Imc { lambda: p.lambda }, form, fit),
        TuneRule::Chr => {
            let setpoint = match p.chr_response.as_deref().unwrap_or("setpoint") {
                "setpoint" => true,
                "load" => false,
                o => {
                    return Err(bad(
                        name,
                        format!("chr_response must be setpoint or load, got '{o}'"),
                    ));
                }
            };
            let overshoot_20 = match p.chr_overshoot.unwrap_or(0) {
                0 => false,
                20 => true,
                o => return Err(bad(name, format!("chr_overshoot must be 0 or 20, got {o}"))),
            };
            crate::pid::rule(
                g,
                Rule::Chr {
                    setpoint,
                    overshoot_20,
                },
                form,
                fit,
            )
        }
        TuneRule::Kitamori => {
            let alpha = match &p.alpha {
                None => None,
                Some(v) if v.len() == 4 && v.iter().all(|x| x.is_finite() && *x > 0.0) => {
                    Some([v[0], v[1], v[2], v[3]])
                }
                Some(v) => {
                    return Err(bad(
                        name,
                        format!("alpha needs four positive coefficients, got {v:?}"),
                    ));
                }
            };
            crate::pid::kitamori(
                g,
                structure.unwrap_or(crate::pid::Structure::Pid),
                p.tau,
                alpha,
            )
        }
        TuneRule::Loopshape => {
            let wc = need(name, "tune", p.wc_rad_s, "wc_rad_s")?;
            let pm = need(name, "tune", p.pm_deg, "pm_deg")?;
            crate::pid::loopshape(g, form, wc, pm, p.n)
        }
        TuneRule::Optimal | TuneRule::Spec => {
            let spec = if p.rule == TuneRule::Spec {
                let sp = cx.analysis.spec.cloned().unwrap_or_default();
                if sp.is_empty() {
                    return Err(bad(
                        name,
                        "rule spec needs a [spec] table with at least one bound",
                    ));
                }
                sp
            } else {
                crate::pid::Spec::default()
            };
            let prob = crate::pid::Problem {
                plants: cx.family,
                form,
                structure: structure.unwrap_or(crate::pid::Structure::Pid),
                n: p.n,
                criterion: p.criterion.unwrap_or(Criterion::Iae),
                input: p.input.unwrap_or(StepInput::Reference),
                spec,
                step: cx.analysis.step,
                horizon: None,
                cancel: cx.cancel.clone(),
            };
            crate::pid::optimize(&prob)
        }
    }
    .map_err(&e)?;
    // an unstable result is an error, not a design
    let t = crate::pid::check_closed_loop(g, t).map_err(&e)?;
    let st = structure.unwrap_or(t.structure);
    let lp = Loop::pid(g, &t.pid, st).map_err(&e)?;
    Ok(Made {
        lp,
        shown: format!("kp {:.4}, ki {:.4}, kd {:.4}", t.pid.kp, t.pid.ki, t.pid.kd),
        extras: Extras::Tune {
            kp: t.pid.kp,
            ki: t.pid.ki,
            kd: t.pid.kd,
            tf: t.pid.tf,
            method: t.method,
            structure: st.name(),
            model: t.model,
            optimization: t.optimization,
            warnings: t.warnings,
        },
        pid: Some((t.pid, st)),
    })
}

/// The core's design specification of a CDM method (`given`: the lengths of a given `ac` and `bc`).
fn cdm_spec(
    name: &str,
    p: &CdmParams,
    given: Option<(usize, usize)>,
) -> Result<crate::cdm::DesignSpec> {
    let tau = match (p.tau, p.tau_range) {
        (Some(t), None) => [t, t],
        (None, Some(r)) => r,
        // analysing given coefficients needs no target
        (None, None) if given.is_some() => [1.0, 1.0],
        _ => return Err(bad(name, "cdm needs `tau` or `tau_range`")),
    };
    Ok(crate::cdm::DesignSpec {
        ac_deg: match (p.ac_deg, given) {
            (Some(k), _) => k,
            (None, Some((a, _))) => a.saturating_sub(1),
            (None, None) => return Err(bad(name, "cdm needs `ac_deg`")),
        },
        bc_deg: match (p.bc_deg, given) {
            (Some(k), _) => k,
            (None, Some((_, b))) => b.saturating_sub(1),
            (None, None) => return Err(bad(name, "cdm needs `bc_deg`")),
        },
        integral: p.integral.unwrap_or(false),
        fixed: vec![],
        gamma: p
            .gamma
            .as_ref()
            .map(|v| v.iter().map(|x| [*x, *x]).collect()),
        tau,
    })
}

impl CdmParams {
    /// How this design is posed on the plant `g` (its Padé model when `g` has a delay) and what its
    /// targets cannot be, without solving: the core's [`crate::cdm::Structure`] and
    /// [`crate::cdm::TargetProblem`]s, each named by the key of these parameters at fault (`gamma`,
    /// `tau_range`, or `tau` when the target was given so). A design with problems is refused by
    /// [`Method::design`] with the same message; a front end shows it beside that field.
    pub fn structure(
        &self,
        g: &Tf,
    ) -> Result<(crate::cdm::Structure, Vec<crate::cdm::TargetProblem>)> {
        let order = pade_order("cdm", self.pade_order)?;
        let (ap, bp, _, _) = crate::cdm::plant_polys(g, order)?;
        let given = match (&self.ac, &self.bc) {
            (Some(a), Some(b)) => Some((a.len(), b.len())),
            _ => None,
        };
        let spec = cdm_spec("cdm", self, given)?;
        let st = crate::cdm::structure(&ap, &bp, &spec)?;
        let mut problems = crate::cdm::target_problems(&st, &spec);
        for pr in &mut problems {
            if pr.key == "tau" && self.tau.is_none() {
                pr.key = "tau_range";
            }
        }
        Ok((st, problems))
    }

    /// Whether a fixed `tau` can be met with these `gamma` targets on the plant `g` (a structure with
    /// fewer unknowns than conditions and every `gamma` fixed has its `tau` set by them:
    /// [`crate::cdm::Structure::tau_settable`]).
    pub fn tau_settable(&self, g: &Tf) -> Result<bool> {
        let order = pade_order("cdm", self.pade_order)?;
        let (ap, bp, _, _) = crate::cdm::plant_polys(g, order)?;
        let given = match (&self.ac, &self.bc) {
            (Some(a), Some(b)) => Some((a.len(), b.len())),
            _ => None,
        };
        // the structure does not depend on the tau target: any will do
        let probe = CdmParams {
            tau: Some(1.0),
            tau_range: None,
            ..self.clone()
        };
        let spec = cdm_spec("cdm", &probe, given)?;
        Ok(crate::cdm::structure(&ap, &bp, &spec)?.tau_settable(&spec))
    }
}

fn cdm(name: &str, g: &Tf, p: &CdmParams) -> Result<Made> {
    let e = within(name);
    let order = pade_order(name, p.pade_order)?;
    let (ap, bp, delay, note) = crate::cdm::plant_polys(g, order).map_err(&e)?;
    let given = match (&p.ac, &p.bc) {
        (Some(a), Some(b)) => Some((a.clone(), b.clone())),
        (None, None) => None,
        _ => {
            return Err(bad(
                name,
                "give both `ac` and `bc` (a controller to analyse), or neither (to solve)",
            ));
        }
    };
    let spec = cdm_spec(name, p, given.as_ref().map(|(a, b)| (a.len(), b.len())))?;
    let des = match given {
        None => {
            let mut d = crate::cdm::design(&ap, &bp, &spec).map_err(&e)?;
            d.warnings.extend(note);
            d
        }
        Some((a, b)) => {
            if a.is_empty() || b.is_empty() || a.iter().chain(&b).any(|x| !x.is_finite()) {
                return Err(bad(
                    name,
                    "`ac` and `bc` must be nonempty lists of finite coefficients",
                ));
            }
            let screen = crate::cdm::Screen {
                ap: ap.clone(),
                bp: bp.clone(),
                delay,
                spec,
                ac: Poly::new(a),
                bc: Poly::new(b),
                points: 300,
            };
            let v = screen.view().map_err(&e)?;
            crate::cdm::Design {
                char_poly: v.analysis.coeffs.clone(),
                ac: v.ac,
                bc: v.bc,
                ba: v.ba,
                target_gamma: v.analysis.gamma.clone(),
                target_tau: v.analysis.tau,
                analysis: v.analysis,
                case: "given",
                method: "the given controller, analysed (not solved for)".into(),
                mismatch: 0.0,
                unknowns: 0,
                equations: 0,
                warnings: note.into_iter().collect(),
            }
        }
    };
    let comparison = if p.compare_lq.unwrap_or(false) {
        Some(crate::cdm::compare_with_lq(&ap, &bp, &des, None, 1.0).map_err(&e)?)
    } else {
        None
    };
    let (ac, bc, ba) = (
        Poly::new(des.ac.clone()),
        Poly::new(des.bc.clone()),
        Poly::new(des.ba.clone()),
    );
    let shown = format!(
        "Ac = {}, Bc = {}, Ba = {}",
        rounded_poly(ac.coeffs()),
        rounded_poly(bc.coeffs()),
        rounded_poly(ba.coeffs())
    );
    // the loop with the exact delay: Ac u = Ba r - Bc y, characteristic Ac Ap + Bc Bp e^{-Ls} (not
    // (Ba/Bc) T, whose denominator would hold Bc's zeros)
    let lp = Loop::two_dof(g, &ba, &bc, &ac).map_err(&e)?;
    Ok(Made {
        lp,
        shown,
        extras: Extras::Cdm {
            ac,
            bc,
            ba,
            gamma: des.analysis.gamma,
            tau: des.analysis.tau,
            diagram_coeffs: Poly::new(des.char_poly),
            warnings: des.warnings,
            comparison,
        },
        pid: None,
    })
}

fn smith(name: &str, g: &Tf, p: &SmithParams) -> Result<Made> {
    let e = within(name);
    let m = p.model.clone().unwrap_or_else(|| g.clone());
    let sp = match (&p.controller, p.imc_lambda) {
        (Some(c), None) => crate::smith::SmithPredictor::new(c.clone(), &m).map_err(&e)?,
        (None, Some(l)) => crate::smith::imc(&m, l).map_err(&e)?,
        _ => return Err(bad(name, "smith needs `controller` or `imc_lambda`")),
    };
    let lp = Loop::smith(g, &sp).map_err(&e)?;
    let vd = crate::smith::verdict(g, &sp).map_err(&e)?;
    // the mismatch range exists only when the model's own loop is internally stable
    let mm = crate::smith::mismatch(&sp).ok();
    let fin = |x: f64| x.is_finite().then_some(x);
    Ok(Made {
        lp,
        shown: format!("Smith predictor, Gc = {}", sp.controller),
        extras: Extras::Smith {
            primary: sp.controller.clone(),
            model_delay_s: sp.model_delay,
            plant_delay_s: vd.plant_delay_s,
            current_mismatch_s: vd.current_mismatch_s,
            verdict: vd.reason.clone(),
            hidden_poles: vd.hidden_poles.clone(),
            delay_mismatch_range_s: mm.as_ref().map(|m| m.delay_mismatch_range_s.map(fin)),
            mismatch_bound_s: mm
                .as_ref()
                .and_then(|m| m.mismatch_bound_s)
                .filter(|x| x.is_finite()),
        },
        pid: None,
    })
}

fn lead_lag(name: &str, g: &Tf, p: &LeadLagParams) -> Result<Made> {
    let e = within(name);
    let wc = need(name, "lead-lag", p.wc_rad_s, "wc_rad_s")?;
    let pm = need(name, "lead-lag", p.pm_deg, "pm_deg")?;
    let ll = crate::leadlag::lead_lag(g, wc, pm, p.integral.unwrap_or(false)).map_err(&e)?;
    let c = ll.tf().map_err(&e)?;
    let lp = Loop::unity(g, &c).map_err(&e)?;
    Ok(Made {
        lp,
        shown: format!("C = {}", c),
        extras: Extras::LeadLag(ll),
        pid: None,
    })
}
