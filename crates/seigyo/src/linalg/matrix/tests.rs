use super::*;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};

fn m(rows: &[&[f64]]) -> Matrix {
    Matrix::from_rows(rows).unwrap()
}

/// Display writes MATLAB syntax by hand: `[0 1; -2 -3]`, `[]` for 0×0, exponent notation outside
/// `[1e-5, 1e16)`, and the shortest decimal that reads back (0.1 is "0.1", not 0.1000000000000000055...).
#[test]
fn display_is_matlab_syntax() {
    assert_eq!(m(&[&[0.0, 1.0], &[-2.0, -3.0]]).to_string(), "[0 1; -2 -3]");
    assert_eq!(Matrix::zeros(0, 0).to_string(), "[]");
    assert_eq!(
        m(&[&[0.1, 1e-20, -2.5e17]]).to_string(),
        "[0.1 1e-20 -2.5e17]"
    );
    assert_eq!(Matrix::from_column(&[1.0, 2.0]).to_string(), "[1; 2]");
    let z = Matrix::from_fn(1, 2, |_, j| [C64::new(1.0, 2.0), C64::new(0.0, -1.0)][j]);
    assert_eq!(z.to_string(), "[1+2i 0-1i]");
}

/// The parser against hand-read matrices: separators, optional brackets, a trailing `;`, the empty matrix.
#[test]
fn from_str_reads_matlab_syntax() {
    let want = m(&[&[0.0, 1.0], &[-2.0, -3.0]]);
    for text in [
        "0 1; -2 -3",
        "[0 1; -2 -3]",
        "[0, 1; -2, -3]",
        " [0,1;-2,-3;] ",
        "0 1\n-2 -3",
    ] {
        assert_eq!(text.parse::<Matrix>().unwrap(), want, "{text:?}");
    }
    assert_eq!("[]".parse::<Matrix>().unwrap().shape(), (0, 0));
    assert_eq!("".parse::<Matrix>().unwrap().shape(), (0, 0));
    assert_eq!(
        "[1e-3 -2E2]".parse::<Matrix>().unwrap(),
        m(&[&[1e-3, -200.0]])
    );
}

/// Every malformed text is an input error whose message names the row (issue 15 needs exactly these on
/// the CLI).
#[test]
fn from_str_errors_name_the_row() {
    for (text, msg) in [
        ("1 2; 3", "row 2 has 1 entry, row 1 has 2"),
        ("1; 2 3 4", "row 2 has 3 entries, row 1 has 1"),
        ("1 2; 3 x", "row 2: \"x\" is not a finite number"),
        ("1 inf", "row 1: \"inf\" is not a finite number"),
        ("1 2;; 3 4", "row 2 is empty"),
        ("[1 2", "unbalanced brackets in \"[1 2\""),
        ("[1 [2]]", "unbalanced brackets in \"[1 [2]]\""),
    ] {
        let e = text.parse::<Matrix>().unwrap_err();
        assert!(matches!(e, Error::InvalidInput(_)), "{text:?}: {e:?}");
        assert_eq!(e.to_string(), msg, "{text:?}");
    }
}

/// `from_rows` refuses ragged rows by name; `from_rows` of no rows is 0×0; `get` is checked.
#[test]
fn from_rows_shape_errors() {
    let e = Matrix::from_rows(&[vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0]]).unwrap_err();
    assert_eq!(
        e,
        Error::InvalidInput("row 3 has 1 entry, row 1 has 2".into())
    );
    let none: [[f64; 0]; 0] = [];
    assert_eq!(Matrix::from_rows(&none).unwrap().shape(), (0, 0));
    let a = m(&[&[1.0, 2.0], &[3.0, 4.0]]);
    assert_eq!(
        (a.get(1, 0), a.get(2, 0), a.get(0, 2)),
        (Some(3.0), None, None)
    );
    assert_eq!(a.to_rows(), vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    assert_eq!(a.transpose(), m(&[&[1.0, 3.0], &[2.0, 4.0]]));
}

/// JSON is an array of rows both ways; a ragged array is refused with the row named.
#[test]
fn serde_is_an_array_of_rows() {
    let a = m(&[&[0.0, 1.0], &[-2.0, -3.5]]);
    let text = serde_json::to_string(&a).unwrap();
    assert_eq!(text, "[[0.0,1.0],[-2.0,-3.5]]");
    assert_eq!(serde_json::from_str::<Matrix>(&text).unwrap(), a);
    let e = serde_json::from_str::<Matrix>("[[1, 2], [3]]").unwrap_err();
    assert!(
        e.to_string().contains("row 2 has 1 entry, row 1 has 2"),
        "{e}"
    );
}

/// Operators against hand products: [1 2; 3 4] [0 1; 1 0] = [2 1; 4 3], sums, negation, scaling.
#[test]
fn operators_by_hand() {
    let a = m(&[&[1.0, 2.0], &[3.0, 4.0]]);
    let p = m(&[&[0.0, 1.0], &[1.0, 0.0]]);
    assert_eq!(&a * &p, m(&[&[2.0, 1.0], &[4.0, 3.0]]));
    assert_eq!(&a + &p, m(&[&[1.0, 3.0], &[4.0, 4.0]]));
    assert_eq!(&a - &a, Matrix::zeros(2, 2));
    assert_eq!(-&a, &a * -1.0);
    assert_eq!(&Matrix::identity(2) * &a, a);
    // inverse of [1 2; 3 4] = [-2 1; 1.5 -0.5] (adjugate / det, det = -2)
    let inv = a.inverse(1e-14).unwrap();
    let want = m(&[&[-2.0, 1.0], &[1.5, -0.5]]);
    assert!((&inv - &want).norm_max() < 1e-15, "{inv}");
    assert!(matches!(
        Matrix::zeros(2, 3).inverse(1e-14),
        Err(Error::InvalidInput(_))
    ));
    assert!(matches!(
        Matrix::zeros(2, 3).eigenvalues(),
        Err(Error::InvalidInput(_))
    ));
    // norm_fro of [3 4] = 5
    assert_eq!(m(&[&[3.0, 4.0]]).norm_fro(), 5.0);
}

fn config(cases: u32) -> ProptestConfig {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    ProptestConfig {
        cases: env("PROPTEST_CASES").map_or(cases, |n| n as u32),
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(env("PROPTEST_RNG_SEED").unwrap_or(0x5E16_0001)),
        ..ProptestConfig::default()
    }
}

/// Entries over many magnitudes, both signs, zero and exact integers.
fn entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (-1000i32..1000).prop_map(f64::from),
        (-1.0f64..1.0, -30i32..30).prop_map(|(m, e)| m * 10f64.powi(e)),
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ]
}

proptest! {
    #![proptest_config(config(256))]

    /// FromStr ∘ Display is the identity, bit for bit (Rust prints the shortest decimal that reads back to
    /// the same `f64`, positional or exponent form), on random shapes up to 5×5 and random entries.
    #[test]
    fn display_then_parse_is_identity(
        (r, c, v) in (1usize..6, 1usize..6).prop_flat_map(|(r, c)| {
            (Just(r), Just(c), prop::collection::vec(entry(), r * c))
        })
    ) {
        let a = Matrix::from_fn(r, c, |i, j| v[i * c + j]);
        let text = a.to_string();
        let back: Matrix = text.parse().map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?;
        prop_assert!(
            (0..r).all(|i| (0..c).all(|j| back[(i, j)].to_bits() == a[(i, j)].to_bits()
                || (a[(i, j)] == 0.0 && back[(i, j)] == 0.0))),
            "{text} read back as {back}"
        );
        let json = serde_json::to_string(&a).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back: Matrix = serde_json::from_str(&json).map_err(|e| TestCaseError::fail(e.to_string()))?;
        // serde_json's default float parser is within 1 ulp, not always correctly rounded: 2 eps relative.
        prop_assert!(
            (0..r).all(|i| (0..c).all(|j| (back[(i, j)] - a[(i, j)]).abs() <= 2.0 * f64::EPSILON * a[(i, j)].abs())),
            "{json} read back as {back}"
        );
    }
}
