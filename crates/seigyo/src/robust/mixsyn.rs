//! The mixed-sensitivity generalized plant (python-control's `augw`, MATLAB's `augw`): the S/KS/T problem
//! `min ‖[W1 S; W2 K S; W3 T]‖∞` posed for [`hinfsyn`](super::hinfsyn).
//!
//! With the plant `G` (`p` outputs, `m` inputs), the exogenous input `w` (`p`: the reference, or an output
//! disturbance), the error `v = w − G u` as the measurement and `u` the control,
//!
//! ```text
//!     [z1]   [W1  −W1 G] [w]          S = (I + G K)^-1     (u = K v, the loop's own negative sign
//!     [z2] = [0    W2  ] [u]          closed by v = w − G u: K is a conventional negative-feedback
//!     [z3]   [0    W3 G]              controller although hinfsyn closes u = K y)
//!     [v ]   [I    −G  ]
//! ```
//!
//! so that `F_l(P, K) = [W1 S; W2 K S; W3 G K S]` with `G K S = T`. Source: Skogestad & Postlethwaite,
//! *Multivariable Feedback Control*, 2nd ed. 2005, §3.8.6 (eq. 3.101) and §9.3.6; the block order and the
//! dropped absent weights follow python-control's `augw` (control/robust.py).

use super::super::ss::{GeneralizedPlant, StateSpace};
use super::youla::blocks;
use crate::error::{Error, Result};
use crate::linalg::Matrix;

/// The mixed-sensitivity generalized plant `P` for `G` and the weights `W1` (on `S`, `p × p` or
/// `q × p`), `W2` (on `K S`, `· × m`) and `W3` (on `T`, `· × p`); an absent weight drops its `z` block
/// (at least one must be given). States `[x_G; x_W1; x_W2; x_W3]`, inputs `[w (p); u (m)]`, outputs
/// `[z1; z2; z3; v (p)]`; `nmeas = p`, `ncon = m` for [`hinfsyn`](super::hinfsyn). Module docs for the
/// formula and its source.
///
/// ```
/// use seigyo::robust::{HinfOptions, augw, hinfsyn};
/// use seigyo::ss::StateSpace;
/// let tf = |e: &str| StateSpace::from_tf(&e.parse()?);
/// // Skogestad & Postlethwaite Ex. 2.11 with W_u = 0.1: γ_opt = 0.92343 (RobustAndOptimalControl.jl)
/// let g = tf("200/((10*s+1)*(0.05*s+1)^2)")?;
/// let p = augw(&g, Some(&tf("(s/1.5+10)/(s+1e-3)")?), Some(&tf("0.1")?), None)?;
/// let s = hinfsyn(p.system(), p.ny(), p.nu(), &HinfOptions::default())?;
/// assert!(s.stable && (s.gamma / 0.923430 - 1.0).abs() < 1e-3);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn augw(
    g: &StateSpace,
    w1: Option<&StateSpace>,
    w2: Option<&StateSpace>,
    w3: Option<&StateSpace>,
) -> Result<GeneralizedPlant> {
    let (p, m, ng) = (g.noutputs(), g.ninputs(), g.nstates());
    if w1.is_none() && w2.is_none() && w3.is_none() {
        return Err(Error::InvalidInput(
            "augw: at least one of the weights W1, W2, W3 must be given".into(),
        ));
    }
    for (name, w, want) in [("W1", w1, p), ("W2", w2, m), ("W3", w3, p)] {
        if let Some(w) = w {
            if w.ninputs() != want {
                return Err(Error::InvalidInput(format!(
                    "augw: {name} must have {want} inputs ({}), it has {}",
                    if name == "W2" {
                        "the plant's inputs"
                    } else {
                        "the plant's outputs"
                    },
                    w.ninputs()
                )));
            }
        }
    }
    let z = |a: usize, b: usize| Matrix::zeros(a, b);
    // an absent weight: a 0-output, 0-state block
    let empty = |inputs: usize| -> Result<StateSpace> {
        StateSpace::new(z(0, 0), z(0, inputs), z(0, 0), z(0, inputs))
    };
    let (w1, w2, w3) = (
        w1.cloned().map_or_else(|| empty(p), Ok)?,
        w2.cloned().map_or_else(|| empty(m), Ok)?,
        w3.cloned().map_or_else(|| empty(p), Ok)?,
    );
    let (n1, n2, n3) = (w1.nstates(), w2.nstates(), w3.nstates());
    let (q1, q2, q3) = (w1.noutputs(), w2.noutputs(), w3.noutputs());
    let (ag, bg, cg, dg) = (g.a(), g.b(), g.c(), g.d());
    // e = w − Cg xg − Dg u feeds W1; u feeds W2; y = Cg xg + Dg u feeds W3
    let a = blocks(
        &[
            &[ag, &z(ng, n1), &z(ng, n2), &z(ng, n3)],
            &[&-&(w1.b() * cg), w1.a(), &z(n1, n2), &z(n1, n3)],
            &[&z(n2, ng), &z(n2, n1), w2.a(), &z(n2, n3)],
            &[&(w3.b() * cg), &z(n3, n1), &z(n3, n2), w3.a()],
        ],
        "augw: A",
    )?;
    let b = blocks(
        &[
            &[&z(ng, p), bg],
            &[w1.b(), &-&(w1.b() * dg)],
            &[&z(n2, p), w2.b()],
            &[&z(n3, p), &(w3.b() * dg)],
        ],
        "augw: B",
    )?;
    let c = blocks(
        &[
            &[&-&(w1.d() * cg), w1.c(), &z(q1, n2), &z(q1, n3)],
            &[&z(q2, ng), &z(q2, n1), w2.c(), &z(q2, n3)],
            &[&(w3.d() * cg), &z(q3, n1), &z(q3, n2), w3.c()],
            &[&-cg, &z(p, n1), &z(p, n2), &z(p, n3)],
        ],
        "augw: C",
    )?;
    let d = blocks(
        &[
            &[w1.d(), &-&(w1.d() * dg)],
            &[&z(q2, p), w2.d()],
            &[&z(q3, p), &(w3.d() * dg)],
            &[&Matrix::identity(p), &-dg],
        ],
        "augw: D",
    )?;
    GeneralizedPlant::new(StateSpace::new(a, b, c, d)?, p, m, q1 + q2 + q3, p)
}
