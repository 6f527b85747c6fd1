"""The bundled arms: capsule fit quality, referee cost, and the engine's step cost per robot.

    .venv/bin/python -m benchmarks.bench_robots [--repeats 5]

Prints the figures of docs/MEASUREMENTS.md § capsule-fit-meshes: for every robot the capsule
volume against the collision geometry's volume; the referee's cost per call (one obstacle,
every segment, and one segment); which kinematics path ``forcelets.integrate`` takes and its
µs per step on a 20 s movement (800 steps; the verdict's reach test is set out of reach so the
run lasts the whole 20 s), best of ``--repeats``, robots interleaved.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import forcelets
import robots
from robots import capsule_fit
from robots.chain import CompiledKinematics, UnsupportedChain
from robots.collision_geometry import element_volume_m3, mesh_is_closed

NAMES = ("cora", "panda", "xarm7", "ur5")
CORA_START = np.array([0.0, -0.6, 0.0, -1.2, 0.0, -0.9, 0.0, 0.0])


def start(robot) -> np.ndarray:
    return CORA_START if robot.name == "cora" else robot.start_posture_rad


def fit_table(robot) -> tuple[float, float, int]:
    cap_v = geo_v = 0.0
    open_meshes = 0
    for seg, e in zip(robot.segments, robot.collision_elements):
        if e.kind == "mesh" and not mesh_is_closed(e):
            open_meshes += 1
            continue
        cap_v += capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m).volume_m3
        geo_v += element_volume_m3(e)
    return cap_v, geo_v, open_meshes


def referee_us(robot, repeats: int) -> tuple[float, float]:
    p, _ = robot.tool_pose(start(robot))
    obstacle = robots.Cylinder(center=p + [0.0, 0.15, 0.0], axis=[0, 0, 1], radius=0.04, length=0.3)
    referee = robots.CollisionReferee(robot, [obstacle])
    q = start(robot)
    out = []
    for segments in (None, [len(robot.segments) - 1]):
        best = np.inf
        for _ in range(repeats):
            t = time.perf_counter()
            for _ in range(200):
                referee.check(q, segments=segments)
            best = min(best, (time.perf_counter() - t) / 200)
        out.append(best * 1e6)
    return out[0], out[1]


def step_us(robot, path: str) -> tuple[float, int]:
    p, _ = robot.tool_pose(start(robot))
    task = forcelets.Task(target_position=p + [0.1, 0.1, -0.1], target_axis=(0, 0, 1))
    criteria = forcelets.Criteria(reach_tol_m=-1.0, progress_window_s=1e9, cycle_window_s=1e9)
    t = time.perf_counter()
    traj = forcelets.integrate(robot, task, q0=start(robot), duration_s=20.0, criteria=criteria, path=path)
    return (time.perf_counter() - t) / len(traj) * 1e6, len(traj)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    arms = {n: robots.load(n) for n in NAMES}
    print("robot  segments  capsule_l  geometry_l  ratio  (open meshes left out)")
    for n, r in arms.items():
        cap_v, geo_v, open_meshes = fit_table(r)
        print(f"{n:6s} {len(r.segments):8d} {cap_v * 1e3:10.2f} {geo_v * 1e3:11.2f} {cap_v / geo_v:6.2f}  ({open_meshes})")
    print("robot  referee_all_us  referee_one_us")
    for n, r in arms.items():
        a, b = referee_us(r, args.repeats)
        print(f"{n:6s} {a:14.1f} {b:15.1f}")
    paths = {}
    for n, r in arms.items():
        try:
            CompiledKinematics(r)
            paths[n] = "compiled"
        except UnsupportedChain:
            paths[n] = "reference"
        step_us(r, paths[n])  # compile / warm up
    best = {n: np.inf for n in arms}
    for _ in range(args.repeats):
        for n, r in arms.items():  # interleaved
            us, steps = step_us(r, paths[n])
            best[n] = min(best[n], us)
    ref = {n: step_us(r, "reference")[0] for n, r in arms.items()}
    print("robot  path      step_us  (reference path step_us)  steps")
    for n in arms:
        print(f"{n:6s} {paths[n]:9s} {best[n]:7.1f}  ({ref[n]:.0f})  {steps}")


if __name__ == "__main__":
    main()
