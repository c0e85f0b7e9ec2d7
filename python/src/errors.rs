//! The Python exceptions and the one conversion of every library error into them.
//!
//! Every exception is a `ValueError` through [`ForcegenError`], except failed file I/O,
//! which is Python's own `OSError` (`FileNotFoundError` for a missing file), as `open`
//! raises. The message is the library's, unchanged.

use forcegen::{align, generalize, motion, plant, regress};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    forcegen,
    ForcegenError,
    PyValueError,
    "Base class of every error forcegen raises (a ValueError)."
);
pyo3::create_exception!(
    forcegen,
    InvalidInput,
    ForcegenError,
    "Bad input: wrong shape, dtype or layout of an array, a NaN or infinite value, an \
     invalid parameter, data a method cannot fit."
);
pyo3::create_exception!(
    forcegen,
    ModelFileError,
    ForcegenError,
    "A byte string or file that is not a valid forcegen policy file."
);
pyo3::create_exception!(
    forcegen,
    OutsideData,
    ForcegenError,
    "A query far from the demonstrations or without support, with strict limits."
);
pyo3::create_exception!(
    forcegen,
    TooLarge,
    ForcegenError,
    "A DTW problem above its resource limits (cells or path memory); nothing was computed."
);
pyo3::create_exception!(forcegen, NotFittedError, ForcegenError, "A regressor used before `fit`.");

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ForcegenError", py.get_type::<ForcegenError>())?;
    m.add("InvalidInput", py.get_type::<InvalidInput>())?;
    m.add("ModelFileError", py.get_type::<ModelFileError>())?;
    m.add("OutsideData", py.get_type::<OutsideData>())?;
    m.add("TooLarge", py.get_type::<TooLarge>())?;
    m.add("NotFittedError", py.get_type::<NotFittedError>())?;
    Ok(())
}

/// An [`InvalidInput`] with this message.
pub(crate) fn invalid(message: impl Into<String>) -> PyErr {
    InvalidInput::new_err(message.into())
}

fn io_error(message: String, source: &std::io::Error) -> PyErr {
    if source.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(message)
    } else {
        PyOSError::new_err(message)
    }
}

/// Every library error, as the exception a Python caller catches.
pub(crate) trait IntoPyErr {
    /// The exception.
    fn into_py_err(self) -> PyErr;
}

impl IntoPyErr for motion::Error {
    fn into_py_err(self) -> PyErr {
        let message = self.to_string();
        match &self {
            motion::Error::Io { source, .. } => io_error(message, source),
            _ => invalid(message),
        }
    }
}

impl IntoPyErr for regress::Error {
    fn into_py_err(self) -> PyErr {
        invalid(self.to_string())
    }
}

impl IntoPyErr for align::Error {
    fn into_py_err(self) -> PyErr {
        match self {
            align::Error::TooLarge { .. } => TooLarge::new_err(self.to_string()),
            align::Error::Motion(e) => e.into_py_err(),
            other => invalid(other.to_string()),
        }
    }
}

impl IntoPyErr for generalize::Error {
    fn into_py_err(self) -> PyErr {
        let message = self.to_string();
        match &self {
            generalize::Error::Io { source, .. } => io_error(message, source),
            generalize::Error::ModelFile { .. } => ModelFileError::new_err(message),
            generalize::Error::OutsideData { .. } => OutsideData::new_err(message),
            generalize::Error::Align(align::Error::TooLarge { .. }) => TooLarge::new_err(message),
            generalize::Error::Motion(motion::Error::Io { source, .. }) => {
                io_error(message, source)
            }
            _ => invalid(message),
        }
    }
}

impl IntoPyErr for plant::Error {
    fn into_py_err(self) -> PyErr {
        match self {
            plant::Error::Motion(e) => e.into_py_err(),
            other => invalid(other.to_string()),
        }
    }
}

impl IntoPyErr for bench_suite::Error {
    fn into_py_err(self) -> PyErr {
        match self {
            bench_suite::Error::Motion(e) => e.into_py_err(),
            bench_suite::Error::Generalize(e) => e.into_py_err(),
            bench_suite::Error::Plant(e) => e.into_py_err(),
            other => invalid(other.to_string()),
        }
    }
}

/// `result.map_err(IntoPyErr::into_py_err)`, shorter.
pub(crate) trait OrRaise<T> {
    /// The value, or the error as a Python exception.
    fn or_raise(self) -> PyResult<T>;
}

impl<T, E: IntoPyErr> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(IntoPyErr::into_py_err)
    }
}
