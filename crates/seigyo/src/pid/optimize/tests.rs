use super::*;
use crate::expr::parse;

fn problem<'a>(plants: &'a [Tf], form: Form) -> Problem<'a> {
    Problem {
        plants,
        form,
        structure: Structure::Pid,
        n: None,
        criterion: Criterion::Iae,
        input: StepInput::Reference,
        spec: Spec::default(),
        step: StepOptions::default(),
        horizon: None,
        cancel: Default::default(),
    }
}

/// Seed 001 §4.9.1 (the NCD example): `G = e^{-s}/(s^2 + s + 1)` (the seed's `s^2 + w0 zeta s + w0^2`
/// with `w0 = zeta = 1`), PID `Kp + Ki/s + Kd s`, overshoot <= 10 %, rise <= 5 s, settling <= 50 s.
///
/// The seed's result `Kp = 0.2796, Ki = 0.2599, Kd = 0.1599` meets "rise <= 5 s" only as the time to
/// reach 80 % of the final value (NCD's default rise definition): 4.81 s; its 10–90 % rise time is
/// 5.97 s. Our design meets all three with the 10–90 % definition, verified by an independent
/// simulation; a tighter overshoot bound becomes the active constraint; and the design holds for a delay
/// anywhere in 0.8–1.2 s when those plants are included.
#[test]
fn seed_001_ncd_specification() {
    let g = parse("exp(-s)/(s^2+s+1)").unwrap();
    let seed = Pid::new(0.2796, 0.2599, 0.1599, 0.0).unwrap();
    let rise = |lo: f64, hi: f64| {
        let o = StepOptions {
            rise: (lo, hi),
            ..StepOptions::default()
        };
        super::super::analyze(&g, &seed, Structure::Pid, &o, 2000)
            .unwrap()
            .responses
            .unwrap()
            .reference
            .info
            .rise_time
            .unwrap()
    };
    let (r80, r1090) = (rise(0.0, 0.8), rise(0.1, 0.9));
    assert!(
        (r80 - 4.807).abs() < 2e-3 && (r1090 - 5.971).abs() < 2e-3,
        "{r80} {r1090}"
    );

    let plants = [g.clone()];
    let mut p = problem(&plants, Form::Pid);
    p.spec = Spec {
        overshoot_pct: Some(10.0),
        rise_time: Some(5.0),
        settling_time: Some(50.0),
        ..Spec::default()
    };
    let t = optimize(&p).unwrap();
    let o = t.optimization.as_ref().unwrap();
    assert!(o.all_met && t.warnings.is_empty(), "{o:?}");
    // independent check by simulation (10–90 % rise, 2 % band)
    let a =
        super::super::analyze(&g, &t.pid, Structure::Pid, &StepOptions::default(), 4000).unwrap();
    let i = &a.responses.as_ref().unwrap().reference.info;
    assert!(a.characteristic.stable && a.margins.closed_loop_stable);
    assert!(
        i.overshoot_pct.unwrap() <= 10.0
            && i.rise_time.unwrap() <= 5.0
            && i.settling_time.unwrap() <= 50.0,
        "{i:?}"
    );
    // minimising IAE does better than the seed's feasible point
    assert!(
        i.iae.unwrap() < 0.8 * rise_iae(&g, &seed),
        "{}",
        i.iae.unwrap()
    );

    // a tight overshoot bound is active
    p.spec.overshoot_pct = Some(2.0);
    let t2 = optimize(&p).unwrap();
    let o2 = t2.optimization.as_ref().unwrap();
    let os = o2
        .constraints
        .iter()
        .find(|c| c.name == "overshoot_pct")
        .unwrap();
    assert!(o2.all_met && os.active, "{o2:?}");

    // robust: the delay anywhere in 0.8..1.2 s (vertices and the nominal)
    let plants: Vec<Tf> = [1.0, 0.8, 1.2]
        .iter()
        .map(|l| parse(&format!("exp(-{l}*s)/(s^2+s+1)")).unwrap())
        .collect();
    let mut pr = problem(&plants, Form::Pid);
    pr.spec = p.spec.clone();
    pr.spec.overshoot_pct = Some(10.0);
    let tr = optimize(&pr).unwrap();
    assert!(
        tr.optimization.as_ref().unwrap().all_met,
        "{:?}",
        tr.optimization
    );
    for g in &plants {
        let a = super::super::analyze(g, &tr.pid, Structure::Pid, &StepOptions::default(), 4000)
            .unwrap();
        let i = &a.responses.as_ref().unwrap().reference.info;
        assert!(
            a.characteristic.stable
                && i.overshoot_pct.unwrap() <= 10.0
                && i.rise_time.unwrap() <= 5.0
                && i.settling_time.unwrap() <= 50.0,
            "{g}: {i:?}"
        );
    }
}

fn rise_iae(g: &Tf, pid: &Pid) -> f64 {
    super::super::analyze(g, pid, Structure::Pid, &StepOptions::default(), 4000)
        .unwrap()
        .responses
        .unwrap()
        .reference
        .info
        .iae
        .unwrap()
}

/// Takahashi's table (seed 001 §3.1) claims IAE-optimal settings for a load step on `R/s e^{-Ls}`. With
/// `R = L = 1` the optimiser finds `Kp` within 1 % of the table (PI 0.9, PID 1.3) and `Td` within 6 %
/// (0.45), and an IAE no larger than the table's; the table's integral times (3.3, 2.2) are longer than
/// the optimum's (4.1 for PI is *longer*, 2.0 for PID shorter): the IAE surface is flat along `Ti`.
/// The optimum is checked as a local minimum by perturbing each gain.
#[test]
fn iae_optimal_against_takahashi() {
    let plants = [parse("exp(-s)/s").unwrap()];
    for (form, table) in [
        (
            Form::Pi,
            Pid::from_standard(super::super::StandardForm {
                k: 0.9,
                ti: Some(3.3),
                td: 0.0,
                n: None,
            })
            .unwrap(),
        ),
        (
            Form::Pid,
            Pid::from_standard(super::super::StandardForm {
                k: 1.3,
                ti: Some(2.2),
                td: 0.45,
                n: None,
            })
            .unwrap(),
        ),
    ] {
        let mut p = problem(&plants, form);
        p.input = StepInput::Disturbance;
        let t = optimize(&p).unwrap();
        let o = t.optimization.as_ref().unwrap();
        let grid = time_grid(o.horizon_s, POINTS);
        let iae = |pid: &Pid| {
            evaluate(&plants[0], pid, &p, &grid, false, false)
                .unwrap()
                .objective
        };
        let best = iae(&t.pid);
        assert!((best - o.search_objective).abs() < 1e-12);
        assert!(
            best <= iae(&table) * (1.0 + 1e-9),
            "{form:?}: {best} vs table {}",
            iae(&table)
        );
        assert!(
            (t.standard.k - table.kp).abs() < 0.01 * table.kp,
            "{form:?}: {:?}",
            t.standard
        );
        if form == Form::Pid {
            assert!(
                (t.standard.td - 0.45).abs() < 0.06 * 0.45,
                "{:?}",
                t.standard
            );
        }
        for k in 0..3 {
            for f in [0.98, 1.02] {
                let mut q = t.pid;
                match k {
                    0 => q.kp *= f,
                    1 => q.ki *= f,
                    _ => q.kd *= f,
                }
                assert!(iae(&q) >= best * (1.0 - 1e-6), "{form:?} gain {k} x{f}");
            }
        }
    }
}

/// Loop shaping: the designed loop crosses over at `wc` with the requested margin (exact delay),
/// for PI, PID and PID with a derivative filter; impossible requests are refused.
#[test]
fn loopshape_meets_crossover_and_margin() {
    let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
    for (form, wc, pm, n) in [
        (Form::Pi, 5.0, 60.0, None),
        (Form::Pid, 10.0, 45.0, None),
        (Form::Pid, 10.0, 45.0, Some(10.0)),
    ] {
        let t = loopshape(&g, form, wc, pm, n).unwrap();
        let m = crate::freq::margins(&t.pid.tf().unwrap().mul(&g).unwrap()).unwrap();
        assert!(
            m.closed_loop_stable && t.warnings.is_empty(),
            "{:?}",
            t.warnings
        );
        assert!(
            (m.gain_crossover_rad_s.unwrap() - wc).abs() < 1e-8 * wc,
            "{m:?}"
        );
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-7, "{m:?}");
        if form == Form::Pid {
            let st = t.pid.standard();
            assert!((st.ti.unwrap() - 4.0 * st.td).abs() < 1e-12 * st.td);
        }
    }
    // a PI cannot add phase: crossing over near the phase crossover with PM 60 needs a lead
    // a PI cannot give the phase lead this crossover needs: valid input, no such controller
    let r = loopshape(&g, Form::Pi, 20.0, 60.0, None);
    assert!(
        matches!(&r, Err(Error::Unsupported(m)) if m.contains("PI controller")),
        "{r:?}"
    );
    let r = loopshape(&g, Form::Pid, 0.0, 60.0, None);
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("crossover frequency")),
        "{r:?}"
    );
    let r = loopshape(&g, Form::Pid, 10.0, 95.0, None);
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("phase margin")),
        "{r:?}"
    );
}

#[test]
fn bad_problems_are_refused() {
    let g = [parse("exp(-s)/(s+1)").unwrap()];
    let mut p = problem(&g, Form::Pd);
    // a form the method has no setting for is a mistake in the request (exit 2), as in `rule()`
    let e = optimize(&p).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("PI or PID")),
        "{e:?}"
    );
    p.form = Form::Pi;
    p.spec.ms = Some(0.9);
    let e = optimize(&p).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("0.9")),
        "{e:?}"
    );
    p.spec.ms = None;
    p.spec.rise_time = Some(-1.0);
    let e = optimize(&p).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("rise time")),
        "{e:?}"
    );
    p.spec.rise_time = None;
    p.form = Form::Pid;
    p.spec.u_max = Some(5.0);
    // ideal derivative: u is improper, an effort limit is not defined for it
    let e = optimize(&p).err();
    assert!(
        matches!(&e, Some(Error::Unsupported(m)) if m.contains("derivative filter")),
        "{e:?}"
    );
    let e = optimize(&problem(&[], Form::Pi)).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("no plant")),
        "{e:?}"
    );
}

/// Nominal, the 4 vertices and Halton points of a 2-parameter box: (1/2, 1/3), (1/4, 2/3), ...
#[test]
fn uncertainty_box_samples() {
    let v = uncertainty_samples(&[[0.0, 1.0], [10.0, 20.0]], 3).unwrap();
    assert_eq!(v.len(), 1 + 4 + 3);
    assert_eq!(v[0], vec![0.5, 15.0]);
    assert_eq!(
        &v[1..5],
        &[
            vec![0.0, 10.0],
            vec![1.0, 10.0],
            vec![0.0, 20.0],
            vec![1.0, 20.0]
        ]
    );
    let want = [(0.5, 1.0 / 3.0), (0.25, 2.0 / 3.0), (0.75, 1.0 / 9.0)];
    for (p, (a, b)) in v[5..].iter().zip(want) {
        assert!(
            (p[0] - a).abs() < 1e-15 && (p[1] - (10.0 + 10.0 * b)).abs() < 1e-12,
            "{p:?}"
        );
    }
    let e = uncertainty_samples(&[], 1).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("got 0")),
        "{e:?}"
    );
    let e = uncertainty_samples(&[[2.0, 1.0]], 1).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("LO <= HI")),
        "{e:?}"
    );
    let e = uncertainty_samples(&[[0.0, 1.0]; 7], 1).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("got 7")),
        "{e:?}"
    );
}
