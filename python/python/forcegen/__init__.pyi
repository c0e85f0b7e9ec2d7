# Type stubs of the forcegen Python package (the native module and its wrappers). The stub
# has no `__all__` of its own: what `from forcegen import *` gives a type checker is every
# public name defined or re-exported (`import X as X`) here, and python/tests/test_stubs.py
# checks that those are the module's `__all__`.
import os
from typing import Any, Literal, Mapping, NamedTuple, Optional, Sequence, TypeVar, Union, final, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import TypedDict, Unpack

from . import plant as plant
from ._regressors import LWPR as LWPR
from ._regressors import LWR as LWR
from ._regressors import RFWR as RFWR
from ._regressors import LinearRegression as LinearRegression

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_F64 = npt.NDArray[np.float64]
_Self = TypeVar("_Self")

STATUS_FAR: int
STATUS_CLAMPED: int
STATUS_NO_SUPPORT: int
STATUS_OUT_OF_RANGE: int

class ForcegenError(ValueError): ...
class InvalidInput(ForcegenError): ...
class ModelFileError(ForcegenError): ...
class OutsideData(ForcegenError): ...
class TooLarge(ForcegenError): ...
class NotFittedError(ForcegenError): ...
class DataWarning(UserWarning): ...

# The keyword-only arguments that several functions share, each set written once: mypy reads
# `**options: Unpack[...]` as these keyword-only arguments (PEP 692), and stubtest checks the
# keys against the module's parameters.
class _DtwOptions(TypedDict, total=False):
    band: Optional[int]
    weights: Optional[_F64]
    normalize: str
    max_cells: Optional[int]
    max_path_bytes: Optional[int]

class _TrajectoryOptions(TypedDict, total=False):
    v: Optional[_F64]
    a: Optional[_F64]
    axes: Optional[Sequence[str]]
    savgol_window: float
    savgol_order: int

class _ReadOptions(TypedDict, total=False):
    derivatives: str
    axes: Optional[Sequence[str]]
    columns: Optional[Mapping[str, str]]
    units: Optional[Mapping[str, str]]
    rate: Optional[float]
    max_gap: float
    savgol_window: float
    savgol_order: int

@overload
def dtw(
    a: _F64, b: _F64, *, path: Literal[False] = ..., **options: Unpack[_DtwOptions]
) -> float: ...
@overload
def dtw(
    a: _F64, b: _F64, *, path: Literal[True], **options: Unpack[_DtwOptions]
) -> tuple[float, npt.NDArray[np.int64]]: ...

@final
class Trajectory:
    def __new__(
        cls,
        t: _F64,
        x: _F64,
        **options: Unpack[_TrajectoryOptions],
    ) -> Trajectory: ...
    @property
    def axes(self) -> list[str]: ...
    @property
    def t(self) -> _F64: ...
    @property
    def x(self) -> _F64: ...
    @property
    def v(self) -> _F64: ...
    @property
    def a(self) -> _F64: ...
    @property
    def dt(self) -> float: ...
    def __len__(self) -> int: ...
    def write_csv(self, path: _Path) -> None: ...

# Demonstration repeats Trajectory's properties: the two are unrelated classes at run time, and
# stubtest does not check what a class inherits from a base the module does not have.
@final
class Demonstration:
    def __new__(
        cls,
        t: _F64,
        x: _F64,
        f: _F64,
        **options: Unpack[_TrajectoryOptions],
    ) -> Demonstration: ...
    @property
    def trajectory(self) -> Trajectory: ...
    @property
    def axes(self) -> list[str]: ...
    @property
    def t(self) -> _F64: ...
    @property
    def x(self) -> _F64: ...
    @property
    def v(self) -> _F64: ...
    @property
    def a(self) -> _F64: ...
    @property
    def f(self) -> _F64: ...
    @property
    def dt(self) -> float: ...
    def __len__(self) -> int: ...
    def write_csv(self, path: _Path) -> None: ...

def read_demonstration(
    path: _Path,
    **options: Unpack[_ReadOptions],
) -> Demonstration: ...
def read_trajectory(
    path: _Path,
    **options: Unpack[_ReadOptions],
) -> Trajectory: ...

class ForceProfile(NamedTuple):
    t: _F64
    force: _F64
    distance: _F64
    status: npt.NDArray[np.uint8]
    axes: list[str]

class StepOutput(NamedTuple):
    force: _F64
    model_force: _F64
    distance: _F64
    nearest: npt.NDArray[np.int64]
    status: npt.NDArray[np.uint8]

@final
class Policy:
    @overload
    def force_profile(self, t: Union[Trajectory, Demonstration]) -> ForceProfile: ...
    @overload
    def force_profile(
        self,
        t: _F64,
        x: _F64,
        v: Optional[_F64] = ...,
        a: Optional[_F64] = ...,
        *,
        axes: Optional[Sequence[str]] = ...,
    ) -> ForceProfile: ...
    def step(self, x: _F64, v: _F64, a: _F64) -> StepOutput: ...
    def step_into(
        self,
        x: _F64,
        v: _F64,
        a: _F64,
        force_out: _F64,
        status_out: Optional[npt.NDArray[np.uint8]] = ...,
    ) -> int: ...
    def reset(self) -> None: ...
    def save(self, path: _Path) -> None: ...
    def to_bytes(self) -> bytes: ...
    @staticmethod
    def from_bytes(data: bytes) -> Policy: ...
    def set_limits(
        self,
        *,
        clamp: Optional[float] = ...,
        force_margin: Optional[float] = ...,
        distance_threshold: Optional[float] = ...,
        strict: Optional[bool] = ...,
    ) -> None: ...
    @property
    def limits(self) -> dict[str, Any]: ...
    @property
    def method(self) -> str: ...
    @property
    def axes(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def derivatives(self) -> str: ...
    @property
    def training_size(self) -> tuple[int, int]: ...
    @property
    def force_ranges(self) -> _F64: ...
    @property
    def force_bounds(self) -> _F64: ...

def fit_policy(
    demos: Sequence[Demonstration],
    method: str = ...,
    *,
    reference: Union[int, str] = ...,
    aligned: bool = ...,
    derivatives: str = ...,
    band: Optional[int] = ...,
    **options: Any,
) -> Policy: ...
def load_policy(path: _Path) -> Policy: ...
def reproduce_table1(
    out: Optional[_Path] = ...,
    *,
    fixtures: Optional[_Path] = ...,
    seeds: int = ...,
    demo_sets: int = ...,
) -> dict[str, Any]: ...

def claims_map(
    out: Optional[_Path] = ...,
    *,
    sets: int = ...,
    presets: Optional[Sequence[str]] = ...,
    configurations: Optional[Sequence[dict[str, Any]]] = ...,
    search: bool = ...,
    backend: str = ...,
    git_commit: Optional[str] = ...,
    rustc: Optional[str] = ...,
) -> dict[str, Any]: ...
def tune(
    demos: Sequence[Demonstration],
    method: str = ...,
    *,
    grid: Optional[dict[str, Sequence[Any]]] = ...,
    reference: Union[int, str] = ...,
    aligned: bool = ...,
    derivatives: str = ...,
    band: Optional[int] = ...,
    backend: str = ...,
    **options: Any,
) -> dict[str, Any]: ...
