//! The simulated plant behind `forcegen.plant`: the standard demonstrations, open-loop
//! execution of a force profile, the oracle and the medium's force.

use std::path::PathBuf;

use forcegen::motion::Trajectory;
use forcegen::plant::{
    AXIS_N, AXIS_P, ActuatorForces, DemonstratorParams, ExecOptions, Medium, Plant, PlantParams,
    Recording, demo_seed, standard_demonstrations,
};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::arrays::{Input, columns_out, vector_out};
use crate::errors::{OrRaise, invalid};
use crate::policy::{PyDemonstration, PyTrajectory};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRecording>()?;
    m.add_function(wrap_pyfunction!(plant_demonstrate, m)?)?;
    m.add_function(wrap_pyfunction!(plant_execute, m)?)?;
    m.add_function(wrap_pyfunction!(plant_oracle, m)?)?;
    m.add_function(wrap_pyfunction!(plant_medium_force, m)?)?;
    m.add("PLANT_DT", PlantParams::default().device.dt)?;
    m.add("EXECUTION_SEED_BASE", forcegen::plant::EXECUTION_SEED_BASE)?;
    Ok(())
}

fn plant() -> PyResult<Plant> {
    Plant::new(PlantParams::default()).or_raise()
}

/// A 1 kHz log of the plant: what the sensors measured and the ground truth.
#[pyclass(module = "forcegen._forcegen", name = "Recording", frozen)]
struct PyRecording {
    rec: Recording,
}

fn pair<'py>(py: Python<'py>, ch: &[Vec<f64>; 2]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    columns_out(py, ch)
}

#[pymethods]
impl PyRecording {
    /// Sample times (s), shape (n,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vector_out(py, self.rec.t.clone())
    }
    /// Measured positions (encoders), shape (n, 2): columns n, p.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.measured.x)
    }
    /// Measured velocities, shape (n, 2).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.measured.v)
    }
    /// Measured actor forces (JR3), shape (n, 2).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.measured.f_a)
    }
    /// True positions, shape (n, 2).
    #[getter]
    fn true_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.truth.x)
    }
    /// True velocities, shape (n, 2).
    #[getter]
    fn true_v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.truth.v)
    }
    /// True actor forces after saturation, shape (n, 2).
    #[getter]
    fn true_f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.truth.f_a)
    }
    /// Medium forces at the start of each step, shape (n, 2).
    #[getter]
    fn f_env<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pair(py, &self.rec.truth.f_env)
    }
    /// Axis names of the columns.
    #[getter]
    fn axes(&self) -> Vec<String> {
        vec!["n".into(), "p".into()]
    }
    fn __len__(&self) -> usize {
        self.rec.len()
    }
    fn __repr__(&self) -> String {
        format!("Recording(samples={})", self.rec.len())
    }
    /// The measured channels as a demonstration (axes n, p; accelerations the
    /// Savitzky–Golay derivative of the measured velocities).
    fn to_demonstration(&self) -> PyResult<PyDemonstration> {
        Ok(PyDemonstration { inner: self.rec.to_demonstration().or_raise()? })
    }
    /// Writes the measured channels as the CLI does (`t,x_n,x_p,v_n,v_p,f_n,f_p`).
    fn write_csv(&self, path: PathBuf) -> PyResult<()> {
        self.rec.to_csv_table().write(&path).or_raise()
    }
}

/// Simulates standard demonstration `demo` (1, 2 or 3).
#[pyfunction]
#[pyo3(signature = (demo, ideal_sensors, seed))]
fn plant_demonstrate(
    py: Python<'_>,
    demo: u32,
    ideal_sensors: bool,
    seed: Option<u64>,
) -> PyResult<PyRecording> {
    let specs = standard_demonstrations();
    let spec = specs
        .iter()
        .find(|s| s.index == demo)
        .ok_or_else(|| invalid(format!("invalid parameter `demo` = {demo}: 1, 2 or 3")))?;
    let seed = seed.unwrap_or_else(|| demo_seed(spec.index, 0));
    let plant = plant()?;
    let rec = py
        .detach(|| {
            plant.demonstrate_with(spec, &DemonstratorParams::default(), seed, ideal_sensors)
        })
        .or_raise()?;
    Ok(PyRecording { rec })
}

/// Applies a force profile (n × 2, columns n and p, at the plant's 1 ms) open loop.
#[pyfunction]
#[pyo3(signature = (forces, ideal_sensors, seed, substeps))]
fn plant_execute(
    py: Python<'_>,
    forces: &Bound<'_, PyAny>,
    ideal_sensors: bool,
    seed: u64,
    substeps: u32,
) -> PyResult<PyRecording> {
    let input = Input::new(forces, "forces")?;
    let (data, n, c) = input.matrix()?;
    if c != 2 {
        return Err(invalid(format!(
            "`forces` must have 2 columns (f_n, f_p), not {c} (shape ({n}, {c}))"
        )));
    }
    let f = [
        data.iter().step_by(2).copied().collect(),
        data.iter().skip(1).step_by(2).copied().collect(),
    ];
    let plant = plant()?;
    let profile = ActuatorForces::new(plant.params().device.dt, f).or_raise()?;
    let opts = ExecOptions { seed, ideal_sensors, substeps };
    let rec = py.detach(|| plant.execute(&profile, &opts)).or_raise()?;
    Ok(PyRecording { rec })
}

/// The oracle force profile (n × 2) along a desired trajectory with axes n and p.
#[pyfunction]
#[pyo3(signature = (desired, kind))]
fn plant_oracle<'py>(
    py: Python<'py>,
    desired: &Bound<'py, PyAny>,
    kind: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let traj: Trajectory = if let Ok(t) = desired.cast::<PyTrajectory>() {
        t.get().inner.clone()
    } else if let Ok(d) = desired.cast::<PyDemonstration>() {
        d.get().inner.trajectory().clone()
    } else {
        return Err(invalid(
            "`desired` must be a forcegen.Trajectory or forcegen.Demonstration (axes n and p)",
        ));
    };
    let plant = plant()?;
    let profile = match kind {
        "discrete" => py.detach(|| plant.oracle_discrete(&traj)),
        "continuous" => py.detach(|| plant.oracle_continuous(&traj)),
        other => {
            return Err(invalid(format!(
                "invalid parameter `kind` = {other:?}: \"discrete\" or \"continuous\""
            )));
        }
    }
    .or_raise()?;
    columns_out(py, &profile.f)
}

/// The medium's force (n × 2) at states `x`, `v` (n × 2 each, columns n and p).
#[pyfunction]
fn plant_medium_force<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (ix, iv) = (Input::new(x, "x")?, Input::new(v, "v")?);
    let (xs, n, cx) = ix.matrix()?;
    let (vs, m, cv) = iv.matrix()?;
    if cx != 2 || cv != 2 || n != m {
        return Err(invalid(format!(
            "`x` and `v` must both be n × 2 (columns n, p): shapes ({n}, {cx}) and ({m}, {cv})"
        )));
    }
    if let Some(k) = xs.iter().chain(vs).position(|v| !v.is_finite()) {
        let (which, k) = if k < xs.len() { ("x", k) } else { ("v", k - xs.len()) };
        return Err(invalid(format!(
            "non-finite value in `{which}` at row {}, column {}",
            k / 2,
            k % 2
        )));
    }
    let plant = plant()?;
    let mut f = [Vec::with_capacity(n), Vec::with_capacity(n)];
    for k in 0..n {
        let fe = plant.medium().force([xs[2 * k], xs[2 * k + 1]], [vs[2 * k], vs[2 * k + 1]]);
        f[AXIS_N].push(fe[AXIS_N]);
        f[AXIS_P].push(fe[AXIS_P]);
    }
    columns_out(py, &f)
}
