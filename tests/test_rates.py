"""Issue 28, points 1 and 3 (the measurement): a movement's rate figures against the arm's limits and
its chatter (forcelets/rates.py) on constructed records, the verdict's outcome over_limits with the
criteria's flag on and not with it off, and the survey's rate summary (scenes/survey/report.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import forcelets
import robots
import scenes
from forcelets import rates, resample
from forcelets.rates import NOT_MEASURED, RateLimits, chatter_steps, rate_figures, step_accelerations
from forcelets.trajectory import REACHED, TIMEOUT
from forcelets.verdict import verdict
from scenes.explain import explain
from scenes.survey import report
from workbench import verdict as verdict_text

DT = 0.025


def limits(n: int, v: float = 2.0, a: float = 10.0, j: float = 5000.0) -> RateLimits:
    return RateLimits(np.full(n, v), np.full(n, a), np.full(n, j))


def states(ddq: np.ndarray, dq0=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, q, dq) of the semi-implicit Euler steps (forcelets/stepper.py's euler_step) of these θ̈
    ((N − 1, n) rad/s²) from q = 0 and ``dq0`` (default rest)."""
    n_steps, n = ddq.shape
    dq = np.zeros((n_steps + 1, n))
    q = np.zeros((n_steps + 1, n))
    if dq0 is not None:
        dq[0] = dq0
    for k in range(n_steps):
        dq[k + 1] = dq[k] + DT * ddq[k]
        q[k + 1] = q[k] + DT * dq[k + 1]
    return np.arange(n_steps + 1) * DT, q, dq


# -------------------------------------------------------------------------------- the chatter count


def test_a_period_two_flip_is_chatter_at_every_step():
    ddq = np.zeros((20, 3))
    ddq[5:15, 1] = 3.0 * (-1.0) ** np.arange(10)  # +3, −3, ... on joint 2 for 10 steps: 9 flips
    assert chatter_steps(ddq) == 9
    t, q, dq = states(ddq)
    fig = rate_figures(t, q, dq, limits(3))
    assert fig.chatter_steps == 9
    np.testing.assert_allclose(step_accelerations(dq, DT), ddq, atol=1e-12)  # θ̈ read back from the record
    assert fig.acceleration_ratio == pytest.approx(0.3) and fig.acceleration_joint == 1
    assert fig.acceleration_t_s == pytest.approx(5 * DT)  # the first of the equal largest, at its step's start


def test_a_flip_counts_only_with_more_than_the_threshold_on_both_sides():
    ddq = np.zeros((8, 2))
    ddq[:, 0] = [3.0, -0.5, 3.0, -1.0, 1.5, -1.5, 0.0, 0.0]  # −0.5 and −1.0 (not more than 1): no flip
    ddq[:, 1] = [0.0, 0.0, 0.0, 0.0, 2.0, -2.0, 0.0, 0.0]  # the same step as joint 1's flip 1.5 → −1.5
    assert chatter_steps(ddq) == 1  # step 4, counted once for its two joints
    assert chatter_steps(ddq, threshold_rad_s2=1.7) == 1 and chatter_steps(ddq, threshold_rad_s2=2.0) == 0
    assert chatter_steps(np.zeros((1, 3))) == 0


def test_a_smooth_ramp_has_no_chatter_and_its_ratios_where_they_are():
    # θ̈ of joint 1 up from 0 to 8 rad/s² over 40 steps, then down to 0 (the same), from rest
    ramp = np.concatenate([np.linspace(0.2, 8.0, 40), np.linspace(8.0, 0.2, 40)])
    ddq = np.zeros((80, 2))
    ddq[:, 0] = ramp
    t, q, dq = states(ddq)
    fig = rate_figures(t, q, dq, limits(2))
    assert fig.chatter_steps == 0
    assert fig.acceleration_ratio == pytest.approx(0.8) and fig.acceleration_joint == 0
    assert fig.acceleration_t_s == pytest.approx(39 * DT)
    v_end = DT * ramp.sum()  # the velocity at the last state
    assert fig.velocity_ratio == pytest.approx(v_end / 2.0) and fig.velocity_joint == 0
    assert fig.velocity_t_s == pytest.approx(t[-1])
    # the ramp's jerk: 7.8 / 39 steps = 8 rad/s³, at 1 kHz within 3 × that (the quintics overshoot at its
    # corners: 18 rad/s³ at the end, where it stops); a jolt of 8 rad/s² in one step is 320 (below)
    assert 8.0 / 5000.0 <= fig.jerk_ratio <= 24.0 / 5000.0 and fig.jerk_joint == 0


def test_a_jerk_spike_is_found_at_its_joint_and_time():
    ddq = np.zeros((60, 3))
    ddq[30, 2] = 8.0  # one step of 8 rad/s² on joint 3 at t = 0.75 s: no flip, a jolt
    t, q, dq = states(ddq)
    fig = rate_figures(t, q, dq, limits(3, j=400.0))
    assert fig.chatter_steps == 0
    assert fig.acceleration_ratio == pytest.approx(0.8) and fig.acceleration_joint == 2
    assert fig.acceleration_t_s == pytest.approx(30 * DT)
    assert fig.jerk_joint == 2 and abs(fig.jerk_t_s - 30 * DT) <= 2 * DT
    # a change of 8 rad/s² within a step is at least 8 / 0.025 = 320 rad/s³ at the controller's rate
    assert fig.jerk_ratio > 320.0 / 400.0
    peak = resample.largest_jerk(t, q, dq)  # the verdict's jerk is the resampler's, at its cost a fifth
    assert fig.jerk_ratio == pytest.approx(peak.value[2] / 400.0, rel=1e-12) and fig.jerk_t_s == peak.t_s[2]
    assert rates.over_limits(fig, 1e-6) and not rates.over_limits(rate_figures(t, q, dq, limits(3)), 1e-6)


def test_the_jerk_is_the_resamplers_on_a_random_record():
    rng = np.random.default_rng(5)
    t, q, dq = states(rng.normal(scale=4.0, size=(200, 7)))
    ours, theirs = rates.largest_jerk(t, q, dq), resample.largest_jerk(t, q, dq)
    np.testing.assert_allclose(ours.value, theirs.value, rtol=1e-12)
    np.testing.assert_array_equal(ours.t_s, theirs.t_s)


def _jerk_from_the_quintics(t, q, dq):
    """The reference: resample's knots and quintics in numpy, each interval's |jerk| · Δt³ at its ends and
    its vertex, the largest per joint (the first interval of it) and its time."""
    poly = resample.quintics(resample.knots(t, q, dq))
    c, dt = poly.coefficients, poly.dt_s
    c3, c4, c5 = c[:, 3], c[:, 4], c[:, 5]
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c5 != 0.0, -c4 / (5.0 * c5), 0.0)
    vertex = np.where((vertex > 0.0) & (vertex < 1.0), vertex, 0.0)
    best, best_s = np.abs(6.0 * c3), np.zeros_like(c3)
    for s in (1.0, vertex):
        value = np.abs(6.0 * c3 + s * (24.0 * c4 + s * 60.0 * c5))
        best, best_s = np.where(value > best, value, best), np.where(value > best, s, best_s)
    k = np.argmax(best, axis=0)
    joints = np.arange(c.shape[2])
    return best[k, joints] / dt**3, poly.t_s[k] + best_s[k, joints] * dt


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_jerk_is_the_quintics_own_to_the_bit(seed):
    """rates.largest_jerk (compiled, one interval at a time) against the quintics' coefficients in numpy:
    the same values and times to the bit, on random records of 2 to 300 states (the ends' continuation
    included) and on a record at rest (every jerk 0: the first interval's start)."""
    rng = np.random.default_rng(seed)
    n_states, n = int(rng.integers(2, 300)), int(rng.integers(1, 9))
    t, q, dq = states(rng.normal(scale=3.0, size=(n_states - 1, n)), dq0=rng.normal(size=n))
    ours = rates.largest_jerk(t, q, dq)
    value, t_s = _jerk_from_the_quintics(t, q, dq)
    np.testing.assert_array_equal(ours.value, value)
    np.testing.assert_array_equal(ours.t_s, t_s)
    still = rates.largest_jerk(t, np.zeros_like(q), np.zeros_like(dq))
    assert not still.value.any() and not still.t_s.any()


def test_a_diverged_record_is_measured_up_to_its_last_finite_state():
    ddq = np.zeros((40, 2))
    ddq[10, 0] = 5.0
    t, q, dq = states(ddq)
    q[30:], dq[30:] = np.nan, np.inf
    fig = rate_figures(t, q, dq, limits(2))
    assert fig.acceleration_ratio == pytest.approx(0.5) and np.isfinite(fig.jerk_ratio)
    q[1:] = np.nan
    assert rate_figures(t, q, dq, limits(2)) == NOT_MEASURED


def test_bad_input_is_refused_by_name():
    t, q, dq = states(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="acceleration_rad_s2"):
        rate_figures(t, q, dq, RateLimits(np.ones(2), np.array([1.0, 0.0]), np.ones(2)))
    with pytest.raises(ValueError, match="velocity_rad_s"):
        rate_figures(t, q, dq, RateLimits(np.ones(3), np.ones(2), np.ones(2)))
    with pytest.raises(ValueError, match="t, q and dq"):
        rate_figures(t[:-1], q, dq, limits(2))
    with pytest.raises(ValueError, match="dt"):
        step_accelerations(dq, 0.0)


def test_the_verdicts_fields_are_the_figures():
    assert forcelets.trajectory.RATE_FIELDS == rates.RateFigures._fields


# ------------------------------------------------------------------------------------ the outcome


@pytest.fixture(scope="module")
def panda_run():
    """default-panda's direct movement (no planner), and the Panda."""
    scene = scenes.load_bundled("default-panda")
    scene = scene.with_changes(switches=dataclasses.replace(scene.switches, intermediate_goals=False))
    return scene, scenes.simulate(scene), scene.load_robot()


def constructed(traj: forcelets.Trajectory, ddq: np.ndarray) -> forcelets.Trajectory:
    """``traj`` with its states those of these θ̈ per step from rest at its start."""
    t, q, dq = states(ddq)
    q += traj.q[0]
    rows = len(t)
    return dataclasses.replace(traj, t=t, q=q, dq=dq, p_tool=traj.p_tool[:rows], scalars=traj.scalars[:rows],
                               margin_upper=traj.margin_upper[:rows], margin_lower=traj.margin_lower[:rows],
                               clearance=traj.clearance[:rows, :0])


@pytest.mark.parametrize("joint_3_rad_s2, over", [(6.0, False), (12.0, True)])
def test_over_limits_with_the_flag_on_and_not_with_it_off(panda_run, joint_3_rad_s2, over):
    scene, traj, panda = panda_run  # joint 3's limits: 2.175 rad/s, 10 rad/s², 5000 rad/s³
    ddq = np.zeros((60, 7))
    ddq[20:30, 2] = joint_3_rad_s2  # 0.25 s at it: 1.5 or 3 rad/s ...
    ddq[30:40, 2] = -joint_3_rad_s2  # ... and back to rest
    movement = constructed(traj, ddq)
    referee = robots.CollisionReferee(panda, ())
    on = forcelets.Criteria(rate_limits=1.0)
    judged = verdict(movement, "reached", REACHED, 0, "", referee, DT, None, panda.rate_limits, on)
    assert judged.outcome == ("over_limits" if over else "reached") and judged.reached and judged.rates_judged
    assert judged.acceleration_joint == 2 and judged.acceleration_ratio == pytest.approx(joint_3_rad_s2 / 10.0)
    if over:  # 3 rad/s against 2.175: the velocity too; jerk of a 12 rad/s² switch within a step
        assert judged.velocity_ratio == pytest.approx(0.25 * joint_3_rad_s2 / 2.175, rel=0.05)
        assert judged.largest_rate()[0] in ("velocity", "acceleration", "jerk") and judged.largest_rate()[1] > 1.0
    off = verdict(movement, "reached", REACHED, 0, "", referee, DT, None, panda.rate_limits,
                  forcelets.Criteria(rate_limits=0.0))
    assert off.outcome == "reached" and not off.rates_judged
    assert dataclasses.replace(off, rates_judged=True, outcome=judged.outcome) == judged  # the same figures
    # only a reached movement is over the limits; a failure keeps its outcome
    failed = verdict(movement, "timeout", TIMEOUT, 0, "", referee, DT, None, panda.rate_limits, on)
    assert failed.outcome == "timeout" and not failed.reached
    # no limits: nothing measured, nothing judged
    bare = verdict(movement, "reached", REACHED, 0, "", referee, DT, None, None, on)
    assert bare.outcome == "reached" and bare.velocity_joint == -1 and not bare.rates_judged


def test_judging_the_engines_movement_changes_no_state(panda_run):
    scene, traj, panda = panda_run
    off = scenes.simulate(scene, criteria=forcelets.Criteria(rate_limits=0.0))
    on = scenes.simulate(scene, criteria=forcelets.Criteria(rate_limits=1.0))
    assert on.q.tobytes() == off.q.tobytes() == traj.q.tobytes() and on.dq.tobytes() == off.dq.tobytes()
    assert off.verdict.outcome == "reached" and not off.verdict.rates_judged and on.verdict.rates_judged
    over = rates.over_limits(rates.rate_figures(on.t, on.q, on.dq, panda.rate_limits), 1e-6)
    assert on.verdict.outcome == ("over_limits" if over else "reached") and on.verdict.reached
    assert dataclasses.replace(on.verdict, outcome="reached", rates_judged=False) == off.verdict  # the same figures


def test_an_engine_movement_over_the_limits_in_words(panda_run):
    scene, traj, panda = panda_run
    tenth = RateLimits(*(0.1 * np.asarray(x) for x in panda.rate_limits))  # the movement over a tenth of Franka's
    referee = robots.CollisionReferee(panda, scene.obstacles)
    on = forcelets.Criteria(rate_limits=1.0)
    v = verdict(traj, "reached", REACHED, 0, "", referee, DT, None, tenth, on)
    assert v.outcome == "over_limits" and v.reached and v.chatter_steps == traj.verdict.chatter_steps
    quantity, ratio, joint, t_s = v.largest_rate()
    assert ratio > 1.0 and ratio == max(v.velocity_ratio, v.acceleration_ratio, v.jerk_ratio)
    judged = dataclasses.replace(traj, verdict=v)
    name = panda.joint_names[joint]
    assert explain(judged, scene).text.startswith(f"reached in {v.time_s:.2f} s, but over the arm's rate limits: "
                                                  f"joint {joint + 1} ({name})'s {quantity} was {ratio:.2f} × its limit "
                                                  f"at {t_s:.3f} s")
    assert verdict_text.headline(v) == (f"reached in {v.time_s:.2f} s, over the arm's rate limits ({quantity} "
                                        f"{ratio:.2f} × its limit, joint {joint + 1} at {t_s:.3f} s)")
    line = verdict_text.rate_figures_line(v)
    assert line.startswith(f"rate figures (25 ms steps, jerk at 1 kHz; over the limits): {quantity} {ratio:.2f} ×")
    assert line.endswith(f"chatter {v.chatter_steps} steps")
    unjudged = verdict(traj, "reached", REACHED, 0, "", referee, DT, None, tenth, forcelets.Criteria(rate_limits=0.0))
    assert unjudged.outcome == "reached" and "not judged" in verdict_text.rate_figures_line(unjudged)


def test_the_rate_figures_are_written_only_where_judged():
    off = forcelets.Criteria(rate_limits=0.0)
    assert "rate_limits" not in off.as_dict() and off.as_dict() == {
        k: v for k, v in off._asdict().items() if k not in ("rate_limits", "rate_tolerance")}
    assert forcelets.Criteria(rate_limits=1.0).as_dict()["rate_tolerance"] == off.rate_tolerance
    v = forcelets.Verdict("reached", True, 1.0, 0, velocity_ratio=0.5, velocity_joint=2, chatter_steps=3)
    assert "chatter_steps" not in v.as_dict() and v.as_dict(rates=True)["chatter_steps"] == 3
    assert dataclasses.replace(v, rates_judged=True).as_dict()["velocity_joint"] == 2


# ------------------------------------------------------------------------------ the survey's report


def case(i: int, reached: bool, velocity: float, acceleration: float, jerk: float, chatter: int) -> dict:
    return {"id": f"s0-t0-o{i}", "outcome": "reached" if reached else "timeout", "reached": reached, "time_s": 5.0,
            "clamp_events": 0, "min_clearance_m": 0.1, "collision_link": "", "start_in_collision": False,
            "velocity_ratio": velocity, "acceleration_ratio": acceleration, "jerk_ratio": jerk,
            "chatter_steps": chatter}


def test_the_survey_summarises_the_reached_movements_rates():
    rows = [case(0, True, 0.2, 0.5, 3.0, 0), case(1, True, 0.4, 1.5, 0.5, 10), case(2, True, 0.6, 2.5, 1.0, 2),
            case(3, False, 9.0, 9.0, 9.0, 99)]  # a failure: left out
    r = report.rates(rows)
    assert r["movements"] == 3
    assert r["velocity_ratio"] == {"median": 0.4, "largest": 0.6, "over": 0, "over_share": 0.0}
    assert r["acceleration_ratio"] == {"median": 1.5, "largest": 2.5, "over": 2, "over_share": round(2 / 3, 6)}
    assert r["jerk_ratio"]["over"] == 1  # 1.0 is at the limit, not over it
    assert r["chatter_steps"] == {"median": 2.0, "mean": 4.0, "largest": 10, "movements_without": 1,
                                  "without_share": round(1 / 3, 6)}
    assert report.rates([{k: v for k, v in rows[0].items() if k != "chatter_steps"}]) == {"movements": 0}
    summary = {"rates": r}
    lines = report.rate_lines(summary)
    assert "acceleration  median 1.50  largest 2.50  over the limit 2 (66.7%)" in lines[2]
    assert "4.0 steps a movement" in lines[-1] and report.rate_lines({"rates": {"movements": 0}}) == []


def test_the_results_record_carries_the_rates_only_where_judged():
    rows = [case(0, True, 0.2, 0.5, 3.0, 0), case(1, True, 0.4, 1.5, 0.5, 10)]
    summary = report.summarize(rows, robot="cora", criteria=forcelets.Criteria(rate_limits=0.0))
    assert "over_limits" not in summary["outcomes"]  # off: the outcomes as before the outcome existed
    record = report.results_record(summary)
    assert "rates" not in record and record["case_fields"] == list(report.RESULTS_FIELDS)
    assert summary["rates"]["movements"] == 2 and summary["case_results"][1][-1] == 10  # the summary has them
    judged = report.summarize(rows, robot="cora", criteria=forcelets.Criteria(rate_limits=1.0))
    assert judged["outcomes"]["over_limits"] == 0  # on: listed, even where none
    record = report.results_record(judged)
    assert record["rates"] == summary["rates"]
    assert record["case_fields"] == [*report.RESULTS_FIELDS, *report.RATE_FIELDS]
    assert record["case_results"][1] == ["s0-t0-o1", "reached", 5.0, 0, 0.4, 1.5, 0.5, 10]
