//! The pickled bytes of trajectories and demonstrations, and the results of a tune's
//! tasks: a tag, the format's version, then the value in postcard. Unpickling checks the tag and version and builds the value
//! through its constructor, so bytes from elsewhere cannot make an invalid one.

use forcegen::motion::{Demonstration, Trajectory};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use crate::errors::{OrRaise, invalid};

/// The first bytes of a pickled trajectory or demonstration.
const TRAJECTORY_TAG: &[u8; 4] = b"FGTJ";
const DEMONSTRATION_TAG: &[u8; 4] = b"FGDM";
/// The first bytes of a tune task's result: one fold's training demonstrations, and one
/// candidate's scores.
pub(crate) const FOLD_TAG: &[u8; 4] = b"FGFD";
pub(crate) const CANDIDATE_TAG: &[u8; 4] = b"FGCS";
/// The version of these bytes; a change of the layout bumps it.
const VERSION: u8 = 1;

pub(crate) fn encode<T: serde::Serialize>(tag: &[u8; 4], value: &T) -> PyResult<Vec<u8>> {
    let mut out = tag.to_vec();
    out.push(VERSION);
    postcard::to_extend(value, out).map_err(|e| invalid(format!("cannot be encoded: {e}")))
}

pub(crate) fn decode<T: serde::de::DeserializeOwned>(
    tag: &[u8; 4],
    what: &str,
    data: &[u8],
) -> PyResult<T> {
    let Some(rest) = data.strip_prefix(tag.as_slice()) else {
        return Err(invalid(format!("not the pickled bytes of a forcegen {what}")));
    };
    match rest.split_first() {
        Some((&VERSION, body)) => postcard::from_bytes(body)
            .map_err(|e| invalid(format!("pickled {what}: {e} (truncated or corrupt)"))),
        Some((v, _)) => Err(invalid(format!(
            "pickled {what}: format version {v}, this forcegen reads version {VERSION}"
        ))),
        None => Err(invalid(format!("pickled {what}: no format version (truncated)"))),
    }
}

/// The checked trajectory of decoded parts.
fn checked(t: Trajectory) -> PyResult<Trajectory> {
    let (axes, time, x, v, a) = t.into_parts();
    Trajectory::new(axes, time, x, v, a).or_raise()
}

pub(crate) fn trajectory_bytes(t: &Trajectory) -> PyResult<Vec<u8>> {
    encode(TRAJECTORY_TAG, t)
}

pub(crate) fn trajectory_from_bytes(data: &[u8]) -> PyResult<Trajectory> {
    checked(decode(TRAJECTORY_TAG, "trajectory", data)?)
}

pub(crate) fn demonstration_bytes(d: &Demonstration) -> PyResult<Vec<u8>> {
    encode(DEMONSTRATION_TAG, d)
}

pub(crate) fn demonstration_from_bytes(data: &[u8]) -> PyResult<Demonstration> {
    checked_demonstration(decode(DEMONSTRATION_TAG, "demonstration", data)?)
}

/// The checked demonstration of decoded parts.
pub(crate) fn checked_demonstration(d: Demonstration) -> PyResult<Demonstration> {
    let (t, f) = d.into_parts();
    Demonstration::new(checked(t)?, f).or_raise()
}

/// `(type(obj)._from_bytes, (bytes,))`: what `__reduce__` returns.
pub(crate) fn reduce<'py>(obj: &Bound<'py, PyAny>, bytes: &[u8]) -> PyResult<Bound<'py, PyTuple>> {
    let py = obj.py();
    let from_bytes = obj.get_type().getattr("_from_bytes")?;
    let args = PyTuple::new(py, [PyBytes::new(py, bytes)])?;
    PyTuple::new(py, [from_bytes, args.into_any()])
}
