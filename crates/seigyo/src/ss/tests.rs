use super::*;

/// Issue 14 item 5: the hand-written `norm_max` folded with `f64::max`, which skips NaN, so a NaN entry
/// passed the finiteness check of `StateSpace::new`; faer's `is_all_finite` refuses NaN and infinities.
#[test]
fn non_finite_entries_are_refused() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let r = StateSpace::from_rows(&[vec![bad]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]);
        assert!(matches!(r, Err(Error::InvalidInput(_))), "{bad}: {r:?}");
    }
    let ragged = StateSpace::from_rows(
        &[vec![1.0, 0.0], vec![0.0]],
        &[vec![1.0], vec![1.0]],
        &[vec![1.0, 1.0]],
        &[vec![0.0]],
    );
    assert!(matches!(ragged, Err(Error::InvalidInput(_))));
}

/// `blockdiag` by hand: diag([[1, 2], [3, 4]], [[5]]) = [[1, 2, 0], [3, 4, 0], [0, 0, 5]].
#[test]
fn blockdiag_by_hand() {
    let x = Mat::from_fn(2, 2, |i, j| (2 * i + j + 1) as f64);
    let y = Mat::from_fn(1, 1, |_, _| 5.0);
    let m = blockdiag(x.as_ref(), y.as_ref());
    assert_eq!(
        Matrix::from_mat(m).to_rows(),
        vec![
            vec![1.0, 2.0, 0.0],
            vec![3.0, 4.0, 0.0],
            vec![0.0, 0.0, 5.0]
        ]
    );
}
use crate::expr::parse;

#[test]
fn tf_ss_tf_round_trip() {
    for e in [
        "(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)",
        "(s^2+3)/(s^2+2*s+5)",
        "4",
        "1/(s+1)^3",
    ] {
        let g = parse(e).unwrap();
        let ss = StateSpace::from_tf(&g).unwrap();
        let back = ss.to_tf(0, 0).unwrap();
        for w in [0.01, 0.3, 2.0, 50.0] {
            let (a, b) = (g.eval_jw(w), back.eval_jw(w));
            assert!(
                (a - b).norm() <= 1e-10 * a.norm().max(1.0),
                "{e} at {w}: {a} vs {b}"
            );
            assert!((ss.eval_jw(w)[(0, 0)] - a).norm() <= 1e-10 * a.norm().max(1.0));
        }
    }
}

#[test]
fn minreal_removes_uncontrollable_and_unobservable_modes() {
    // (s+1)/((s+1)(s+2)) realized without cancellation has 2 states; minimal has 1.
    let ss = StateSpace::from_polys(&Poly::new([1.0, 1.0]), &Poly::new([1.0, 3.0, 2.0])).unwrap();
    assert_eq!(ss.nstates(), 2);
    let m = ss.minreal().unwrap();
    assert_eq!(m.nstates(), 1);
    assert!((m.poles().unwrap()[0] - C64::new(-2.0, 0.0)).norm() < 1e-10);
    // parallel of a system with itself: 2n states, n minimal
    let g = StateSpace::from_tf(&parse("1/(s^2+s+1)").unwrap()).unwrap();
    let pp = g.parallel(&g).unwrap();
    assert_eq!(pp.minreal().unwrap().nstates(), 2);
}

#[test]
fn transfer_matrix_realization_has_the_mcmillan_degree() {
    // G = [[1/(s+1), 1/(s+1)], [1/(s+2), 2/(s+1)]]: residues at -1 [[1,1],[0,2]] (rank 2), at -2
    // [[0,0],[1,0]] (rank 1): McMillan degree 3.
    let e = |x: &str| parse(x).unwrap();
    let g = vec![
        vec![e("1/(s+1)"), e("1/(s+1)")],
        vec![e("1/(s+2)"), e("2/(s+1)")],
    ];
    let ss = StateSpace::from_tf_matrix(&g).unwrap();
    assert_eq!(ss.nstates(), 3);
    for w in [0.1, 1.0, 7.0] {
        let h = ss.eval_jw(w);
        for i in 0..2 {
            for j in 0..2 {
                assert!((h[(i, j)] - g[i][j].eval_jw(w)).norm() < 1e-10);
            }
        }
    }
}

#[test]
fn feedback_poles_are_closed_loop_roots() {
    let g = parse("(s+3)/(s^3+2*s^2+s+1)").unwrap();
    let h = parse("2/(s+4)").unwrap();
    let ss = StateSpace::from_tf(&g)
        .unwrap()
        .feedback(&StateSpace::from_tf(&h).unwrap())
        .unwrap();
    let mut p = ss.poles().unwrap();
    let cl = g.feedback(&h).unwrap();
    let mut r = cl.poles().unwrap();
    crate::poly::sort_roots(&mut p);
    crate::poly::sort_roots(&mut r);
    for (a, b) in p.iter().zip(r.iter()) {
        assert!((a - b).norm() < 1e-9, "{p:?} vs {r:?}");
    }
}

#[test]
fn lft_form_reproduces_the_delay_response() {
    for e in [
        "feedback(2*exp(-0.1*s)/(0.1*s+1))",
        "exp(-0.1*s)/(0.1*s+1)",
        "feedback((0.8*s+0.8)/s * exp(-0.3*s)/(s+1))",
        "(exp(-s) + 0.5*exp(-2*s))/(s+1)",
        "feedback((s+2)/(s+1)*0.5*exp(-0.2*s), 1/(0.1*s+1))",
        "0.4*exp(-0.008*s)",
        "feedback(0.5*exp(-s))",
        "feedback(0.5*exp(-s), exp(-0.3*s) + 2)",
    ] {
        let g = parse(e).unwrap();
        let lft = DelaySs::from_tf(&g).unwrap();
        // (w = 0 is avoided: a block of the realization may hold an integrator that only the loop cancels.)
        for w in [1e-3, 0.2, 1.7, 9.0, 120.0] {
            let (a, b) = (g.eval_jw(w), lft.eval_jw(w));
            assert!(
                (a - b).norm() <= 1e-10 * a.norm().max(1.0),
                "{e} at {w}: {a} vs {b}"
            );
        }
    }
}
