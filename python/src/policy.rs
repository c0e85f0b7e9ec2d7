//! Trajectories, demonstrations and task policies: `forcegen.Trajectory`,
//! `forcegen.Demonstration`, `read_demonstration`, `read_trajectory`, `fit_policy`,
//! `forcegen.Policy` and `load_policy`. Model files are the CLI's (`forcegen fit`,
//! `forcegen predict`), byte for byte.

use std::path::PathBuf;

use forcegen::align::Reference;
use forcegen::generalize::{
    AlignmentChoice, CheckedPolicyParams, ForceLimit, Limits, Method, OutsideData, PolicyParams,
    StepState, TaskPolicy,
};
use forcegen::motion::{
    self, Demonstration, DerivativeMode, SavitzkyGolay, Trajectory, WriteOptions,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyDictMethods, PyTuple};

use crate::arrays::{Input, columns_out, optional, vector_out};
use crate::errors::{OrRaise, invalid};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyDemonstration>()?;
    m.add_class::<PyPolicy>()?;
    m.add_function(wrap_pyfunction!(fit_policy, m)?)?;
    m.add_function(wrap_pyfunction!(load_policy, m)?)?;
    Ok(())
}

pub(crate) fn derivative_mode(s: &str) -> PyResult<DerivativeMode> {
    s.parse().map_err(|e: String| invalid(format!("invalid parameter `derivatives`: {e}")))
}

pub(crate) fn savgol(window: f64, order: usize) -> SavitzkyGolay {
    SavitzkyGolay { window, order }
}

/// A trajectory from arrays: `t` (n), `x` (n or n × A), optional `v` and `a` of x's
/// shape. Without `v` and `a`, both are Savitzky–Golay derivatives of `x`; with `v` only,
/// `a` is the derivative of `v` (as a CSV without `a_` columns is read).
fn trajectory_of(
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    a: Option<&Bound<'_, PyAny>>,
    axes: Option<Vec<String>>,
    sg: &SavitzkyGolay,
) -> PyResult<Trajectory> {
    let t = Input::new(t, "t")?.vector()?.to_vec();
    let n = t.len();
    let x = Input::new(x, "x")?.columns(Some(n))?;
    let axes = match axes {
        Some(axes) => axes,
        None => (0..x.len()).map(|i| i.to_string()).collect(),
    };
    if axes.len() != x.len() {
        return Err(invalid(format!(
            "{} axis names given for the {} columns of `x`",
            axes.len(),
            x.len()
        )));
    }
    let v = optional(v, "v")?.map(|v| v.columns(Some(n))).transpose()?;
    let a = optional(a, "a")?.map(|a| a.columns(Some(n))).transpose()?;
    match (v, a) {
        (None, None) => Trajectory::from_positions(axes, t, x, sg).or_raise(),
        (Some(v), Some(a)) => Trajectory::new(axes, t, x, v, a).or_raise(),
        (Some(v), None) => {
            let dt = motion::check_uniform_time(&t).or_raise()?;
            let a = v.iter().map(|vi| sg.derivative(vi, dt, 1)).collect::<Result<Vec<_>, _>>();
            Trajectory::new(axes, t, x, v, a.or_raise()?).or_raise()
        }
        (None, Some(_)) => Err(invalid(
            "`a` was given without `v`: give both, `v` alone (then `a` is its derivative), or \
             neither (both are derivatives of `x`)",
        )),
    }
}

/// The channels of a trajectory as arrays.
fn trajectory_arrays<'py>(
    py: Python<'py>,
    traj: &Trajectory,
    channel: char,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols: Vec<Vec<f64>> = (0..traj.axes().len())
        .map(|i| match channel {
            'x' => traj.position(i).to_vec(),
            'v' => traj.velocity(i).to_vec(),
            _ => traj.acceleration(i).to_vec(),
        })
        .collect();
    columns_out(py, &cols)
}

/// The Python class `$name` (the pyclass `$class`) of a `$inner` whose kinematics
/// `$kinematics(&inner)` gives, pickled through `$to_bytes` and `$from_bytes` (see
/// [`crate::pickles`]): the getters of the kinematics (`axes`, `t`, `x`, `v`, `a`, `dt`),
/// `len`, `repr` and pickling, shared by `Trajectory` and `Demonstration`, with `$own`,
/// the class's own methods.
macro_rules! kinematic_class {
    (
        $(#[$meta:meta])*
        $class:ident = $name:literal, $inner:ty, kinematics $kinematics:expr,
        bytes $to_bytes:path, $from_bytes:path;
        $($own:tt)*
    ) => {
        $(#[$meta])*
        #[pyclass(module = "forcegen._forcegen", name = $name, frozen)]
        pub(crate) struct $class {
            pub(crate) inner: $inner,
        }

        impl $class {
            /// The kinematics of the value.
            fn kinematics(&self) -> &Trajectory {
                $kinematics(&self.inner)
            }
        }

        #[pymethods]
        impl $class {
            $($own)*

            /// Axis names, in column order.
            #[getter]
            fn axes(&self) -> Vec<String> {
                self.kinematics().axes().to_vec()
            }
            /// Sample times (s), shape (n,).
            #[getter]
            fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                vector_out(py, self.kinematics().t().to_vec())
            }
            /// Positions, shape (n, A).
            #[getter]
            fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                trajectory_arrays(py, self.kinematics(), 'x')
            }
            /// Velocities, shape (n, A).
            #[getter]
            fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                trajectory_arrays(py, self.kinematics(), 'v')
            }
            /// Accelerations, shape (n, A).
            #[getter]
            fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                trajectory_arrays(py, self.kinematics(), 'a')
            }
            /// Mean sample step (s).
            #[getter]
            fn dt(&self) -> f64 {
                self.kinematics().dt()
            }
            fn __len__(&self) -> usize {
                self.kinematics().len()
            }
            fn __repr__(&self) -> String {
                let k = self.kinematics();
                format!(concat!($name, "(axes={:?}, samples={}, dt={})"), k.axes(), k.len(), k.dt())
            }
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                crate::pickles::reduce(slf.as_any(), &$to_bytes(&slf.get().inner)?)
            }
            #[staticmethod]
            fn _from_bytes(data: &[u8]) -> PyResult<Self> {
                Ok(Self { inner: $from_bytes(data)? })
            }
        }
    };
}

kinematic_class! {
    /// Positions, velocities and accelerations of named axes at uniformly spaced times.
    PyTrajectory = "Trajectory", Trajectory, kinematics std::convert::identity,
    bytes crate::pickles::trajectory_bytes, crate::pickles::trajectory_from_bytes;

    #[new]
    #[pyo3(signature = (t, x, *, v=None, a=None, axes=None, savgol_window=0.051, savgol_order=3))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        v: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        axes: Option<Vec<String>>,
        savgol_window: f64,
        savgol_order: usize,
    ) -> PyResult<Self> {
        let inner = trajectory_of(t, x, v, a, axes, &savgol(savgol_window, savgol_order))?;
        Ok(Self { inner })
    }

    /// Writes the trajectory as CSV (`t, x_<axis>…, v_<axis>…, a_<axis>…`), atomically.
    fn write_csv(&self, path: PathBuf) -> PyResult<()> {
        motion::trajectory_table(&self.inner, &WriteOptions::default()).write(&path).or_raise()
    }
}

kinematic_class! {
    /// A trajectory with the force measured on each axis at each sample.
    PyDemonstration = "Demonstration", Demonstration, kinematics Demonstration::trajectory,
    bytes crate::pickles::demonstration_bytes, crate::pickles::demonstration_from_bytes;

    #[new]
    #[pyo3(signature = (t, x, f, *, v=None, a=None, axes=None, savgol_window=0.051, savgol_order=3))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        t: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        f: &Bound<'_, PyAny>,
        v: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        axes: Option<Vec<String>>,
        savgol_window: f64,
        savgol_order: usize,
    ) -> PyResult<Self> {
        let traj = trajectory_of(t, x, v, a, axes, &savgol(savgol_window, savgol_order))?;
        let f = Input::new(f, "f")?.columns(Some(traj.len()))?;
        Ok(Self { inner: Demonstration::new(traj, f).or_raise()? })
    }

    /// The kinematics.
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory { inner: self.inner.trajectory().clone() }
    }
    /// Forces (N), shape (n, A).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cols: Vec<Vec<f64>> =
            (0..self.inner.axes().len()).map(|i| self.inner.force(i).to_vec()).collect();
        columns_out(py, &cols)
    }
    /// Writes the demonstration as CSV (`t, x_…, v_…, a_…, f_…`), atomically.
    fn write_csv(&self, path: PathBuf) -> PyResult<()> {
        motion::write_demonstration(&path, &self.inner, &WriteOptions::default()).or_raise()
    }
}

/// The checked parameters of a fit (or a tune) of `count` demonstrations: `method`, the
/// alignment reference (an index, 0-based, or a name, as the command line reads its
/// `--reference`), whether the demonstrations are given aligned, the derivatives, the
/// band and the `(key, value)` options of `PolicyParams::set`.
pub(crate) fn checked_params(
    count: usize,
    method: &str,
    reference: &Bound<'_, PyAny>,
    aligned: bool,
    derivatives: &str,
    band: Option<i64>,
    options: &[(String, String)],
) -> PyResult<CheckedPolicyParams> {
    let method: Method = method.parse().or_raise()?;
    let band = crate::dtw::band_of(band)?;
    let spec = match reference.extract::<i64>() {
        Ok(k) => k.to_string(),
        Err(_) => reference.extract::<String>().unwrap_or_else(|_| reference.to_string()),
    };
    let reference = Reference::parse(&spec, count, 0, None)
        .map_err(|e| invalid(format!("invalid parameter `reference` = {reference}: {e}")))?;
    let alignment = AlignmentChoice::from_flags(aligned, reference, band).or_raise()?;
    let mode = derivative_mode(derivatives)?;
    let mut params = PolicyParams::new(method).derivatives(mode);
    for (k, v) in options {
        params.set(k, v).or_raise()?;
    }
    params.alignment(alignment).check().or_raise()
}

/// Fits a task policy; `options` are `(key, value)` pairs of `PolicyParams::set` (the
/// CLI's `--set`). Returns the policy and the data warnings of the demonstrations.
#[pyfunction]
#[pyo3(signature = (demos, method, reference, aligned, derivatives, band, options))]
#[allow(clippy::too_many_arguments)]
fn fit_policy(
    py: Python<'_>,
    demos: Vec<PyRef<'_, PyDemonstration>>,
    method: &str,
    reference: &Bound<'_, PyAny>,
    aligned: bool,
    derivatives: &str,
    band: Option<i64>,
    options: Vec<(String, String)>,
) -> PyResult<(PyPolicy, Vec<String>)> {
    let params =
        checked_params(demos.len(), method, reference, aligned, derivatives, band, &options)?;
    let demos: Vec<Demonstration> = demos.iter().map(|d| d.inner.clone()).collect();
    let (fitted, warnings) = py.detach(|| {
        let mut warnings = Vec::new();
        // Python refuses nothing: the warnings go back with the policy.
        let fitted = forcegen::generalize::fit_policy(&params, &demos, Default::default(), |w| {
            warnings = w.iter().map(ToString::to_string).collect()
        });
        (fitted.map(|f| f.policy), warnings)
    });
    Ok((PyPolicy::new(fitted.or_raise()?), warnings))
}

/// Loads a model file written by `Policy.save` or `forcegen fit`.
#[pyfunction]
fn load_policy(py: Python<'_>, path: PathBuf) -> PyResult<PyPolicy> {
    let policy = py.detach(|| TaskPolicy::load(&path)).or_raise()?;
    Ok(PyPolicy::new(policy))
}

/// A fitted task policy: one model per axis, the Eq. 14 layout, the demonstrated ranges
/// and the run-time limits; and, for `step`, the state of a control loop.
#[pyclass(module = "forcegen._forcegen", name = "Policy")]
pub(crate) struct PyPolicy {
    policy: TaskPolicy,
    state: StepState,
}

impl PyPolicy {
    fn new(policy: TaskPolicy) -> Self {
        let state = policy.step_state();
        Self { policy, state }
    }
}

/// The most axes `Policy.step_into` reads into its stack buffers.
const MAX_STEP_AXES: usize = 16;

/// One state channel of `Policy.step_into` (`name` in messages): a 1-D float64 array of
/// `out.len()` entries, copied element by element (no borrow, no allocation).
fn read_axes(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    let array = obj.cast::<PyArray1<f64>>().map_err(|_| not_a(obj, name, "float64"))?;
    if array.len() != out.len() {
        return Err(invalid(format!(
            "`{name}` has {} entries, the policy has {} axes",
            array.len(),
            out.len()
        )));
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = array.get_owned(i).ok_or_else(|| invalid(format!("`{name}`[{i}] cannot be read")))?;
    }
    Ok(())
}

/// An output array of `Policy.step_into` (`name` in messages): 1-D, `T` (numpy's `dtype`),
/// `n` entries, C-contiguous and writeable, borrowed for writing.
fn out_array<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
    n: usize,
) -> PyResult<numpy::PyReadwriteArray1<'py, T>> {
    let array = obj.cast::<PyArray1<T>>().map_err(|_| not_a(obj, name, dtype))?;
    if array.len() != n || !array.is_c_contiguous() {
        return Err(invalid(format!(
            "`{name}` must hold {n} contiguous entries (one per axis), it has shape {:?} and \
             strides {:?}",
            array.shape(),
            array.strides()
        )));
    }
    array.try_readwrite().map_err(|e| {
        invalid(format!("`{name}` cannot be written: {e} (read-only, or in use by another call)"))
    })
}

/// The error of an argument of `Policy.step_into` that is not a 1-D `dtype` array.
fn not_a(obj: &Bound<'_, PyAny>, name: &str, dtype: &str) -> PyErr {
    let got = match obj.cast::<numpy::PyUntypedArray>() {
        Ok(a) => format!("a {}-D array of dtype {}", a.ndim(), a.dtype()),
        Err(_) => obj.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string()),
    };
    invalid(format!(
        "`{name}` must be a 1-D numpy array of {dtype} (no conversion is made here), not {got}"
    ))
}

/// Per-axis values of a step as an array.
fn per_axis<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

/// The named tuple `forcegen.<name>` (defined by the Python package) of `items`.
fn named<'py, const N: usize>(
    py: Python<'py>,
    name: &str,
    items: [Bound<'py, PyAny>; N],
) -> PyResult<Bound<'py, PyAny>> {
    py.import("forcegen")?.getattr(name)?.call1(PyTuple::new(py, items)?)
}

#[pymethods]
impl PyPolicy {
    /// The force profile along a desired trajectory: `(t, force, distance, status)`.
    #[pyo3(signature = (t, x=None, v=None, a=None, *, axes=None))]
    fn force_profile<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: Option<&Bound<'py, PyAny>>,
        v: Option<&Bound<'py, PyAny>>,
        a: Option<&Bound<'py, PyAny>>,
        axes: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let owned;
        let desired: &Trajectory = if let Ok(traj) = t.cast::<PyTrajectory>() {
            if x.is_some() || v.is_some() || a.is_some() || axes.is_some() {
                return Err(invalid("give a Trajectory alone, or the arrays t, x[, v, a]"));
            }
            owned = traj.get().inner.clone();
            &owned
        } else if let Ok(demo) = t.cast::<PyDemonstration>() {
            if x.is_some() || v.is_some() || a.is_some() || axes.is_some() {
                return Err(invalid("give a Demonstration alone, or the arrays t, x[, v, a]"));
            }
            owned = demo.get().inner.trajectory().clone();
            &owned
        } else {
            let x = x.ok_or_else(|| invalid("`x` is required with the times `t`"))?;
            let axes = axes.unwrap_or_else(|| self.policy.axes().to_vec());
            owned = trajectory_of(t, x, v, a, Some(axes), &SavitzkyGolay::default())?;
            &owned
        };
        let policy = &self.policy;
        let profile = py.detach(|| policy.force_profile(desired)).or_raise()?;
        let n = profile.t.len();
        let na = profile.axes.len();
        let mut status = Vec::with_capacity(n * na);
        for k in 0..n {
            status.extend(profile.status.iter().map(|s| s[k].bits()));
        }
        let status = Array2::from_shape_vec((n, na), status)
            .map_err(|e| invalid(format!("statuses of {n} × {na}: {e}")))?
            .into_pyarray(py);
        let items: [Bound<'py, PyAny>; 5] = [
            vector_out(py, profile.t).into_any(),
            columns_out(py, &profile.force)?.into_any(),
            columns_out(py, &profile.distance)?.into_any(),
            status.into_any(),
            profile.axes.into_pyobject(py)?.into_any(),
        ];
        named(py, "ForceProfile", items)
    }

    /// One control-loop step at the measured state, as `forcegen predict` does per row.
    ///
    /// Parameters
    /// ----------
    /// x, v, a:
    ///     Position (m), velocity (m/s) and acceleration (m/s²) of every axis, 1-D
    ///     arrays of one entry per axis in the policy's axis order (lists and other
    ///     numeric dtypes are converted to float64).
    ///
    /// Returns
    /// -------
    /// A `StepOutput` `(force, model_force, distance, nearest, status)`, one entry per
    /// axis: the force to command (N, clamped to the limits, always finite), the
    /// model's force before the clamp (N), the distance to the demonstrated data
    /// (z-units), the index of the nearest point of the average demonstration, and the
    /// `STATUS_*` bits.
    ///
    /// The nearest-point cursor advances from the previous step (`reset` forgets it).
    ///
    /// Raises
    /// ------
    /// InvalidInput: an array of the wrong length or with a non-finite value.
    /// OutsideData: a query outside the data under strict limits.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (ix, iv, ia) = (Input::new(x, "x")?, Input::new(v, "v")?, Input::new(a, "a")?);
        let out = self.policy.step(ix.vector()?, iv.vector()?, ia.vector()?, &mut self.state);
        let out = out.or_raise()?;
        let items: [Bound<'py, PyAny>; 5] = [
            per_axis(py, out.iter().map(|o| o.force).collect()).into_any(),
            per_axis(py, out.iter().map(|o| o.model_force).collect()).into_any(),
            per_axis(py, out.iter().map(|o| o.distance).collect()).into_any(),
            per_axis(py, out.iter().map(|o| o.nearest as i64).collect()).into_any(),
            per_axis(py, out.iter().map(|o| o.status.bits()).collect()).into_any(),
        ];
        named(py, "StepOutput", items)
    }

    /// One control-loop step, as `step`, writing into arrays the caller owns: the form
    /// for a control loop, which allocates nothing (on a 2-axis policy it measured 0.5 to
    /// 1.4 µs more than the library's step, `step` 3 to 4 µs more; python/README.md).
    ///
    /// Parameters
    /// ----------
    /// x, v, a:
    ///     Position (m), velocity (m/s) and acceleration (m/s²) of every axis: 1-D
    ///     float64 numpy arrays of one entry per axis in the policy's axis order (any
    ///     strides; no conversion is made, so lists and other dtypes are refused).
    /// force_out:
    ///     A writeable 1-D float64 array of one entry per axis, C-contiguous: receives the
    ///     forces to command (N, clamped to the limits, always finite).
    /// status_out:
    ///     None, or a writeable 1-D uint8 array of one entry per axis, C-contiguous:
    ///     receives the `STATUS_*` bits of every axis.
    ///
    /// Returns
    /// -------
    /// The `STATUS_*` bits of all axes or-ed together (0: every force can be trusted).
    ///
    /// The nearest-point cursor advances from the previous step, shared with `step`
    /// (`reset` forgets it). Nothing is written when an error is raised.
    ///
    /// Raises
    /// ------
    /// InvalidInput: an array of the wrong type, dtype, shape or length, an output that
    ///     is not writeable, or a non-finite state.
    /// OutsideData: a query outside the data under strict limits.
    #[pyo3(signature = (x, v, a, force_out, status_out=None))]
    fn step_into(
        &mut self,
        x: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        a: &Bound<'_, PyAny>,
        force_out: &Bound<'_, PyAny>,
        status_out: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u8> {
        let na = self.policy.axes().len();
        let mut state = [[0.0; MAX_STEP_AXES]; 3];
        if na > MAX_STEP_AXES {
            return Err(invalid(format!(
                "step_into takes policies of at most {MAX_STEP_AXES} axes, this one has {na}; \
                 use step"
            )));
        }
        for ((obj, name), buf) in [(x, "x"), (v, "v"), (a, "a")].into_iter().zip(&mut state) {
            read_axes(obj, name, &mut buf[..na])?;
        }
        let mut force_out = out_array::<f64>(force_out, "force_out", "float64", na)?;
        let mut status_out = status_out
            .filter(|s| !s.is_none())
            .map(|s| out_array::<u8>(s, "status_out", "uint8", na))
            .transpose()?;
        // Both outputs are in hand before the step, so an error writes nothing.
        let force = force_out.as_slice_mut().map_err(|e| invalid(format!("`force_out`: {e}")))?;
        let status = match status_out.as_mut() {
            Some(s) => Some(s.as_slice_mut().map_err(|e| invalid(format!("`status_out`: {e}")))?),
            None => None,
        };
        let [x, v, a] = &state;
        let out = self.policy.step(&x[..na], &v[..na], &a[..na], &mut self.state).or_raise()?;
        let mut all = 0;
        for (f, o) in force.iter_mut().zip(out) {
            *f = o.force;
            all |= o.status.bits();
        }
        if let Some(status) = status {
            for (s, o) in status.iter_mut().zip(out) {
                *s = o.status.bits();
            }
        }
        Ok(all)
    }

    /// Forgets the control loop's nearest-point cursors (after a jump of the motion).
    fn reset(&mut self) {
        self.state.reset();
    }

    /// Saves the model file (atomically).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let policy = &self.policy;
        py.detach(|| policy.save(&path)).or_raise()
    }

    /// The model file's bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.policy.to_bytes())
    }

    /// A policy from model file bytes.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self::new(TaskPolicy::from_bytes(data).or_raise()?))
    }

    /// Pickling goes through the model file bytes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let from_bytes = slf.get_type().getattr("from_bytes")?;
        let bytes = slf.borrow().to_bytes(py);
        PyTuple::new(py, [from_bytes, PyTuple::new(py, [bytes])?.into_any()])
    }

    /// Sets run-time limits, as `forcegen predict`'s flags: `clamp` (±N on every axis) or
    /// `force_margin` (fraction of each axis's demonstrated span), `distance_threshold`
    /// (z-units, in place of each axis's calibrated threshold) and `strict` (raise
    /// `OutsideData` instead of extrapolating).
    #[pyo3(signature = (*, clamp=None, force_margin=None, distance_threshold=None, strict=None))]
    fn set_limits(
        &mut self,
        clamp: Option<f64>,
        force_margin: Option<f64>,
        distance_threshold: Option<f64>,
        strict: Option<bool>,
    ) -> PyResult<()> {
        let mut limits: Limits = *self.policy.limits();
        match (clamp, force_margin) {
            (Some(_), Some(_)) => {
                return Err(invalid("give `clamp` or `force_margin`, not both"));
            }
            (Some(c), None) => limits.force = ForceLimit::Absolute(c),
            (None, Some(m)) => limits.force = ForceLimit::Margin(m),
            (None, None) => {}
        }
        if let Some(z) = distance_threshold {
            limits.distance_threshold = Some(z);
        }
        if let Some(s) = strict {
            limits.outside_data = if s { OutsideData::Error } else { OutsideData::Extrapolate };
        }
        self.policy.set_limits(limits).or_raise()
    }

    /// The run-time limits as a dict.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = self.policy.limits();
        let d = PyDict::new(py);
        match l.force {
            ForceLimit::Absolute(c) => {
                d.set_item("clamp", c)?;
                d.set_item("force_margin", py.None())?;
            }
            ForceLimit::Margin(m) => {
                d.set_item("clamp", py.None())?;
                d.set_item("force_margin", m)?;
            }
        }
        d.set_item("distance_threshold", l.distance_threshold)?;
        d.set_item("strict", l.outside_data == OutsideData::Error)?;
        Ok(d)
    }

    /// The method (`gwdl`, `dlwr`, `lwr`, `lwpr`, `lr`).
    #[getter]
    fn method(&self) -> String {
        self.policy.method().to_string()
    }
    /// Axis names, in order.
    #[getter]
    fn axes(&self) -> Vec<String> {
        self.policy.axes().to_vec()
    }
    /// Sample step of the training data (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.policy.dt()
    }
    /// Where the training velocities and accelerations came from.
    #[getter]
    fn derivatives(&self) -> String {
        self.policy.derivatives().to_string()
    }
    /// (K demonstrations, N aligned points).
    #[getter]
    fn training_size(&self) -> (usize, usize) {
        self.policy.training_size()
    }
    /// Per axis, (min, max) of the demonstrated forces, shape (A, 2).
    #[getter]
    fn force_ranges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.policy.force_ranges();
        crate::arrays::matrix_out(py, r.iter().flat_map(|&(lo, hi)| [lo, hi]).collect(), r.len(), 2)
    }
    /// The force interval of every axis under the current limits, shape (A, 2).
    #[getter]
    fn force_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let na = self.policy.axes().len();
        let mut out = Vec::with_capacity(2 * na);
        for i in 0..na {
            let (lo, hi) = self.policy.force_bounds(i).or_raise()?;
            out.extend([lo, hi]);
        }
        crate::arrays::matrix_out(py, out, na, 2)
    }
    fn __repr__(&self) -> String {
        let (k, n) = self.policy.training_size();
        format!(
            "Policy(method={:?}, axes={:?}, demonstrations={k}, points={n}, dt={})",
            self.policy.method().to_string(),
            self.policy.axes(),
            self.policy.dt()
        )
    }
}
