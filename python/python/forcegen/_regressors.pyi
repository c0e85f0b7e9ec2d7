# Type stubs of the scikit-learn-style regressors (`forcegen._regressors`). The estimators'
# keyword arguments are generated from the library's parameter tables (see
# python/tests/test_stubs.py).
from typing import Any, Literal, Optional, Sequence, TypeVar, Union, overload

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_Self = TypeVar("_Self")

class _Estimator:
    def get_params(self, deep: bool = ...) -> dict[str, Any]: ...
    def set_params(self, **params: Any) -> Any: ...
    def score(self, X: Any, y: Any, sample_weight: Any = ...) -> float: ...
    def __sklearn_is_fitted__(self) -> bool: ...
    def __deepcopy__(self: _Self, memo: dict[int, Any]) -> _Self: ...
    @property
    def n_features_in_(self) -> int: ...

class LinearRegression(_Estimator):
    def __init__(self) -> None: ...
    def fit(self, X: _F64, y: _F64) -> LinearRegression: ...
    def predict(self, X: _F64) -> _F64: ...
    @property
    def coef_(self) -> _F64: ...
    @property
    def intercept_(self) -> float: ...

class LWR(_Estimator):
    # Keyword arguments: generated from the parameter table by python/tests/test_stubs.py.
    fields: int
    bandwidth: float
    ridge: float
    seed: int
    centres: Optional[_F64]
    odd: bool
    def __init__(
        self,
        fields: int = ...,
        bandwidth: float = ...,
        ridge: float = ...,
        seed: int = ...,
        centres: Optional[_F64] = ...,
        odd: bool = ...,
    ) -> None: ...
    # End of the generated keyword arguments.
    def fit(self, X: _F64, y: _F64) -> LWR: ...
    @overload
    def predict(self, X: _F64, return_support: Literal[False] = ...) -> _F64: ...
    @overload
    def predict(self, X: _F64, return_support: Literal[True]) -> tuple[_F64, npt.NDArray[np.bool_]]: ...
    @property
    def n_receptive_fields_(self) -> int: ...

class _Incremental(_Estimator):
    def fit(self: _Self, X: _F64, y: _F64) -> _Self: ...
    def partial_fit(self: _Self, X: _F64, y: _F64) -> _Self: ...
    def update(self: _Self, x: _F64, y: float) -> _Self: ...
    @overload
    def predict(self, X: _F64, return_confidence: Literal[False] = ...) -> _F64: ...
    @overload
    def predict(self, X: _F64, return_confidence: Literal[True]) -> tuple[_F64, _F64]: ...
    @property
    def n_receptive_fields_(self) -> int: ...
    @property
    def n_updates_(self) -> int: ...

class LWPR(_Incremental):
    # Keyword arguments: generated from the parameter table by python/tests/test_stubs.py.
    init_d: float
    init_alpha: float
    w_gen: float
    w_prune: float
    penalty: float
    diag_only: bool
    update_d: bool
    meta: bool
    meta_rate: float
    init_lambda: float
    final_lambda: float
    tau_lambda: float
    init_s2: float
    add_threshold: float
    norm_in: Optional[Union[float, Sequence[float]]]
    cutoff: float
    max_fields: int
    epochs: int
    shuffle: bool
    seed: int
    def __init__(
        self,
        init_d: float = ...,
        init_alpha: float = ...,
        w_gen: float = ...,
        w_prune: float = ...,
        penalty: float = ...,
        diag_only: bool = ...,
        update_d: bool = ...,
        meta: bool = ...,
        meta_rate: float = ...,
        init_lambda: float = ...,
        final_lambda: float = ...,
        tau_lambda: float = ...,
        init_s2: float = ...,
        add_threshold: float = ...,
        norm_in: Optional[Union[float, Sequence[float]]] = ...,
        cutoff: float = ...,
        max_fields: int = ...,
        epochs: int = ...,
        shuffle: bool = ...,
        seed: int = ...,
    ) -> None: ...
    # End of the generated keyword arguments.

class RFWR(_Incremental):
    # Keyword arguments: generated from the parameter table by python/tests/test_stubs.py.
    init_d: float
    update_d: bool
    init_alpha: float
    penalty: float
    w_gen: float
    w_prune: float
    init_p: float
    init_lambda: float
    final_lambda: float
    tau_lambda: float
    norm_in: Optional[Union[float, Sequence[float]]]
    cutoff: float
    max_fields: int
    epochs: int
    shuffle: bool
    seed: int
    def __init__(
        self,
        init_d: float = ...,
        update_d: bool = ...,
        init_alpha: float = ...,
        penalty: float = ...,
        w_gen: float = ...,
        w_prune: float = ...,
        init_p: float = ...,
        init_lambda: float = ...,
        final_lambda: float = ...,
        tau_lambda: float = ...,
        norm_in: Optional[Union[float, Sequence[float]]] = ...,
        cutoff: float = ...,
        max_fields: int = ...,
        epochs: int = ...,
        shuffle: bool = ...,
        seed: int = ...,
    ) -> None: ...
    # End of the generated keyword arguments.
    @property
    def n_pruned_(self) -> int: ...
