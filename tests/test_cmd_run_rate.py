"""``workbench run SCENE --trajectory out.csv --rate 1000`` (workbench/cmd_run.py, forcelets/resample.py): the
movement at the controller's rate, read back and differentiated; bad rates exit 2 with the reason."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robots
import scenes
from forcelets import resample
from workbench import cli

PANDA = "default-panda"  # the Panda's default scene: reached, the arm Franka's limits are for


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = cli.main(["run", *argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def panda_file(tmp_path_factory) -> tuple[np.ndarray, list[str]]:
    """default-panda at 1 kHz, written by the command and read back: (table, header)."""
    path = tmp_path_factory.mktemp("rate") / "out.csv"
    assert cli.main(["run", PANDA, "--trajectory", str(path), "--rate", "1000"]) == 0
    lines = path.read_text().splitlines()
    return np.loadtxt(path, delimiter=",", skiprows=1), lines[0].split(",")


def test_the_file_has_a_header_and_a_row_per_millisecond(panda_file):
    table, header = panda_file
    joints = robots.load("panda").joint_names
    assert header == ["t_s", *(f"q_{j}" for j in joints), *(f"dq_{j}" for j in joints), *(f"ddq_{j}" for j in joints)]
    traj = scenes.simulate(scenes.load_bundled(PANDA))
    assert table.shape == ((len(traj) - 1) * 25 + 1, 1 + 3 * len(joints))
    np.testing.assert_allclose(np.diff(table[:, 0]), 1e-3, rtol=0, atol=1e-12)
    # the 25 ms states are in it: every 25th row is a recorded state's time and position
    np.testing.assert_array_equal(table[::25, 0], traj.t)
    np.testing.assert_array_equal(table[::25, 1 : 1 + len(joints)], traj.q)


def test_differentiated_the_file_is_consistent(panda_file):
    """Central differences of the positions are the velocities, of the velocities the accelerations, to
    the error a 1 ms difference makes on a curve of that jerk."""
    table, _ = panda_file
    n = (table.shape[1] - 1) // 3
    q, dq, ddq = table[:, 1 : 1 + n], table[:, 1 + n : 1 + 2 * n], table[:, 1 + 2 * n :]
    d = 1e-3
    jerk_fd = np.diff(ddq, axis=0) / d
    jerk_max = np.abs(jerk_fd).max(0)
    v_fd = (q[2:] - q[:-2]) / (2 * d)
    a_fd = (dq[2:] - dq[:-2]) / (2 * d)
    assert np.all(np.abs(v_fd - dq[1:-1]).max(0) <= 2 * d * d * jerk_max + 1e-9)
    assert np.all(np.abs(a_fd - ddq[1:-1]).max(0) <= d * jerk_max)
    # and the positions' own second differences are the accelerations, as finely
    a_fd2 = (q[2:] - 2 * q[1:-1] + q[:-2]) / (d * d)
    assert np.all(np.abs(a_fd2 - ddq[1:-1]).max(0) <= d * jerk_max)


def jerk_ratio_at_1khz(table: np.ndarray) -> np.ndarray:
    """Per joint, the file's largest |Δθ̈| / 1 ms over the Panda's jerk limit."""
    n = (table.shape[1] - 1) // 3
    jerk = np.abs(np.diff(table[:, 1 + 2 * n :], axis=0)).max(0) / 1e-3
    return jerk / robots.load("panda").rate_limits.jerk_rad_s3


def test_the_1khz_jerk_is_within_the_pandas_limits_on_a_smooth_movement(panda_file):
    """The file's jerk (its 1 ms differences of θ̈) and the quintics' own peak (which bounds it) within
    Franka's limit on every joint."""
    table, _ = panda_file
    assert np.all(jerk_ratio_at_1khz(table) <= 1.0), jerk_ratio_at_1khz(table).round(3)
    traj = scenes.simulate(scenes.load_bundled(PANDA))
    peak = resample.largest_jerk(traj.t, traj.q, traj.dq).value / robots.load("panda").rate_limits.jerk_rad_s3
    assert np.all(peak <= 1.0), peak.round(3)


def test_without_a_rate_the_file_holds_the_steps(capsys, tmp_path):
    path = tmp_path / "steps.csv"
    assert run(capsys, PANDA, "--trajectory", str(path))[0] == 0
    assert path.read_text().splitlines()[0].startswith("t,q1,q2,")


def test_the_npz_holds_the_same_columns(capsys, tmp_path, panda_file):
    table, header = panda_file
    path = tmp_path / "out.npz"
    assert run(capsys, PANDA, "--trajectory", str(path), "--rate", "1000")[0] == 0
    with np.load(path) as data:
        assert list(data.files) == header
        for k, name in enumerate(header):
            np.testing.assert_array_equal(data[name], table[:, k])  # the CSV is exact (%.17g)


@pytest.mark.parametrize("rate, message", [
    ("0", "--rate: the rate must be positive"),
    ("-1000", "--rate: the rate must be positive"),
    ("nan", "--rate: the rate must be a finite number"),
    ("inf", "--rate: the rate must be a finite number"),
    ("1010", "--rate: the rate must be a multiple of the step's 40 Hz"),
    ("30", "--rate: the rate must be a multiple of the step's 40 Hz"),
])
def test_a_bad_rate_exits_2_with_the_reason(capsys, tmp_path, rate, message):
    path = tmp_path / "out.csv"
    code, out, err = run(capsys, PANDA, "--trajectory", str(path), "--rate", rate)
    assert code == 2 and out == "" and err.startswith(f"error: {message}"), err
    assert not path.exists()


def test_a_rate_without_a_file_or_a_number_is_refused(capsys):
    code, _, err = run(capsys, PANDA, "--rate", "1000")
    assert code == 2 and err.startswith("error: --rate: it resamples the trajectory file")
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", PANDA, "--trajectory", "x.csv", "--rate", "fast"])
    assert exc.value.code == 2
    assert "invalid float value: 'fast'" in capsys.readouterr().err


def test_an_existing_file_is_replaced_as_without_a_rate(capsys, tmp_path):
    path = tmp_path / "out.csv"
    path.write_text("old\n")
    assert run(capsys, PANDA, "--trajectory", str(path), "--rate", "40")[0] == 0
    lines = path.read_text().splitlines()
    assert lines[0].startswith("t_s,q_panda_joint1,") and len(lines) == len(scenes.simulate(scenes.load_bundled(PANDA))) + 1
    assert math.isclose(float(lines[2].split(",")[0]), 0.025)
