"""The regressors LR, LWR, LWPR and RFWR with scikit-learn's conventions: keyword
hyperparameters with the Rust library's defaults, ``fit(X, y) -> self``, ``predict(X)``,
``score(X, y)`` (R²), ``get_params`` / ``set_params``, ``n_features_in_``. When
scikit-learn is installed they are ``RegressorMixin`` + ``BaseEstimator`` subclasses (so
its tags, ``clone``, ``cross_val_score``, ``GridSearchCV`` and ``Pipeline`` take them);
scikit-learn is not required.

``X`` is an array-like of shape (n_samples, n_features) and ``y`` of shape (n_samples,):
lists, strided views and boolean, integer or float arrays are converted to float64 by
numpy; a 1-D ``X`` is refused (reshape one feature with ``X.reshape(-1, 1)``), as in
scikit-learn. Fitted models pickle through versioned bytes of the library's model
encoding."""

from __future__ import annotations

import copy
import inspect
import numbers
import warnings
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _forcegen
from ._forcegen import InvalidInput, NotFittedError

try:  # scikit-learn is optional
    from sklearn.base import BaseEstimator as _Base
    from sklearn.base import RegressorMixin as _Mixin
    from sklearn.exceptions import DataConversionWarning as _ConversionWarning
    from sklearn.exceptions import NotFittedError as _SkNotFitted

    class _NotFittedError(NotFittedError, _SkNotFitted):  # type: ignore[misc]
        """forcegen's NotFittedError that is also scikit-learn's."""

except ImportError:  # pragma: no cover - exercised where scikit-learn is absent

    class _Base:  # type: ignore[no-redef]
        pass

    class _Mixin:  # type: ignore[no-redef]
        pass

    class _ConversionWarning(UserWarning):  # type: ignore[no-redef]
        pass

    _NotFittedError = NotFittedError  # type: ignore[misc]


def _int_param(owner: str, name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an int within ``[low, high]``, else :class:`InvalidInput` naming it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InvalidInput(
            f"invalid parameter `{name}` = {value!r} for {owner}: an integer from {low} "
            f"to {high} is required"
        )
    if not low <= int(value) <= high:
        raise InvalidInput(
            f"invalid parameter `{name}` = {value!r} for {owner}: allowed range is "
            f"{low} to {high}"
        )
    return int(value)


def _float_param(owner: str, name: str, value: Any) -> float:
    """``value`` as a float, else :class:`InvalidInput` naming it (the library checks
    the range)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InvalidInput(
            f"invalid parameter `{name}` = {value!r} for {owner}: a real number is required"
        )
    return float(value)


def _bool_param(owner: str, name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInput(
            f"invalid parameter `{name}` = {value!r} for {owner}: True or False is required"
        )
    return bool(value)


def _reals_param(owner: str, name: str, value: Any) -> Any:
    """None, a float, or a list of floats."""
    if value is None:
        return None
    if np.isscalar(value):
        return _float_param(owner, name, value)
    return [_float_param(owner, name, v) for v in value]


def _checked(owner: str, spec: "dict[str, Any]", value: Any) -> Any:
    """A keyword argument checked for the type of its table row (and a count for its
    range); the library checks the other domains."""
    name, kind = spec["name"], spec["kind"]
    if kind == "count":
        return _int_param(owner, name, value, *spec["range"])
    if kind == "flag":
        return _bool_param(owner, name, value)
    if kind == "reals":
        return _reals_param(owner, name, value)
    if kind == "array":
        return None if value is None else _array(value, name)
    return _float_param(owner, name, value)


#: The annotation of each kind of keyword argument (the stubs' too).
_ANNOTATIONS = {
    "real": "float",
    "count": "int",
    "flag": "bool",
    "reals": "Optional[Union[float, Sequence[float]]]",
    "array": "Optional[np.ndarray]",
}


def _keyword_arguments(cls: Any) -> Any:
    """Gives the estimator class ``cls`` the keyword arguments of its native model's
    parameter table (``cls._native.params()``): an ``__init__`` whose signature names
    each with its default, keyword-only (as scikit-learn's own estimators take their
    parameters), and a "Parameters" section in the class docstring."""
    specs = list(cls._native.params())
    sig = inspect.Signature(
        [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
        + [
            inspect.Parameter(
                s["name"],
                inspect.Parameter.KEYWORD_ONLY,
                default=s["default"],
                annotation=_ANNOTATIONS[s["kind"]],
            )
            for s in specs
        ],
        return_annotation="None",
    )

    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        bound = sig.bind(self, *args, **kwargs)  # positional hyperparameters: TypeError
        bound.apply_defaults()
        for name, value in list(bound.arguments.items())[1:]:
            setattr(self, name, value)
        self._model = None

    __init__.__signature__ = sig  # type: ignore[attr-defined]
    __init__.__qualname__ = f"{cls.__name__}.__init__"
    __init__.__doc__ = f"A {cls.__name__} with these hyperparameters (see the class)."
    cls.__init__ = __init__
    cls._specs = specs
    lines = ["", "    Parameters", "    ----------"]
    for s in specs:
        default = "None" if s["default"] is None else repr(s["default"])
        lines.append(f"    {s['name']}:")
        lines.append(f"        {s['doc']} ({s['domain']}; default {default})")
    cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n" + "\n".join(lines) + "\n"
    return cls


def _array(value: Any, name: str) -> np.ndarray:
    """``value`` as a numpy array, converted to C-order float64 when its dtype is real;
    other dtypes are left for the library's message."""
    if value is None:
        raise InvalidInput(f"`{name}` is None: an array is required")
    if hasattr(value, "toarray") and hasattr(value, "format"):
        raise InvalidInput(
            f"`{name}` is a scipy sparse matrix; sparse input is not supported, pass "
            f"{name}.toarray()"
        )
    a = np.asarray(value)
    if a.dtype.kind == "O":
        a = np.asarray(a, dtype=np.float64)  # numbers held as objects; numpy's TypeError else
    if a.dtype.kind == "c":
        raise InvalidInput(
            f"Complex data not supported: `{name}` has dtype {a.dtype}, float64 is required"
        )
    if a.dtype.kind in "biuf" and not (a.dtype == np.float64 and a.flags.c_contiguous):
        a = np.ascontiguousarray(a, dtype=np.float64)
    return a


def _matrix(X: Any) -> np.ndarray:
    """``X`` as an (n_samples, n_features) array; the dimension is checked first."""
    a = _array(X, "X")
    if a.ndim != 2:
        raise InvalidInput(
            f"Expected 2D array, got {a.ndim}D array instead: `X` must be 2-D (n_samples, "
            f"n_features), not shape {a.shape}; "
            "Reshape your data either using X.reshape(-1, 1) if it has a single feature "
            "or X.reshape(1, -1) if it holds a single sample"
        )
    if a.shape[1] == 0:
        raise InvalidInput(
            f"Found array with 0 feature(s) (shape={a.shape}) while a minimum of 1 is "
            "required."
        )
    return a


def _target(y: Any) -> np.ndarray:
    """``y`` as an (n_samples,) array; a column vector is flattened with a warning."""
    if y is None:
        raise InvalidInput("this estimator requires y to be passed, but the target y is None")
    a = _array(y, "y")
    if a.ndim == 2 and a.shape[1] == 1:
        warnings.warn(
            "A column-vector y was passed when a 1d array was expected; it was "
            "flattened with y.ravel()",
            _ConversionWarning,
            stacklevel=3,
        )
        a = a.ravel()
    if a.ndim != 1:
        raise InvalidInput(f"`y` must be 1-D (n_samples,), got shape {a.shape}")
    return a


class _Estimator(_Mixin, _Base):
    """get_params / set_params from the constructor's keyword arguments, as
    scikit-learn's ``BaseEstimator`` (so ``sklearn.base.clone`` works), ``score`` and
    the input checks shared by the regressors."""

    _model: Any = None
    #: The native model class, whose ``params()`` are the keyword arguments.
    _native: Any = None
    #: Those keyword arguments (see :func:`_keyword_arguments`).
    _specs: "list[dict[str, Any]]" = []

    def _params(self) -> "dict[str, Any]":
        """The hyperparameters, checked for type (and a count for its range) here; the
        library checks the other domains."""
        owner = type(self).__name__
        return {s["name"]: _checked(owner, s, getattr(self, s["name"])) for s in self._specs}

    @classmethod
    def _param_names(cls) -> "list[str]":
        sig = inspect.signature(cls.__init__)
        return [p for p in sig.parameters if p != "self"]

    def get_params(self, deep: bool = True) -> "dict[str, Any]":
        """The hyperparameters, by name."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> "_Estimator":
        """Sets hyperparameters by name; an unknown name raises :class:`InvalidInput`.
        Takes effect at the next ``fit``."""
        valid = self._param_names()
        for name, value in params.items():
            if name not in valid:
                raise InvalidInput(
                    f"invalid parameter `{name}` for {type(self).__name__}: "
                    f"expected one of {', '.join(valid)}"
                )
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def _fitted(self) -> Any:
        if self._model is None:
            raise _NotFittedError(
                f"this {type(self).__name__} is not fitted yet: call fit(X, y) first"
            )
        return self._model

    @property
    def n_features_in_(self) -> int:
        """Number of features seen by ``fit`` (absent before it)."""
        try:
            return self.__dict__["_n_features"]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no n_features_in_ before fit"
            ) from None

    def __sklearn_is_fitted__(self) -> bool:
        return self._model is not None

    def _train_data(self, X: Any, y: Any) -> "tuple[np.ndarray, np.ndarray]":
        """Checked training data; at least two samples."""
        Xa = _matrix(X)
        ya = _target(y)
        if Xa.shape[0] < 2:
            raise InvalidInput(
                f"{type(self).__name__} needs at least 2 samples, got n_samples = "
                f"{Xa.shape[0]}"
            )
        return Xa, ya

    def _query(self, X: Any) -> np.ndarray:
        """A checked query matrix with the fitted number of features."""
        model = self._fitted()
        Xa = _matrix(X)
        if Xa.shape[1] != self._n_features:
            raise InvalidInput(
                f"X has {Xa.shape[1]} features, but {type(self).__name__} is expecting "
                f"{self._n_features} features as input"
            )
        return Xa

    def score(self, X: Any, y: Any, sample_weight: Any = None) -> float:
        """The coefficient of determination R² of ``predict(X)`` against ``y``, as
        ``sklearn.metrics.r2_score`` (1.0 is a perfect fit; a constant ``y`` scores
        1.0 when predicted exactly and 0.0 otherwise)."""
        pred = np.asarray(self.predict(X), dtype=np.float64)
        ya = _target(y)
        if ya.shape != pred.shape:
            raise InvalidInput(f"`y` has {ya.shape[0]} samples, `X` has {pred.shape[0]}")
        w = np.ones_like(ya) if sample_weight is None else _array(sample_weight, "sample_weight")
        mean = np.average(ya, weights=w)
        ss_res = float(np.sum(w * (ya - pred) ** 2))
        ss_tot = float(np.sum(w * (ya - mean) ** 2))
        if ss_tot == 0.0:
            return 1.0 if ss_res == 0.0 else 0.0
        return 1.0 - ss_res / ss_tot

    def __deepcopy__(self, memo: "dict[int, Any]") -> "_Estimator":
        new = type(self)(**copy.deepcopy(self.get_params(), memo))
        if self._model is not None:
            new._model = self._model.copy() if hasattr(self._model, "copy") else self._model
            new._n_features = self._n_features
        return new


class LinearRegression(_Estimator):
    """Ordinary least squares with an intercept (the paper's Eqs. 2–4), solved by
    column-pivoted QR. No hyperparameters.

    Attributes after ``fit``: ``coef_`` (n_features,), ``intercept_``.
    """

    def __init__(self) -> None:
        self._model = None

    def fit(self, X: np.ndarray, y: np.ndarray) -> "LinearRegression":
        """Fits the model; needs more rows than features and inputs that are not
        collinear (a constant column is collinear with the intercept)."""
        X, y = self._train_data(X, y)
        self._model = _forcegen._LinearModel.fit(X, y)
        self._n_features = int(X.shape[1])
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predictions for every row of ``X``, shape (n_samples,)."""
        return self._fitted().predict(self._query(X))

    @property
    def coef_(self) -> np.ndarray:
        """The slopes, one per feature."""
        return self._fitted().coef

    @property
    def intercept_(self) -> float:
        """The intercept."""
        return self._fitted().intercept


@_keyword_arguments
class LWR(_Estimator):
    """Locally weighted regression (the paper's Eq. 6): Gaussian receptive fields in
    standardized input space, each with a weighted least-squares local linear model,
    combined by their normalized weights. The parameters are those of the Rust
    library's ``LwrParams``.
    """

    _native = _forcegen._LwrModel

    def fit(self, X: np.ndarray, y: np.ndarray) -> "LWR":
        """Fits the receptive fields; fields with too few effective points are left out."""
        params = self._params()
        X, y = self._train_data(X, y)
        self._model = self._native.fit(X, y, params)
        self._n_features = int(X.shape[1])
        return self

    def predict(
        self, X: np.ndarray, return_support: bool = False
    ) -> Union[np.ndarray, "tuple[np.ndarray, np.ndarray]"]:
        """Predictions for every row of ``X``; with ``return_support``, also a boolean
        array saying whether some receptive field is active at each row (where none is,
        the nearest centre's local model answers)."""
        values, supported = self._fitted().predict(self._query(X))
        return (values, supported) if return_support else values

    @property
    def n_receptive_fields_(self) -> int:
        """Receptive fields in the fitted model."""
        return self._fitted().n_receptive_fields


class _Incremental(_Estimator):
    """What LWPR and RFWR share: ``fit`` trains a new model, ``partial_fit`` and
    ``update`` keep training the one there is, ``predict`` gives confidence bounds."""

    def fit(self, X: np.ndarray, y: np.ndarray) -> Any:
        """Trains a new model for ``epochs`` passes over the rows (shuffled with ``seed``
        when ``shuffle``, else in their order), discarding any earlier one."""
        params = self._params()
        X, y = self._train_data(X, y)
        self._model = self._native.fit(X, y, params)
        self._n_features = int(X.shape[1])
        return self

    def partial_fit(self, X: np.ndarray, y: np.ndarray) -> Any:
        """One pass of incremental updates over the rows of ``X`` in their order (any
        number of rows, one included). The first call (or the first after
        construction, ``clone`` or ``set_params`` on an unfitted estimator) starts an
        empty model with ``X``'s number of features; later calls must give that many,
        else :class:`InvalidInput`. ``epochs``, ``shuffle`` and ``seed`` do not apply:
        chunks passed to ``partial_fit`` in order learn exactly what ``fit`` with
        ``shuffle=False`` learns from their concatenation, one pass per epoch."""
        Xa = _matrix(X)
        ya = _target(y)
        if self._model is None:
            model = self._native.empty(self._params(), Xa.shape[1])
            model.train(Xa, ya)
            self._model = model
            self._n_features = int(Xa.shape[1])
        else:
            self._model.train(self._query(Xa), ya)
        return self

    def update(self, x: np.ndarray, y: float) -> Any:
        """One incremental update with the sample ``(x, y)``, ``x`` of shape
        (n_features,); starts an empty model on the first call."""
        if self._model is None:
            n = np.shape(x)[0] if np.ndim(x) == 1 else 0
            model = self._native.empty(self._params(), n)
            model.update(x, float(y))
            self._model = model
            self._n_features = int(n)
        else:
            self._model.update(x, float(y))
        return self

    def predict(
        self, X: np.ndarray, return_confidence: bool = False
    ) -> Union[np.ndarray, "tuple[np.ndarray, np.ndarray]"]:
        """Predictions for every row of ``X`` (0 where no receptive field is active);
        with ``return_confidence``, also the confidence bounds of the LWPR paper (2005,
        Section 3.4; ``inf`` where no receptive field is active)."""
        values, conf = self._fitted().predict(self._query(X), return_confidence)
        return (values, conf) if return_confidence else values

    @property
    def n_receptive_fields_(self) -> int:
        """Receptive fields of the model."""
        return self._fitted().n_receptive_fields

    @property
    def n_updates_(self) -> int:
        """Samples the model has learned from."""
        return self._fitted().n_updates


@_keyword_arguments
class LWPR(_Incremental):
    """Locally weighted projection regression (Vijayakumar, D'Souza & Schaal 2005) with
    the reference library's defaults: an incremental learner that grows receptive fields,
    each with a local partial-least-squares regression and a learned distance metric.

    ``fit`` trains a new model for ``epochs`` passes over the rows (shuffled with
    ``seed`` when ``shuffle``); ``partial_fit`` makes one pass over new rows in their
    order; ``update`` learns from one sample. The parameters are those of the Rust
    library's ``LwprParams`` (``norm_in``: per-input divisors, a number for all or None
    for 1).
    """

    _native = _forcegen._LwprModel


@_keyword_arguments
class RFWR(_Incremental):
    """Receptive field weighted regression (Schaal & Atkeson 1998), the predecessor of
    LWPR: an incremental learner that grows Gaussian receptive fields (one at a sample
    that activates none above ``w_gen``) starting at the metric ``D = init_d * I`` (in
    units of ``1 / norm_in**2``), which each field then adapts by gradient descent on
    its penalized leave-one-out cost (the library's defaults: learning rate 50, penalty
    1e-6), each with a full local linear regression learned by recursive weighted least
    squares with a forgetting factor. The prediction is the activation-weighted mean of the trusted
    active fields' local models (0 where none is active).

    ``fit`` trains a new model for ``epochs`` passes over the rows (shuffled with
    ``seed`` when ``shuffle``); ``partial_fit`` makes one pass over new rows in their
    order; ``update`` learns from one sample. At most 32 features. The parameters are
    those of the Rust library's ``RfwrParams``.
    """

    _native = _forcegen._RfwrModel

    @property
    def n_pruned_(self) -> int:
        """Receptive fields removed by pruning."""
        return self._fitted().n_pruned
