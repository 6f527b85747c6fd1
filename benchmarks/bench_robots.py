"""The bundled robots: µs per integration step and ms per referee check, for each one.

- ``step_us_<robot>`` (panda, xarm7, ur5): measured as CoRA's ``step_us`` (benchmarks/bench_engine.py):
  four movements with one obstacle and every forcelet on, through forcelets.integrate's default
  (compiled) path, each movement's wall time divided by its steps, the median over movements,
  ≥ 10,000 steps per robot. The movements start at the robot's start posture; the targets lie
  at fixed offsets from its tool point there, the obstacle (a vertical cylinder, r 0.04 m) beside
  the straight line to each. CoRA's own movements are the ones of ``step_us``. The robots take
  turns, movement by movement (the machine's speed drifts), and ``step_ratio_<robot>`` is the
  robot's figure over CoRA's, taken in the same turns.
- ``verdict_ms_<robot>`` (cora too): the verdict's share of a movement (its exact minimum clearance,
  forcelets.integrate's ``_verdict``, asked again of each movement's trajectory), median over the
  four movements, taken in turns; the rest of ``step_us`` is the integration on the capsules.
- ``referee_ms_<robot>`` (cora too): one full check of the robot's collision geometry
  (robots.CollisionReferee.check), median over the configurations that a verdict asks about (the
  16 steps of each movement nearest to the obstacle); ``referee_plain_ms_<robot>`` the same
  checks without the referee's culling (every pair on the whole geometry), taken in turns.

    .venv/bin/python -m benchmarks.bench_robots          # these figures
    .venv/bin/python -m benchmarks.bench_robots --fit    # and the capsule fit table

``--fit`` prints, for every robot, the capsule volume against the collision geometry's volume
(docs/MEASUREMENTS.md § capsule-fit-meshes).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import forcelets
import robots
from benchmarks import bench_engine
from forcelets.trajectory import REACHED
from forcelets.verdict import verdict as _verdict
from robots import capsule_fit
from robots.collision_geometry import element_volume_m3, mesh_is_closed

NAMES = ("cora", "panda", "xarm7", "ur5")
# targets relative to the tool point at the start posture (m): ahead, to both sides, lower and higher
TARGET_OFFSETS = [(0.10, 0.20, -0.15), (0.05, -0.20, -0.10), (0.15, 0.10, -0.20), (0.10, -0.10, 0.05)]
BESIDE_M = 0.15  # the obstacle's axis, sideways from the middle of the start–target line


def tasks(robot) -> tuple[np.ndarray, list[forcelets.Task]]:
    """The start posture and the four tasks of a robot's step_us (CoRA: those of bench_engine)."""
    if robot.name == "cora":
        return bench_engine.START, [bench_engine._task(t, c) for t, c in zip(bench_engine.TARGETS, bench_engine.OBSTACLES)]
    q0 = robot.start_posture_rad
    p0, _ = robot.tool_pose(q0)
    out = []
    for offset in TARGET_OFFSETS:
        target = p0 + np.asarray(offset)
        side = np.cross([0.0, 0.0, 1.0], target - p0)
        centre = 0.5 * (p0 + target) + BESIDE_M * side / np.linalg.norm(side)
        out.append(forcelets.Task(target, (0, 0, 1), [robots.Cylinder(centre, (0, 0, 1), 0.04, 0.30)]))
    return q0, out


def _movement_us(robot, q0, task):
    t0 = time.perf_counter()
    traj = forcelets.integrate(robot, task, q0)
    elapsed = time.perf_counter() - t0
    n = len(traj) - 1
    return 1e6 * elapsed / max(n, 1), n, traj


def step_and_referee(names=NAMES, min_steps: int = 10_000, referee_rounds: int = 3) -> dict:
    arms = {n: robots.load(n) for n in names}
    work = {n: tasks(r) for n, r in arms.items()}
    per_step = {n: [] for n in arms}
    ratios = {n: [] for n in arms}
    steps = dict.fromkeys(arms, 0)
    trajectories = {n: [] for n in arms}
    for n, r in arms.items():  # compile / warm up
        _movement_us(r, work[n][0], work[n][1][0])
    while min(steps.values()) < min_steps:
        for k in range(len(TARGET_OFFSETS)):
            this_turn = {}
            for n, r in arms.items():  # interleaved, movement by movement
                q0, ts = work[n]
                us, s, traj = _movement_us(r, q0, ts[k])
                per_step[n].append(us)
                steps[n] += s
                this_turn[n] = us
                if len(trajectories[n]) < len(ts):
                    trajectories[n].append((ts[k], traj))
            if "cora" in this_turn:
                for n, us in this_turn.items():
                    ratios[n].append(us / this_turn["cora"])
    out = {}
    for n in arms:
        key = "step_us" if n == "cora" else f"step_us_{n}"
        if n != "cora":  # CoRA's step_us is bench_engine's, on the same movements
            out[key] = statistics.median(per_step[n])
            out[f"step_us_{n}_steps"] = steps[n]
            if ratios[n]:
                out[f"step_ratio_{n}"] = statistics.median(ratios[n])
        else:
            out["step_us_cora_interleaved"] = statistics.median(per_step[n])
        out[f"segments_{n}"] = len(arms[n].segments)
    # the verdict alone, on each movement's trajectory
    verdict_ms = {n: [] for n in arms}
    for _ in range(referee_rounds):
        for n, r in arms.items():
            for task, traj in trajectories[n]:
                referee = robots.CollisionReferee(r, task.obstacles)
                t0 = time.perf_counter()
                _verdict(traj, traj.verdict.outcome, REACHED, 0, "", referee, 0.025)
                verdict_ms[n].append(1e3 * (time.perf_counter() - t0))
    for n in arms:
        out[f"verdict_ms_{n}"] = statistics.median(verdict_ms[n])
    # the referee on the configurations a verdict asks about
    fast_ms = {n: [] for n in arms}
    plain_ms = {n: [] for n in arms}
    cases = {}
    for n, r in arms.items():
        cases[n] = []
        for task, traj in trajectories[n]:
            order = np.argsort(traj.clearance.min(axis=1))[:16]
            fast = robots.CollisionReferee(r, task.obstacles)
            plain = robots.CollisionReferee(r, task.obstacles, cull=False)
            cases[n] += [(fast, plain, traj.q[i]) for i in order]
        fast, _, q = cases[n][0]
        fast.check(q)  # compile the culling's bounds
    for _ in range(referee_rounds):
        for n in arms:
            for fast, plain, q in cases[n]:
                t0 = time.perf_counter()
                a = fast.check(q)
                t1 = time.perf_counter()
                b = plain.check(q)
                t2 = time.perf_counter()
                if a.in_collision != b.in_collision or a.link != b.link:
                    raise AssertionError(f"{n}: the culled referee disagrees with the plain one: {a} vs {b}")
                fast_ms[n].append(1e3 * (t1 - t0))
                plain_ms[n].append(1e3 * (t2 - t1))
    for n in arms:
        out[f"referee_ms_{n}"] = statistics.median(fast_ms[n])
        out[f"referee_plain_ms_{n}"] = statistics.median(plain_ms[n])
    return out


def run() -> dict:
    """The figures ``make bench`` records (benchmarks/__main__.py)."""
    return step_and_referee()


def fit_table(robot) -> tuple[float, float, int]:
    cap_v = geo_v = 0.0
    open_meshes = 0
    merged = {k for k in robot.element_segment if robot.element_segment.count(k) > 1}
    for k, e in zip(robot.element_segment, robot.collision_elements):
        if (e.kind == "mesh" and not mesh_is_closed(e)) or k in merged:
            open_meshes += e.kind == "mesh"
            continue
        seg = robot.segments[k]
        cap_v += capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m).volume_m3
        geo_v += element_volume_m3(e)
    return cap_v, geo_v, open_meshes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fit", action="store_true", help="also print the capsule fit table")
    parser.add_argument("--min-steps", type=int, default=10_000)
    args = parser.parse_args()
    if args.fit:
        print("robot  segments  capsule_l  geometry_l  ratio  (open meshes and merged links left out)")
        for n in NAMES:
            r = robots.load(n)
            cap_v, geo_v, open_meshes = fit_table(r)
            print(f"{n:6s} {len(r.segments):8d} {cap_v * 1e3:10.2f} {geo_v * 1e3:11.2f} {cap_v / geo_v:6.2f}  ({open_meshes})")
    for key, value in step_and_referee(min_steps=args.min_steps).items():
        print(f"{key:34s} {value:10.3f}")


if __name__ == "__main__":
    main()
