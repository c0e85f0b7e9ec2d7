import pickle

import numpy as np
import pytest

import forcegen
from conftest import read_csv, run_cli, write_csv

DEMOS = ["demo1.csv", "demo2.csv", "demo3.csv"]


@pytest.fixture(scope="module")
def demos(fixtures):
    return [forcegen.read_demonstration(fixtures / d) for d in DEMOS]


def test_read_demonstration(fixtures, demos):
    d = demos[0]
    assert d.axes == ["n", "p"]
    n = len(d)
    assert d.t.shape == (n,) and d.x.shape == (n, 2) and d.f.shape == (n, 2)
    assert d.dt == pytest.approx(1e-3)
    header, rows = read_csv(fixtures / "demo1.csv")
    np.testing.assert_array_equal(d.x[:, 0], rows[:, header.index("x_n")])
    np.testing.assert_array_equal(d.f[:, 1], rows[:, header.index("f_p")])
    logged = forcegen.read_demonstration(fixtures / "demo1.csv", derivatives="logged", axes=["p"])
    assert logged.axes == ["p"]
    np.testing.assert_array_equal(logged.v[:, 0], rows[:, header.index("v_p")])


def test_read_with_a_schema_is_the_clis(tmp_path, cli, fixtures):
    """A log with its own column names, in ms and mm, read through `columns` and `units`,
    equals the CLI's reading with --column and --unit; `rate` resamples as --rate."""
    header, rows = read_csv(fixtures / "demo1.csv")
    col = {h: rows[:, k] for k, h in enumerate(header)}
    write_csv(tmp_path / "log.csv", ["stamp_ms", "tool_n_mm", "tool_p_mm", "fz", "fx", "x_cmd"],
              [col["t"] * 1e3, col["x_n"] * 1e3, col["x_p"] * 1e3, col["f_n"], col["f_p"],
               np.zeros(len(rows))])
    schema = dict(
        axes=["n", "p"],
        columns={"t": "stamp_ms", "x_n": "tool_n_mm", "x_p": "tool_p_mm", "f_n": "fz", "f_p": "fx"},
        units={"t": "ms", "x": "mm"},
    )
    d = forcegen.read_demonstration(tmp_path / "log.csv", **schema)
    np.testing.assert_allclose(d.x[:, 0], col["x_n"], rtol=1e-15, atol=0)
    np.testing.assert_array_equal(d.f[:, 1], col["f_p"])
    flags = ["--axes", "n,p", "--column", "t=stamp_ms", "--column", "x_n=tool_n_mm",
             "--column", "x_p=tool_p_mm", "--column", "f_n=fz", "--column", "f_p=fx",
             "--unit", "t=ms,x=mm"]
    run_cli(cli, "resample", tmp_path / "log.csv", "--rate", "500", *flags,
            "--out", tmp_path / "cli.csv")
    cli_header, cli_rows = read_csv(tmp_path / "cli.csv")
    d = forcegen.read_demonstration(tmp_path / "log.csv", **schema, rate=500.0)
    assert d.dt == pytest.approx(2e-3) and len(d) == len(cli_rows)
    for k, axis in enumerate(d.axes):
        np.testing.assert_allclose(d.x[:, k], cli_rows[:, cli_header.index(f"x_{axis}")],
                                   rtol=0, atol=1e-15)
        np.testing.assert_allclose(d.f[:, k], cli_rows[:, cli_header.index(f"f_{axis}")],
                                   rtol=0, atol=1e-12)
    with pytest.raises(forcegen.InvalidInput, match="units"):
        forcegen.read_demonstration(tmp_path / "log.csv", **{**schema, "units": {"x": "ms"}})
    with pytest.raises(forcegen.InvalidInput, match="columns"):
        forcegen.read_demonstration(tmp_path / "log.csv", **{**schema, "columns": {"q": "fz"}})


def test_demonstration_from_arrays_is_the_csvs(demos):
    d = demos[1]
    again = forcegen.Demonstration(d.t, d.x, d.f, axes=["n", "p"])
    # Derivatives recomputed from the positions, as read_demonstration does.
    np.testing.assert_array_equal(again.v, d.v)
    np.testing.assert_array_equal(again.a, d.a)
    given = forcegen.Demonstration(d.t, d.x, d.f, v=d.v, a=d.a, axes=["n", "p"])
    np.testing.assert_array_equal(given.a, d.a)
    one = forcegen.Demonstration(d.t, d.x[:, 0].copy(), d.f[:, 0].copy())
    assert one.axes == ["0"] and one.x.shape == (len(d), 1)


def test_policy_files_are_the_clis(tmp_path, cli, fixtures, demos):
    paths = [fixtures / d for d in DEMOS]
    run_cli(cli, "fit", "--method", "gwdl", "--reference", "3", "--out", tmp_path / "cli.fgp", *paths)
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    policy.save(tmp_path / "py.fgp")
    # The same model file, byte for byte.
    assert (tmp_path / "py.fgp").read_bytes() == (tmp_path / "cli.fgp").read_bytes()
    assert policy.to_bytes() == (tmp_path / "cli.fgp").read_bytes()

    # The CLI predicts with the Python file, Python with the CLI's: the same profile.
    run_cli(cli, "predict", "--policy", tmp_path / "py.fgp", "--desired", fixtures / "demo2.csv",
            "--out", tmp_path / "forces.csv")
    header, rows = read_csv(tmp_path / "forces.csv")
    loaded = forcegen.load_policy(tmp_path / "cli.fgp")
    desired = forcegen.read_trajectory(fixtures / "demo2.csv")
    prof = loaded.force_profile(desired)
    assert prof.axes == ["n", "p"]
    for k, axis in enumerate(prof.axes):
        np.testing.assert_allclose(prof.force[:, k], rows[:, header.index(f"f_{axis}")], rtol=0, atol=1e-12)
        np.testing.assert_allclose(prof.distance[:, k], rows[:, header.index(f"dist_{axis}")], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(prof.status[:, k], rows[:, header.index(f"status_{axis}")])
    np.testing.assert_array_equal(prof.t, rows[:, 0])
    # Arrays give the same profile as the trajectory object.
    again = policy.force_profile(desired.t, desired.x)
    np.testing.assert_array_equal(again.force, prof.force)
    assert prof.status.dtype == np.uint8


@pytest.mark.parametrize("method, options", [("lwr", {"fields": 20}), ("dlwr", {}), ("lr", {"coupling": "none"})])
def test_other_methods_equal_the_cli(tmp_path, cli, fixtures, demos, method, options):
    paths = [fixtures / d for d in DEMOS]
    sets = [x for k, v in options.items() for x in ("--set", f"{k}={v}")]
    run_cli(cli, "fit", "--method", method, "--out", tmp_path / "cli.fgp", *sets, *paths)
    policy = forcegen.fit_policy(demos, method, **options)
    assert policy.to_bytes() == (tmp_path / "cli.fgp").read_bytes()
    assert policy.method == method


def test_step_follows_the_profile(demos):
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    desired = demos[1].trajectory
    prof = policy.force_profile(desired)
    x, v, a = desired.x, desired.v, desired.a
    for k in range(0, len(desired), 250):
        out = policy.step(x[k], v[k], a[k])
        assert isinstance(out, forcegen.StepOutput)
    policy.reset()
    forces = np.array([policy.step(x[k], v[k], a[k]).force for k in range(len(desired))])
    np.testing.assert_array_equal(forces, prof.force)
    out = policy.step(x[0], v[0], a[0])
    assert out.status.dtype == np.uint8 and out.nearest.dtype == np.int64


def test_step_into_writes_what_step_returns(demos):
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    desired = demos[1].trajectory
    # Half the motion inside the data, half shifted away from it (statuses set).
    x = desired.x.copy()
    x[len(x) // 2 :] += 0.5
    v, a = desired.v, desired.a
    want = [policy.step(x[k], v[k], a[k]) for k in range(len(x))]
    policy.reset()
    force = np.full(2, np.nan)
    status = np.zeros(2, dtype=np.uint8)
    seen = 0
    for k in range(len(x)):
        got = policy.step_into(x[k], v[k], a[k], force, status)
        np.testing.assert_array_equal(force, want[k].force)
        np.testing.assert_array_equal(status, want[k].status)
        assert got == int(np.bitwise_or.reduce(want[k].status))
        seen |= got
    assert seen & forcegen.STATUS_FAR and np.all(np.isfinite(force))
    # Without status_out, and on strided inputs (every other entry of a wider array).
    policy.reset()
    wide = np.zeros((3, 4))
    wide[:, ::2] = [x[0], v[0], a[0]]
    policy.step_into(wide[0, ::2], wide[1, ::2], wide[2, ::2], force)
    np.testing.assert_array_equal(force, want[0].force)


def test_step_into_refuses_bad_arrays_and_writes_nothing_then(demos):
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    z, force, status = np.zeros(2), np.full(2, 7.0), np.full(2, 9, dtype=np.uint8)
    for args, words in [
        ((np.zeros(3), z, z, force), "`x` has 3 entries, the policy has 2 axes"),
        (([0.0, 0.0], z, z, force), "`x` must be a 1-D numpy array of float64 .* not list"),
        ((z, z.astype(np.float32), z, force), "`v` must be .* not a 1-D array of dtype float32"),
        ((z, z, np.zeros((1, 2)), force), "`a` must be .* not a 2-D array"),
        ((z, z, z, np.zeros(2, dtype=np.float32)), "`force_out` must be a 1-D numpy array"),
        ((z, z, z, np.zeros(4)[::2]), "`force_out` must hold 2 contiguous entries"),
        ((z, z, z, np.zeros(3)), "`force_out` must hold 2 contiguous entries"),
        ((z, z, z, force, np.zeros(2)), "`status_out` must be a 1-D numpy array of uint8"),
        ((np.array([0.0, np.inf]), z, z, force, status), "non-finite"),
    ]:
        with pytest.raises(forcegen.InvalidInput, match=words):
            policy.step_into(*args)
    frozen = np.zeros(2)
    frozen.flags.writeable = False
    with pytest.raises(forcegen.InvalidInput, match="`force_out` cannot be written"):
        policy.step_into(z, z, z, frozen)
    policy.set_limits(strict=True)
    far = demos[1].x[0] + 1.0
    with pytest.raises(forcegen.OutsideData, match="axis"):
        policy.step_into(far, z, z, force, status)
    assert force.tolist() == [7.0, 7.0] and status.tolist() == [9, 9]


def test_limits_and_errors(tmp_path, demos):
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    assert policy.limits == {"clamp": None, "force_margin": 0.25, "distance_threshold": None, "strict": False}
    t = demos[1].t
    far = demos[1].x + 1.0
    prof = policy.force_profile(t, far)
    assert np.all(prof.status & forcegen.STATUS_FAR)
    policy.set_limits(clamp=5.0)
    assert np.all(np.abs(policy.force_profile(t, far).force) <= 5.0)
    np.testing.assert_array_equal(policy.force_bounds, [[-5.0, 5.0], [-5.0, 5.0]])
    policy.set_limits(strict=True)
    with pytest.raises(forcegen.OutsideData, match="axis"):
        policy.force_profile(t, far)
    with pytest.raises(forcegen.InvalidInput, match="clamp"):
        policy.set_limits(clamp=-1.0)
    with pytest.raises(forcegen.InvalidInput, match="rows"):
        policy.force_profile(t, demos[1].x[:-5].copy())
    bad = demos[1].x.copy()
    bad[7, 1] = np.nan
    with pytest.raises(forcegen.InvalidInput, match="non-finite"):
        policy.force_profile(t, bad)
    with pytest.raises(forcegen.InvalidInput, match="no axis `p`"):
        policy.force_profile(t, demos[1].x, axes=["n", "q"])
    with pytest.raises(forcegen.InvalidInput, match="positions"):
        policy.step(np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.raises(forcegen.InvalidInput, match="too few demonstrations"):
        forcegen.fit_policy(demos[:1])
    with pytest.raises(forcegen.InvalidInput, match="method"):
        forcegen.fit_policy(demos, "gpr")
    with pytest.raises(forcegen.InvalidInput, match="does not use this key"):
        forcegen.fit_policy(demos, "gwdl", fields=10)
    with pytest.raises(forcegen.InvalidInput, match="reference"):
        forcegen.fit_policy(demos, reference=3)
    with pytest.raises(forcegen.ModelFileError, match="bad magic"):
        forcegen.Policy.from_bytes(b"not a policy file")
    (tmp_path / "junk.fgp").write_bytes(b"FGPOLICY\x01")
    with pytest.raises(forcegen.ModelFileError, match="junk.fgp"):
        forcegen.load_policy(tmp_path / "junk.fgp")
    with pytest.raises(FileNotFoundError):
        forcegen.load_policy(tmp_path / "missing.fgp")
    with pytest.raises(forcegen.InvalidInput, match="does not strictly increase"):
        forcegen.Trajectory(np.array([0.0, 0.002, 0.001]), np.zeros(3))


def test_copies_warn_and_pickle(demos):
    with pytest.warns(forcegen.DataWarning):
        policy = forcegen.fit_policy([demos[0], demos[0], demos[1]], "lwr")
    back = pickle.loads(pickle.dumps(policy))
    assert back.to_bytes() == policy.to_bytes()
