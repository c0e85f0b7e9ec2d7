"""Demonstrations and trajectories pickle through versioned bytes (a tag, a format
version, the value in postcard) and come back equal, bit for bit; bytes that are not
theirs are refused with a message."""

import copy
import pickle

import numpy as np
import pytest

import forcegen


def same(a, b):
    assert type(a) is type(b)
    assert a.axes == b.axes
    for name in ("t", "x", "v", "a") + (("f",) if hasattr(a, "f") else ()):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_demonstrations_and_trajectories_round_trip(fixtures):
    demo = forcegen.read_demonstration(fixtures / "demo2.csv")
    for value in (demo, demo.trajectory):
        same(pickle.loads(pickle.dumps(value)), value)
        same(copy.deepcopy(value), value)
        same(copy.copy(value), value)


def test_a_fit_from_unpickled_demonstrations_is_the_same_policy(fixtures):
    demos = [forcegen.read_demonstration(fixtures / f"demo{k}.csv") for k in (1, 2, 3)]
    back = pickle.loads(pickle.dumps(demos))
    a = forcegen.fit_policy(demos, "lwr", reference=2)
    b = forcegen.fit_policy(back, "lwr", reference=2)
    assert a.to_bytes() == b.to_bytes()


def test_demonstrations_cross_joblib_workers(fixtures):
    joblib = pytest.importorskip("joblib", reason="joblib is not installed")
    demo = forcegen.read_demonstration(fixtures / "demo1.csv")
    got = joblib.Parallel(n_jobs=2)(joblib.delayed(lambda d: d)(demo) for _ in range(2))
    for d in got:
        same(d, demo)


def test_foreign_or_damaged_bytes_are_refused():
    t = np.arange(100) * 0.001
    traj = forcegen.Trajectory(t, np.c_[t, 2 * t], axes=["n", "p"])
    good = pickle.dumps(traj)
    fn, (data,) = traj.__reduce__()
    with pytest.raises(forcegen.InvalidInput, match="not the pickled bytes of a forcegen trajectory"):
        fn(b"FGDM" + data[4:])
    with pytest.raises(forcegen.InvalidInput, match="format version 9"):
        fn(data[:4] + b"\x09" + data[5:])
    with pytest.raises(forcegen.InvalidInput, match="truncated"):
        fn(data[: len(data) // 2])
    assert pickle.loads(good).axes == ["n", "p"]
