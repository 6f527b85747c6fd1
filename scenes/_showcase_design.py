"""How the showcase scenes (``scenes/bundled/showcase-*.yaml``) were found: a seeded search.

``python -m scenes._showcase_design NAME [--seeds A:B] [--workers K] [--robust]`` repeats it for
one showcase of :mod:`scenes.showcases` (``damping``, ``coupling``, ``joint-limits``,
``intermediate-goals``) and prints
every candidate of seeds A … B−1 for which all the showcase's claims hold (with ``--robust``:
also with the obstacle moved by ±3 and ±6 mm along x, y and z).

Each seed draws one candidate scene with its own ``numpy.random.default_rng(seed)``:

- a start posture: one of 16 human-like postures, the tool point on the grid
  x ∈ {0.35, 0.45}, y ∈ {−0.4, −0.2, 0, 0.2}, z ∈ {0.15, 0.3} m, found by the inverse-kinematics
  search of :mod:`scenes.posture_search` (its ``posture_cost``: grasp axis vertical, upper arm
  down, forearm forward, a margin from every joint limit) with ``RESTARTS`` L-BFGS-B starts;
- a target (uniform in a box, ``TARGET_BOX``), with a vertical object axis, or a random one for
  ``coupling`` (so that the gripper has to turn: γ at the start up to π/2);
- one vertical cylinder (diameter 0.08 m, length 0.30 m, the survey's) at a point a fraction
  s ∈ ``ALONG`` of the way from the start's tool point to the target, moved sideways by a normal
  offset (``SIDEWAYS_M``), its centre at a uniform height (``CENTRE_Z``);
- for ``intermediate-goals``, one goal of the tool point: a single-point candidate of the planner's
  catalogue (:func:`forcelets.planning.detour.candidate_catalogue`, ``GOAL_NAMES``) around that cylinder,
  drawn by name, stored in the scene as a fixed point (``intermediate_goals: true``).

Candidates whose start is closer than 3 cm to the cylinder (python-fcl referee) or whose target
is closer to its centre than ``MIN_TARGET_GAP_M`` are skipped; the rest are run with
:func:`scenes.showcases.run`. Values are rounded as the scene files store them (joint angles to
1e-4 rad, positions to 1 mm, axes to 1e-3) before anything is judged, so a printed seed is
exactly the scene that was judged.

Among the candidates where every claim held, also under the ±3/±6 mm moves, the stored one was
picked by hand for resemblance to the paper's figure (the columns printed after each candidate):

- damping, seed 2041: in the permanently damped run the obstacle forcelet acts through all of
  the extra time (the conflict is with the obstacle, as in the paper, not with a joint limit), and
  the state-damped run completes in under 10 s (8.7 s; permanent 3.5×, 3.2–4.0× under the moves).
  Of the 36 candidates of seeds 0–3000 that held under all twelve moves, five met both criteria;
  it has the paper's ratio. (Seed 2760 before the sub-stepped obstacle forcelet and the rate
  stage: on them one move gave 1.8×.)
- coupling, seed 675: γ starts at 1.20 rad, w_γ is 1 until the cylinder is met (1.0 s) and falls
  to 0.27 while the hand evades it, the saving is of the paper's order (29 %) and at least 15 % under
  every move. (Seed 939 on the engine before the rate stage's own jerk bound and the final pull of
  0.4 m/s²: on this one its always-on variant times out; seed 14 before the sub-stepped obstacle
  forcelet, on which it saved 3 %. Of the 31 candidates of seeds 0–1500 where every claim held, the
  seven with γ(0) ≥ 1.2 rad met after 0.4 s or later were run under the moves; seed 675 alone held
  under all twelve: docs/MEASUREMENTS.md § showcase-design.)
- joint-limits, seed 1141: without the cylinder (clip mode) the elbow stays 0.125 rad from its
  limit, so the final configuration is near the limit *because of the obstacle*; the combined run
  is smooth, and the clip run ends at the limit. Of the 35 candidates of seeds 0–4000 that held
  under all twelve moves it has the second largest such margin (seed 610's 0.234 rad clip run
  leaves the limit before its end). (In the clip run the shoulder's roll and pivot reach their
  limits as well; the paper's figure and claims are about joint 5 only. Seed 2258 before the
  sub-stepped obstacle forcelet and the rate stage: on them simple mode came to rest under a
  +3 mm move.)
- intermediate-goals, seed 545: of the seven candidates among seeds 200–800 that held under all
  twelve moves, the direct run is stuck early (10.7 s) under every move, and the clearance of the
  run through the goal is the second largest (5.0 cm) (docs/MEASUREMENTS.md
  § showcase-intermediate-goals).

Searched ranges: damping seeds 0–3000, coupling 0–3000 (0–1500 on the final engine of 2026-12-24), joint-limits 0–4000 (on the engine of
2026-12-24; before it 0–4000 and 10000–18000), intermediate-goals 0–800.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import cache

import numpy as np

import forcelets
import robots
from forcelets.planning.detour import candidate_catalogue
from scenes import showcases
from scenes.posture_search import soft_posture
from scenes.scene import Scene, SceneError
from scenes.showcases.joint_limits import elbow_index, limit_margin
from scenes.simulation import simulate

TOOL_GRID_M = [(x, y, z) for x in (0.35, 0.45) for y in (-0.4, -0.2, 0.0, 0.2) for z in (0.15, 0.3)]
RESTARTS = 8
IK_SEED = 1
START_CLEARANCE_M = 0.03
CYLINDER = {"radius": 0.04, "length": 0.3}

# per showcase: target box (x, y, z ranges, m), fraction along start → target, sideways sigma,
# centre height range, least target–centre distance, object axis mode
DESIGN = {
    "damping": dict(target_box=((0.45, 0.75), (-0.5, 0.5), (0.1, 0.4)), along=(0.3, 0.95), sideways_m=0.05,
                    centre_z=(0.1, 0.3), min_target_gap_m=0.12, axis="vertical"),
    "coupling": dict(target_box=((0.45, 0.75), (-0.5, 0.5), (0.1, 0.4)), along=(0.3, 0.95), sideways_m=0.05,
                     centre_z=(0.1, 0.3), min_target_gap_m=0.12, axis="random"),
    "joint-limits": dict(target_box=((0.15, 0.45), (-0.35, 0.3), (0.25, 0.55)), along=(0.2, 1.1), sideways_m=0.08,
                         centre_z=(0.05, 0.35), min_target_gap_m=0.1, axis="vertical"),
    # the cylinder close to the straight reach, its surface well away from the target (nearer, the
    # final approach is what fails: docs/MEASUREMENTS.md § intermediate-goals-planner)
    "intermediate-goals": dict(target_box=((0.45, 0.75), (-0.5, 0.5), (0.1, 0.4)), along=(0.35, 0.8),
                               sideways_m=0.03, centre_z=(0.1, 0.3), min_target_gap_m=0.15, axis="vertical"),
}
# intermediate-goals: the one goal, a single-point candidate of the planner's catalogue
# (forcelets/planning/detour.py) drawn by name, "other" the +e2 side of the start-target line
GOAL_NAMES = ("up0", "side_other0", "side_same0", "side_other1", "side_same1", "behind_other", "behind_same",
              "high_other", "high_same")
BASE_FORCELETS = {
    "damping": {},
    "coupling": {},
    "joint-limits": {"orientation": False, "damping": "permanent"},
    "intermediate-goals": {"intermediate_goals": True},
}


def _key(tool) -> str:
    return ",".join(str(v) for v in tool)


KEYS = sorted(_key(t) for t in TOOL_GRID_M)  # the order the seeds index


@cache
def _robot() -> robots.Robot:
    return robots.load("cora")


_POSTURES: dict[str, tuple[float, ...]] = {}


def start_posture(key: str) -> tuple[float, ...]:
    """The posture for one grid tool point (cached; about 2 s to compute)."""
    if key not in _POSTURES:
        _POSTURES[key] = _solve_posture(key)
    return _POSTURES[key]


def _solve_posture(key: str) -> tuple[float, ...]:
    """The best of RESTARTS L-BFGS-B runs of posture_cost for the tool point ``key`` (the shared search)."""
    tool = np.array([float(v) for v in key.split(",")])
    return tuple(float(v) for v in soft_posture(_robot(), tool, restarts=RESTARTS, seed=IK_SEED).best.x)


def candidate(name: str, seed: int) -> Scene | None:
    """The candidate scene of ``seed`` for showcase ``name``, or None when it is skipped."""
    spec = DESIGN[name]
    rng = np.random.default_rng(seed)
    key = KEYS[rng.integers(len(KEYS))]
    q0 = np.array(start_posture(key))
    p0, _ = _robot().tool_pose(q0)
    (x0, x1), (y0, y1), (z0, z1) = spec["target_box"]
    g = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(z0, z1)])
    if spec["axis"] == "random":
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
    else:
        axis = np.array([0.0, 0.0, 1.0])
    s = rng.uniform(*spec["along"])
    c = p0 + s * (g - p0)
    c[:2] += rng.normal(scale=spec["sideways_m"], size=2)
    c[2] = rng.uniform(*spec["centre_z"])
    if np.linalg.norm(g - c) < spec["min_target_gap_m"]:
        return None
    try:
        scene = Scene(robot="cora", start=tuple(round(v, 4) for v in q0),
                      target_position=tuple(round(float(v), 3) for v in g),
                      target_axis=tuple(round(float(v), 3) for v in axis),
                      obstacles=[{"shape": "cylinder", "center": [round(float(v), 3) for v in c],
                                  "axis": [0.0, 0.0, 1.0], **CYLINDER}],
                      switches=forcelets.Switches(**BASE_FORCELETS[name]), duration_s=60.0,
                      name=f"showcase-{name}", description=f"design candidate, seed {seed}")
    except SceneError:
        return None
    referee = robots.CollisionReferee(_robot(), list(scene.obstacles))
    if referee.check(np.array(scene.start)).clearance_m < START_CLEARANCE_M:
        return None
    if name == "intermediate-goals":
        goal_name = GOAL_NAMES[rng.integers(len(GOAL_NAMES))]
        goal = candidate_catalogue(p0, g, scene.obstacles[0])[goal_name][0]
        scene = scene.with_changes(intermediate_goals=(tuple(round(float(v), 3) for v in goal),),
                                   description=f"design candidate, seed {seed}, goal {goal_name}")
    return scene


def _notes(name: str, result, scene: Scene) -> str:
    """The columns the stored scene was picked by (see the module docstring)."""
    if name == "damping":
        st, pm = result.runs["state"], result.runs["permanent"]
        window = (pm.t >= st.verdict.time_s) & (pm.t <= pm.verdict.time_s)
        frac = float((pm.mag_obstacles[window] > 0).mean()) if window.any() else 0.0
        return f"obstacle forcelet acts in {frac:.0%} of the extra time"
    if name == "coupling":
        m = result.measured
        met = m["w_gamma_obstacle_met_s"]
        return f"gamma(0) {m['initial_gamma_rad']:.2f} rad, obstacle met at {met:.1f} s"
    if name == "intermediate-goals":
        return f"{scene.description.rsplit(', ', 1)[-1]} {list(scene.intermediate_goals[0])}"
    free = scene.with_changes(obstacles=[])
    clip = simulate(showcases.variant_scenes(name, free)["clip"])
    j = elbow_index(clip)
    return f"without the cylinder the elbow stays {limit_margin(clip, j).min():.3f} rad from its limit"


def screen(name: str, seed: int, robust: bool = False) -> str | None:
    """One line for a candidate where every claim holds (and, with ``robust``, under every obstacle
    move), else None."""
    scene = candidate(name, seed)
    if scene is None:
        return None
    result = showcases.run(name, scene)
    if not result.ok:
        return None
    line = f"seed {seed}: {result.summary()}; {_notes(name, result, scene)}"
    if robust:
        moved = showcases.robustness(name, scene)
        held = sum(r.ok for _, r in moved)
        if held < len(moved):
            return None
        line += f"; robust {held}/{len(moved)}"
    return line


def _screen(args):
    return screen(*args)


def _init_worker(postures: dict) -> None:
    _POSTURES.update(postures)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m scenes._showcase_design", description=__doc__.split("\n\n")[0])
    p.add_argument("name", choices=showcases.names())
    p.add_argument("--seeds", default="0:200", metavar="A:B", help="seeds A … B−1 (default 0:200)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--robust", action="store_true", help="keep only candidates that survive the ±3/±6 mm moves")
    args = p.parse_args(argv)
    a, b = (int(v) for v in args.seeds.split(":"))
    jobs = [(args.name, seed, args.robust) for seed in range(a, b)]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        postures = dict(zip(KEYS, pool.map(_solve_posture, KEYS)))
    with ProcessPoolExecutor(max_workers=args.workers, initializer=_init_worker, initargs=(postures,)) as pool:
        for line in pool.map(_screen, jobs, chunksize=8):
            if line:
                print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
