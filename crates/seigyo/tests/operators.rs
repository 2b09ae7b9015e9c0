//! Property tests of the `Tf` operators (`+ - *`, negation, scalars) and `FromStr` (proptest).
//!
//! Independent truth: a transfer function's frequency response is a ring homomorphism, so every identity
//! of complex arithmetic must hold pointwise, `(a*(b+c))(jw) = a(jw) (b(jw) + c(jw))`, etc. The operators
//! are checked against complex arithmetic on `eval_jw` of the operands, never against the operators
//! themselves, to 1e-9 relative (the products carry at most a few hundred rounding errors).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use proptest::prelude::*;
use seigyo::{C64, Error, Poly, Tf};

/// A random stable proper transfer function with an optional delay (the strategy of `properties.rs`).
fn tf_strategy() -> impl Strategy<Value = Tf> {
    (
        prop::collection::vec(-3.0f64..3.0, 1..3),
        prop::collection::vec(0.2f64..3.0, 1..4),
        prop_oneof![Just(0.0), 0.0f64..0.5],
    )
        .prop_filter_map("nonzero", |(num, den_roots, tau)| {
            let roots: Vec<C64> = den_roots.iter().map(|r| C64::new(-r, 0.0)).collect();
            let d = Poly::from_roots(&roots, 1.0);
            let n = Poly::new(num);
            if n.is_zero() || n.degree() > d.degree() {
                return None;
            }
            Tf::with_delay(n, d, tau).ok()
        })
}

fn close(a: C64, b: C64) -> bool {
    (a - b).norm() <= 1e-9 * (1.0 + a.norm().max(b.norm()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Distributivity and the pointwise meaning of `+ - *` and unary `-`.
    #[test]
    fn operators_follow_complex_arithmetic(a in tf_strategy(), b in tf_strategy(), c in tf_strategy(), w in 0.01f64..50.0) {
        let (av, bv, cv) = (a.eval_jw(w), b.eval_jw(w), c.eval_jw(w));
        let lhs = &a * &(&b + &c);
        let rhs = &a * &b + &a * &c;
        prop_assert!(close(lhs.eval_jw(w), av * (bv + cv)), "a*(b+c) = {} vs {}", lhs.eval_jw(w), av * (bv + cv));
        prop_assert!(close(rhs.eval_jw(w), av * bv + av * cv));
        prop_assert!(close((&a - &b).eval_jw(w), av - bv));
        prop_assert!(close((-&a).eval_jw(w), -av));
        prop_assert!(close((a.clone() - b.clone() + c.clone()).eval_jw(w), av - bv + cv));
        // a - a is exactly the zero model (numerators cancel term by term over the common denominator).
        prop_assert_eq!((&a - &a).dc_gain(), Some(0.0));
    }

    /// Commutativity of `+` and `*` and associativity of `*`, pointwise.
    #[test]
    fn operators_commute_and_associate(a in tf_strategy(), b in tf_strategy(), c in tf_strategy(), w in 0.01f64..50.0) {
        prop_assert!(close((&a * &b).eval_jw(w), (&b * &a).eval_jw(w)));
        prop_assert!(close((&a + &b).eval_jw(w), (&b + &a).eval_jw(w)));
        prop_assert!(close(((&a * &b) * &c).eval_jw(w), (&a * (&b * &c)).eval_jw(w)));
    }

    /// Scalars on either side: `k*G = G*k`, and `k + G`, `G - k` are sums with the constant gain.
    #[test]
    fn scalars_on_either_side(a in tf_strategy(), k in -5.0f64..5.0, w in 0.01f64..50.0) {
        let av = a.eval_jw(w);
        prop_assert!(close((k * &a).eval_jw(w), av * k));
        prop_assert!(close((&a * k).eval_jw(w), av * k));
        prop_assert!(close((k + &a).eval_jw(w), av + k));
        prop_assert!(close((a.clone() - k).eval_jw(w), av - k));
        prop_assert!(close((k - a.clone()).eval_jw(w), C64::new(k, 0.0) - av));
    }

    /// The operators are the checked methods without the `Result`: identical models, not just responses.
    #[test]
    fn operators_equal_the_checked_methods(a in tf_strategy(), b in tf_strategy()) {
        prop_assert_eq!(&a * &b, a.mul(&b).unwrap());
        prop_assert_eq!(&a + &b, a.add(&b).unwrap());
        prop_assert_eq!(&a - &b, a.sub(&b).unwrap());
        prop_assert_eq!(-&a, a.neg());
    }

    /// `Display` then `FromStr` gives back the model's response (the printed coefficients are shortest
    /// round-trip decimals, so the response agrees to rounding).
    #[test]
    fn display_then_from_str_round_trips(a in tf_strategy(), b in tf_strategy(), w in 0.01f64..50.0) {
        for g in [a.clone(), &a * &b, a.feedback(&b).unwrap_or(a.clone())] {
            let back: Tf = g.to_string().parse().unwrap();
            prop_assert!(close(back.eval_jw(w), g.eval_jw(w)), "{} -> {}", g, back);
        }
    }
}

/// Closed forms by hand: with `G = 1/(s+1)` and `C = 2 + 1/s` (a PI controller),
/// `C G = (2 s + 1)/(s^2 + s)` and `1 + C G` has numerator `s^2 + 3 s + 1`.
#[test]
fn pi_times_first_order_by_hand() {
    let g: Tf = "1/(s+1)".parse().unwrap();
    let c = 2.0 + Tf::s().inv().unwrap();
    let l = &c * &g;
    let (n, d, t) = l.as_rational_delay().unwrap();
    assert_eq!(
        (n.coeffs(), d.coeffs(), t),
        (&[2.0, 1.0][..], &[1.0, 1.0, 0.0][..], 0.0)
    );
    let one_plus = 1.0 + &l;
    assert_eq!(one_plus.num().as_poly().unwrap().coeffs(), &[1.0, 3.0, 1.0]);
    // A zero gain gives the zero model 0/1.
    assert_eq!((0.0 * &g).to_string(), "0");
}

/// The operators document a panic where the methods return an error: `(s+1)^300 * (s+1)^300` has degree 600,
/// above `MAX_DEGREE` = 400.
#[test]
#[should_panic(expected = "exceeds the limit")]
fn operator_panics_where_the_method_errs() {
    let p: Tf = "(s+1)^100".parse().unwrap();
    let p3 = p.powi(3).unwrap();
    let e = p3.mul(&p3).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("degree 600 exceeds the limit of 400")),
        "{e:?}"
    );
    let _ = &p3 * &p3;
}
