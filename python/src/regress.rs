//! The fitted models behind `forcegen.LinearRegression`, `forcegen.LWR`,
//! `forcegen.LWPR` and `forcegen.RFWR` (the scikit-learn-style estimators of the Python
//! package, which keep the hyperparameters and call these).

use forcegen::regress::faer::MatRef;
use forcegen::regress::{
    Centres, Dataset, Fit, FitOrder, LinearModel, LrParams, LwprModel, LwprParams, LwrModel,
    LwrParams, ParamGuard, Predict, RfwrModel, RfwrParams,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyDictMethods, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::arrays::{Input, vector_out};
use crate::errors::{ModelFileError, OrRaise, invalid};

/// Predictions and, per row, whether a receptive field supports it.
type PredictionsWithSupport<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>);
/// Predictions and, when asked for, their confidence bounds.
type PredictionsWithConfidence<'py> =
    (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeLinear>()?;
    m.add_class::<NativeLwr>()?;
    m.add_class::<NativeLwpr>()?;
    m.add_class::<NativeRfwr>()?;
    m.add_function(wrap_pyfunction!(lwr_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(lwpr_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(rfwr_defaults, m)?)?;
    Ok(())
}

/// `X` as an n × p matrix read in place.
fn inputs<'a>(x: &'a Input<'_>) -> PyResult<MatRef<'a, f64>> {
    let (data, n, p) = x.matrix()?;
    Ok(MatRef::from_row_major_slice(data, n, p))
}

/// The training data `X` (n × p) and `y` (n) of a fit.
fn with_dataset<T>(
    x: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    f: impl FnOnce(&Dataset<'_>) -> PyResult<T>,
) -> PyResult<T> {
    let (ix, iy) = (Input::new(x, "X")?, Input::new(y, "y")?);
    let x = inputs(&ix)?;
    let y = iy.vector()?;
    let data = Dataset::new(x, y).or_raise()?;
    f(&data)
}

/// The number of inputs of a query matrix, checked against the model's.
fn query<'a>(x: &'a Input<'_>, p: usize) -> PyResult<MatRef<'a, f64>> {
    let m = inputs(x)?;
    if m.ncols() != p {
        return Err(invalid(format!(
            "`X` has {} features (columns), the model was fitted on {p}",
            m.ncols()
        )));
    }
    Ok(m)
}

/// The first bytes of a pickled regressor: a tag, then the format's version and the
/// model's kind, then the model in postcard (the library's model file encoding).
const PICKLE_TAG: &[u8; 4] = b"FGRG";
/// The version of the pickled regressors' bytes; a change of the layout bumps it.
const PICKLE_VERSION: u8 = 1;

/// A fitted model's pickle bytes (see [`PICKLE_TAG`]).
fn model_bytes<'py, T: Serialize>(
    py: Python<'py>,
    kind: u8,
    model: &T,
) -> PyResult<Bound<'py, PyBytes>> {
    let mut out = PICKLE_TAG.to_vec();
    out.extend([PICKLE_VERSION, kind]);
    let out = postcard::to_extend(model, out)
        .map_err(|e| invalid(format!("the model cannot be encoded: {e}")))?;
    Ok(PyBytes::new(py, &out))
}

/// A fitted model from its pickle bytes, checked (tag, version, kind, then the model's
/// own validation on decoding).
fn model_from_bytes<T: DeserializeOwned>(kind: u8, what: &str, data: &[u8]) -> PyResult<T> {
    let Some(body) = data.strip_prefix(PICKLE_TAG.as_slice()) else {
        return Err(ModelFileError::new_err(format!(
            "not a pickled forcegen {what}: the bytes do not start with {PICKLE_TAG:?}"
        )));
    };
    match body {
        [PICKLE_VERSION, k, model @ ..] if *k == kind => postcard::from_bytes(model)
            .map_err(|e| ModelFileError::new_err(format!("a pickled forcegen {what}: {e}"))),
        [PICKLE_VERSION, k, ..] => Err(ModelFileError::new_err(format!(
            "the bytes hold a model of kind {k}, not a {what} (kind {kind})"
        ))),
        [v, ..] => Err(ModelFileError::new_err(format!(
            "a pickled forcegen {what} of format version {v}; this build reads version \
             {PICKLE_VERSION}"
        ))),
        [] => Err(ModelFileError::new_err(format!("a pickled forcegen {what}: no data"))),
    }
}

/// `(cls.from_bytes, (bytes,))`, what `pickle` calls to rebuild a model.
fn reduce<'py>(
    cls: Bound<'py, pyo3::types::PyType>,
    bytes: Bound<'py, PyBytes>,
) -> PyResult<Bound<'py, PyTuple>> {
    let py = cls.py();
    let args = PyTuple::new(py, [bytes])?;
    PyTuple::new(py, [cls.getattr("from_bytes")?, args.into_any()])
}

/// A fitted linear model (LR, Eqs. 2–4).
#[pyclass(module = "forcegen._forcegen", name = "_LinearModel", frozen)]
struct NativeLinear {
    model: LinearModel,
}

#[pymethods]
impl NativeLinear {
    /// Fits ordinary least squares with an intercept.
    #[staticmethod]
    fn fit(py: Python<'_>, x: &Bound<'_, PyAny>, y: &Bound<'_, PyAny>) -> PyResult<Self> {
        with_dataset(x, y, |data| {
            let model = py.detach(|| LrParams::default().fit(data)).or_raise()?;
            Ok(Self { model })
        })
    }

    /// Predictions for every row of `X`.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ix = Input::new(x, "X")?;
        let q = query(&ix, self.model.n_inputs())?;
        let y = py.detach(|| self.model.predict_batch(q)).or_raise()?;
        Ok(vector_out(py, y))
    }

    /// The slopes (one per input).
    #[getter]
    fn coef<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.model.slopes().to_vec())
    }

    /// The intercept.
    #[getter]
    fn intercept(&self) -> f64 {
        self.model.intercept()
    }

    /// The pickle bytes (versioned, see `from_bytes`).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        model_bytes(py, 0, &self.model)
    }

    /// A model from `to_bytes`; anything else raises `ModelFileError`.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self { model: model_from_bytes(0, "LinearRegression", data)? })
    }

    /// Pickling goes through `to_bytes`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let bytes = slf.borrow().to_bytes(slf.py())?;
        reduce(slf.get_type(), bytes)
    }
}

/// The LWR defaults, as a dict, for the Python estimator's signature test.
#[pyfunction]
fn lwr_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = LwrParams::default().check().or_raise()?;
    let d = PyDict::new(py);
    d.set_item("fields", p.fields())?;
    d.set_item("bandwidth", p.bandwidth())?;
    d.set_item("ridge", p.ridge())?;
    let Centres::KMeansPlusPlus { seed } = p.centres() else {
        return Err(invalid("the default LWR centres are not k-means++"));
    };
    d.set_item("seed", *seed)?;
    d.set_item("odd", p.odd())?;
    Ok(d)
}

/// A fitted LWR model (Eq. 6).
#[pyclass(module = "forcegen._forcegen", name = "_LwrModel", frozen)]
struct NativeLwr {
    model: LwrModel,
}

#[pymethods]
impl NativeLwr {
    /// Fits LWR with these hyperparameters; `centres`, when given, are the receptive
    /// fields' centres in input units (m × p) instead of k-means++.
    #[staticmethod]
    #[pyo3(signature = (x, y, fields, bandwidth, ridge, seed, odd, centres=None))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        fields: usize,
        bandwidth: f64,
        ridge: f64,
        seed: u64,
        odd: bool,
        centres: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let centres = match crate::arrays::optional(centres, "centres")? {
            None => Centres::KMeansPlusPlus { seed },
            Some(c) => {
                let (data, m, p) = c.matrix()?;
                Centres::Explicit {
                    raw: data.chunks_exact(p.max(1)).take(m).map(<[f64]>::to_vec).collect(),
                }
            }
        };
        let params = LwrParams::default()
            .fields(fields)
            .bandwidth(bandwidth)
            .ridge(ridge)
            .centres(centres)
            .odd(odd)
            .check()
            .or_raise()?;
        with_dataset(x, y, |data| {
            let model = py.detach(|| params.fit(data)).or_raise()?;
            Ok(Self { model })
        })
    }

    /// Predictions for every row of `X`, and whether a receptive field supports each.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<PredictionsWithSupport<'py>> {
        let ix = Input::new(x, "X")?;
        let q = query(&ix, self.model.n_inputs())?;
        forcegen::regress::check_matrix("inputs", q).or_raise()?;
        let (values, supported): (Vec<f64>, Vec<bool>) = py.detach(|| {
            let mut row = vec![0.0; q.ncols()];
            (0..q.nrows())
                .map(|i| {
                    for (j, r) in row.iter_mut().enumerate() {
                        *r = q[(i, j)];
                    }
                    let e = self.model.evaluate(&row);
                    (e.value, e.supported)
                })
                .unzip()
        });
        Ok((vector_out(py, values), PyArray1::from_vec(py, supported)))
    }

    /// Receptive fields in the model (those left out of the fit excluded).
    #[getter]
    fn n_receptive_fields(&self) -> usize {
        self.model.n_receptive_fields()
    }

    /// The pickle bytes (versioned, see `from_bytes`).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        model_bytes(py, 1, &self.model)
    }

    /// A model from `to_bytes`; anything else raises `ModelFileError`.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self { model: model_from_bytes(1, "LWR", data)? })
    }

    /// Pickling goes through `to_bytes`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let bytes = slf.borrow().to_bytes(slf.py())?;
        reduce(slf.get_type(), bytes)
    }
}

/// The LWPR defaults, as a dict, for the Python estimator's signature test.
#[pyfunction]
fn lwpr_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = LwprParams::default().check().or_raise()?;
    let d = PyDict::new(py);
    d.set_item("init_d", p.init_d())?;
    d.set_item("init_alpha", p.init_alpha())?;
    d.set_item("w_gen", p.w_gen())?;
    d.set_item("w_prune", p.w_prune())?;
    d.set_item("penalty", p.penalty())?;
    d.set_item("diag_only", p.diag_only())?;
    d.set_item("update_d", p.update_d())?;
    d.set_item("meta", p.meta())?;
    d.set_item("meta_rate", p.meta_rate())?;
    d.set_item("init_lambda", p.init_lambda())?;
    d.set_item("final_lambda", p.final_lambda())?;
    d.set_item("tau_lambda", p.tau_lambda())?;
    d.set_item("init_s2", p.init_s2())?;
    d.set_item("add_threshold", p.add_threshold())?;
    d.set_item("cutoff", p.cutoff())?;
    d.set_item("max_fields", p.max_fields())?;
    d.set_item("epochs", p.epochs())?;
    match p.order() {
        FitOrder::File => {
            d.set_item("shuffle", false)?;
            d.set_item("seed", 0)?;
        }
        FitOrder::Shuffled { seed, .. } => {
            d.set_item("shuffle", true)?;
            d.set_item("seed", seed)?;
        }
    }
    Ok(d)
}

/// The hyperparameter `key` of a dict of keyword hyperparameters (see [`lwpr_params`]),
/// extracted as a `T`.
fn param_item<'py, T: for<'a> FromPyObject<'a, 'py>>(
    p: &Bound<'py, PyDict>,
    method: &str,
    key: &str,
) -> PyResult<T> {
    let v =
        p.get_item(key)?.ok_or_else(|| invalid(format!("missing {method} parameter `{key}`")))?;
    v.extract::<T>().map_err(|_| {
        invalid(format!("invalid parameter `{key}` = {v}: not a {}", std::any::type_name::<T>()))
    })
}

/// `norm_in` of a dict of keyword hyperparameters: absent or None (empty: all 1), a
/// number (for every input) or a sequence of numbers (one per input).
fn norm_in_item(p: &Bound<'_, PyDict>) -> PyResult<Vec<f64>> {
    Ok(match p.get_item("norm_in")? {
        None => Vec::new(),
        Some(v) if v.is_none() => Vec::new(),
        Some(v) => match v.extract::<f64>() {
            Ok(x) => vec![x],
            Err(_) => v.extract::<Vec<f64>>().map_err(|_| {
                invalid(format!(
                    "invalid parameter `norm_in` = {v}: a number or a sequence of numbers"
                ))
            })?,
        },
    })
}

/// The row order of a fit from the keyword hyperparameters `shuffle` and `seed`.
fn order_items(p: &Bound<'_, PyDict>, method: &str) -> PyResult<FitOrder> {
    Ok(if param_item::<bool>(p, method, "shuffle")? {
        FitOrder::Shuffled { seed: param_item(p, method, "seed")?, stream: 0 }
    } else {
        FitOrder::File
    })
}

/// LWPR parameters from the Python estimator's keyword hyperparameters (a dict with
/// every key of [`lwpr_defaults`], and `norm_in`: None, a number or a sequence).
fn lwpr_params(p: &Bound<'_, PyDict>) -> PyResult<LwprParams> {
    const M: &str = "LWPR";
    Ok(LwprParams::default()
        .init_d(param_item(p, M, "init_d")?)
        .init_alpha(param_item(p, M, "init_alpha")?)
        .w_gen(param_item(p, M, "w_gen")?)
        .w_prune(param_item(p, M, "w_prune")?)
        .penalty(param_item(p, M, "penalty")?)
        .diag_only(param_item(p, M, "diag_only")?)
        .update_d(param_item(p, M, "update_d")?)
        .meta(param_item(p, M, "meta")?)
        .meta_rate(param_item(p, M, "meta_rate")?)
        .init_lambda(param_item(p, M, "init_lambda")?)
        .final_lambda(param_item(p, M, "final_lambda")?)
        .tau_lambda(param_item(p, M, "tau_lambda")?)
        .init_s2(param_item(p, M, "init_s2")?)
        .add_threshold(param_item(p, M, "add_threshold")?)
        .cutoff(param_item(p, M, "cutoff")?)
        .max_fields(param_item(p, M, "max_fields")?)
        .epochs(param_item(p, M, "epochs")?)
        .order(order_items(p, M)?)
        .norm_in(norm_in_item(p)?))
}

/// An LWPR model, trained in batches (`fit`, `train`) or one sample at a time (`update`).
#[pyclass(module = "forcegen._forcegen", name = "_LwprModel")]
struct NativeLwpr {
    model: LwprModel,
}

#[pymethods]
impl NativeLwpr {
    /// Fits a new model: `epochs` passes over the rows in the order of `params`.
    #[staticmethod]
    fn fit(
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        params: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let params = lwpr_params(params)?.check().or_raise()?;
        with_dataset(x, y, |data| {
            let model = py.detach(|| params.fit(data)).or_raise()?;
            Ok(Self { model })
        })
    }

    /// An empty model for `n_inputs` inputs.
    #[staticmethod]
    fn empty(params: &Bound<'_, PyDict>, n_inputs: usize) -> PyResult<Self> {
        let params = lwpr_params(params)?.check().or_raise()?;
        Ok(Self { model: LwprModel::new(&params, n_inputs).or_raise()? })
    }

    /// One pass of updates over the rows of `X`, in order.
    fn train(
        &mut self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let model = &mut self.model;
        with_dataset(x, y, |data| py.detach(|| model.train(data, 1, FitOrder::File)).or_raise())
    }

    /// One update with the sample `(x, y)`.
    fn update(&mut self, x: &Bound<'_, PyAny>, y: f64) -> PyResult<()> {
        let ix = Input::new(x, "x")?;
        self.model.update(ix.vector()?, y).or_raise()
    }

    /// Predictions for every row of `X`; with `confidence`, also the confidence bounds.
    #[pyo3(signature = (x, confidence=false))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        confidence: bool,
    ) -> PyResult<PredictionsWithConfidence<'py>> {
        let ix = Input::new(x, "X")?;
        let q = query(&ix, self.model.n_inputs())?;
        forcegen::regress::check_matrix("inputs", q).or_raise()?;
        let model = &self.model;
        let (values, conf): (Vec<f64>, Vec<f64>) = py.detach(|| {
            let mut row = vec![0.0; q.ncols()];
            (0..q.nrows())
                .map(|i| {
                    for (j, r) in row.iter_mut().enumerate() {
                        *r = q[(i, j)];
                    }
                    if confidence {
                        model.predict_with_confidence(&row)
                    } else {
                        (model.predict(&row), 0.0)
                    }
                })
                .unzip()
        });
        Ok((vector_out(py, values), confidence.then(|| vector_out(py, conf))))
    }

    /// Number of inputs.
    #[getter]
    fn n_inputs(&self) -> usize {
        self.model.n_inputs()
    }

    /// Number of receptive fields.
    #[getter]
    fn n_receptive_fields(&self) -> usize {
        self.model.n_receptive_fields()
    }

    /// Number of samples the model was updated with.
    #[getter]
    fn n_updates(&self) -> u64 {
        self.model.n_updates()
    }

    /// A copy of the model (for `copy.deepcopy` of a fitted estimator).
    fn copy(&self) -> Self {
        Self { model: self.model.clone() }
    }

    /// The pickle bytes (versioned, see `from_bytes`).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        model_bytes(py, 2, &self.model)
    }

    /// A model from `to_bytes`; anything else raises `ModelFileError`.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self { model: model_from_bytes(2, "LWPR", data)? })
    }

    /// Pickling goes through `to_bytes`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let bytes = slf.borrow().to_bytes(slf.py())?;
        reduce(slf.get_type(), bytes)
    }
}

/// The RFWR defaults, as a dict, for the Python estimator's signature test.
#[pyfunction]
fn rfwr_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = RfwrParams::default().check().or_raise()?;
    let d = PyDict::new(py);
    d.set_item("init_d", p.init_d())?;
    d.set_item("update_d", p.update_d())?;
    d.set_item("init_alpha", p.init_alpha())?;
    d.set_item("penalty", p.penalty())?;
    d.set_item("w_gen", p.w_gen())?;
    d.set_item("w_prune", p.w_prune())?;
    d.set_item("init_p", p.init_p())?;
    d.set_item("init_lambda", p.init_lambda())?;
    d.set_item("final_lambda", p.final_lambda())?;
    d.set_item("tau_lambda", p.tau_lambda())?;
    d.set_item("cutoff", p.cutoff())?;
    d.set_item("max_fields", p.max_fields())?;
    d.set_item("epochs", p.epochs())?;
    match p.order() {
        FitOrder::File => {
            d.set_item("shuffle", false)?;
            d.set_item("seed", 0)?;
        }
        FitOrder::Shuffled { seed, .. } => {
            d.set_item("shuffle", true)?;
            d.set_item("seed", seed)?;
        }
    }
    Ok(d)
}

/// RFWR parameters from the Python estimator's keyword hyperparameters (a dict with
/// every key of [`rfwr_defaults`], and `norm_in`: None, a number or a sequence).
fn rfwr_params(p: &Bound<'_, PyDict>) -> PyResult<RfwrParams> {
    const M: &str = "RFWR";
    Ok(RfwrParams::default()
        .init_d(param_item(p, M, "init_d")?)
        .update_d(param_item(p, M, "update_d")?)
        .init_alpha(param_item(p, M, "init_alpha")?)
        .penalty(param_item(p, M, "penalty")?)
        .w_gen(param_item(p, M, "w_gen")?)
        .w_prune(param_item(p, M, "w_prune")?)
        .init_p(param_item(p, M, "init_p")?)
        .init_lambda(param_item(p, M, "init_lambda")?)
        .final_lambda(param_item(p, M, "final_lambda")?)
        .tau_lambda(param_item(p, M, "tau_lambda")?)
        .cutoff(param_item(p, M, "cutoff")?)
        .max_fields(param_item(p, M, "max_fields")?)
        .epochs(param_item(p, M, "epochs")?)
        .order(order_items(p, M)?)
        .norm_in(norm_in_item(p)?))
}

/// An RFWR model, trained in batches (`fit`, `train`) or one sample at a
/// time (`update`).
#[pyclass(module = "forcegen._forcegen", name = "_RfwrModel")]
struct NativeRfwr {
    model: RfwrModel,
}

#[pymethods]
impl NativeRfwr {
    /// Fits a new model: `epochs` passes over the rows in the order of `params`.
    #[staticmethod]
    fn fit(
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
        params: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let params = rfwr_params(params)?.check().or_raise()?;
        with_dataset(x, y, |data| {
            let model = py.detach(|| params.fit(data)).or_raise()?;
            Ok(Self { model })
        })
    }

    /// An empty model for `n_inputs` inputs.
    #[staticmethod]
    fn empty(params: &Bound<'_, PyDict>, n_inputs: usize) -> PyResult<Self> {
        let params = rfwr_params(params)?.check().or_raise()?;
        Ok(Self { model: RfwrModel::new(&params, n_inputs).or_raise()? })
    }

    /// One pass of updates over the rows of `X`, in order.
    fn train(
        &mut self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        y: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let model = &mut self.model;
        with_dataset(x, y, |data| py.detach(|| model.train(data, 1, FitOrder::File)).or_raise())
    }

    /// One update with the sample `(x, y)`.
    fn update(&mut self, x: &Bound<'_, PyAny>, y: f64) -> PyResult<()> {
        let ix = Input::new(x, "x")?;
        self.model.update(ix.vector()?, y).or_raise()
    }

    /// Predictions for every row of `X`; with `confidence`, also the confidence bounds.
    #[pyo3(signature = (x, confidence=false))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        confidence: bool,
    ) -> PyResult<PredictionsWithConfidence<'py>> {
        let ix = Input::new(x, "X")?;
        let q = query(&ix, self.model.n_inputs())?;
        forcegen::regress::check_matrix("inputs", q).or_raise()?;
        let model = &self.model;
        let (values, conf): (Vec<f64>, Vec<f64>) = py.detach(|| {
            let mut row = vec![0.0; q.ncols()];
            (0..q.nrows())
                .map(|i| {
                    for (j, r) in row.iter_mut().enumerate() {
                        *r = q[(i, j)];
                    }
                    if confidence {
                        model.predict_with_confidence(&row)
                    } else {
                        (model.predict(&row), 0.0)
                    }
                })
                .unzip()
        });
        Ok((vector_out(py, values), confidence.then(|| vector_out(py, conf))))
    }

    /// Number of inputs.
    #[getter]
    fn n_inputs(&self) -> usize {
        self.model.n_inputs()
    }

    /// Number of receptive fields.
    #[getter]
    fn n_receptive_fields(&self) -> usize {
        self.model.n_receptive_fields()
    }

    /// Number of samples the model was updated with.
    #[getter]
    fn n_updates(&self) -> u64 {
        self.model.n_updates()
    }

    /// Number of receptive fields removed by pruning.
    #[getter]
    fn n_pruned(&self) -> u64 {
        self.model.n_pruned()
    }

    /// A copy of the model (for `copy.deepcopy` of a fitted estimator).
    fn copy(&self) -> Self {
        Self { model: self.model.clone() }
    }

    /// The pickle bytes (versioned, see `from_bytes`).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        model_bytes(py, 3, &self.model)
    }

    /// A model from `to_bytes`; anything else raises `ModelFileError`.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self { model: model_from_bytes(3, "RFWR", data)? })
    }

    /// Pickling goes through `to_bytes`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let bytes = slf.borrow().to_bytes(slf.py())?;
        reduce(slf.get_type(), bytes)
    }
}
