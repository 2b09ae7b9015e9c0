use super::*;

fn t(c: &[f64]) -> RouthTable {
    routh(&Poly::new(c.to_vec())).unwrap()
}

#[test]
fn regular_table() {
    // s^3 + 2 s^2 + 3 s + 4: rows 1 3 / 2 4 / 1 / 4 (Ogata-style textbook case), stable.
    let r = t(&[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(
        r.rows,
        vec![vec![1.0, 3.0], vec![2.0, 4.0], vec![1.0], vec![4.0]]
    );
    assert!(r.stable);
    // s^4 + 2 s^3 + 3 s^2 + 4 s + 5: first column 1, 2, 1, -6, 5: two RHP roots.
    let r = t(&[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(r.rhp_roots, 2);
    assert_eq!(r.rows[3], vec![-6.0]);
}

#[test]
fn zero_first_element() {
    // s^5 + 2s^4 + 2s^3 + 4s^2 + 11s + 10: the s^3 row starts with 0 -> eps; two RHP roots.
    let r = t(&[1.0, 2.0, 2.0, 4.0, 11.0, 10.0]);
    assert_eq!(r.eps_rows, vec![3]);
    assert_eq!(r.rhp_roots, 2);
    assert_eq!(r.rows_text[2][0], "eps");
    // s^3 - 3s + 2 = (s-1)^2 (s+2): zero in the s^2 row, two RHP roots.
    let r = t(&[1.0, 0.0, -3.0, 2.0]);
    assert_eq!(r.rhp_roots, 2);
}

#[test]
fn all_zero_row() {
    // s^5 + 7s^4 + 6s^3 + 42s^2 + 8s + 56: the s^3 row vanishes; A = 7s^4 + 42s^2 + 56 = 7(s^2+2)(s^2+4).
    let r = t(&[1.0, 7.0, 6.0, 42.0, 8.0, 56.0]);
    assert_eq!(
        r.auxiliary_polynomials,
        vec![(4, vec![7.0, 0.0, 42.0, 0.0, 56.0])]
    );
    assert_eq!(r.rhp_roots, 0);
    assert!(!r.stable);
    let im: Vec<f64> = r.imaginary_axis_roots.iter().map(|z| z.im).collect();
    let want = [2.0, 2f64.sqrt(), -(2f64.sqrt()), -2.0];
    for (a, b) in im.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{im:?}");
    }
    // s^4 - 1 = (s^2+1)(s-1)(s+1): row s^3 is zero; one RHP root, ±j on the axis.
    let r = t(&[1.0, 0.0, 0.0, 0.0, -1.0]);
    assert_eq!(r.rhp_roots, 1);
    assert_eq!(r.imaginary_axis_roots.len(), 2);
    // a root at the origin: s^3 + 2s^2 + s = s (s+1)^2
    let r = t(&[1.0, 2.0, 1.0, 0.0]);
    assert_eq!(r.rhp_roots, 0);
    assert_eq!(r.imaginary_axis_roots, vec![C64::new(0.0, 0.0)]);
    assert!(!r.stable);
}

/// Routh counts against root counts on many random polynomials (integer coefficients hit the special
/// cases now and then; real ones exercise the regular table).
#[test]
fn counts_agree_with_roots() {
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut checked = 0;
    for trial in 0..3000 {
        let deg = 1 + (rnd() % 8) as usize;
        let c: Vec<f64> = (0..=deg)
            .map(|i| {
                let v = if trial % 2 == 0 {
                    (rnd() % 11) as f64 - 3.0
                } else {
                    (rnd() % 2_000_001) as f64 / 1e5 - 5.0
                };
                if i == 0 && v == 0.0 { 1.0 } else { v }
            })
            .collect();
        let p = Poly::new(c.clone());
        let roots = p.roots().unwrap();
        // Skip polynomials with roots too close to the axis to classify by floating point.
        if roots.iter().any(|z| z.re.abs() < 1e-6 * (1.0 + z.norm())) {
            continue;
        }
        let want = roots.iter().filter(|z| z.re > 0.0).count();
        let r = routh(&p).unwrap();
        assert_eq!(
            r.rhp_roots, want,
            "{c:?}: roots {roots:?}, table {:?}",
            r.rows_text
        );
        assert_eq!(r.stable, want == 0, "{c:?}");
        checked += 1;
    }
    assert!(checked > 2000);
}

/// Issue 13 item 3: nested all-zero rows list each imaginary-axis root once per multiplicity.
#[test]
fn nested_zero_rows_multiplicity() {
    // (s+2)(s^2+1)^2 = s^5+2s^4+2s^3+4s^2+s+2: ±j each twice, one LHP root at -2.
    let r = t(&[1.0, 2.0, 2.0, 4.0, 1.0, 2.0]);
    let im: Vec<f64> = r.imaginary_axis_roots.iter().map(|z| z.im).collect();
    assert_eq!(im.len(), 4, "{im:?}");
    for (a, b) in im.iter().zip([1.0, 1.0, -1.0, -1.0]) {
        assert!((a - b).abs() < 1e-9, "{im:?}");
    }
    assert_eq!((r.rhp_roots, r.lhp_roots), (0, 1));
    assert!(!r.stable);
    // s^2: a double root at 0; s^4: a quadruple one.
    for n in [2usize, 4] {
        let mut c = vec![0.0; n + 1];
        c[0] = 1.0;
        let r = t(&c);
        assert_eq!(r.imaginary_axis_roots, vec![C64::new(0.0, 0.0); n]);
        assert_eq!((r.rhp_roots, r.lhp_roots), (0, 0));
    }
    // (s^2+1)^12: ±j twelve times each (24 roots).
    let p = Poly::new(vec![1.0, 0.0, 1.0]).pow(12);
    let r = routh(&p).unwrap();
    assert_eq!(r.imaginary_axis_roots.len(), 24);
    assert!(
        r.imaginary_axis_roots
            .iter()
            .all(|z| (z.im.abs() - 1.0).abs() < 1e-6)
    );
    assert_eq!((r.rhp_roots, r.lhp_roots), (0, 0));
}

/// Thirty coefficients finish in polynomial time (they took more than 20 s with exact eps rationals).
/// Truth: 1 + s + ... + s^29 = (s^30 - 1)/(s - 1) has the 30th roots of unity but 1: 14 in the open
/// RHP (angles 2 pi k / 30 with |k| < 7.5, k != 0), 15 in the LHP, none on the axis.
/// 30 s^29 + ... + 1 (coefficients 1..30 ascending powers reversed) is checked against its roots.
#[test]
fn thirty_coefficients_fast() {
    let t0 = std::time::Instant::now();
    let r = t(&[1.0; 30]);
    assert_eq!(
        (r.rhp_roots, r.imaginary_axis_roots.len(), r.lhp_roots),
        (14, 0, 15)
    );
    let c: Vec<f64> = (1..=30).map(|x| x as f64).collect();
    let r = t(&c);
    let roots = Poly::new(c.clone()).roots().unwrap();
    assert!(roots.iter().all(|z| z.re.abs() > 1e-3));
    let want = roots.iter().filter(|z| z.re > 0.0).count();
    assert_eq!(r.rhp_roots, want);
    assert!(t0.elapsed().as_secs_f64() < 2.0, "{:?}", t0.elapsed());
}

/// `1e308 s^2 + 1e308 s + 1e308` (roots -1/2 ± j sqrt(3)/2) is stable: rows are scaled by powers of two.
#[test]
fn huge_coefficients_scaled() {
    let r = t(&[1e308, 1e308, 1e308]);
    assert!(r.stable, "{:?}", r.rows_text);
    assert!(r.auxiliary_polynomials.is_empty());
    assert_eq!(r.rows, vec![vec![1e308, 1e308], vec![1e308], vec![1e308]]);
    let r = t(&[1e-300, 3e-300, 3e-300, 1e-300]); // 1e-300 (s+1)^3
    assert!(r.stable);
}

/// A zero first element before an all-zero row: s^4+s^3+2s^2+2s+3 has roots
/// 0.0915 ± 1.2855j... (two in the RHP, checked by roots below); times (s^2+1) the eps row comes first and
/// the common factor s^2+1 must come out as the auxiliary polynomial, not be perturbed off the axis.
#[test]
fn eps_before_zero_row() {
    let base = Poly::new(vec![1.0, 1.0, 2.0, 2.0, 3.0]);
    let roots = base.roots().unwrap();
    let want = roots.iter().filter(|z| z.re > 0.0).count();
    assert_eq!(want, 2);
    let r = routh(&base).unwrap();
    assert_eq!(r.rhp_roots, 2);
    assert_eq!(r.eps_rows, vec![2]);
    let p = &base * &Poly::new(vec![1.0, 0.0, 1.0]);
    let r = routh(&p).unwrap();
    assert_eq!(
        (r.rhp_roots, r.imaginary_axis_roots.len(), r.lhp_roots),
        (2, 2, 2),
        "{:?}",
        r.rows_text
    );
}
