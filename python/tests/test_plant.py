import numpy as np
import pytest

import forcegen
from forcegen import plant
from conftest import read_csv, run_cli, write_csv


def test_demonstrations_are_the_fixtures(tmp_path, fixtures):
    for k in (1, 2, 3):
        rec = plant.demonstrate(k)
        rec.write_csv(tmp_path / f"demo{k}.csv")
        assert (tmp_path / f"demo{k}.csv").read_bytes() == (fixtures / f"demo{k}.csv").read_bytes()
    assert rec.x.shape == (len(rec), 2) and rec.axes == ["n", "p"]
    ideal = plant.demonstrate(1, ideal_sensors=True)
    np.testing.assert_array_equal(ideal.x, ideal.true_x)


def test_oracle_then_execute_tracks_the_desired_positions(fixtures):
    desired = forcegen.read_trajectory(fixtures / "demo2.csv")
    forces = plant.oracle(desired)
    assert forces.shape == (len(desired), 2)
    run = plant.execute(forces, ideal_sensors=True)
    np.testing.assert_allclose(run.x[1:], desired.x[1:], rtol=0, atol=1e-6)
    noisy = plant.execute(forces, seed=plant.EXECUTION_SEED_BASE + 1)
    assert not np.array_equal(noisy.f, run.f)


def test_equals_the_cli(tmp_path, cli, fixtures):
    run_cli(cli, "plant", "oracle", "--desired", fixtures / "demo1.csv", "--out", tmp_path / "oracle.csv")
    header, rows = read_csv(tmp_path / "oracle.csv")
    desired = forcegen.read_trajectory(fixtures / "demo1.csv")
    forces = plant.oracle(desired)
    np.testing.assert_allclose(forces, rows[:, 1:3], rtol=0, atol=1e-12)
    cont = plant.oracle(desired, kind="continuous")
    run_cli(cli, "plant", "oracle", "--kind", "continuous", "--desired", fixtures / "demo1.csv",
            "--out", tmp_path / "cont.csv")
    np.testing.assert_allclose(cont, read_csv(tmp_path / "cont.csv")[1][:, 1:3], rtol=0, atol=1e-12)

    write_csv(tmp_path / "forces.csv", ["t", "f_n", "f_p"], [desired.t, forces[:, 0], forces[:, 1]])
    run_cli(cli, "plant", "execute", "--forces", tmp_path / "forces.csv", "--out", tmp_path / "cli.csv")
    plant.execute(forces).write_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_profile_of_a_policy_executes(fixtures):
    demos = [forcegen.read_demonstration(fixtures / f"demo{k}.csv") for k in (1, 2, 3)]
    policy = forcegen.fit_policy(demos, "gwdl", reference=2)
    prof = policy.force_profile(forcegen.read_trajectory(fixtures / "demo2.csv"))
    run = plant.execute(prof, ideal_sensors=True)
    assert len(run) == len(prof.t)


def test_medium_force():
    f = plant.medium_force(np.array([[10e-3, 0.0]]), np.array([[10e-3, 0.0]]))
    assert f[0, 0] == pytest.approx(12.4205, abs=1e-3)


def test_bad_inputs():
    with pytest.raises(forcegen.InvalidInput, match="2 columns"):
        plant.execute(np.zeros((10, 3)))
    bad = np.zeros((10, 2))
    bad[4, 0] = np.nan
    with pytest.raises(forcegen.InvalidInput, match="f_n"):
        plant.execute(bad)
    with pytest.raises(forcegen.InvalidInput, match="demo"):
        plant.demonstrate(4)
    traj = forcegen.Trajectory(np.arange(100) * 1e-3, np.zeros((100, 2)), axes=["n", "q"])
    with pytest.raises(forcegen.InvalidInput, match="no axis `p`"):
        plant.oracle(traj)
    with pytest.raises(forcegen.InvalidInput, match="kind"):
        plant.oracle(traj, kind="exact")
    with pytest.raises(forcegen.InvalidInput, match="Trajectory"):
        plant.oracle(np.zeros((10, 2)))
