import copy
import inspect

import numpy as np
import pytest

import forcegen
from forcegen import _forcegen
from conftest import read_csv, run_cli, write_csv


def data(n=300, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, 2))
    y = np.sin(2 * X[:, 0]) + 0.5 * X[:, 1] ** 2 + 0.01 * rng.normal(size=n)
    return X, y


def cli_predict(cli, tmp_path, X, y, Q, method, *flags):
    write_csv(tmp_path / "train.csv", ["a", "b", "y"], [X[:, 0], X[:, 1], y])
    write_csv(tmp_path / "query.csv", ["a", "b"], [Q[:, 0], Q[:, 1]])
    run_cli(cli, "regress", "--method", method, "--train", tmp_path / "train.csv",
            "--query", tmp_path / "query.csv", "--out", tmp_path / "pred.csv", *flags)
    header, rows = read_csv(tmp_path / "pred.csv")
    return {h: rows[:, k] for k, h in enumerate(header)}


def test_linear_regression_recovers_a_plane_and_equals_the_cli(tmp_path, cli):
    rng = np.random.default_rng(4)
    X = rng.normal(size=(50, 2))
    y = 3.0 * X[:, 0] - 2.0 * X[:, 1] + 0.5
    model = forcegen.LinearRegression().fit(X, y)
    np.testing.assert_allclose(model.coef_, [3.0, -2.0], atol=1e-12)
    assert model.intercept_ == pytest.approx(0.5, abs=1e-12)
    Q = rng.normal(size=(20, 2))
    want = cli_predict(cli, tmp_path, X, y, Q, "lr")["y_pred"]
    np.testing.assert_allclose(model.predict(Q), want, rtol=0, atol=1e-12)
    assert model.n_features_in_ == 2


def test_lwr_equals_the_cli(tmp_path, cli):
    X, y = data()
    Q = np.ascontiguousarray(data(40, seed=9)[0])
    model = forcegen.LWR(fields=30, bandwidth=0.3, ridge=1e-6, seed=3).fit(X, y)
    want = cli_predict(cli, tmp_path, X, y, Q, "lwr", "--set", "fields=30", "--set",
                       "bandwidth=0.3", "--set", "seed=3")["y_pred"]
    got = model.predict(Q)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert np.max(np.abs(got - (np.sin(2 * Q[:, 0]) + 0.5 * Q[:, 1] ** 2))) < 0.3
    values, supported = model.predict(np.array([[0.0, 0.0], [1e3, 1e3]]), return_support=True)
    assert supported.tolist() == [True, False]
    assert model.n_receptive_fields_ <= 30


def test_lwpr_equals_the_cli(tmp_path, cli):
    X, y = data()
    Q = np.array([[0.1, 0.2], [-1.0, 1.0], [1.5, -0.5]])
    model = forcegen.LWPR().fit(X, y)
    # The library's defaults: 10 epochs, shuffled with seed 0.
    want = cli_predict(cli, tmp_path, X, y, Q, "lwpr", "--epochs", "10", "--order", "shuffle",
                       "--seed", "0")
    values, conf = model.predict(Q, return_confidence=True)
    np.testing.assert_allclose(values, want["y_pred"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(conf, want["confidence"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(model.predict(Q), values)
    assert model.n_updates_ == 10 * len(y)
    # Far from every receptive field: no support, 0 and an infinite bound.
    v, c = model.predict(np.array([[100.0, 100.0]]), return_confidence=True)
    assert v[0] == 0.0 and np.isinf(c[0])
    # The metric-adaptation settings reach the library as the CLI's --set does.
    fixed = forcegen.RFWR(init_d=5.0, update_d=False).fit(X, y)
    want = cli_predict(cli, tmp_path, X, y, Q, "rfwr", "--epochs", "10", "--order", "shuffle",
                       "--seed", "0", "--set", "init_d=5", "--set", "update_d=false")
    np.testing.assert_allclose(fixed.predict(Q), want["y_pred"], rtol=0, atol=1e-12)
    assert not np.array_equal(fixed.predict(Q), values)


def test_lwpr_incremental_learning_is_the_batch_fit():
    X, y = data(120)
    batch = forcegen.LWPR(epochs=2, shuffle=False).fit(X, y)
    parts = forcegen.LWPR().partial_fit(X[:50], y[:50]).partial_fit(X[50:], y[50:])
    parts.partial_fit(X, y)
    one = forcegen.LWPR()
    for _ in range(2):
        for xi, yi in zip(X, y):
            one.update(xi, yi)
    Q = data(30, seed=7)[0]
    np.testing.assert_array_equal(parts.predict(Q), batch.predict(Q))
    np.testing.assert_array_equal(one.predict(Q), batch.predict(Q))
    assert one.n_updates_ == 2 * len(y)


def test_rfwr_equals_the_cli(tmp_path, cli):
    X, y = data()
    Q = np.array([[0.1, 0.2], [-1.0, 1.0], [1.5, -0.5]])
    model = forcegen.RFWR(init_d=5.0).fit(X, y)
    want = cli_predict(cli, tmp_path, X, y, Q, "rfwr", "--epochs", "10", "--order", "shuffle",
                       "--seed", "0", "--set", "init_d=5")
    values, conf = model.predict(Q, return_confidence=True)
    np.testing.assert_allclose(values, want["y_pred"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(conf, want["confidence"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(model.predict(Q), values)
    truth = np.sin(2 * Q[:, 0]) + 0.5 * Q[:, 1] ** 2
    assert np.max(np.abs(values - truth)) < 0.3
    assert model.n_updates_ == 10 * len(y) and model.n_pruned_ == 0
    v, c = model.predict(np.array([[100.0, 100.0]]), return_confidence=True)
    assert v[0] == 0.0 and np.isinf(c[0])


@pytest.mark.parametrize("cls", [forcegen.LWPR, forcegen.RFWR])
def test_partial_fit_over_chunks_is_the_unshuffled_fit(cls):
    # Chunks in order, one pass each, are what `fit(shuffle=False)` presents per epoch:
    # the same updates in the same order, so the same model bit for bit.
    X, y = data(120)
    batch = cls(epochs=3, shuffle=False).fit(X, y)
    chunked = cls()
    for _ in range(3):
        for lo in range(0, len(y), 25):
            chunked.partial_fit(X[lo : lo + 25], y[lo : lo + 25])
    single = cls().partial_fit(X[:1], y[:1])  # one row is a chunk too
    for xi, yi in zip(X[1:], y[1:]):
        single.update(xi, yi)
    Q = data(30, seed=7)[0]
    np.testing.assert_array_equal(chunked.predict(Q), batch.predict(Q))
    np.testing.assert_array_equal(
        single.predict(Q), cls(epochs=1, shuffle=False).fit(X, y).predict(Q)
    )
    assert chunked.n_updates_ == 3 * len(y) == batch.n_updates_
    assert chunked.n_receptive_fields_ == batch.n_receptive_fields_
    # A shuffled fit sees the rows in another order: close to, not equal to, the chunks.
    shuffled = cls(epochs=3).fit(X, y)
    truth = np.sin(2 * Q[:, 0]) + 0.5 * Q[:, 1] ** 2
    for m in (chunked, shuffled):
        assert np.sqrt(np.mean((m.predict(Q) - truth) ** 2)) < 0.3


@pytest.mark.parametrize("cls", [forcegen.LWPR, forcegen.RFWR])
def test_partial_fit_checks_n_features_across_calls(cls):
    X, y = data(60)
    est = cls().partial_fit(X[:30], y[:30])
    assert est.n_features_in_ == 2
    updates = est.n_updates_
    with pytest.raises(forcegen.InvalidInput, match="X has 3 features, but .* expecting 2"):
        est.partial_fit(np.zeros((5, 3)), np.zeros(5))
    with pytest.raises(forcegen.InvalidInput, match="Expected 2D array"):
        est.partial_fit(X[:5, 0], y[:5])
    with pytest.raises(forcegen.InvalidInput, match="row 1, column 0"):
        bad = X[30:35].copy()
        bad[1, 0] = np.nan
        est.partial_fit(bad, y[30:35])
    assert est.n_updates_ == updates  # a refused chunk teaches nothing
    est.partial_fit(X[30:], y[30:])
    assert est.n_updates_ == updates + 30 and est.n_features_in_ == 2
    # A failed first call leaves the estimator unfitted.
    fresh = cls(max_fields=0)
    with pytest.raises(forcegen.InvalidInput, match="max_fields"):
        fresh.partial_fit(X, y)
    assert not fresh.__sklearn_is_fitted__()
    with pytest.raises(AttributeError):
        fresh.n_features_in_


def test_keyword_arguments_are_the_librarys_tables():
    for cls in (forcegen.LWR, forcegen.LWPR, forcegen.RFWR):
        specs = cls._native.params()
        params = cls().get_params()
        assert list(params) == [s["name"] for s in specs], cls.__name__
        assert params == {s["name"]: s["default"] for s in specs}, cls.__name__
        assert list(inspect.signature(cls).parameters) == list(params)
        # Keyword-only, as scikit-learn's estimators take their parameters (decision 0091).
        kinds = {p.kind for p in inspect.signature(cls).parameters.values()}
        assert kinds == {inspect.Parameter.KEYWORD_ONLY}, cls.__name__
        first = specs[0]["name"]
        assert cls(**{first: specs[0]["default"]}).get_params() == params
        with pytest.raises(TypeError, match="positional"):
            cls(specs[0]["default"])
        for s in specs:  # the docstring says each one's meaning, domain and default
            assert f"    {s['name']}:\n        {s['doc']} ({s['domain']}; default" in cls.__doc__
    # The library's defaults, as its tables give them (the row order of a fit is
    # `shuffle` and `seed`, LWR's placement `seed` and `centres`).
    lwpr = forcegen.LWPR().get_params()
    assert (lwpr["init_d"], lwpr["epochs"], lwpr["shuffle"], lwpr["seed"]) == (25.0, 10, True, 0)
    assert lwpr["norm_in"] is None and forcegen.RFWR().init_p == 1e4
    assert forcegen.LWR().get_params() == {
        "fields": 30, "bandwidth": 1.0, "ridge": 1e-6, "seed": 0, "centres": None, "odd": False,
    }
    by_name = {s["name"]: s for s in _forcegen._RfwrModel.params()}
    assert by_name["max_fields"]["range"] == (1, 10000) and by_name["w_gen"]["domain"] == "(0, 1)"
    with pytest.raises(TypeError):
        forcegen.RFWR(diag_only=True)  # LWPR's, not RFWR's


def test_get_set_params_and_clone():
    est = forcegen.LWR(fields=7)
    assert est.get_params()["fields"] == 7
    assert est.set_params(bandwidth=0.3) is est and est.bandwidth == 0.3
    with pytest.raises(forcegen.InvalidInput, match="expected one of"):
        est.set_params(width=1.0)
    X, y = data(80)
    fitted = forcegen.LWPR(epochs=3).fit(X, y)
    twin = copy.deepcopy(fitted)
    twin.partial_fit(X, y)
    assert twin.n_updates_ == fitted.n_updates_ + len(y)
    assert "LWPR(" in repr(fitted) and "epochs=3" in repr(fitted)
    sklearn_base = pytest.importorskip("sklearn.base")
    clone = sklearn_base.clone(est)
    assert clone.get_params() == est.get_params()


def test_errors():
    X, y = data(40)
    for est in (forcegen.LinearRegression(), forcegen.LWR(), forcegen.LWPR(), forcegen.RFWR()):
        with pytest.raises(forcegen.NotFittedError, match="not fitted"):
            est.predict(X)
        with pytest.raises(forcegen.InvalidInput, match="2-D"):
            est.fit(X[:, 0].copy(), y)
        with pytest.raises(forcegen.InvalidInput, match="rows of inputs vs targets"):
            est.fit(X, y[:-1].copy())
        bad = X.copy()
        bad[3, 1] = np.inf
        with pytest.raises(forcegen.InvalidInput, match="row 3, column 1"):
            est.fit(bad, y)
        with pytest.raises(forcegen.InvalidInput, match="2-D"):
            est.fit(np.zeros((40, 2))[:, 0], y)  # a strided 1-D view: the ndim first
        with pytest.raises(forcegen.InvalidInput, match="dtype complex128"):
            est.fit(X.astype(np.complex128), y)
        est.fit(X, y)
        with pytest.raises(forcegen.InvalidInput, match="3 features"):
            est.predict(np.zeros((2, 3)))
    with pytest.raises(forcegen.InvalidInput, match="bandwidth"):
        forcegen.LWR(bandwidth=-1.0).fit(X, y)
    with pytest.raises(forcegen.InvalidInput, match="w_gen"):
        forcegen.LWPR(w_gen=2.0).fit(X, y)
    with pytest.raises(forcegen.InvalidInput, match="constant"):
        forcegen.LinearRegression().fit(np.ones((10, 1)), np.arange(10.0))
