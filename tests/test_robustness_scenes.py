"""Robustness (issue 8), random scenes: a property test (hypothesis) over random scenes: targets anywhere
(unreachable too), obstacles anywhere (through the arm at the start too), gains across and beyond the
slider ranges (their ends × [0, 3]), any switches and modes, dt up to 0.1 s, time limits up to 60 s.
The engine never raises, never records a NaN (an infinity only in the state a diverged run stopped at;
the clearance is +inf without obstacles), and always judges the movement with one of
``forcelets.OUTCOMES``. 50 examples in the quick tier, 1000 in the slow one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import forcelets
import robots
import scenes

# =============================================================================== 1. random scenes

CORA = robots.load("cora")
GAIN_NAMES = tuple(forcelets.Gains.names())
MAX_STEPS_TESTED = 8000  # caps duration / dt so that 1000 movements fit in the slow tier's budget


def _finite(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _gain_value(name: str):
    """A value across and beyond the slider range: the range's ends times [0, 3], with the ends,
    zero and the stretched ends themselves drawn often (where divisions by widths live)."""
    _, lo, hi = forcelets.gain_meta(name)
    a, b = min(0.0, 3.0 * lo), max(0.0, 3.0 * hi)
    return st.one_of(st.sampled_from(sorted({0.0, lo, hi, 3.0 * lo, 3.0 * hi})), _finite(a, b))


def _vec3(lo: float, hi: float):
    return st.tuples(_finite(lo, hi), _finite(lo, hi), _finite(lo, hi))


def _direction():
    return _vec3(-1.0, 1.0).filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-3)


# where the arm is (so that obstacles often touch it), or anywhere in a 4 m box
_near_arm = _vec3(-0.8, 0.8).map(lambda v: (v[0] + 0.3, v[1] - 0.1, v[2] + 0.4))
_center = st.one_of(_near_arm, _vec3(-2.0, 2.0))
_size = st.one_of(_finite(1e-3, 0.3), _finite(0.3, 2.0))

_obstacle = st.one_of(
    st.fixed_dictionaries({"shape": st.just("cylinder"), "center": _center, "axis": _direction(),
                           "radius": _size, "length": _size}),
    st.fixed_dictionaries({"shape": st.just("sphere"), "center": _center, "radius": _size}),
    st.fixed_dictionaries({"shape": st.just("box"), "center": _center, "size": st.tuples(_size, _size, _size)},
                          optional={"axis": _direction()}),
)

_switches = st.fixed_dictionaries({
    "reaching": st.booleans(), "orientation": st.booleans(), "coupling": st.booleans(),
    "obstacles": st.booleans(), "damping": st.sampled_from(tuple(forcelets.DAMPING_MODES)),
    "joint_limits": st.sampled_from(tuple(forcelets.LIMIT_MODES))})


DEFAULT = scenes.load_bundled("default")


@st.composite
def random_scenes(draw) -> scenes.Scene:
    """Anything a scene file may say, within the ranges above; a third of them near the default
    scene (a start near its start, a target near the table), where movements run longer."""
    lower, upper = CORA.lower_rad, CORA.upper_rad
    if draw(st.integers(0, 2)) == 0:  # near the default scene
        offsets = draw(st.lists(_finite(-0.6, 0.6), min_size=8, max_size=8))
        start = [float(np.clip(q + o, lo, hi)) for q, o, lo, hi in zip(DEFAULT.start, offsets, lower, upper)]
        target = draw(_vec3(-0.3, 0.3).map(lambda v: (0.5 + v[0], -0.1 + v[1], 0.3 + v[2])))
    else:
        fractions = draw(st.lists(st.one_of(st.sampled_from([0.0, 1.0]), _finite(0.0, 1.0)), min_size=8,
                                  max_size=8))
        start = [float(min(max(lo + f * (hi - lo), lo), hi)) for f, lo, hi in zip(fractions, lower, upper)]
        target = draw(st.one_of(_vec3(-1.5, 1.5), _vec3(-100.0, 100.0)))  # far outside the reach too
    start_velocity = draw(st.one_of(st.none(), st.lists(_finite(-3.0, 3.0), min_size=8, max_size=8)))
    gain_names = draw(st.one_of(st.lists(st.sampled_from(GAIN_NAMES), unique=True, max_size=3),
                                st.lists(st.sampled_from(GAIN_NAMES), unique=True, max_size=len(GAIN_NAMES))))
    gains = {name: draw(_gain_value(name)) for name in gain_names}
    dt = draw(st.one_of(st.sampled_from([0.1, 0.025]), _finite(1e-3, 0.1)))
    duration = draw(st.one_of(st.sampled_from([60.0]), _finite(dt, 60.0)))
    duration = max(dt, min(duration, MAX_STEPS_TESTED * dt))
    data = {
        "robot": "cora", "start": start,
        "target": {"position": list(target), "axis": list(draw(_direction()))},
        "obstacles": draw(st.lists(_obstacle, max_size=4)),
        "forcelets": draw(_switches), "gains": gains, "duration": duration, "dt": dt,
    }
    if start_velocity is not None:
        data["start_velocity"] = start_velocity
    return scenes.from_dict(data)


def check_movement(scene: scenes.Scene) -> forcelets.Trajectory:
    """Simulate the scene and check the record and the verdict; returns the trajectory."""
    traj = scenes.simulate(scene)  # raises nothing
    v = traj.verdict
    assert v.outcome in forcelets.OUTCOMES, v
    n = len(traj)
    assert n >= 1 and traj.t.shape == (n,)
    # never NaN; an infinity only in the state a run diverged at (its last row: the run stops
    # there); every row before is finite
    for name in ("t", "q", "dq", "p_tool", "scalars", "margin_upper", "margin_lower"):
        arr = getattr(traj, name)
        assert arr.shape[0] == n
        assert not np.any(np.isnan(arr)), f"{name} has NaN: {v}"
        assert np.all(np.isfinite(arr[:-1])), f"{name} has an infinity before the last row: {v}"
        if v.outcome != "diverged":
            assert np.all(np.isfinite(arr[-1])), f"{name} has an infinity: {v}"
    # the clearance is +inf for a segment without an obstacle, never NaN (nor -inf)
    assert not np.any(np.isnan(traj.clearance)) and not np.any(traj.clearance == -np.inf), v
    assert np.all(np.diff(traj.t) > 0)
    assert traj.t[-1] <= scene.duration_s + 0.5 * scene.dt_s + 1e-9  # round(duration / dt) steps
    lo, hi = CORA.lower_rad, CORA.upper_rad
    assert np.all(traj.q >= lo - 1e-9) and np.all(traj.q <= hi + 1e-9), "the clamp let a joint out"
    for key, value in v.as_dict().items():
        if isinstance(value, float):
            assert not math.isnan(value), f"verdict {key} is NaN: {v}"
    assert math.isfinite(v.time_s) and v.time_s == traj.t[-1]
    assert v.steps == n - 1 and v.clamp_events >= 0
    if v.outcome == "reached":
        assert v.reached
    if v.outcome == "collision":
        assert v.collision_link and scene.obstacles
    else:
        assert v.collision_link == ""
    return traj


PROPERTY = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                      HealthCheck.filter_too_much])


def _round_trip(scene: scenes.Scene) -> None:
    assert scenes.loads(scenes.dumps(scene)) == scene  # a scene that validates also survives its file


@settings(max_examples=50, **PROPERTY)
@given(random_scenes())
def test_random_scenes_never_break_the_engine(scene):
    _round_trip(scene)
    check_movement(scene)


@pytest.mark.slow
@settings(max_examples=1000, **PROPERTY)
@given(random_scenes())
def test_random_scenes_never_break_the_engine_1000(scene):
    _round_trip(scene)
    check_movement(scene)


@pytest.mark.parametrize("scene", [
    scenes.load_bundled("default").with_changes(obstacles=()),  # no obstacle: clearance +inf, not NaN
    scenes.load_bundled("default").with_changes(target_position=(5.0, 5.0, 5.0)),  # out of reach
    scenes.load_bundled("default").with_changes(  # a sphere through the arm at the start
        obstacles=(robots.Sphere([0.0, 0.0, 0.5], 0.5),), duration_s=5.0),
    scenes.load_bundled("default").with_changes(dt_s=0.1, duration_s=60.0),
    scenes.load_bundled("default").with_gains(**{n: 3.0 * forcelets.gain_meta(n)[2] for n in GAIN_NAMES}),
], ids=["no-obstacles", "unreachable", "intersecting", "dt-0.1", "all-gains-3x-max"])
def test_extreme_scenes_give_a_verdict(scene):
    traj = check_movement(scene)
    if not scene.obstacles:
        assert np.all(traj.clearance == np.inf) and traj.verdict.min_clearance_m == math.inf
    if scene.target_position == (5.0, 5.0, 5.0):
        assert traj.verdict.outcome != "reached"
    if scene.obstacles and scene.obstacles[0].kind == "sphere":
        assert traj.verdict.outcome == "collision" and traj.verdict.time_s == 0.0


@pytest.mark.parametrize("gain, start", [("v_des", "default"), ("rho_des", "default"),
                                         ("delta_floor_rad", "lower")])
def test_a_zero_divisor_gain_does_not_raise(gain, start):
    """The engine divides by these (the coupling's T_d = d / v_des and T_γ = γ / |ρ_des|, the
    combined joint-limit force's ν / max(δ, floor)); 0 lies in the slider ranges ×[0, 3] and a
    scene file may hold it. Found by the random scenes: a ZeroDivisionError out of the compiled
    loop (and a traceback from `workbench run`) before the guards."""
    scene = scenes.load_bundled("default").with_changes(duration_s=5.0)
    if start == "lower":  # a joint at its limit: the margin is 0 too
        scene = scene.with_changes(start=tuple(CORA.lower_rad))
    check_movement(scene.with_gains(**{gain: 0.0}))
