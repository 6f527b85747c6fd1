"""What went wrong in a movement, in words: :func:`explain` (a pure function of a trajectory and
its verdict, and of its scene where it names an obstacle or takes the forcelets apart).

- *collision*: the colliding link (the verdict's) and the obstacle it touched (the referee asked
  again at the last state, which names the pair), and which forcelets were strongest just before.
- *joint_limit*: the joint at its limit (the smallest margin at the last state, where the clamp
  acted), which limit, and the forcelets just before.
- *over_limits*: reached, but over the arm's rate limits: the quantity (velocity, acceleration, jerk),
  joint and time of the largest ratio to its limit, and the chatter (forcelets/rates.py).
- *stuck*, *cycle*, *timeout*: how far from the target (or how far the grasp axis is off), and
  which forcelets balanced or took turns in the last seconds, from their magnitudes. With the
  scene, each forcelet's θ̈ share is evaluated again at up to :data:`SAMPLES` states of the window
  (:func:`forcelets.breakdown.breakdown`), so the magnitudes are in one unit (rad/s²) and their
  sum says whether they cancel; without it the recorded magnitudes are used (the obstacle
  forcelet's in m/s², Σ f_obs). *Took turns*: the larger of the two strongest changed at least
  :data:`TURNS` times in the window; else they *balance* (at rest) or *pull against each other*.
  The joint-limit forcelet is named with the joint it acts on most, the obstacle forcelet with the
  segment closest to an obstacle.

``Explanation.time_s`` is the moment to look at: the failure's time, or where the analysed window
begins (from there on the arm makes no progress).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import forcelets
from forcelets.breakdown import FORCELETS, I_JOINT_LIMITS, breakdown, previous_acceleration, target_at_row

__all__ = ["Explanation", "SAMPLES", "TURNS", "WINDOW_S", "explain"]

WINDOW_S = 5.0  # s, the "last seconds" of a stuck, cycling or timed-out movement (the stuck verdict's window)
BEFORE_S = 1.0  # s, what acted just before a collision, a joint limit or a divergence
SAMPLES = 40  # states of the window taken apart with the scene
TURNS = 3  # the larger of the two strongest forcelets changed this often: they took turns
SHARE = 0.15  # a forcelet weaker than this share of the strongest is not named

WORDS = {"reaching": "reaching", "orientation": "orientation", "obstacles": "the obstacle forcelet",
         "damping": "damping", "joint_limits": "the joint-limit forcelet"}
MAG_COLUMNS = tuple(f"mag_{name}" for name in FORCELETS)


@dataclasses.dataclass(frozen=True)
class Explanation:
    """A verdict explained: ``text`` for a student, the moment, and what to highlight."""

    outcome: str
    text: str
    time_s: float  # the moment to look at
    link: str = ""  # the colliding link (a segment name)
    obstacle_index: int = -1  # the obstacle it touched (0-based), -1: none or unknown
    joint: str = ""  # the joint at its limit
    forcelets: tuple[str, ...] = ()  # the forcelets that balanced, took turns or acted most (FORCELETS names)
    magnitudes: tuple[float, ...] = ()  # their mean ‖F‖ over the window, in ``unit``
    unit: str = ""

    def as_dict(self) -> dict:
        return {"outcome": self.outcome, "text": self.text, "time_s": self.time_s, "link": self.link,
                "obstacle_index": self.obstacle_index, "joint": self.joint, "forcelets": list(self.forcelets),
                "magnitudes": [float(m) for m in self.magnitudes], "unit": self.unit}


@dataclasses.dataclass(frozen=True)
class _Acting:
    names: tuple[str, ...]  # strongest first, at most two
    means: tuple[float, ...]
    unit: str
    changes: int  # how often the larger of the two changed
    residual: float  # mean ‖ΣF‖ over the window (nan without the scene)
    total: float  # mean Σ‖F_i‖
    joint: int  # the joint the joint-limit forcelet acts on most
    segment: int  # the segment closest to an obstacle in the window (-1: none)


def _rows(traj: forcelets.Trajectory, window_s: float) -> np.ndarray:
    dt = float(traj.t[1] - traj.t[0]) if len(traj) > 1 else 1.0
    first = max(0, len(traj) - 1 - int(round(window_s / dt)))
    return np.arange(first, len(traj))


def _acting(traj: forcelets.Trajectory, rows: np.ndarray, scene=None) -> _Acting:
    """Which forcelets acted most over ``rows``, from their magnitudes (see the module docstring)."""
    joint = -1
    residual = math.nan
    if scene is not None:
        rows = rows[np.unique(np.linspace(0, len(rows) - 1, min(SAMPLES, len(rows))).round().astype(int))]
        robot, task, gains, sw = scene.load_robot(), scene.task(), scene.gains(), scene.switches.codes()
        arrays = task.arrays()
        kin = robot.new_state()
        mags, sums, lim = [], [], np.zeros(robot.n_joints)
        for k in rows:
            target = target_at_row(traj.goals, traj.goal_switch_t, task.target_position, scene.dt_s, int(k))
            b = breakdown(robot, arrays._replace(target_position=target), gains, sw, traj.q[k], traj.dq[k],
                          scene.dt_s, kin, int(k) * scene.dt_s, previous_acceleration(traj.dq, int(k), scene.dt_s))
            mags.append(np.linalg.norm(b.ddq_parts, axis=1))
            sums.append(float(np.linalg.norm(b.ddq)))
            lim += np.abs(b.ddq_parts[I_JOINT_LIMITS])
        mags = np.array(mags)
        residual = float(np.mean(sums))
        unit = "rad/s²"
        if lim.any():
            joint = int(np.argmax(lim))
    else:
        mags = np.column_stack([getattr(traj, c)[rows] for c in MAG_COLUMNS])
        unit = "rad/s² (obstacles: m/s²)"
    if joint < 0 and traj.margin_upper.size:
        joint = int(np.argmin(np.minimum(traj.margin_upper[rows], traj.margin_lower[rows]).min(axis=0)))
    segment = -1
    if traj.clearance.shape[1]:
        nearest = traj.clearance[rows].min(axis=0)
        if np.isfinite(nearest).any():
            segment = int(np.nanargmin(np.where(np.isfinite(nearest), nearest, np.nan)))
    means = mags.mean(axis=0)
    order = [int(i) for i in np.argsort(-means, kind="stable") if means[i] > 0.0]
    named = [i for i in order[:2] if means[i] >= SHARE * means[order[0]]] if order else []
    changes = 0
    if len(named) == 2:
        larger = mags[:, named[0]] >= mags[:, named[1]]
        changes = int(np.count_nonzero(larger[1:] != larger[:-1]))
    return _Acting(tuple(FORCELETS[i] for i in named), tuple(float(means[i]) for i in named), unit, changes,
                   residual, float(mags.sum(axis=1).mean()), joint, segment)


def _joint_words(traj: forcelets.Trajectory, j: int) -> str:
    name = traj.joint_names[j] if j < len(traj.joint_names) else ""
    return f"joint {j + 1}" + (f" ({name})" if name else "")


def _forcelet_words(traj: forcelets.Trajectory, name: str, acting: _Acting) -> str:
    words = WORDS[name]
    if name == "joint_limits" and acting.joint >= 0:
        return f"{words} on {_joint_words(traj, acting.joint)}"
    if name == "obstacles" and acting.segment >= 0 and acting.segment < len(traj.segment_names):
        return f"{words} at {traj.segment_names[acting.segment]}"
    return words


def _figures(acting: _Acting) -> str:
    return " and ".join(f"{m:.2g}" for m in acting.means) + f" {acting.unit}"


def _interplay(traj: forcelets.Trajectory, acting: _Acting, window_s: float, at_rest: bool) -> str:
    """"reaching and the joint-limit forcelet on joint 5 balance (‖F‖ 0.8 and 0.8 rad/s², ...)"."""
    if not acting.names:
        return "no forcelet acts"
    names = [_forcelet_words(traj, n, acting) for n in acting.names]
    if len(names) == 1:
        return f"only {names[0]} acts (‖F‖ {_figures(acting)}, the last {window_s:.0f} s)"
    both = f"{names[0]} and {names[1]}"
    if acting.changes >= TURNS:
        how = f"took turns (the stronger changed {acting.changes} times in the last {window_s:.0f} s"
    elif at_rest:
        how = f"balance (over the last {window_s:.0f} s"
    else:
        how = f"pull against each other (over the last {window_s:.0f} s"
    sums = f", their sum {acting.residual:.2g} rad/s²" if math.isfinite(acting.residual) else ""
    return f"{both} {how}; ‖F‖ {_figures(acting)}{sums})"


def _obstacle_words(scene, index: int) -> str:
    if scene is None or not 0 <= index < len(scene.obstacles):
        return "an obstacle"
    return f"obstacle {index + 1} ({scene.obstacles[index].kind})"


def _short(v: forcelets.Verdict, reach_tol_m: float) -> str:
    d = v.final_distance_m
    if math.isfinite(d) and d > reach_tol_m:
        return f"{100.0 * d:.1f} cm short of the target"
    g = v.final_gamma_rad
    if math.isfinite(g):
        return f"at the target, the grasp axis {g:.2f} rad ({math.degrees(g):.0f}°) off the object axis"
    return "at the target"


def explain(traj: forcelets.Trajectory, scene=None, criteria: forcelets.Criteria = forcelets.Criteria()
            ) -> Explanation:
    """``traj``'s verdict in words (see the module docstring). ``scene`` (a :class:`scenes.Scene`,
    the one ``traj`` is the movement of) names the obstacle touched and puts the forcelets'
    magnitudes in one unit; without it the explanation uses the trajectory alone."""
    v = traj.verdict
    last = len(traj) - 1
    t_end = float(traj.t[last])
    if v.outcome == "reached":
        return Explanation(v.outcome, f"reached in {v.time_s:.2f} s", v.time_s)
    if v.outcome == "over_limits":
        quantity, ratio, j, t_s = v.largest_rate()
        chatter = f"; its acceleration flipped sign at {v.chatter_steps} steps (chatter)" if v.chatter_steps else ""
        text = (f"reached in {v.time_s:.2f} s, but over the arm's rate limits: {_joint_words(traj, j)}'s {quantity} "
                f"was {ratio:.2f} × its limit at {t_s:.3f} s{chatter}.")
        return Explanation(v.outcome, text, t_s, joint=traj.joint_names[j] if 0 <= j < len(traj.joint_names) else "")
    if v.outcome in ("collision", "joint_limit", "diverged"):
        acting = _acting(traj, _rows(traj, BEFORE_S), scene)
        before = ""
        if acting.names:
            parts = [f"{_forcelet_words(traj, n, acting)} ({m:.2g})" for n, m in zip(acting.names, acting.means)]
            before = f" In the last second the strongest were {' and '.join(parts)} {acting.unit}."
        if v.outcome == "collision":
            index = -1
            if scene is not None and scene.obstacles:
                import robots

                index = robots.CollisionReferee(scene.load_robot(), scene.obstacles).check(traj.q[last]).obstacle_index
            link = v.collision_link
            off = "" if scene is None or scene.switches.obstacles else " Obstacle avoidance is switched off."
            text = f"collision at {t_end:.2f} s: {link or 'a link'} touched {_obstacle_words(scene, index)}.{off}{before}"
            return Explanation(v.outcome, text, t_end, link=link, obstacle_index=index,
                               forcelets=acting.names, magnitudes=acting.means, unit=acting.unit)
        if v.outcome == "joint_limit":
            upper, lower = traj.margin_upper[last], traj.margin_lower[last]
            j = int(np.argmin(np.minimum(upper, lower)))
            which = "upper" if upper[j] <= lower[j] else "lower"
            text = (f"joint limit at {t_end:.2f} s: {_joint_words(traj, j)} reached its {which} limit "
                    f"({traj.q[last, j]:.3f} rad) and the clamp stopped it.{before}")
            return Explanation(v.outcome, text, t_end, joint=traj.joint_names[j] if j < len(traj.joint_names) else "",
                               forcelets=acting.names, magnitudes=acting.means, unit=acting.unit)
        text = (f"diverged at {t_end:.2f} s: a joint rate passed {criteria.max_joint_speed_rad_s:.0f} rad/s or a "
                f"value stopped being finite.{before}")
        return Explanation(v.outcome, text, t_end, forcelets=acting.names, magnitudes=acting.means, unit=acting.unit)

    window_s = min(WINDOW_S, t_end)
    rows = _rows(traj, window_s)
    acting = _acting(traj, rows, scene)
    where = _short(v, criteria.reach_tol_m)
    if v.outcome == "stuck":
        head = f"stuck {where} at {t_end:.2f} s"
    elif v.outcome == "cycle":
        head = f"cycling {where}: moving without progress for the last {criteria.cycle_window_s:.0f} s"
    else:
        speed = float(traj.speed[last])
        head = f"time limit ({t_end:.0f} s) {where}, the tool moving at {100.0 * speed:.1f} cm/s"
    text = f"{head}: {_interplay(traj, acting, window_s, at_rest=v.outcome == 'stuck')}."
    return Explanation(v.outcome, text, float(traj.t[rows[0]]), forcelets=acting.names, magnitudes=acting.means,
                       unit=acting.unit)
