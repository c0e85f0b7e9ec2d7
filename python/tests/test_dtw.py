import json
import threading
import time

import numpy as np
import pytest

import forcegen
from conftest import run_cli, write_csv


def test_known_alignment():
    a = np.array([0.0, 1.0, 2.0, 3.0])
    b = np.array([0.0, 1.0, 1.0, 2.0, 3.0])
    assert forcegen.dtw(a, b) == 0.0
    d, path = forcegen.dtw(a, b, path=True)
    assert d == 0.0
    assert path.dtype == np.int64 and path.shape == (5, 2)
    assert path.tolist() == [[0, 0], [1, 1], [1, 2], [2, 3], [3, 4]]
    # One channel as a column is the same series.
    assert forcegen.dtw(a.reshape(-1, 1), b.reshape(-1, 1)) == 0.0
    assert forcegen.dtw(np.array([0.0, 0.0, 1.0, 3.0]), np.array([0.0, 1.0, 1.0])) == 2.0


@pytest.mark.parametrize("band", [None, 7])
def test_equals_the_cli(tmp_path, cli, band):
    rng = np.random.default_rng(5)
    a = np.cumsum(rng.normal(size=(80, 3)), axis=0)
    b = np.cumsum(rng.normal(size=(65, 3)), axis=0)
    write_csv(tmp_path / "a.csv", ["c0", "c1", "c2"], a.T)
    write_csv(tmp_path / "b.csv", ["c0", "c1", "c2"], b.T)
    extra = [] if band is None else ["--band", band]
    plain = json.loads(run_cli(cli, "dtw", tmp_path / "a.csv", tmp_path / "b.csv", "--json", *extra))
    with_path = json.loads(
        run_cli(cli, "dtw", tmp_path / "a.csv", tmp_path / "b.csv", "--json", "--path", *extra)
    )
    assert forcegen.dtw(a, b, band=band) == plain["distance"]
    d, path = forcegen.dtw(a, b, band=band, path=True)
    assert d == with_path["distance"]
    assert path.tolist() == with_path["path"]
    # Normalization, as the CLI's --normalize.
    series = json.loads(
        run_cli(cli, "dtw", tmp_path / "a.csv", tmp_path / "b.csv", "--json", "--normalize", "series", *extra)
    )
    assert forcegen.dtw(a, b, band=band, normalize="series") == series["distance"]


def test_weights_scale_channels():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(40, 2)), rng.normal(size=(30, 2))
    w = np.array([4.0, 0.25])
    scaled = forcegen.dtw(a * np.sqrt(w), b * np.sqrt(w))
    assert forcegen.dtw(a, b, weights=w) == pytest.approx(scaled, rel=1e-12)
    # A zero weight ignores that channel.
    assert forcegen.dtw(a, b, weights=np.array([1.0, 0.0])) == pytest.approx(
        forcegen.dtw(a[:, :1].copy(), b[:, :1].copy()), rel=1e-12
    )


def test_agrees_with_dtaidistance():
    dtw_ndim = pytest.importorskip("dtaidistance.dtw_ndim")
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(120, 6)), rng.normal(size=(100, 6))
    ours = forcegen.dtw(a, b)
    theirs = dtw_ndim.distance(a, b, use_c=True)
    assert ours == pytest.approx(theirs, rel=1e-12)
    assert forcegen.dtw(a, b, band=30) == pytest.approx(
        dtw_ndim.distance(a, b, window=31, use_c=True), rel=1e-12
    )


@pytest.mark.parametrize(
    "bad, words",
    [
        (np.zeros(4, dtype=np.complex128), "dtype complex128"),
        (np.array(["a", "b"]), "dtype <U1"),
        (np.array([0.0, np.nan, 1.0]), "non-finite value NaN in series `a` at row 1"),
        (np.zeros((3, 2, 2)), "1-D (n samples) or 2-D"),
        (np.zeros(0), "empty"),
    ],
)
def test_bad_inputs_raise_invalid_input(bad, words):
    with pytest.raises(forcegen.InvalidInput) as e:
        forcegen.dtw(bad, np.zeros(3))
    assert words in str(e.value)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    "given",
    [
        np.arange(10),
        np.arange(10, dtype=np.float32),
        list(range(10)),
        np.ascontiguousarray(np.tile(np.arange(10.0), (4, 1)).T)[:, 1],
        np.tile(np.arange(10.0), (4, 1))[1],
        np.arange(20.0)[::2] / 2,
    ],
)
def test_numeric_inputs_are_converted_by_numpy(given):
    b = np.array([0.5, 3.0, 7.25])
    want = forcegen.dtw(np.asarray(given, dtype=np.float64).copy(), b)
    assert forcegen.dtw(given, b) == want
    assert forcegen.dtw(given, list(b)) == want


def test_bad_options():
    a = np.zeros((5, 2))
    with pytest.raises(forcegen.InvalidInput, match="has 2 channels but `b` has 3"):
        forcegen.dtw(a, np.zeros((5, 3)))
    with pytest.raises(forcegen.InvalidInput, match="band"):
        forcegen.dtw(a, a, band=-1)
    with pytest.raises(forcegen.InvalidInput, match="normalization"):
        forcegen.dtw(a, a, normalize="zscore")
    with pytest.raises(forcegen.InvalidInput, match="weights given for 2 channels"):
        forcegen.dtw(a, a, weights=np.ones(3))
    with pytest.raises(forcegen.TooLarge, match="max_cells"):
        forcegen.dtw(a, a, max_cells=10)
    assert issubclass(forcegen.TooLarge, forcegen.ForcegenError)


def test_gil_is_released():
    rng = np.random.default_rng(3)
    # Large enough to take well over 0.03 s on a fast machine (6000 × 6000 took 0.029 s).
    a, b = rng.normal(size=(15000, 3)), rng.normal(size=(15000, 3))
    stamps = []
    stop = threading.Event()

    def tick():
        # Each iteration needs the GIL to read the clock after its sleep: with the GIL
        # held by the DTW, no stamp can fall inside the call.
        while not stop.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.001)

    worker = threading.Thread(target=tick)
    worker.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        forcegen.dtw(a, b)
        end = time.perf_counter()
    finally:
        stop.set()
        worker.join()
    inside = sum(start < s < end for s in stamps)
    assert end - start > 0.03, f"the DTW took only {end - start:.4f} s; make it longer"
    assert inside >= 3, f"{inside} ticks of the other thread during {end - start:.3f} s of DTW"
