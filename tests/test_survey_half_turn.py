"""The start programme's half turn of the last joint (scenes/survey/starts.py ``half_turn_twin``; the Panda's
starts file; docs/MEASUREMENTS.md § survey-panda-half-turn)."""

import math

import numpy as np
import pytest

import robots
from scenes import survey
from scenes.survey import posture as survey_posture
from scenes.survey import starts as survey_starts

pytestmark = pytest.mark.skipif(not survey.starts_path("panda").exists(), reason="no Panda starts file")


@pytest.fixture(scope="module")
def panda():
    return robots.load("panda")


def test_only_the_panda_turns_its_last_joint():
    turning = {name for name, arm in survey_posture.ARMS.items() if arm.last_joint_half_turn_from_rad is not None}
    assert turning == {"panda"}


def test_each_turned_start_is_the_half_turn_of_its_optimum(panda):
    """Joint 7 at or above the bound; the tool point and the grasp line those of the optimum before the turn
    (the axis reversed); the other joints moved by the polish only (< 0.01 rad)."""
    from_rad = survey_posture.ARMS["panda"].last_joint_half_turn_from_rad
    turned = 0
    for rec in survey.starts_data("panda")["starts"]:
        q = np.array(rec["q_rad"])
        assert q[-1] >= from_rad
        if "half_turn_of_q_rad" not in rec:
            continue
        turned += 1
        before = np.array(rec["half_turn_of_q_rad"])
        assert before[-1] < from_rad
        twin = np.append(before[:-1], before[-1] + math.pi)
        assert np.abs(q - twin).max() < 0.01
        np.testing.assert_allclose(panda.tool_pose(q)[0], panda.tool_pose(before)[0], atol=1e-6)
        axis = panda.kinematics(q, np.zeros(panda.n_joints)).axis_world_grasp.copy()
        axis_before = panda.kinematics(before, np.zeros(panda.n_joints)).axis_world_grasp.copy()
        assert float(axis @ axis_before) < -0.9999
    assert turned == 5  # every start but front-low, whose joint 7 was at +2.30 rad already


def test_a_half_turn_out_of_range_is_a_clear_error(panda):
    q = np.array(survey.starts_data("panda")["starts"][0]["q_rad"])
    q[-1] = -0.1  # + π = 3.04 rad, beyond joint 7's 2.897
    with pytest.raises(RuntimeError, match="half turn of panda_joint7"):
        survey_starts.half_turn_twin(q, None, None, None, 0.0, panda)


def test_the_grasp_tilt_bound_of_a_half_turning_arm_is_on_the_grasp_line(panda):
    """The half turn reverses the grasp axis: where the arm turns its last joint, the tilt row reads the grasp
    line, so a posture and its twin meet it alike (a one-signed row would reject every twin of a feasible start)."""
    d = survey.survey_design("panda")
    arm = survey_posture.ARMS["panda"]._replace(grasp_tilt_bound=True, max_grasp_tilt_deg=60.0)
    rows = survey_posture.ArmPosture(panda, arm, d)
    signed = survey_posture.ArmPosture(panda, arm._replace(last_joint_half_turn_from_rad=None), d)
    q = np.array(survey.starts_data("panda")["starts"][0]["q_rad"])  # right-low: grasp axis 152° from up
    twin = np.append(q[:-1], q[-1] - math.pi)
    k = len(rows.constraints(q)) - len(rows.pairs)  # the posture rows, before the self gaps (the fingers' capsules turn)
    np.testing.assert_allclose(rows.constraints(q)[:k], rows.constraints(twin)[:k], atol=1e-6)
    tilt_row = 4  # after the approach row, the elbow bend and the elbow's and wrist's height
    assert rows.constraints(q)[tilt_row] == pytest.approx(math.cos(math.radians(180 - 152.38)) - 0.5, abs=1e-3)
    assert signed.constraints(q)[tilt_row] < -1.0 < 0.0 < signed.constraints(twin)[tilt_row]
