//! [`Matrix`]: the core's own dense, owned matrix. The public API of `linalg` and `ss` takes and returns it,
//! so no faer type appears in a public signature (faer stays an implementation detail, pinned in the
//! workspace, and can be upgraded without breaking users). Inside the crate it is a newtype over
//! `faer::Mat`: crate-internal accessors hand the numerical code the faer matrix without a copy.
//!
//! Text form: MATLAB's matrix syntax, `[0 1; -2 -3]` (rows separated by `;`, entries by spaces or commas,
//! brackets optional), both for [`Display`](core::fmt::Display) and [`FromStr`](core::str::FromStr).
//! JSON form (serde): an array of rows, `[[0, 1], [-2, -3]]`.

use core::fmt;
use core::ops::{Add, Index, IndexMut, Mul, Neg, Sub};
use core::str::FromStr;

use faer::{Mat, MatRef};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::C64;
use crate::error::{Error, Result};

/// A dense matrix with owned storage, `T` real (`f64`, the default) or complex ([`C64`]).
///
/// ```
/// use seigyo::linalg::Matrix;
/// let a: Matrix = "0 1; -2 -3".parse()?;            // MATLAB syntax, brackets optional
/// assert_eq!((a.nrows(), a.ncols()), (2, 2));
/// assert_eq!(a[(1, 0)], -2.0);
/// assert_eq!(a.to_string(), "[0 1; -2 -3]");          // Display writes it back
/// assert_eq!(a, Matrix::from_rows(&[[0.0, 1.0], [-2.0, -3.0]])?);
/// // Eigenvalues of the companion matrix of s^2 + 3 s + 2: -1 and -2.
/// let mut ev: Vec<f64> = a.eigenvalues()?.iter().map(|z| z.re).collect();
/// ev.sort_by(f64::total_cmp);
/// assert!((ev[0] + 2.0).abs() < 1e-14 && (ev[1] + 1.0).abs() < 1e-14);
/// // A row of the wrong length is an input error that names the row.
/// let e = "1 2; 3".parse::<Matrix>().unwrap_err();
/// assert_eq!(e.to_string(), "row 2 has 1 entry, row 1 has 2");
/// // JSON: an array of rows.
/// assert_eq!(serde_json::to_string(&a).unwrap(), "[[0.0,1.0],[-2.0,-3.0]]");
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Clone)]
pub struct Matrix<T = f64>(Mat<T>);

impl<T: Copy> Matrix<T> {
    /// A `nrows × ncols` matrix with entry `(i, j)` equal to `f(i, j)`.
    pub fn from_fn(nrows: usize, ncols: usize, f: impl FnMut(usize, usize) -> T) -> Self {
        Matrix(Mat::from_fn(nrows, ncols, f))
    }

    /// A matrix from rows of equal length (`&[[f64; 2]]`, `&[&[f64]]`, `&[Vec<f64>]`, ...): a ragged input is
    /// [`Error::InvalidInput`] naming the first row whose length differs from the first row's. No rows give
    /// the `0 × 0` matrix.
    pub fn from_rows<R: AsRef<[T]>>(rows: &[R]) -> Result<Self> {
        let n = rows.first().map_or(0, |r| r.as_ref().len());
        if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.as_ref().len() != n) {
            return Err(Error::InvalidInput(ragged(i, r.as_ref().len(), n)));
        }
        Ok(Self::from_fn(rows.len(), n, |i, j| rows[i].as_ref()[j]))
    }

    /// A column vector (`n × 1`).
    pub fn from_column(v: &[T]) -> Self {
        Self::from_fn(v.len(), 1, |i, _| v[i])
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.0.nrows()
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.0.ncols()
    }

    /// `(nrows, ncols)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.nrows(), self.ncols())
    }

    /// True for a square matrix.
    pub fn is_square(&self) -> bool {
        self.nrows() == self.ncols()
    }

    /// Entry `(i, j)`, `None` out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<T> {
        (i < self.nrows() && j < self.ncols()).then(|| self.0[(i, j)])
    }

    /// Row `i` as a vector (panics if `i >= nrows`, like indexing).
    pub fn row(&self, i: usize) -> Vec<T> {
        (0..self.ncols()).map(|j| self.0[(i, j)]).collect()
    }

    /// The rows, in order, each as a vector.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = Vec<T>> + '_ {
        (0..self.nrows()).map(|i| self.row(i))
    }

    /// The rows as vectors (`m[i][j]` is row `i`, column `j`).
    pub fn to_rows(&self) -> Vec<Vec<T>> {
        self.rows().collect()
    }

    /// The transpose (not conjugated).
    pub fn transpose(&self) -> Self {
        Self::from_fn(self.ncols(), self.nrows(), |i, j| self.0[(j, i)])
    }

    /// The faer matrix, for the crate's numerical code (no copy).
    pub(crate) fn mat(&self) -> &Mat<T> {
        &self.0
    }

    /// A faer view, for the crate's numerical code (no copy).
    pub(crate) fn as_ref(&self) -> MatRef<'_, T> {
        self.0.as_ref()
    }
}

impl<T> Matrix<T> {
    /// Wraps a faer matrix (crate-internal: faer stays out of the public API).
    pub(crate) fn from_mat(m: Mat<T>) -> Self {
        Matrix(m)
    }
}

fn ragged(i: usize, len: usize, first: usize) -> String {
    format!(
        "row {} has {len} entr{}, row 1 has {first}",
        i + 1,
        if len == 1 { "y" } else { "ies" }
    )
}

impl Matrix<f64> {
    /// The `nrows × ncols` zero matrix.
    pub fn zeros(nrows: usize, ncols: usize) -> Self {
        Self::from_fn(nrows, ncols, |_, _| 0.0)
    }

    /// The `n × n` identity.
    pub fn identity(n: usize) -> Self {
        Self::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 })
    }

    /// True if every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.0.is_all_finite()
    }

    /// The largest absolute entry (0 for an empty matrix).
    pub fn norm_max(&self) -> f64 {
        self.0.norm_max()
    }

    /// The Frobenius norm `sqrt(sum |a_ij|^2)`.
    pub fn norm_fro(&self) -> f64 {
        self.0.norm_l2()
    }

    /// Eigenvalues: for `n <= 48` Householder reduction to Hessenberg form and the Francis double-shift QR
    /// iteration (Golub & Van Loan, Alg. 7.5.2), otherwise or on failure faer's eigensolver; an input error
    /// unless square and finite.
    pub fn eigenvalues(&self) -> Result<Vec<C64>> {
        if !self.is_square() {
            return Err(Error::InvalidInput(format!(
                "eigenvalues need a square matrix, got {}x{}",
                self.nrows(),
                self.ncols()
            )));
        }
        super::eigenvalues(self.as_ref())
    }

    /// Singular values, nonincreasing.
    pub fn singular_values(&self) -> Result<Vec<f64>> {
        super::singular_values(self.as_ref())
    }

    /// The full SVD `A = U diag(s) V^T`: `(U, s, V)`.
    pub fn svd(&self) -> Result<(Matrix, Vec<f64>, Matrix)> {
        let (u, s, v) = super::svd(self.as_ref())?;
        Ok((Matrix(u), s, Matrix(v)))
    }

    /// Solves the square system `A x = b` (LU with full pivoting); a numerical error when the reciprocal
    /// condition number `s_min/s_max` is below `rcond_min`.
    pub fn solve(&self, b: &[f64], rcond_min: f64) -> Result<Vec<f64>> {
        super::solve(self.as_ref(), b, rcond_min)
    }

    /// The minimum-norm least-squares solution of `A x = b` by the SVD (singular values below
    /// `rcond * s_max` dropped): `x` and the numerical rank.
    pub fn lstsq(&self, b: &[f64], rcond: f64) -> Result<(Vec<f64>, usize)> {
        super::lstsq(self.as_ref(), b, rcond)
    }

    /// The inverse (LU with full pivoting); a numerical error when `s_min/s_max < rcond_min`.
    pub fn inverse(&self, rcond_min: f64) -> Result<Matrix> {
        if self.nrows() == 0 || !self.is_square() {
            return Err(Error::InvalidInput(format!(
                "inverse: the matrix is {}x{}, not square and nonempty",
                self.nrows(),
                self.ncols()
            )));
        }
        super::inverse(self.as_ref(), rcond_min).map(Matrix)
    }

    /// The matrix exponential `e^A` by scaling and squaring with the [7/7] Padé approximant (Higham, SIAM J.
    /// Matrix Anal. Appl. 26, 2005; see [`super::expm_small`]).
    pub fn expm(&self) -> Result<Matrix> {
        super::expm(self.as_ref()).map(Matrix)
    }

    /// The principal matrix logarithm by inverse scaling and squaring (Higham, *Functions of Matrices*, 2008,
    /// §11.5); an error for eigenvalues on the closed negative real axis (no real logarithm).
    pub fn logm(&self) -> Result<Matrix> {
        super::logm(self.as_ref()).map(Matrix)
    }
}

impl<T: Copy> Index<(usize, usize)> for Matrix<T> {
    type Output = T;
    /// Entry `(row, column)`; panics out of range (use [`Matrix::get`] for a checked read).
    fn index(&self, ij: (usize, usize)) -> &T {
        &self.0[ij]
    }
}

impl<T: Copy> IndexMut<(usize, usize)> for Matrix<T> {
    fn index_mut(&mut self, ij: (usize, usize)) -> &mut T {
        &mut self.0[ij]
    }
}

impl<T: Copy + PartialEq> PartialEq for Matrix<T> {
    fn eq(&self, o: &Self) -> bool {
        self.shape() == o.shape()
            && (0..self.nrows()).all(|i| (0..self.ncols()).all(|j| self.0[(i, j)] == o.0[(i, j)]))
    }
}

impl<T: Copy + fmt::Debug> fmt::Debug for Matrix<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Matrix").field(&self.to_rows()).finish()
    }
}

/// One number for the MATLAB text: the shortest decimal that reads back to the same `f64`, in positional
/// notation for `1e-5 <= |x| < 1e16` (and 0) and in exponent notation (`1e-20`) otherwise.
fn number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        if x == 0.0 { "0".into() } else { format!("{x}") }
    } else {
        format!("{x:e}")
    }
}

fn write_matlab<T: Copy>(
    m: &Matrix<T>,
    f: &mut fmt::Formatter<'_>,
    entry: impl Fn(T) -> String,
) -> fmt::Result {
    f.write_str("[")?;
    for i in 0..m.nrows() {
        if i > 0 {
            f.write_str("; ")?;
        }
        for j in 0..m.ncols() {
            if j > 0 {
                f.write_str(" ")?;
            }
            f.write_str(&entry(m.0[(i, j)]))?;
        }
    }
    f.write_str("]")
}

/// MATLAB syntax, `[0 1; -2 -3]`; every entry the shortest text that parses back to the same number, so
/// `s.parse::<Matrix>()` of the output gives the same matrix (finite entries).
impl fmt::Display for Matrix<f64> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_matlab(self, f, number)
    }
}

/// MATLAB syntax with `i` for the imaginary unit, `[1+2i 0-1i]`.
impl fmt::Display for Matrix<C64> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_matlab(self, f, |z| {
            let im = number(z.im);
            let sign = if im.starts_with('-') { "" } else { "+" };
            format!("{}{sign}{im}i", number(z.re))
        })
    }
}

/// MATLAB's matrix syntax: rows separated by `;` (or line breaks), entries by spaces or commas, the outer
/// brackets optional, one trailing `;` allowed; `""` and `"[]"` are the `0 × 0` matrix. Errors
/// ([`Error::InvalidInput`]) name the row: an entry that is not a finite number, an empty row, a row whose
/// length differs from the first row's.
impl FromStr for Matrix<f64> {
    type Err = Error;

    fn from_str(text: &str) -> Result<Self> {
        let t = text.trim();
        let inner = t.strip_prefix('[').unwrap_or(t);
        let inner = inner.strip_suffix(']').unwrap_or(inner);
        if inner.contains(['[', ']']) || t.starts_with('[') != t.ends_with(']') {
            return Err(Error::InvalidInput(format!(
                "unbalanced brackets in \"{text}\""
            )));
        }
        let inner = inner.trim();
        if inner.is_empty() {
            return Ok(Matrix::zeros(0, 0));
        }
        let inner = inner.strip_suffix(';').unwrap_or(inner);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (i, r) in inner.split([';', '\n']).enumerate() {
            let row = r
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|x| !x.is_empty())
                .map(|x| {
                    x.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            Error::InvalidInput(format!(
                                "row {}: \"{x}\" is not a finite number",
                                i + 1
                            ))
                        })
                })
                .collect::<Result<Vec<f64>>>()?;
            if row.is_empty() {
                return Err(Error::InvalidInput(format!("row {} is empty", i + 1)));
            }
            rows.push(row);
        }
        Matrix::from_rows(&rows)
    }
}

/// An array of rows, `[[0.0, 1.0], [-2.0, -3.0]]` (non-finite entries as `null`, as the conventions fix).
impl Serialize for Matrix<f64> {
    fn serialize<S: Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.nrows()))?;
        for row in self.rows() {
            let row: Vec<Option<f64>> = row
                .into_iter()
                .map(|x| x.is_finite().then_some(x))
                .collect();
            seq.serialize_element(&row)?;
        }
        seq.end()
    }
}

/// From an array of rows of equal length (design files); a ragged array is an error naming the row.
impl<'de> Deserialize<'de> for Matrix<f64> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        let rows = Vec::<Vec<f64>>::deserialize(d)?;
        Matrix::from_rows(&rows).map_err(serde::de::Error::custom)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt, $what:literal) => {
        #[doc = concat!("Entrywise ", $what, "; panics when the shapes differ (as indexing out of range does).")]
        impl $tr<&Matrix<f64>> for &Matrix<f64> {
            type Output = Matrix<f64>;
            fn $f(self, o: &Matrix<f64>) -> Matrix<f64> {
                assert_eq!(self.shape(), o.shape(), concat!("matrix ", $what, ": shapes differ"));
                Matrix(&self.0 $op &o.0)
            }
        }
    };
}
binop!(Add, add, +, "sum");
binop!(Sub, sub, -, "difference");

/// The matrix product; panics when `self.ncols() != o.nrows()` (as indexing out of range does).
impl Mul<&Matrix<f64>> for &Matrix<f64> {
    type Output = Matrix<f64>;
    fn mul(self, o: &Matrix<f64>) -> Matrix<f64> {
        assert_eq!(
            self.ncols(),
            o.nrows(),
            "matrix product: inner dimensions differ"
        );
        Matrix(&self.0 * &o.0)
    }
}

/// Every entry times a scalar.
impl Mul<f64> for &Matrix<f64> {
    type Output = Matrix<f64>;
    fn mul(self, k: f64) -> Matrix<f64> {
        Matrix::from_fn(self.nrows(), self.ncols(), |i, j| k * self.0[(i, j)])
    }
}

/// The entrywise negation.
impl Neg for &Matrix<f64> {
    type Output = Matrix<f64>;
    fn neg(self) -> Matrix<f64> {
        self * -1.0
    }
}

#[cfg(test)]
mod tests;
