//! numpy arrays in and out. Inputs that are `float64`, C-contiguous (row-major) arrays
//! are read in place, without a copy; lists, strided views and other real dtypes are
//! converted by numpy first; complex, string and object arrays are an
//! [`InvalidInput`](crate::errors::InvalidInput) that says how to convert them. Outputs are
//! built from the vectors the library returns, without a copy where their layout is
//! already the array's.

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::invalid;

/// A checked input array: float64, C-contiguous, borrowed read-only from Python.
pub(crate) struct Input<'py> {
    name: String,
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> Input<'py> {
    /// Reads `obj` as a float64, C-contiguous array; `name` is the argument's name in
    /// messages. A float64 C-contiguous array is read in place; lists, strided views and
    /// boolean, integer or other float arrays are converted by numpy
    /// (`numpy.ascontiguousarray(obj, dtype=numpy.float64)`); other dtypes (complex,
    /// strings, objects) are refused.
    pub(crate) fn new(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Self> {
        let py = obj.py();
        let f64_dtype = numpy::dtype::<f64>(py);
        let array = if obj.cast::<PyUntypedArray>().is_ok() {
            obj.clone()
        } else {
            let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
            py.import("numpy")?.call_method1("asarray", (obj,)).map_err(|e| {
                invalid(format!(
                    "`{name}` must be a numpy.ndarray of float64 or convertible to one, not \
                     {ty} ({e})"
                ))
            })?
        };
        let untyped = array
            .cast::<PyUntypedArray>()
            .map_err(|_| invalid(format!("`{name}` must be a numpy.ndarray of float64")))?;
        let dtype = untyped.dtype();
        let array = if dtype.is_equiv_to(&f64_dtype) && untyped.is_c_contiguous() {
            array.clone()
        } else if matches!(dtype.kind(), b'b' | b'i' | b'u' | b'f') {
            let kwargs = PyDict::new(py);
            kwargs.set_item("dtype", &f64_dtype)?;
            py.import("numpy")?.call_method("ascontiguousarray", (&array,), Some(&kwargs))?
        } else {
            return Err(invalid(format!(
                "`{name}` has dtype {dtype}, float64 is required; convert it with \
                 {name}.astype(numpy.float64)"
            )));
        };
        let typed = array
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| invalid(format!("`{name}` has dtype {dtype}, float64 is required")))?;
        let array = typed.try_readonly().map_err(|e| {
            invalid(format!("`{name}` cannot be read: {e} (is another call writing to it?)"))
        })?;
        Ok(Self { name: name.to_string(), array })
    }

    /// The array's shape.
    pub(crate) fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The values in row-major order, in place.
    pub(crate) fn slice(&self) -> PyResult<&[f64]> {
        self.array
            .as_slice()
            .map_err(|e| invalid(format!("`{}` cannot be read in place: {e}", self.name)))
    }

    /// A series: 1-D (n samples of one channel) or 2-D (n × c, rows are samples), as
    /// `(values, n, c)`.
    pub(crate) fn series(&self) -> PyResult<(&[f64], usize, usize)> {
        match *self.shape() {
            [n] => Ok((self.slice()?, n, 1)),
            [n, c] => Ok((self.slice()?, n, c)),
            ref s => Err(invalid(format!(
                "`{}` must be 1-D (n samples) or 2-D (n samples × c channels), not {}-D with \
                 shape {s:?}",
                self.name,
                s.len()
            ))),
        }
    }

    /// A matrix n × p (rows are samples), as `(values, n, p)`.
    pub(crate) fn matrix(&self) -> PyResult<(&[f64], usize, usize)> {
        match *self.shape() {
            [n, p] => Ok((self.slice()?, n, p)),
            ref s => Err(invalid(format!(
                "`{}` must be 2-D (n samples × p features), not {}-D with shape {s:?}; \
                 reshape one feature with {}.reshape(-1, 1)",
                self.name,
                s.len(),
                self.name
            ))),
        }
    }

    /// A vector of n values.
    pub(crate) fn vector(&self) -> PyResult<&[f64]> {
        match *self.shape() {
            [_] => self.slice(),
            ref s => Err(invalid(format!(
                "`{}` must be 1-D, not {}-D with shape {s:?}",
                self.name,
                s.len()
            ))),
        }
    }

    /// Per-axis columns of a 1-D (one axis) or 2-D (n × A) array, checked to have `n`
    /// rows when given.
    pub(crate) fn columns(&self, n: Option<usize>) -> PyResult<Vec<Vec<f64>>> {
        let (data, rows, cols) = self.series()?;
        if let Some(n) = n
            && rows != n
        {
            return Err(invalid(format!(
                "`{}` has {rows} rows, expected {n} (one per sample of `t`)",
                self.name
            )));
        }
        Ok((0..cols).map(|j| (0..rows).map(|i| data[i * cols + j]).collect()).collect())
    }
}

/// Checks an optional input.
pub(crate) fn optional<'py>(
    obj: Option<&Bound<'py, PyAny>>,
    name: &str,
) -> PyResult<Option<Input<'py>>> {
    obj.filter(|o| !o.is_none()).map(|o| Input::new(o, name)).transpose()
}

/// A (rows × cols) array owning `data` (row-major), without a copy.
pub(crate) fn matrix_out(
    py: Python<'_>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| invalid(format!("an output of {rows} × {cols}: {e}")))
}

/// Per-axis columns (A vectors of n) as an n × A array.
pub(crate) fn columns_out<'py>(
    py: Python<'py>,
    columns: &[Vec<f64>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols = columns.len();
    let rows = columns.first().map_or(0, Vec::len);
    let mut data = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        data.extend(columns.iter().map(|c| c[i]));
    }
    matrix_out(py, data, rows, cols)
}

/// A 1-D array owning `data`, without a copy.
pub(crate) fn vector_out(py: Python<'_>, data: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    data.into_pyarray(py)
}
