//! Matrix equations and robust-control commands: `lyap`, `sylvester`, `care`, `dare`, `lqr`, `norm`,
//! `balred`, and the design files `hinfsyn`, `pidq` (read and written by `seigyo_report::robust`). The core solves and checks each equation (residual, stabilization) and computes each norm and
//! reduction; this module reads the matrices or the model and formats the answers.

use serde_json::{Value, json};

use seigyo::linalg::{self, Matrix};
use seigyo::robust;
use seigyo::ss::{Sampling, StateSpace};
use seigyo_report::text::fmt;

use super::discrete::{mat_json, parse_matrix};
use super::{check_ts, cvec, finite};
use crate::args::{BalredArg, NormKind, SsModel};
use crate::output::{Failure, Out, Output, usage};

/// `NAME = [a b; c d]` with the text formatting of every command.
fn show(name: &str, m: &Matrix) -> String {
    let rows: Vec<String> = m
        .rows()
        .map(|row| row.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(" "))
        .collect();
    format!("{name} = [{}]", rows.join("; "))
}

pub(super) fn lyap_cmd(a: &str, q: &str, discrete: bool) -> Out {
    let (a, q) = (parse_matrix(a, "a")?, parse_matrix(q, "q")?);
    let x = if discrete {
        linalg::dlyap(&a, &q)?
    } else {
        linalg::lyap(&a, &q)?
    };
    let equation = if discrete {
        "A X A^T - X + Q = 0"
    } else {
        "A X + X A^T + Q = 0"
    };
    Ok(Output::new(
        json!({"x": mat_json(&x.to_rows()), "equation": equation}),
        format!("{}\n({equation})", show("X", &x)),
    ))
}

pub(super) fn sylvester_cmd(a: &str, b: &str, c: &str) -> Out {
    let (a, b, c) = (
        parse_matrix(a, "a")?,
        parse_matrix(b, "b")?,
        parse_matrix(c, "c")?,
    );
    let x = linalg::sylvester(&a, &b, &c)?;
    Ok(Output::new(
        json!({"x": mat_json(&x.to_rows()), "equation": "A X + X B = C"}),
        format!("{}\n(A X + X B = C)", show("X", &x)),
    ))
}

/// `A`, `B`, `Q` and `R` (default the identity) of the Riccati and LQ commands.
fn weights(
    a: &str,
    b: &str,
    q: &str,
    r: Option<&str>,
) -> Result<(Matrix, Matrix, Matrix, Matrix), Failure> {
    let (a, b, q) = (
        parse_matrix(a, "a")?,
        parse_matrix(b, "b")?,
        parse_matrix(q, "q")?,
    );
    let r = match r {
        Some(r) => parse_matrix(r, "r")?,
        None => Matrix::identity(b.ncols()),
    };
    Ok((a, b, q, r))
}

pub(super) fn care_cmd(a: &str, b: &str, q: &str, r: Option<&str>) -> Out {
    let (a, b, q, r) = weights(a, b, q, r)?;
    let s = linalg::care(&a, &b, &q, &r)?;
    Ok(riccati_output(
        &s.x,
        &s.k,
        &s.closed_loop_poles,
        s.relative_residual,
        json!({"equation": "A^T X + X A - X B R^-1 B^T X + Q = 0"}),
    ))
}

/// The Riccati-type answers every solver command prints: X, K, the closed-loop poles, the residual.
fn riccati_output(
    x: &Matrix,
    k: &Matrix,
    poles: &[seigyo::C64],
    residual: f64,
    extra: Value,
) -> Output {
    let shown: Vec<String> = poles.iter().map(super::fmt_c).collect();
    let mut v = json!({
        "x": mat_json(&x.to_rows()),
        "k": mat_json(&k.to_rows()),
        "closed_loop_poles": cvec(poles),
        "relative_residual": residual,
    });
    if let (Value::Object(o), Value::Object(e)) = (&mut v, extra) {
        o.extend(e);
    }
    Output::new(
        v,
        format!(
            "{}\n{}\nclosed-loop poles (A - B K): {}\nrelative residual {:.1e}",
            show("X", x),
            show("K", k),
            shown.join(", "),
            residual
        ),
    )
}

pub(super) fn dare_cmd(a: &str, b: &str, q: &str, r: Option<&str>) -> Out {
    let (a, b, q, r) = weights(a, b, q, r)?;
    let s = linalg::dare(&a, &b, &q, &r)?;
    Ok(riccati_output(
        &s.x,
        &s.k,
        &s.closed_loop_poles,
        s.relative_residual,
        json!({"equation": "A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q = 0"}),
    ))
}

pub(super) fn lqr_cmd(
    a: &str,
    b: &str,
    q: &str,
    r: Option<&str>,
    n: Option<&str>,
    ts: Option<f64>,
) -> Out {
    let (a, b, q, r) = weights(a, b, q, r)?;
    let n = n.map(|n| parse_matrix(n, "n")).transpose()?;
    let s = match ts {
        Some(ts) => {
            check_ts(ts)?;
            robust::dlqr(&a, &b, &q, &r, n.as_ref())?
        }
        None => robust::lqr(&a, &b, &q, &r, n.as_ref())?,
    };
    Ok(riccati_output(
        &s.x,
        &s.k,
        &s.closed_loop_poles,
        s.relative_residual,
        json!({"control_law": "u = -K x", "ts": ts}),
    ))
}

/// The model of a state-space command and its time domain: an expression in s (or in z with --ts) is
/// realized in controllable canonical form; matrices are taken as given.
fn ss_model(m: &SsModel) -> Result<(StateSpace, Sampling), Failure> {
    let sampling = match m.ts {
        Some(ts) => {
            check_ts(ts)?;
            Sampling::Discrete { ts }
        }
        None => Sampling::Continuous,
    };
    let sys = match (&m.expr, &m.a) {
        (Some(e), None) => {
            if m.b.is_some() || m.c.is_some() || m.d.is_some() {
                return Err(usage("--b, --c, --d go with --a, not with EXPR".into()));
            }
            if m.ts.is_some() {
                let (num, den) = seigyo::expr::parse_z(e)?;
                StateSpace::from_polys(&num, &den)?
            } else {
                StateSpace::from_tf(&seigyo::expr::parse(e)?)?
            }
        }
        (None, Some(a)) => {
            let am = parse_matrix(a, "a")?;
            let bm = parse_matrix(
                m.b.as_deref()
                    .ok_or_else(|| usage("--b is required with --a".into()))?,
                "b",
            )?;
            let cm = parse_matrix(
                m.c.as_deref()
                    .ok_or_else(|| usage("--c is required with --a".into()))?,
                "c",
            )?;
            let dm = match &m.d {
                Some(d) => parse_matrix(d, "d")?,
                None => Matrix::zeros(cm.nrows(), bm.ncols()),
            };
            StateSpace::new(am, bm, cm, dm)?
        }
        (Some(_), Some(_)) => {
            return Err(usage(
                "give either EXPR or --a/--b/--c/--d, not both".into(),
            ));
        }
        (None, None) => {
            return Err(usage(
                "give a model EXPR or a state-space model --a A --b B --c C [--d D]".into(),
            ));
        }
    };
    Ok((sys, sampling))
}

pub(super) fn norm_cmd(m: &SsModel, kind: NormKind) -> Out {
    let (sys, sampling) = ss_model(m)?;
    match kind {
        NormKind::Hinf => {
            let h = robust::hinfnorm(&sys, sampling)?;
            let what = if h.stable {
                "H-infinity"
            } else {
                "L-infinity (the model is unstable)"
            };
            let at = if h.peak_w_rad_s.is_finite() {
                format!("at w = {} rad/s", fmt(h.peak_w_rad_s))
            } else {
                "approached as w -> infinity".to_string()
            };
            Ok(Output::new(
                json!({"type": "hinf", "value": finite(h.value), "infinite": h.value.is_infinite(),
                    "peak_w_rad_s": finite(h.peak_w_rad_s), "stable": h.stable,
                    "value_db": finite(20.0 * h.value.log10()), "ts": m.ts}),
                format!(
                    "{what} norm {} ({} dB), {at}",
                    fmt(h.value),
                    fmt(20.0 * h.value.log10())
                ),
            ))
        }
        NormKind::H2 => {
            let v = robust::h2norm(&sys, sampling)?;
            let text = if v.is_finite() {
                format!("H2 norm {}", fmt(v))
            } else {
                "H2 norm infinite (a continuous model with a direct feedthrough D != 0)".to_string()
            };
            Ok(Output::new(
                json!({"type": "h2", "value": finite(v), "infinite": v.is_infinite(), "ts": m.ts}),
                text,
            ))
        }
    }
}

pub(super) fn balred_cmd(m: &SsModel, order: usize, method: BalredArg) -> Out {
    let (sys, sampling) = ss_model(m)?;
    let r = robust::balred(&sys, sampling, order, method.into())?;
    let red = &r.sys;
    let hsv: Vec<String> = r.hankel_singular_values.iter().map(|x| fmt(*x)).collect();
    Ok(Output::new(
        json!({
            "order": red.nstates(),
            "method": method.name(),
            "hankel_singular_values": r.hankel_singular_values,
            "error_bound": r.error_bound,
            "a": mat_json(&red.a_rows()),
            "b": mat_json(&red.b_rows()),
            "c": mat_json(&red.c_rows()),
            "d": mat_json(&red.d_rows()),
            "ts": m.ts,
        }),
        format!(
            "Hankel singular values: {}\n{}\n{}\n{}\n{}\n{} states -> {}, error bound ||G - Gr||inf <= {}",
            hsv.join(", "),
            show("Ar", red.a()),
            show("Br", red.b()),
            show("Cr", red.c()),
            show("Dr", red.d()),
            sys.nstates(),
            red.nstates(),
            fmt(r.error_bound)
        ),
    ))
}

fn design_failure(e: seigyo_report::design::DesignError) -> Failure {
    Failure::new(
        crate::output::Kind::DesignFile {
            input: e.is_input(),
        },
        e.to_string(),
    )
}

pub(super) fn hinfsyn_cmd(file: &std::path::Path, out: Option<&std::path::Path>) -> Out {
    seigyo_report::robust::hinfsyn(file, out)
        .map(|(json, text)| Output::new(json, text))
        .map_err(design_failure)
}

pub(super) fn pidq_cmd(file: &std::path::Path, out: Option<&std::path::Path>) -> Out {
    seigyo_report::robust::pidq(file, out)
        .map(|(json, text)| Output::new(json, text))
        .map_err(design_failure)
}
