//! The studio's design screen ("screen optimize", seed 003 §3.1 (1), Table 3): one change at a time,
//! the view after it.

use serde::Serialize;

use super::analysis::{Analysis, analyze, standard_gamma};
use super::design::{Coef, DesignSpec, design};
use super::robustness::loop_analysis;
use crate::error::{Error, Result};
use crate::poly::Poly;

/// One change of a design in the studio ("screen optimize", seed 003 §3.1 (1), Table 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Change {
    /// Set one controller coefficient (the rest stay).
    Coefficient(Coef, f64),
    /// Set the target `gamma_i` (1-based) and re-solve.
    Gamma(usize, f64),
    /// Set the target `tau` and re-solve.
    Tau(f64),
}

/// What the design screen shows after a change.
#[derive(Clone, Debug, Serialize)]
pub struct ScreenView {
    /// `Ac`, descending.
    pub ac: Vec<f64>,
    /// `Bc`, descending.
    pub bc: Vec<f64>,
    /// `Ba`, descending.
    pub ba: Vec<f64>,
    /// The analysis of `P` (with the diagram).
    pub analysis: Analysis,
    /// The loop's analysis (delay exact): margins, roots, the steps and the control signal.
    pub report: crate::design::LoopAnalysis,
}

/// The state of a design being adjusted on the screen.
#[derive(Clone, Debug)]
pub struct Screen {
    /// Plant denominator.
    pub ap: Poly,
    /// Plant numerator.
    pub bp: Poly,
    /// Plant delay (s), exact in the loop report.
    pub delay: f64,
    /// The design inputs (targets updated by [`Change::Gamma`] / [`Change::Tau`]).
    pub spec: DesignSpec,
    /// Current `Ac`.
    pub ac: Poly,
    /// Current `Bc`.
    pub bc: Poly,
    /// Points of the step response.
    pub points: usize,
}

impl Screen {
    /// Starts from a design.
    pub fn new(ap: Poly, bp: Poly, delay: f64, spec: DesignSpec, points: usize) -> Result<Screen> {
        let d = design(&ap, &bp, &spec)?;
        Ok(Screen {
            ac: Poly::new(d.ac),
            bc: Poly::new(d.bc),
            ap,
            bp,
            delay,
            spec,
            points,
        })
    }

    /// Applies one change and recomputes the diagram, margins and step response: a coefficient change
    /// only rebuilds `P`; a target change re-solves the design.
    pub fn apply(&mut self, change: Change) -> Result<ScreenView> {
        match change {
            Change::Coefficient(c, v) => {
                if !v.is_finite() {
                    return Err(Error::InvalidInput(format!("{c:?} = {v} is not finite")));
                }
                let (p, k) = match c {
                    Coef::Ac(k) => (&mut self.ac, k),
                    Coef::Bc(k) => (&mut self.bc, k),
                };
                if k > p.degree() {
                    return Err(Error::InvalidInput(format!(
                        "{c:?}: the polynomial has degree {}",
                        p.degree()
                    )));
                }
                let mut desc = p.coeffs().to_vec();
                let len = desc.len();
                desc[len - 1 - k] = v;
                *p = Poly::new(desc);
            }
            Change::Gamma(i, v) => {
                let n =
                    (self.ap.degree() + self.spec.ac_deg).max(self.bp.degree() + self.spec.bc_deg);
                if i == 0 || i >= n || !(v > 0.0 && v.is_finite()) {
                    return Err(Error::InvalidInput(format!(
                        "gamma_{i} = {v}: the index must be 1..{} and the value positive",
                        n - 1
                    )));
                }
                let mut g = self
                    .spec
                    .gamma
                    .clone()
                    .unwrap_or_else(|| standard_gamma(n).iter().map(|x| [*x, *x]).collect());
                g[i - 1] = [v, v];
                self.spec.gamma = Some(g);
                self.resolve()?;
            }
            Change::Tau(v) => {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(Error::InvalidInput(format!(
                        "tau must be positive, got {v}"
                    )));
                }
                self.spec.tau = [v, v];
                self.resolve()?;
            }
        }
        self.view()
    }

    fn resolve(&mut self) -> Result<()> {
        let d = design(&self.ap, &self.bp, &self.spec)?;
        self.ac = Poly::new(d.ac);
        self.bc = Poly::new(d.bc);
        Ok(())
    }

    /// The current view.
    pub fn view(&self) -> Result<ScreenView> {
        let p = &(&self.ap * &self.ac) + &(&self.bp * &self.bc);
        let analysis = analyze(&p)?;
        let b0 = self.bp.coeff(0);
        let ba = Poly::constant(if b0 != 0.0 { p.coeff(0) / b0 } else { 1.0 });
        let report = loop_analysis(
            &self.ap,
            &self.bp,
            self.delay,
            (&self.ac, &self.bc, &ba),
            self.points,
        )?;
        Ok(ScreenView {
            ac: self.ac.coeffs().to_vec(),
            bc: self.bc.coeffs().to_vec(),
            ba: ba.coeffs().to_vec(),
            analysis,
            report,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdm::design::tests::spec;
    use crate::cdm::robustness::{robustness, robustness_range};

    /// Screen optimize: a coefficient change only rebuilds `P`; a target change re-solves; the view's
    /// `gamma` are those of the changed `P`. Robustness over the DC motor's inertia J = 0.5..2.
    #[test]
    fn screen_and_robustness() {
        let ap = Poly::new([0.25, 1.25, 1.0, 0.0]);
        let bp = Poly::new([1.0]);
        let mut sc =
            Screen::new(ap.clone(), bp.clone(), 0.0, spec(0, 1, [1.0, 10.0]), 300).unwrap();
        let v = sc.apply(Change::Coefficient(Coef::Bc(0), 3.15)).unwrap();
        assert_eq!(v.bc, vec![2.125, 3.15]);
        // gamma_1 = a1^2/(a2 a0) = 3.125^2/(1.25 * 3.15)
        assert!((v.analysis.gamma[0] - 3.125f64.powi(2) / (1.25 * 3.15)).abs() < 1e-12);
        assert!((v.report.margins.phase_margin_deg.unwrap() - 52.683).abs() < 1e-3);
        // with Ac = 1 and Bc of degree 1 the plant fixes tau = 1: a fixed tau = 2 cannot be placed
        let e = sc.apply(Change::Tau(2.0)).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("too low to place")),
            "{e:?}"
        );
        let mut sc2 = Screen::new(
            Poly::new([1.0, 1.0, 0.0]),
            bp.clone(),
            0.0,
            spec(1, 1, [2.0, 2.0]),
            300,
        )
        .unwrap();
        let v = sc2.apply(Change::Tau(3.0)).unwrap();
        assert!((v.analysis.tau - 3.0).abs() < 1e-9);
        let v = sc2.apply(Change::Gamma(1, 3.0)).unwrap();
        assert!((v.analysis.gamma[0] - 3.0).abs() < 1e-9 && (v.analysis.tau - 3.0).abs() < 1e-9);
        let e = sc.apply(Change::Gamma(5, 2.0)).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("gamma_5")),
            "{e:?}"
        );
        let e = sc.apply(Change::Coefficient(Coef::Ac(3), 1.0)).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("Ac(3)")),
            "{e:?}"
        );
        // robustness: J in 0.5..2 scales the (s+1) factor: Ap = s (J s + 1)(0.25 s + 1)
        let plants: Vec<(Poly, Poly)> = [0.5, 1.0, 2.0]
            .iter()
            .map(|j| {
                (
                    &(&Poly::new([1.0, 0.0]) * &Poly::new([*j, 1.0])) * &Poly::new([0.25, 1.0]),
                    bp.clone(),
                )
            })
            .collect();
        let r = robustness(&plants, &Poly::new([1.0]), &Poly::new([2.125, 3.125])).unwrap();
        assert_eq!(r.cases.len(), 3);
        // J = 1 is the design: gamma = (2.5, 2)
        assert!(
            (r.cases[1].gamma[0] - 2.5).abs() < 1e-12 && (r.cases[1].gamma[1] - 2.0).abs() < 1e-12
        );
        assert!(r.gamma_ranges[1][0] < 2.0 && r.gamma_ranges[1][1] > 2.0);
        // over a range of the armature time constant La/Ra = T in 0.05..2 (Ap = s (s+1)(T s+1)): by Routh
        // (a2 a1 > a3 a0 with a3 = T, a2 = 1 + T, a1 = 3.125, a0 = 3.125) stable iff 1 + T > T, always
        let (ps, rr) = robustness_range(
            &|t: f64| {
                Ok((
                    &(&Poly::new([1.0, 0.0]) * &Poly::new([1.0, 1.0])) * &Poly::new([t, 1.0]),
                    bp.clone(),
                ))
            },
            0.05,
            2.0,
            40,
            &Poly::new([1.0]),
            &Poly::new([2.125, 3.125]),
        )
        .unwrap();
        assert_eq!(ps.len(), 40);
        assert!(rr.stable_over_all);
        // each case's verdict agrees with Routh for a cubic: a2 a1 > a3 a0
        for c in &r.cases {
            let a = &c.coeffs;
            assert_eq!(c.stable, a[1] * a[2] > a[0] * a[3]);
        }
    }
}
