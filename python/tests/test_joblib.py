"""Fitted regressors and a policy sent to joblib's worker processes (pickled there and
back) predict bit for bit what they predict in this process. joblib comes with
scikit-learn; skipped where it is not installed."""

import numpy as np
import pytest

import forcegen

joblib = pytest.importorskip("joblib", reason="joblib (scikit-learn's dependency) is not installed")

DEMOS = ["demo1.csv", "demo2.csv", "demo3.csv"]


def data(n=200, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-2, 2, size=(n, 2))
    y = np.sin(2 * X[:, 0]) + 0.5 * X[:, 1] ** 2 + 0.01 * rng.normal(size=n)
    return X, y


def predict(est, Q):
    return est.predict(Q)


def profile(policy, t, x, v, a):
    """The force profile and a step loop along a desired motion given as arrays."""
    prof = policy.force_profile(t, x, v, a)
    policy.reset()
    steps = np.array([policy.step(x[k], v[k], a[k]).force for k in range(0, len(t), 97)])
    return prof.force, prof.status, steps


def test_parallel_regressors_predict_as_the_serial_ones():
    X, y = data()
    fitted = [
        forcegen.LinearRegression().fit(X, y),
        forcegen.LWR(bandwidth=0.3).fit(X, y),
        forcegen.LWPR(epochs=3).fit(X, y),
        forcegen.RFWR(init_d=5.0, epochs=3).fit(X, y),
    ]
    queries = [data(100, seed=s)[0] for s in (3, 4)]
    jobs = [(est, Q) for est in fitted for Q in queries]
    serial = [predict(est, Q) for est, Q in jobs]
    parallel = joblib.Parallel(n_jobs=2)(joblib.delayed(predict)(est, Q) for est, Q in jobs)
    assert len(parallel) == len(serial)
    for got, want in zip(parallel, serial):
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, want)
    # The workers really had the fitted models: the predictions are not a constant.
    assert all(np.ptp(p) > 0 for p in serial)


def test_parallel_policy_predicts_as_the_serial_one(fixtures):
    demos = [forcegen.read_demonstration(fixtures / d) for d in DEMOS]
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    motions = []
    for k, scale in enumerate((0.8, 1.0, 1.1)):
        d = demos[k]
        x = np.ascontiguousarray(d.x * [scale, 1.0])
        motions.append((d.t, x, d.v * [scale, 1.0], d.a * [scale, 1.0]))
    serial = [profile(policy, *m) for m in motions]
    policy.reset()
    parallel = joblib.Parallel(n_jobs=2)(joblib.delayed(profile)(policy, *m) for m in motions)
    for got, want in zip(parallel, serial):
        for g, w in zip(got, want):
            assert g.dtype == w.dtype
            np.testing.assert_array_equal(g, w)
    assert np.all(np.isfinite(serial[0][0])) and np.ptp(serial[0][0]) > 0
