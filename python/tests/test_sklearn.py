"""scikit-learn's own estimator checks and tools on the regressors; skipped where
scikit-learn is not installed (it is an optional test dependency)."""

import numpy as np
import pytest

import forcegen

sklearn = pytest.importorskip("sklearn", reason="scikit-learn is not installed")

ESTIMATORS = [forcegen.LinearRegression(), forcegen.LWR(), forcegen.LWPR(), forcegen.RFWR()]


def data(n=200, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, 2))
    y = np.sin(2 * X[:, 0]) + 0.5 * X[:, 1] ** 2 + 0.01 * rng.normal(size=n)
    return X, y

import sklearn.metrics  # noqa: E402
from sklearn.base import clone, is_regressor  # noqa: E402
from sklearn.model_selection import GridSearchCV, cross_val_score  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402
from sklearn.utils.estimator_checks import parametrize_with_checks  # noqa: E402

#: Checks that cannot apply, with the reason (listed in python/README.md).
_SMALL = (
    "LWR's 30 default receptive fields need more samples than this check's 10 to 30: fit "
    "raises InvalidInput 'no usable receptive field'"
)
_LWPR_SCORE = (
    "LWPR with its reference defaults (init_d=25, 10 epochs) scores R^2 below the check's "
    "0.5 on 200 samples of 10 standardized features"
)
_RFWR_SCORE = (
    "RFWR with its defaults (init_d=25) makes one receptive field per sample "
    "of the check's 200 in 10 standardized features; none sees the 2(n + 1) = 22 samples "
    "that make a field trusted, so no prediction is supported (0) and R^2 is 0, below 0.5"
)
EXPECTED_FAILED: "dict[str, dict[str, str]]" = {
    "LWR": {
        "check_estimators_dtypes": _SMALL,
        "check_dtype_object": _SMALL,
        "check_regressors_no_decision_function": _SMALL,
        "check_regressors_int": _SMALL,
    },
    "LWPR": {"check_regressors_train": _LWPR_SCORE},
    "RFWR": {"check_regressors_train": _RFWR_SCORE},
}


@parametrize_with_checks(
    ESTIMATORS, expected_failed_checks=lambda est: EXPECTED_FAILED.get(type(est).__name__, {})
)
def test_scikit_learn_estimator_checks(estimator, check):
    check(estimator)


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_cross_val_score_with_default_scoring(est):
    X, y = data(300)
    assert is_regressor(est)
    scores = cross_val_score(est, X, y, cv=3)
    assert scores.shape == (3,) and np.all(np.isfinite(scores))
    fitted = clone(est).fit(X, y)
    assert fitted.score(X, y) == pytest.approx(
        sklearn.metrics.r2_score(y, fitted.predict(X)), abs=1e-12
    )


def test_grid_search_over_lwr_bandwidth():
    X, y = data(300)
    grid = GridSearchCV(forcegen.LWR(), {"bandwidth": [0.2, 0.3, 3.0]}, cv=3).fit(X, y)
    assert grid.best_params_["bandwidth"] in (0.2, 0.3, 3.0)
    assert np.all(np.isfinite(grid.cv_results_["mean_test_score"]))
    assert grid.best_score_ == max(grid.cv_results_["mean_test_score"])


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_pipeline_with_standard_scaler(est):
    X, y = data(300)
    X = X * [100.0, 0.01] + [5.0, -3.0]
    pipe = make_pipeline(StandardScaler(), clone(est))
    scores = cross_val_score(pipe, X, y, cv=3)
    assert np.all(np.isfinite(scores))
    pipe.fit(X, y)
    assert pipe.score(X, y) > 0.0
