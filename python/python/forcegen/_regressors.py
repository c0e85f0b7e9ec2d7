"""The regressors LR, LWR and LWPR with scikit-learn's conventions: keyword
hyperparameters with the Rust library's defaults, ``fit(X, y) -> self``, ``predict(X)``,
``get_params`` / ``set_params``. ``X`` is a float64 C-order array of shape
(n_samples, n_features), ``y`` a float64 array of shape (n_samples,)."""

from __future__ import annotations

import copy
import inspect
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _forcegen
from ._forcegen import InvalidInput, NotFittedError


class _Estimator:
    """get_params / set_params from the constructor's keyword arguments, as
    scikit-learn's ``BaseEstimator`` (so ``sklearn.base.clone`` works)."""

    _model: Any = None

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
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet: call fit(X, y) first"
            )
        return self._model

    @property
    def n_features_in_(self) -> int:
        """Number of features seen by ``fit``."""
        return self._n_features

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
        self._model = _forcegen._LinearModel.fit(X, y)
        self._n_features = int(np.shape(X)[1])
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predictions for every row of ``X``, shape (n_samples,)."""
        return self._fitted().predict(X)

    @property
    def coef_(self) -> np.ndarray:
        """The slopes, one per feature."""
        return self._fitted().coef

    @property
    def intercept_(self) -> float:
        """The intercept."""
        return self._fitted().intercept


class LWR(_Estimator):
    """Locally weighted regression (the paper's Eq. 6): Gaussian receptive fields in
    standardized input space, each with a weighted least-squares local linear model,
    combined by their normalized weights.

    Parameters
    ----------
    fields:
        Number of receptive fields M, placed by seeded k-means++ (1 to 10000).
    bandwidth:
        Kernel width σ in z-units (> 0).
    ridge:
        Relative ridge on the local slopes (≥ 0).
    seed:
        Seed of the k-means++ placement (ChaCha8).
    odd:
        Constrain the model to be odd, ``f(-x) = -f(x)``.
    centres:
        Explicit centres in input units, shape (m, n_features), instead of k-means++
        (``fields`` is then ignored).
    """

    def __init__(
        self,
        fields: int = 30,
        bandwidth: float = 1.0,
        ridge: float = 1e-6,
        seed: int = 0,
        odd: bool = False,
        centres: Optional[np.ndarray] = None,
    ) -> None:
        self.fields = fields
        self.bandwidth = bandwidth
        self.ridge = ridge
        self.seed = seed
        self.odd = odd
        self.centres = centres
        self._model = None

    def fit(self, X: np.ndarray, y: np.ndarray) -> "LWR":
        """Fits the receptive fields; fields with too few effective points are left out."""
        self._model = _forcegen._LwrModel.fit(
            X, y, self.fields, self.bandwidth, self.ridge, self.seed, self.odd, self.centres
        )
        self._n_features = int(np.shape(X)[1])
        return self

    def predict(
        self, X: np.ndarray, return_support: bool = False
    ) -> Union[np.ndarray, "tuple[np.ndarray, np.ndarray]"]:
        """Predictions for every row of ``X``; with ``return_support``, also a boolean
        array saying whether some receptive field is active at each row (where none is,
        the nearest centre's local model answers)."""
        values, supported = self._fitted().predict(X)
        return (values, supported) if return_support else values

    @property
    def n_receptive_fields_(self) -> int:
        """Receptive fields in the fitted model."""
        return self._fitted().n_receptive_fields


class LWPR(_Estimator):
    """Locally weighted projection regression (Vijayakumar, D'Souza & Schaal 2005) with
    the reference library's defaults: an incremental learner that grows receptive fields,
    each with a local partial-least-squares regression and a learned distance metric.

    ``fit`` trains a new model for ``epochs`` passes over the rows (shuffled with
    ``seed`` when ``shuffle``); ``partial_fit`` makes one pass over new rows in their
    order; ``update`` learns from one sample. The parameters are those of the Rust
    library's ``LwprParams`` (``norm_in``: per-input divisors, a number for all or None
    for 1).
    """

    def __init__(
        self,
        init_d: float = 25.0,
        init_alpha: float = 50.0,
        w_gen: float = 0.1,
        w_prune: float = 1.0,
        penalty: float = 1e-6,
        diag_only: bool = True,
        update_d: bool = True,
        meta: bool = False,
        meta_rate: float = 250.0,
        init_lambda: float = 0.999,
        final_lambda: float = 0.99999,
        tau_lambda: float = 0.9999,
        init_s2: float = 1e-10,
        add_threshold: float = 0.5,
        norm_in: Optional[Union[float, Sequence[float]]] = None,
        cutoff: float = 0.001,
        max_fields: int = 10000,
        epochs: int = 10,
        shuffle: bool = True,
        seed: int = 0,
    ) -> None:
        self.init_d = init_d
        self.init_alpha = init_alpha
        self.w_gen = w_gen
        self.w_prune = w_prune
        self.penalty = penalty
        self.diag_only = diag_only
        self.update_d = update_d
        self.meta = meta
        self.meta_rate = meta_rate
        self.init_lambda = init_lambda
        self.final_lambda = final_lambda
        self.tau_lambda = tau_lambda
        self.init_s2 = init_s2
        self.add_threshold = add_threshold
        self.norm_in = norm_in
        self.cutoff = cutoff
        self.max_fields = max_fields
        self.epochs = epochs
        self.shuffle = shuffle
        self.seed = seed
        self._model = None

    def _params(self) -> "dict[str, Any]":
        p = self.get_params()
        if p["norm_in"] is not None and not np.isscalar(p["norm_in"]):
            p["norm_in"] = [float(v) for v in p["norm_in"]]
        return p

    def fit(self, X: np.ndarray, y: np.ndarray) -> "LWPR":
        """Trains a new model for ``epochs`` passes over the rows."""
        self._model = _forcegen._LwprModel.fit(X, y, self._params())
        self._n_features = int(np.shape(X)[1])
        return self

    def partial_fit(self, X: np.ndarray, y: np.ndarray) -> "LWPR":
        """One pass of incremental updates over the rows of ``X`` in their order; starts
        an empty model on the first call."""
        if self._model is None:
            n = np.shape(X)[1] if np.ndim(X) == 2 else 0
            self._model = _forcegen._LwprModel.empty(self._params(), n)
            self._n_features = int(n)
        self._model.train(X, y)
        return self

    def update(self, x: np.ndarray, y: float) -> "LWPR":
        """One incremental update with the sample ``(x, y)``, ``x`` of shape
        (n_features,); starts an empty model on the first call."""
        if self._model is None:
            n = np.shape(x)[0] if np.ndim(x) == 1 else 0
            self._model = _forcegen._LwprModel.empty(self._params(), n)
            self._n_features = int(n)
        self._model.update(x, float(y))
        return self

    def predict(
        self, X: np.ndarray, return_confidence: bool = False
    ) -> Union[np.ndarray, "tuple[np.ndarray, np.ndarray]"]:
        """Predictions for every row of ``X`` (0 where no receptive field is active);
        with ``return_confidence``, also the confidence bounds of the 2005 paper
        (Section 3.4; ``inf`` where no receptive field is active)."""
        values, conf = self._fitted().predict(X, return_confidence)
        return (values, conf) if return_confidence else values

    @property
    def n_receptive_fields_(self) -> int:
        """Receptive fields of the model."""
        return self._fitted().n_receptive_fields

    @property
    def n_updates_(self) -> int:
        """Samples the model has learned from."""
        return self._fitted().n_updates
