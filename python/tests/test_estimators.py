"""The regressors without scikit-learn: numpy-style inputs, parameter checks, pickling,
and the docstrings and signatures of the native functions (scikit-learn's own checks are
in test_sklearn.py)."""

import copy
import inspect
import pickle

import numpy as np
import pytest

import forcegen

ESTIMATORS = [
    forcegen.LinearRegression(),
    forcegen.LWR(),
    forcegen.LWPR(),
    forcegen.RFWR(),
]


def data(n=200, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, 2))
    y = np.sin(2 * X[:, 0]) + 0.5 * X[:, 1] ** 2 + 0.01 * rng.normal(size=n)
    return X, y


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_numpy_style_inputs_fit_as_float64(est):
    X, y = data()
    want = copy.deepcopy(est).fit(X, y).predict(X)
    Xi = np.round(X * 100).astype(np.int64)
    want_int = copy.deepcopy(est).fit(Xi.astype(np.float64), y).predict(Xi.astype(np.float64))
    for given_X, given_y, ref, Q in [
        (X.tolist(), y.tolist(), want, X),
        (np.asfortranarray(X), y, want, X),
        (np.repeat(X, 2, axis=0)[::2], np.repeat(y, 2)[::2], want, X[::-1][::-1]),
        (Xi, y, want_int, Xi.astype(np.float32)),
    ]:
        got = copy.deepcopy(est).fit(given_X, given_y).predict(Q)
        np.testing.assert_array_equal(got, ref)
    f32 = X.astype(np.float32)
    got = copy.deepcopy(est).fit(f32, y.astype(np.float32)).predict(f32)
    ref = copy.deepcopy(est).fit(f32.astype(np.float64), y.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(got, ref.predict(f32.astype(np.float64)))


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_one_dimensional_X_follows_scikit_learns_rule(est):
    X, y = data()
    with pytest.raises(ValueError, match=r"Expected 2D array, got 1D array.*reshape\(-1, 1\)"):
        est.fit(X[:, 0], y)
    est = copy.deepcopy(est).fit(X[:, :1], y)
    with pytest.raises(ValueError, match="Expected 2D array"):
        est.predict(X[:, 0])
    with pytest.raises(ValueError, match="X has 2 features, but .* is expecting 1 features"):
        est.predict(X)


@pytest.mark.parametrize(
    "est, name, words",
    [
        (forcegen.LWR(fields=-1), "fields", "allowed range is 1 to 10000"),
        (forcegen.LWR(fields=0), "fields", "allowed range is 1 to 10000"),
        (forcegen.LWR(fields=2.5), "fields", "an integer from 1 to 10000"),
        (forcegen.LWR(seed=-3), "seed", "allowed range is 0 to 18446744073709551615"),
        (forcegen.LWR(bandwidth="wide"), "bandwidth", "a real number"),
        (forcegen.LWR(odd=1), "odd", "True or False"),
        (forcegen.LWPR(epochs=-1), "epochs", "allowed range is 1 to 100000"),
        (forcegen.LWPR(max_fields=0), "max_fields", "allowed range is 1 to"),
        (forcegen.LWPR(seed=2**64), "seed", "allowed range is 0 to"),
        (forcegen.LWPR(init_d=None), "init_d", "a real number"),
        (forcegen.RFWR(epochs=0), "epochs", "allowed range is 1 to 100000"),
        (forcegen.RFWR(max_fields=10001), "max_fields", "allowed range is 1 to 10000"),
        (forcegen.RFWR(shuffle="yes"), "shuffle", "True or False"),
        (forcegen.RFWR(w_gen=1.5), "w_gen", "must lie in (0, 1)"),
        (forcegen.RFWR(init_p=0.0), "init_p", "must be finite and > 0"),
        (forcegen.RFWR(w_prune=0.05), "w_prune", "must be finite and > w_gen = 0.1"),
        (forcegen.RFWR(norm_in=[1.0, -2.0]), "norm_in", "every entry must be finite and > 0"),
        (forcegen.RFWR(init_alpha=0.0), "init_alpha", "must be finite and > 0"),
        (forcegen.RFWR(penalty=-1.0), "penalty", "must be finite and ≥ 0"),
        (forcegen.RFWR(update_d="no"), "update_d", "True or False"),
    ],
)
def test_invalid_parameters_raise_value_error_naming_them(est, name, words):
    X, y = data(50)
    with pytest.raises(ValueError) as e:
        est.fit(X, y)
    assert isinstance(e.value, forcegen.InvalidInput)
    assert f"`{name}`" in str(e.value) and words in str(e.value)


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_fitted_regressors_pickle_to_identical_predictions(est):
    X, y = data()
    Q = data(50, seed=7)[0]
    est = copy.deepcopy(est).fit(X, y)
    for proto in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(est, protocol=proto))
        assert type(back) is type(est) and back.get_params().keys() == est.get_params().keys()
        np.testing.assert_array_equal(back.predict(Q), est.predict(Q))
        assert back.n_features_in_ == 2
    np.testing.assert_array_equal(copy.deepcopy(est).predict(Q), est.predict(Q))
    unfitted = pickle.loads(pickle.dumps(type(est)()))
    assert unfitted._model is None


def test_pickled_lwpr_keeps_learning_as_the_original():
    X, y = data()
    a = forcegen.LWPR(epochs=2).fit(X, y)
    b = pickle.loads(pickle.dumps(a))
    X2, y2 = data(60, seed=3)
    a.partial_fit(X2, y2)
    b.partial_fit(X2, y2)
    np.testing.assert_array_equal(a.predict(X), b.predict(X))
    assert a.n_updates_ == b.n_updates_


def test_pickled_rfwr_keeps_learning_as_the_original():
    X, y = data()
    a = forcegen.RFWR(epochs=2).fit(X, y)
    b = pickle.loads(pickle.dumps(a))
    X2, y2 = data(60, seed=3)
    a.partial_fit(X2, y2)
    b.partial_fit(X2, y2)
    np.testing.assert_array_equal(a.predict(X), b.predict(X))
    assert a.n_updates_ == b.n_updates_ and a.n_receptive_fields_ == b.n_receptive_fields_


def test_model_bytes_are_checked():
    X, y = data()
    native = forcegen.LWR().fit(X, y)._model
    raw = native.to_bytes()
    assert raw[:4] == b"FGRG" and raw[4] == 1
    cls = type(native)
    np.testing.assert_array_equal(cls.from_bytes(raw).predict(X)[0], native.predict(X)[0])
    rfwr = type(forcegen.RFWR(epochs=1).fit(X, y)._model)
    with pytest.raises(forcegen.ModelFileError, match="kind 1, not a RFWR"):
        rfwr.from_bytes(raw)
    for bad, words in [
        (b"nope", "do not start with"),
        (raw[:4] + bytes([9]) + raw[5:], "format version 9"),
        (raw[:5] + bytes([0]) + raw[6:], "not a LWR"),
        (raw[:-5], "LWR"),
    ]:
        with pytest.raises(forcegen.ModelFileError, match=words):
            cls.from_bytes(bad)


def test_docstrings_and_signatures():
    assert len(forcegen.Policy.step.__doc__.strip().splitlines()) > 5
    sig = str(inspect.signature(forcegen.read_demonstration))
    assert "Ellipsis" not in sig and "max_gap=5.0" in sig
    assert "max_gap=5.0" in str(inspect.signature(forcegen.read_trajectory))
