//! The fitted models behind `forcegen.LinearRegression`, `forcegen.LWR`,
//! `forcegen.LWPR` and `forcegen.RFWR` (the scikit-learn-style estimators of the Python
//! package, which keep the hyperparameters and call these).

use forcegen::regress::faer::MatRef;
use forcegen::regress::{
    Centres, Dataset, Fit, FitOrder, LinearModel, LrParams, LwprModel, LwprParams, LwrModel,
    LwrParams, ParamGuard, ParamTable, ParamValue, Predict, RfwrModel, RfwrParams,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyDictMethods, PyList, PyTuple};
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

/// A native model class: the pyclass `$native` (`$pyname` in Python, with the pyclass
/// options `$opt`) holding a `$model`, with its own `$methods`, pickling through
/// `to_bytes`, `from_bytes` and `__reduce__` (`$kind` is the pickle's model kind, `$what`
/// the model's name in the errors of `from_bytes`) and, with `table $params`, the learner's
/// parameter table as the Python estimator's keyword arguments (`params` and `fit`).
macro_rules! native_model {
    (
        $(#[$meta:meta])*
        $native:ident = $pyname:tt [$($opt:ident),*], $model:ty, kind $kind:literal, $what:expr
        $(, table $params:ty)?;
        $($methods:tt)*
    ) => {
        $(#[$meta])*
        #[pyclass(module = "forcegen._forcegen", name = $pyname $(, $opt)*)]
        struct $native {
            model: $model,
        }

        #[pymethods]
        impl $native {
            $(
                /// The keyword arguments of the Python estimator, from the library's
                /// parameter table: a list of dicts (`name`, `kind`, `default`, `domain`,
                /// `range`, `doc`).
                #[staticmethod]
                fn params(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
                    keywords::<$params>(py)
                }

                /// Fits a new model with the keyword arguments `params` (every name of
                /// `params()`; an incremental learner makes `epochs` passes over the rows
                /// in the order they set).
                #[staticmethod]
                fn fit(
                    py: Python<'_>,
                    x: &Bound<'_, PyAny>,
                    y: &Bound<'_, PyAny>,
                    params: &Bound<'_, PyDict>,
                ) -> PyResult<Self> {
                    let params = table_params::<$params>(params)?;
                    with_dataset(x, y, |data| {
                        let model = py.detach(|| params.fit(data)).or_raise()?;
                        Ok(Self { model })
                    })
                }
            )?

            $($methods)*

            /// The pickle bytes (versioned, see `from_bytes`).
            fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
                model_bytes(py, $kind, &self.model)
            }

            /// A model from `to_bytes`; anything else raises `ModelFileError`.
            #[staticmethod]
            fn from_bytes(data: &[u8]) -> PyResult<Self> {
                Ok(Self { model: model_from_bytes($kind, $what, data)? })
            }

            /// Pickling goes through `to_bytes`.
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                let bytes = slf.borrow().to_bytes(slf.py())?;
                reduce(slf.get_type(), bytes)
            }
        }
    };
}

/// `f` of every row of the query `q`, in order, computed without the GIL.
fn per_row<T: Send>(py: Python<'_>, q: MatRef<'_, f64>, f: impl Fn(&[f64]) -> T + Sync) -> Vec<T> {
    py.detach(|| {
        let mut row = vec![0.0; q.ncols()];
        (0..q.nrows())
            .map(|i| {
                for (j, r) in row.iter_mut().enumerate() {
                    *r = q[(i, j)];
                }
                f(&row)
            })
            .collect()
    })
}

native_model! {
    /// A fitted linear model (LR, Eqs. 2–4).
    NativeLinear = "_LinearModel" [frozen], LinearModel, kind 0, "LinearRegression";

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
}

/// The front end's own spelling of the rows that are not plain values: a fit's row order
/// is `shuffle` and `seed`, LWR's placement is `seed` (of k-means++) and `centres`.
const SHUFFLE: &str = "shuffle";
const SEED: &str = forcegen::regress::SEED_PARAM;
const CENTRES: &str = "centres";

/// One keyword argument of a Python estimator, as a dict: `name`, `kind` (`real`,
/// `count`, `flag`, `reals`, `array`), `default`, `domain` (in words), `range` (a count's
/// smallest and largest value, else None) and `doc`.
fn keyword<'py>(
    py: Python<'py>,
    name: &str,
    kind: &str,
    default: Bound<'py, PyAny>,
    domain: &str,
    range: Option<(u64, u64)>,
    doc: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item("kind", kind)?;
    d.set_item("default", default)?;
    d.set_item("domain", domain)?;
    d.set_item("range", range)?;
    d.set_item("doc", doc)?;
    Ok(d)
}

/// The keyword arguments of the Python estimator of the learner `P`: its table's rows in
/// order (see [`SHUFFLE`] for the two that become two arguments each).
fn keywords<P: ParamTable>(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    let seed = |seed: u64, doc: &str| {
        keyword(
            py,
            SEED,
            "count",
            seed.into_pyobject(py)?.into_any(),
            "0 to 2**64 - 1",
            Some((0, u64::MAX)),
            doc,
        )
    };
    for spec in P::specs() {
        let range = spec.range.map(|(lo, hi)| (lo as u64, hi as u64));
        let (name, domain, doc) = (spec.name, spec.domain.as_str(), spec.doc.as_str());
        // A row that is one argument of its own name, domain, range and doc.
        let plain = |kind, default| keyword(py, name, kind, default, domain, range, doc);
        match spec.default {
            ParamValue::Real(v) => out.append(plain("real", v.into_pyobject(py)?.into_any())?)?,
            ParamValue::Count(v) => out.append(plain("count", v.into_pyobject(py)?.into_any())?)?,
            ParamValue::Flag(v) => {
                out.append(plain("flag", v.into_pyobject(py)?.to_owned().into_any())?)?
            }
            // An empty list is the default (all 1): None in Python, whose defaults are
            // immutable.
            ParamValue::Reals(_) => out.append(keyword(
                py,
                name,
                "reals",
                py.None().into_bound(py),
                domain,
                range,
                &format!(
                    "{doc} None (the default) for all 1, a number for every input, or a \
                          sequence of one per input."
                ),
            )?)?,
            ParamValue::Order(order) => {
                let (shuffle, s) = match order {
                    FitOrder::File => (false, 0),
                    FitOrder::Shuffled { seed, .. } => (true, seed),
                };
                out.append(keyword(
                    py,
                    SHUFFLE,
                    "flag",
                    shuffle.into_pyobject(py)?.to_owned().into_any(),
                    "any",
                    None,
                    &format!(
                        "{doc} Shuffle the rows in every epoch of `fit` (ChaCha8 seeded \
                              with `seed`), or keep their order."
                    ),
                )?)?;
                out.append(seed(s, "The seed of the shuffle (ChaCha8).")?)?;
            }
            ParamValue::Centres(centres) => {
                let Centres::KMeansPlusPlus { seed: s } = centres else {
                    return Err(invalid("the default centres are not k-means++"));
                };
                out.append(seed(s, "Seed of the k-means++ placement (ChaCha8).")?)?;
                out.append(keyword(
                    py,
                    CENTRES,
                    "array",
                    py.None().into_bound(py),
                    "rows of one length, finite",
                    None,
                    "Explicit centres in input units, shape (m, n_features), instead of \
                     k-means++ (`fields` is then ignored).",
                )?)?;
            }
        }
    }
    Ok(out)
}

/// The keyword argument `key` of the dict `p` (see [`table_params`]), extracted as a `T`.
fn item<'py, T: for<'a> FromPyObject<'a, 'py>>(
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

/// A list of reals of the dict `p`: absent or None (empty), a number (one for every input)
/// or a sequence of numbers.
fn reals_item(p: &Bound<'_, PyDict>, key: &str) -> PyResult<Vec<f64>> {
    Ok(match p.get_item(key)? {
        None => Vec::new(),
        Some(v) if v.is_none() => Vec::new(),
        Some(v) => match v.extract::<f64>() {
            Ok(x) => vec![x],
            Err(_) => v.extract::<Vec<f64>>().map_err(|_| {
                invalid(format!(
                    "invalid parameter `{key}` = {v}: a number or a sequence of numbers"
                ))
            })?,
        },
    })
}

/// The parameters of the learner `P` from the Python estimator's keyword arguments (a dict
/// with every name of [`keywords`]; the Python side has checked each one's type and a
/// count's range), checked.
fn table_params<P: ParamTable + ParamGuard>(p: &Bound<'_, PyDict>) -> PyResult<P::Checked> {
    let method = P::METHOD;
    let mut params = P::default();
    for spec in P::specs() {
        let value = match spec.default {
            ParamValue::Real(_) => ParamValue::Real(item(p, method, spec.name)?),
            ParamValue::Count(_) => ParamValue::Count(item(p, method, spec.name)?),
            ParamValue::Flag(_) => ParamValue::Flag(item(p, method, spec.name)?),
            ParamValue::Reals(_) => ParamValue::Reals(reals_item(p, spec.name)?),
            ParamValue::Order(_) => ParamValue::Order(if item::<bool>(p, method, SHUFFLE)? {
                FitOrder::Shuffled { seed: item(p, method, SEED)?, stream: 0 }
            } else {
                FitOrder::File
            }),
            ParamValue::Centres(_) => {
                let given = p.get_item(CENTRES)?;
                ParamValue::Centres(match crate::arrays::optional(given.as_ref(), CENTRES)? {
                    None => Centres::KMeansPlusPlus { seed: item(p, method, SEED)? },
                    Some(c) => {
                        let (data, m, cols) = c.matrix()?;
                        Centres::Explicit {
                            raw: data
                                .chunks_exact(cols.max(1))
                                .take(m)
                                .map(<[f64]>::to_vec)
                                .collect(),
                        }
                    }
                })
            }
        };
        params.set_value(spec.name, value).or_raise()?;
    }
    params.check().or_raise()
}

native_model! {
    /// A fitted LWR model (Eq. 6).
    NativeLwr = "_LwrModel" [frozen], LwrModel, kind 1, "LWR", table LwrParams;

    /// Predictions for every row of `X`, and whether a receptive field supports each.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<PredictionsWithSupport<'py>> {
        let ix = Input::new(x, "X")?;
        let q = query(&ix, self.model.n_inputs())?;
        forcegen::regress::check_matrix("inputs", q).or_raise()?;
        let (values, supported): (Vec<f64>, Vec<bool>) = per_row(py, q, |row| {
            let e = self.model.evaluate(row);
            (e.value, e.supported)
        })
        .into_iter()
        .unzip();
        Ok((vector_out(py, values), PyArray1::from_vec(py, supported)))
    }

    /// Receptive fields in the model (those left out of the fit excluded).
    #[getter]
    fn n_receptive_fields(&self) -> usize {
        self.model.n_receptive_fields()
    }
}

/// The native class of an incremental learner (LWPR, RFWR): trained in batches (`fit`,
/// `train`) or one sample at a time (`update`), with the learner's parameter table as the
/// Python estimator's keyword arguments. `$kind` is the pickle's model kind; `$extra`, the
/// class's own methods.
macro_rules! incremental_model {
    (
        $(#[$meta:meta])*
        $native:ident = $pyname:tt, $model:ty, $params:ty, kind $kind:literal;
        $($extra:tt)*
    ) => {
        native_model! {
            $(#[$meta])*
            $native = $pyname [], $model, kind $kind, <$params>::METHOD, table $params;

            /// An empty model for `n_inputs` inputs.
            #[staticmethod]
            fn empty(params: &Bound<'_, PyDict>, n_inputs: usize) -> PyResult<Self> {
                let params = table_params::<$params>(params)?;
                Ok(Self { model: <$model>::new(&params, n_inputs).or_raise()? })
            }

            /// One pass of updates over the rows of `X`, in order.
            fn train(
                &mut self,
                py: Python<'_>,
                x: &Bound<'_, PyAny>,
                y: &Bound<'_, PyAny>,
            ) -> PyResult<()> {
                let model = &mut self.model;
                with_dataset(x, y, |data| {
                    py.detach(|| model.train(data, 1, FitOrder::File)).or_raise()
                })
            }

            /// One update with the sample `(x, y)`.
            fn update(&mut self, x: &Bound<'_, PyAny>, y: f64) -> PyResult<()> {
                let ix = Input::new(x, "x")?;
                self.model.update(ix.vector()?, y).or_raise()
            }

            /// Predictions for every row of `X`; with `confidence`, also the confidence
            /// bounds.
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
                let (values, conf): (Vec<f64>, Vec<f64>) = per_row(py, q, |row| {
                    if confidence {
                        model.predict_with_confidence(row)
                    } else {
                        (model.predict(row), 0.0)
                    }
                })
                .into_iter()
                .unzip();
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

            $($extra)*
        }
    };
}

incremental_model! {
    /// An LWPR model.
    NativeLwpr = "_LwprModel", LwprModel, LwprParams, kind 2;
}

incremental_model! {
    /// An RFWR model.
    NativeRfwr = "_RfwrModel", RfwrModel, RfwrParams, kind 3;

    /// Number of receptive fields removed by pruning.
    #[getter]
    fn n_pruned(&self) -> u64 {
        self.model.n_pruned()
    }
}
