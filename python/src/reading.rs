//! `read_demonstration` and `read_trajectory`: CSV files read with the command line's schema
//! and options.

use std::path::PathBuf;

use forcegen::motion::{self, ReadOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::errors::{OrRaise, invalid};
use crate::policy::{PyDemonstration, PyTrajectory, derivative_mode, savgol};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_demonstration, m)?)?;
    m.add_function(wrap_pyfunction!(read_trajectory, m)?)?;
    Ok(())
}

/// The schema keywords of `read_demonstration` and `read_trajectory`.
struct SchemaArgs<'py> {
    columns: Option<Bound<'py, PyDict>>,
    units: Option<Bound<'py, PyDict>>,
    rate: Option<f64>,
    max_gap: f64,
}

fn string_pairs(dict: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Vec<(String, String)>> {
    let Some(dict) = dict else { return Ok(Vec::new()) };
    dict.iter()
        .map(|(k, v)| match (k.extract::<String>(), v.extract::<String>()) {
            (Ok(k), Ok(v)) => Ok((k, v)),
            _ => Err(invalid(format!(
                "invalid parameter `{what}`: keys and values must be strings, got {k:?}: {v:?}"
            ))),
        })
        .collect()
}

fn read_options(
    derivatives: &str,
    axes: Option<Vec<String>>,
    window: f64,
    order: usize,
    schema: SchemaArgs<'_>,
) -> PyResult<ReadOptions> {
    let mut columns = Vec::new();
    for (role, column) in string_pairs(schema.columns.as_ref(), "columns")? {
        let map: motion::ColumnMap = format!("{role}={column}")
            .parse()
            .map_err(|e: String| invalid(format!("invalid parameter `columns`: {e}")))?;
        columns.push(map);
    }
    let mut units = motion::Units::default();
    for (role, unit) in string_pairs(schema.units.as_ref(), "units")? {
        units
            .set(&format!("{role}={unit}"))
            .map_err(|e| invalid(format!("invalid parameter `units`: {e}")))?;
    }
    Ok(ReadOptions {
        derivatives: derivative_mode(derivatives)?,
        savgol: savgol(window, order),
        axes,
        schema: motion::Schema { columns, units },
        resample: schema
            .rate
            .map(|rate| motion::Resampling { rate, max_gap_steps: schema.max_gap }),
    })
}

// The signatures show `max_gap`'s default as a literal (a path would show as `...`).
const _: () = assert!(motion::DEFAULT_MAX_GAP_STEPS == 5.0);

/// A reader of the CLI's CSV schema and options as a Python function: `$read` is the
/// library's reader, `$class` the Python class of what it reads.
macro_rules! csv_reader {
    ($(#[$doc:meta])* $name:ident, $read:path, $class:ident) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = (
            path, *, derivatives="recompute", axes=None, columns=None, units=None, rate=None,
            max_gap=5.0, savgol_window=0.051, savgol_order=3
        ))]
        #[allow(clippy::too_many_arguments)]
        fn $name(
            py: Python<'_>,
            path: PathBuf,
            derivatives: &str,
            axes: Option<Vec<String>>,
            columns: Option<Bound<'_, PyDict>>,
            units: Option<Bound<'_, PyDict>>,
            rate: Option<f64>,
            max_gap: f64,
            savgol_window: f64,
            savgol_order: usize,
        ) -> PyResult<$class> {
            let schema = SchemaArgs { columns, units, rate, max_gap };
            let opts = read_options(derivatives, axes, savgol_window, savgol_order, schema)?;
            let inner = py.detach(|| $read(&path, &opts)).or_raise()?;
            Ok($class { inner })
        }
    };
}

csv_reader!(
    /// Reads a demonstration CSV (the CLI's schema and options: `columns` maps roles of the
    /// schema to columns of the file, `units` gives the units they were logged in, `rate`
    /// resamples onto a uniform grid).
    read_demonstration,
    motion::read_demonstration,
    PyDemonstration
);

csv_reader!(
    /// Reads a desired-trajectory CSV (the demonstration schema, forces not needed).
    read_trajectory,
    motion::read_trajectory,
    PyTrajectory
);
