//! The claims map and `tune` from Python: run on this process's threads, or handed out as
//! tasks to another engine (the Python package's Ray backend) and merged.
//!
//! A [`MapTasks`] or a [`TuneTasks`] is the checked plan of one sweep; its methods are the
//! plan's tasks, each a pure function of the plan and its arguments whose result is
//! versioned bytes. A plan pickles as its arguments, so a worker process rebuilds the same
//! plan.

use std::path::PathBuf;

use bench_suite::SuiteConfig;
use bench_suite::map::{ClaimsMap, MapConfig, MapPlan, PointScore, SearchConfig, SetOutcome};
use forcegen::generalize::{
    CandidateScore, CheckedPolicyParams, LeaveOneOut, Limits, Method, MethodParams, OptionKey,
    TuneGrid,
};
use forcegen::motion::Demonstration;
use forcegen::{motion, plant::PlantConfig};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{OrRaise, invalid};
use crate::policy::PyDemonstration;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MapTasks>()?;
    m.add_class::<TuneTasks>()?;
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

/// The plan of one tune: leave-one-demonstration-out validation of a method's grid (the
/// command line's `forcegen tune`), as tasks: each fold's alignment, then each candidate
/// on every fold.
#[pyclass(module = "forcegen._forcegen", frozen)]
pub(crate) struct TuneTasks {
    arguments: TuneArguments,
    demos: Vec<Demonstration>,
    params: CheckedPolicyParams,
    grid: TuneGrid,
    candidates: Vec<MethodParams>,
}

/// What [`TuneTasks`] is made of, and pickles as.
struct TuneArguments {
    demos: Vec<Py<PyDemonstration>>,
    method: String,
    reference: Py<PyAny>,
    aligned: bool,
    derivatives: String,
    band: Option<i64>,
    options: Vec<(String, String)>,
    grid: Vec<(String, String)>,
}

type TuneArgs = (
    Vec<Py<PyDemonstration>>,
    String,
    Py<PyAny>,
    bool,
    String,
    Option<i64>,
    Vec<(String, String)>,
    Vec<(String, String)>,
);

fn report_text(report: &forcegen::generalize::TuneReport) -> PyResult<String> {
    let mut text = serde_json::to_string_pretty(report)
        .map_err(|e| invalid(format!("the report cannot be written: {e}")))?;
    text.push('\n');
    Ok(text)
}

impl TuneTasks {
    /// The folds from the first round's results, in fold order.
    fn folds_of(&self, folds: &[Vec<u8>]) -> PyResult<LeaveOneOut> {
        let folds = folds
            .iter()
            .map(|b| {
                let fold: Vec<Demonstration> =
                    crate::pickles::decode(crate::pickles::FOLD_TAG, "tune fold", b)?;
                fold.into_iter().map(crate::pickles::checked_demonstration).collect()
            })
            .collect::<PyResult<Vec<Vec<Demonstration>>>>()?;
        LeaveOneOut::from_aligned_folds(&self.params, &self.demos, &folds).or_raise()
    }
}

#[pymethods]
impl TuneTasks {
    /// `demos`, `method`, `reference`, `aligned`, `derivatives`, `band` and `options`
    /// (`(key, value)` pairs of `--set`) as `fit_policy` takes them; `grid`: `(key,
    /// "v1,v2,…")` pairs in place of the documented lists (`--grid`). An option the caller
    /// set is held off the grid; one that is also on `grid` is an error.
    #[new]
    #[pyo3(signature = (demos, method, reference, aligned, derivatives, band, options, grid))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        demos: Vec<Py<PyDemonstration>>,
        method: String,
        reference: Bound<'_, PyAny>,
        aligned: bool,
        derivatives: String,
        band: Option<i64>,
        options: Vec<(String, String)>,
        grid: Vec<(String, String)>,
    ) -> PyResult<Self> {
        let params = crate::policy::checked_params(
            demos.len(),
            &method,
            &reference,
            aligned,
            &derivatives,
            band,
            &options,
        )?;
        let kind = params.training().method.method();
        if matches!(kind, Method::Lr | Method::Gwdl) {
            return Err(invalid(format!("{kind} has no hyperparameters to tune")));
        }
        let mut tune_grid = TuneGrid::default_for(kind);
        let mut varied = Vec::new();
        for (key, values) in &grid {
            varied.push(tune_grid.vary(kind, key, values).or_raise()?);
        }
        for (key, _) in &options {
            let Some(key) = OptionKey::parse(key) else { continue };
            if varied.contains(&key) {
                return Err(invalid(format!(
                    "`{key}` is both an option and on the grid: give one of them"
                )));
            }
            tune_grid.fix(key);
        }
        let candidates = tune_grid.candidates(&params.training().method);
        let inner = demos.iter().map(|d| d.get().inner.clone()).collect();
        let arguments = TuneArguments {
            demos,
            method,
            reference: reference.unbind(),
            aligned,
            derivatives,
            band,
            options,
            grid,
        };
        Ok(Self { arguments, demos: inner, params, grid: tune_grid, candidates })
    }

    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(Py<PyAny>, TuneArgs)> {
        let py = slf.py();
        let a = &slf.get().arguments;
        let cls = slf.get_type().into_any().unbind();
        let demos = a.demos.iter().map(|d| d.clone_ref(py)).collect();
        let args = (
            demos,
            a.method.clone(),
            a.reference.clone_ref(py),
            a.aligned,
            a.derivatives.clone(),
            a.band,
            a.options.clone(),
            a.grid.clone(),
        );
        Ok((cls, args))
    }

    /// How many first-round tasks (folds, one per demonstration) there are.
    fn fold_tasks(&self) -> usize {
        self.demos.len()
    }

    /// How many second-round tasks (candidates of the grid) there are.
    fn candidate_tasks(&self) -> usize {
        self.candidates.len()
    }

    /// First-round task `i`: fold `i`'s training demonstrations, aligned, as bytes.
    fn align_fold<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyBytes>> {
        let fold =
            py.detach(|| LeaveOneOut::align_fold(&self.params, &self.demos, i)).or_raise()?;
        Ok(PyBytes::new(py, &crate::pickles::encode(crate::pickles::FOLD_TAG, &fold)?))
    }

    /// Second-round task `c`: candidate `c` scored on every fold (`folds`: every
    /// first-round result, in order), as bytes.
    fn score_candidate<'py>(
        &self,
        py: Python<'py>,
        folds: Vec<Vec<u8>>,
        c: usize,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let Some(method) = self.candidates.get(c) else {
            return Err(invalid(format!(
                "candidate {c}: the grid has {} candidates",
                self.candidates.len()
            )));
        };
        let folds = self.folds_of(&folds)?;
        let score = py
            .detach(|| folds.score_candidate(&self.params, method, Limits::default()))
            .or_raise()?;
        Ok(PyBytes::new(py, &crate::pickles::encode(crate::pickles::CANDIDATE_TAG, &score)?))
    }

    /// The report (the JSON text of `forcegen tune --json`) from every task's result, each
    /// round in task order.
    fn assemble(&self, folds: Vec<Vec<u8>>, scores: Vec<Vec<u8>>) -> PyResult<String> {
        if scores.len() != self.candidates.len() {
            return Err(invalid(format!(
                "the grid has {} candidates, {} results were given",
                self.candidates.len(),
                scores.len()
            )));
        }
        let scores = scores
            .iter()
            .zip(&self.candidates)
            .enumerate()
            .map(|(c, (b, method))| {
                let score: CandidateScore = crate::pickles::decode(
                    crate::pickles::CANDIDATE_TAG,
                    "tune candidate score",
                    b,
                )?;
                if &score.method != method {
                    return Err(invalid(format!("result {c} is not candidate {c}'s")));
                }
                Ok(score)
            })
            .collect::<PyResult<Vec<_>>>()?;
        report_text(&self.folds_of(&folds)?.report(scores).or_raise()?)
    }

    /// The whole tune on this process's threads: the JSON text of `forcegen tune --json`.
    fn run_local(&self, py: Python<'_>) -> PyResult<String> {
        let report = py
            .detach(|| {
                forcegen::generalize::tune(&self.params, &self.demos, &self.grid, Limits::default())
            })
            .or_raise()?;
        report_text(&report)
    }
}
