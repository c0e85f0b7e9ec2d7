//! The claims map from Python: run on this process's threads, or handed out as tasks to
//! another engine (the Python package's Ray backend) and merged.
//!
//! A [`MapTasks`] is the checked plan of one map; its methods are the plan's tasks, each a
//! pure function of the plan and its index whose result is versioned bytes. It pickles as
//! its arguments, so a worker process rebuilds the same plan.

use std::path::PathBuf;

use bench_suite::SuiteConfig;
use bench_suite::map::{ClaimsMap, MapConfig, MapPlan, PointScore, SearchConfig, SetOutcome};
use forcegen::{motion, plant::PlantConfig};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{OrRaise, invalid};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MapTasks>()?;
    m.add_function(wrap_pyfunction!(write_files, m)?)?;
    m.add("BUILD_COMMIT", env!("FORCEGEN_BUILD_COMMIT"))?;
    m.add("BUILD_RUSTC", env!("FORCEGEN_BUILD_RUSTC"))?;
    Ok(())
}

/// The plan of one claims map.
#[pyclass(module = "forcegen._forcegen", frozen)]
pub(crate) struct MapTasks {
    presets: Option<Vec<String>>,
    configurations_json: Option<String>,
    sets: u32,
    search: bool,
    plan: MapPlan,
}

fn bench_error(e: bench_suite::Error) -> PyErr {
    invalid(e.to_string())
}

fn scores_of(scores: Vec<Vec<u8>>) -> PyResult<Vec<PointScore>> {
    scores.iter().map(|b| PointScore::from_bytes(b).map_err(bench_error)).collect()
}

fn config_of(json: &str) -> PyResult<PlantConfig> {
    serde_json::from_str(json).map_err(|e| invalid(format!("configuration: {e}")))
}

fn outputs<'py>(py: Python<'py>, map: &ClaimsMap) -> PyResult<Bound<'py, PyDict>> {
    let files = PyDict::new(py);
    files.set_item("map.json", map.to_json())?;
    files.set_item("map.md", map.to_markdown())?;
    files.set_item("map.svg", map.map_svg())?;
    files.set_item("methods.svg", map.methods_svg())?;
    Ok(files)
}

#[pymethods]
impl MapTasks {
    /// The named presets (every preset for `None`), then `configurations`, a JSON array of
    /// plant configurations (partial objects: unnamed fields are the defaults; names unique),
    /// each mapped with `sets` demonstration sets and, with `search`, the paper-nearest
    /// search: the configurations of `cargo xtask claims-map --presets … --configs …`.
    #[new]
    #[pyo3(signature = (presets, configurations, sets, search))]
    fn new(
        presets: Option<Vec<String>>,
        configurations: Option<String>,
        sets: u32,
        search: bool,
    ) -> PyResult<Self> {
        let mut list = match &presets {
            None => PlantConfig::presets(),
            Some(names) => names
                .iter()
                .map(|n| PlantConfig::preset(n).map_err(|e| invalid(format!("presets: {e}"))))
                .collect::<PyResult<Vec<_>>>()?,
        };
        if let Some(json) = &configurations {
            let more: Vec<PlantConfig> =
                serde_json::from_str(json).map_err(|e| invalid(format!("configurations: {e}")))?;
            list.extend(more);
        }
        let map = MapConfig {
            configurations: list,
            sets,
            suite: SuiteConfig::new(""),
            search: search.then(SearchConfig::default),
        };
        let plan = MapPlan::new(map).map_err(bench_error)?;
        Ok(Self { presets, configurations_json: configurations, sets, search, plan })
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__(
        slf: &Bound<'_, Self>,
    ) -> PyResult<(Py<PyAny>, (Option<Vec<String>>, Option<String>, u32, bool))> {
        let this = slf.get();
        let cls = slf.get_type().into_any().unbind();
        let args = (this.presets.clone(), this.configurations_json.clone(), this.sets, this.search);
        Ok((cls, args))
    }

    /// How many first-round tasks (search points and the default plant's score) there are.
    fn point_tasks(&self) -> usize {
        self.plan.point_tasks()
    }

    /// First-round task `i`'s result as bytes.
    fn score_point<'py>(&self, py: Python<'py>, i: usize) -> Bound<'py, PyBytes> {
        let bytes = py.detach(|| self.plan.score_point(i).to_bytes());
        PyBytes::new(py, &bytes)
    }

    /// The second round's configurations (JSON objects) from every first-round result.
    fn configurations(&self, scores: Vec<Vec<u8>>) -> PyResult<Vec<String>> {
        let scores = scores_of(scores)?;
        let configs = self.plan.configurations(&scores).map_err(bench_error)?;
        configs
            .iter()
            .map(|c| serde_json::to_string(c).map_err(|e| invalid(format!("configuration: {e}"))))
            .collect()
    }

    /// The second round's tasks, in merge order: (configuration index, set).
    fn cell_tasks(&self, configurations: usize) -> Vec<(usize, u32)> {
        self.plan.cell_tasks(configurations)
    }

    /// Second-round task: set `set` of the configuration given as JSON, its result as bytes.
    fn run_cell<'py>(
        &self,
        py: Python<'py>,
        configuration: &str,
        set: u32,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let config = config_of(configuration)?;
        let outcome = py.detach(|| self.plan.run_cell(&config, set)).map_err(bench_error)?;
        Ok(PyBytes::new(py, &outcome.to_bytes()))
    }

    /// The map's four files (name → text) from every task's result, each round in task
    /// order.
    fn assemble<'py>(
        &self,
        py: Python<'py>,
        scores: Vec<Vec<u8>>,
        outcomes: Vec<Vec<u8>>,
        git_commit: String,
        rustc: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let scores = scores_of(scores)?;
        let outcomes = outcomes
            .iter()
            .map(|b| SetOutcome::from_bytes(b).map_err(bench_error))
            .collect::<PyResult<Vec<_>>>()?;
        let map = self.plan.assemble(&scores, outcomes, git_commit, rustc).map_err(bench_error)?;
        outputs(py, &map)
    }

    /// The whole map on this process's threads; its four files (name → text).
    fn run_local<'py>(
        &self,
        py: Python<'py>,
        git_commit: String,
        rustc: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let config = self.plan.config().clone();
        let map = py
            .detach(|| bench_suite::map::claims_map(&config, git_commit, rustc, |_| {}))
            .map_err(bench_error)?;
        outputs(py, &map)
    }
}

/// Writes `files` (name → text) under `out`, creating it; each file is replaced atomically,
/// and a special file (a FIFO, `/dev/null`) is written into, never replaced.
#[pyfunction]
pub(crate) fn write_files(out: PathBuf, files: Vec<(String, String)>) -> PyResult<()> {
    if out.as_os_str().is_empty() {
        return Err(invalid("`out` is an empty path"));
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", out.display())))?;
    for (name, text) in files {
        motion::write_atomic(&out.join(name), text.as_bytes()).or_raise()?;
    }
    Ok(())
}
