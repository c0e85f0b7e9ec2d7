//! `forcegen.dtw`: the DTW distance (and optionally the warping path) of two series, as
//! `forcegen dtw` computes it.

use forcegen::align::{self, DtwOptions, Normalization, ResourceLimits};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{Input, optional};
use crate::errors::{OrRaise, invalid};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(dtw, m)?)?;
    m.add("DEFAULT_MAX_CELLS", align::DEFAULT_MAX_CELLS)?;
    m.add("DEFAULT_MAX_PATH_BYTES", align::DEFAULT_MAX_PATH_BYTES)?;
    Ok(())
}

/// A Sakoe–Chiba half-width from Python: a non-negative integer or `None`.
pub(crate) fn band_of(band: Option<i64>) -> PyResult<Option<usize>> {
    band.map(|w| {
        usize::try_from(w).map_err(|_| {
            invalid(format!("invalid parameter `band` = {w}: a half-width in samples, ≥ 0"))
        })
    })
    .transpose()
}

/// DTW distance of `a` and `b` (1-D, or 2-D with rows as samples); with `path`, the
/// tuple `(distance, path)`, the path an (k, 2) int64 array of index pairs.
#[pyfunction]
#[pyo3(signature = (a, b, *, band=None, weights=None, path=false, normalize="none", max_cells=None, max_path_bytes=None))]
#[allow(clippy::too_many_arguments)]
fn dtw<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    band: Option<i64>,
    weights: Option<&Bound<'py, PyAny>>,
    path: bool,
    normalize: &str,
    max_cells: Option<u64>,
    max_path_bytes: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (ia, ib) = (Input::new(a, "a")?, Input::new(b, "b")?);
    let (sa, _, ca) = ia.series()?;
    let (sb, _, cb) = ib.series()?;
    if ca != cb {
        return Err(align::Error::ChannelMismatch {
            a_name: "a".into(),
            a: ca,
            b_name: "b".into(),
            b: cb,
        })
        .or_raise();
    }
    let weights = match optional(weights, "weights")? {
        Some(w) => Some(w.vector()?.to_vec()),
        None => None,
    };
    let normalization: Normalization = normalize.parse().map_err(invalid)?;
    let defaults = ResourceLimits::default();
    let opts = DtwOptions {
        band: band_of(band)?,
        normalization,
        weights,
        upper_bound: None,
        limits: ResourceLimits {
            max_cells: max_cells.unwrap_or(defaults.max_cells),
            max_path_bytes: max_path_bytes.unwrap_or(defaults.max_path_bytes),
        },
    };
    if path {
        let al = py.detach(|| align::dtw(sa, sb, ca, &opts)).or_raise()?;
        let k = al.path.len();
        let flat: Vec<i64> = al.path.iter().flat_map(|&(i, j)| [i as i64, j as i64]).collect();
        let arr = Array2::from_shape_vec((k, 2), flat)
            .map_err(|e| invalid(format!("warping path of {k} steps: {e}")))?
            .into_pyarray(py);
        Ok(PyTuple::new(py, [al.distance.into_pyobject(py)?.into_any(), arr.into_any()])?
            .into_any())
    } else {
        let d = py.detach(|| align::dtw_distance(sa, sb, ca, &opts)).or_raise()?;
        // Without an upper bound the computation always completes.
        let d = d.ok_or_else(|| invalid("DTW was abandoned"))?;
        Ok(d.into_pyobject(py)?.into_any())
    }
}
