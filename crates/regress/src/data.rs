//! The training data of a fit, checked once when it is built.

use faer::MatRef;

use crate::error::{Error, Result};

/// Training data: inputs `x` (n × p, raw units), targets `y` (n) and optional per-row
/// weights, borrowed from the caller.
///
/// Built only by [`Dataset::new`] (and [`Dataset::with_weights`]), which check the shapes and
/// that every value is finite, so every fit can rely on it without checking again.
///
/// ```
/// use forcegen::regress::Dataset;
/// use forcegen::regress::faer::Mat;
///
/// let x = Mat::from_fn(3, 1, |i, _| i as f64);
/// let data = Dataset::new(x.as_ref(), &[1.0, 2.0, 3.0])?.with_weights(&[1.0, 0.5, 0.0])?;
/// assert_eq!((data.n_samples(), data.n_inputs()), (3, 1));
/// assert!(Dataset::new(x.as_ref(), &[1.0, f64::NAN, 3.0]).is_err());
/// # Ok::<(), forcegen::regress::Error>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Dataset<'a> {
    x: MatRef<'a, f64>,
    y: &'a [f64],
    weights: Option<&'a [f64]>,
}

impl<'a> Dataset<'a> {
    /// Checks that `x` (n × p) and `y` (n) have matching rows, n ≥ 1, p ≥ 1, and that every
    /// value is finite: otherwise [`Error::DimensionMismatch`], [`Error::TooFewRows`] or
    /// [`Error::NonFinite`] with its row and column.
    pub fn new(x: MatRef<'a, f64>, y: &'a [f64]) -> Result<Self> {
        if x.nrows() != y.len() {
            return Err(Error::DimensionMismatch {
                what: "rows of inputs vs targets",
                expected: x.nrows(),
                found: y.len(),
            });
        }
        if x.nrows() == 0 {
            return Err(Error::TooFewRows { what: "any fit", found: 0, required: 1 });
        }
        if x.ncols() == 0 {
            return Err(Error::DimensionMismatch { what: "input columns", expected: 1, found: 0 });
        }
        check_matrix("inputs", x)?;
        check_vector("targets", y)?;
        Ok(Self { x, y, weights: None })
    }

    /// The same data with per-row weights `w` (n values, finite, ≥ 0, positive sum):
    /// otherwise [`Error::DimensionMismatch`], [`Error::NonFinite`],
    /// [`Error::NegativeWeight`] or [`Error::ZeroTotalWeight`].
    pub fn with_weights(self, w: &'a [f64]) -> Result<Self> {
        let n = self.x.nrows();
        if w.len() != n {
            return Err(Error::DimensionMismatch {
                what: "rows of weights vs inputs",
                expected: n,
                found: w.len(),
            });
        }
        check_vector("weights", w)?;
        if let Some(row) = w.iter().position(|&v| v < 0.0) {
            return Err(Error::NegativeWeight { row, value: w[row] });
        }
        if w.iter().sum::<f64>() <= 0.0 {
            return Err(Error::ZeroTotalWeight);
        }
        Ok(Self { weights: Some(w), ..self })
    }

    /// The inputs (n × p).
    pub fn x(&self) -> MatRef<'a, f64> {
        self.x
    }

    /// The targets (n).
    pub fn y(&self) -> &'a [f64] {
        self.y
    }

    /// The per-row weights, if any.
    pub fn weights(&self) -> Option<&'a [f64]> {
        self.weights
    }

    /// Number of rows n.
    pub fn n_samples(&self) -> usize {
        self.x.nrows()
    }

    /// Number of inputs p.
    pub fn n_inputs(&self) -> usize {
        self.x.ncols()
    }
}

/// Checks that every entry of `x` is finite; the error names the first bad row and column.
pub fn check_matrix(what: &'static str, x: MatRef<'_, f64>) -> Result<()> {
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            let value = x[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite { what, row: i, column: j, value });
            }
        }
    }
    Ok(())
}

/// Checks that every entry of `v` is finite; the error names the first bad row.
pub(crate) fn check_vector(what: &'static str, v: &[f64]) -> Result<()> {
    match v.iter().position(|v| !v.is_finite()) {
        Some(row) => Err(Error::NonFinite { what, row, column: 0, value: v[row] }),
        None => Ok(()),
    }
}

/// Checks a query of a model with `p` inputs: length `p` and finite values (the error names
/// the first bad entry as column `j` of row 0).
pub fn check_query(x: &[f64], p: usize) -> Result<()> {
    if x.len() != p {
        return Err(Error::DimensionMismatch {
            what: "query length (number of inputs)",
            expected: p,
            found: x.len(),
        });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(column) => Err(Error::NonFinite { what: "query", row: 0, column, value: x[column] }),
        None => Ok(()),
    }
}
