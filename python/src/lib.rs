//! The native module `forcegen._forcegen` behind the `forcegen` Python package: DTW,
//! the LR, LWR and LWPR regressors, demonstrations and task policies, the simulated plant
//! the Table 1 benchmark and the claims map, with numpy arrays in and out.
//!
//! The Python package (`python/python/forcegen`) wraps these functions and classes in
//! its public API (scikit-learn conventions for the regressors, docstrings, type stubs);
//! this crate only converts arrays and errors and releases the GIL around the work.

mod arrays;
mod dtw;
mod errors;
mod pickles;
mod plant;
mod policy;
mod reading;
mod regress;
mod sweeps;
mod table1;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _forcegen(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    dtw::register(m)?;
    regress::register(m)?;
    policy::register(m)?;
    reading::register(m)?;
    plant::register(m)?;
    table1::register(m)?;
    sweeps::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
