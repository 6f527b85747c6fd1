"""``workbench run SCENE [--json] [--trajectory FILE.csv|FILE.npz [--rate HZ]] [--intermediate-goals]
[--planner attractor|pink]``: one scene, headless. With ``--rate`` the trajectory file is the movement
at the controller's rate (forcelets/resample.py; docs/EQUATIONS.md § The movement at the controller's rate)."""

from __future__ import annotations

import argparse
import dataclasses
import io
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

EXIT_REACHED = 0
EXIT_NOT_REACHED = 1
EXIT_BAD_INPUT = 2
TRAJECTORY_FORMATS = (".csv", ".npz")

EPILOG = """\
exit status:
  0  the movement reached the target with every constraint met (outcome "reached")
  1  it ran but did not succeed (collision, joint_limit, timeout, stuck, diverged, over_limits, ...)
  2  bad input: the scene file is missing or invalid, the rate is not one the movement can be
     resampled at, or the trajectory file cannot be written; the reason is printed to stderr as
     "error: <message>"

The scene file format is described in README.md ("Scenes") and scenes/bundled/default.yaml;
SCENE may also be the name of a bundled scene (e.g. "default"), or a MotionBenchMaker problem
"mbm:<scenario>/<NNNN>" (e.g. mbm:bookshelf_small/0007; --problems PATH names a local copy).
"""


def register(sub) -> None:
    p = sub.add_parser(
        "run", help="run one scene headless and print the verdict",
        description="Integrate the movement of one scene file without the browser and print the verdict.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", metavar="SCENE", help="a scene file (.yaml, .yml or .json), a bundled scene's name, "
                                                  "or a MotionBenchMaker problem mbm:<scenario>/<NNNN>")
    p.add_argument("--problems", default=None, metavar="PATH",
                   help="MotionBenchMaker's problems for an mbm: SCENE: problems.tar.bz2 or a directory laid out "
                        "like it (default: the user cache, fetched once by pip)")
    p.add_argument("--json", action="store_true",
                   help="print the verdict as one JSON object (infinite or undefined values are null)")
    p.add_argument("--trajectory", metavar="FILE", type=Path,
                   help="also write the trajectory: FILE.csv (a header row, one column per quantity) or "
                        "FILE.npz (one named array per quantity)")
    p.add_argument("--rate", metavar="HZ", type=float, default=None,
                   help="write the trajectory resampled at HZ (a multiple of the step's rate, 40 Hz for 25 ms; "
                        "1000 for a 1 kHz controller): t_s, then q_<joint>, dq_<joint>, ddq_<joint> of every "
                        "joint (rad, rad/s, rad/s²), one row per sample, from one quintic per step; "
                        "without it the file holds the recorded steps as they are")
    p.add_argument("--intermediate-goals", action=argparse.BooleanOptionalAction, default=None,
                   help="switch intermediate goals on (as 'forcelets: {intermediate_goals: true}' in the scene "
                        "does): the scene's own goals, or the planner's where the movement needs them; "
                        "--no-intermediate-goals: off (default: the scene's switch)")
    p.add_argument("--global-route", action=argparse.BooleanOptionalAction, default=None,
                   help="beyond the paper: plan a route in joint space (OMPL's RRTConnect) and follow it (as "
                        "'forcelets: {global_route: true}' in the scene does); --no-global-route: off (default: "
                        "the scene's switch)")
    p.add_argument("--planner", choices=("attractor", "pink"), default="attractor",
                   help="attractor (the engine, default) or pink: the QP-IK baseline (the optional extra "
                        "'baselines'), judged by the engine's verdict")
    p.add_argument("--pink-gains", default=None, metavar="SET",
                   help="the pink baseline's gain set: natural (default) or speed-matched")
    p.set_defaults(func=_run)


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _run(args: argparse.Namespace) -> int:
    import forcelets
    import scenes

    if args.trajectory is not None and args.trajectory.suffix.lower() not in TRAJECTORY_FORMATS:
        return _error(f"--trajectory: the file must end in .csv or .npz, got '{args.trajectory}'")
    rate = getattr(args, "rate", None)
    if rate is not None and args.trajectory is None:
        return _error("--rate: it resamples the trajectory file; give --trajectory FILE as well")
    from workbench.scene_refs import load_scene

    try:
        scene = load_scene(args.scene, getattr(args, "problems", None))
    except scenes.SceneError as exc:
        return _error(str(exc))
    if rate is not None:
        from forcelets.resample import check_rate

        try:
            check_rate(rate, scene.dt_s)
        except ValueError as exc:
            return _error(f"--rate: {exc}")
    goals = getattr(args, "intermediate_goals", None)
    if goals is not None:
        scene = scene.with_changes(switches=dataclasses.replace(scene.switches, intermediate_goals=goals))
    route = getattr(args, "global_route", None)
    if route is not None:
        scene = scene.with_changes(switches=dataclasses.replace(scene.switches, global_route=route))
    planner = getattr(args, "planner", "attractor")
    try:
        if planner == "attractor":
            traj = scenes.simulate(scene)
        else:
            from scenes.planners import simulate_with

            traj = simulate_with(scene, planner, getattr(args, "pink_gains", None))
    except ImportError as exc:  # the baseline's optional extra is missing
        return _error(str(exc))
    except (ValueError, forcelets.Cancelled) as exc:  # the engine refused the scene
        return _error(f"{args.scene}: {exc}")
    verdict = traj.verdict
    if args.trajectory is not None:
        try:
            if rate is None:
                write_trajectory(traj, args.trajectory)
            else:
                write_resampled(traj, args.trajectory, rate)
        except OSError as exc:
            return _error(f"--trajectory: cannot write '{args.trajectory}': {exc.strerror or exc}")
        except ValueError as exc:  # the movement cannot be resampled
            return _error(f"--trajectory: cannot resample the movement: {exc}")
    if args.json:
        out = verdict_dict(verdict, scene, traj)
        if planner != "attractor":
            from scenes.planners import planner_gains

            out["baseline"] = {"planner": planner, "gains": planner_gains(scene, planner, args.pink_gains)}
        else:  # the explanation reads the engine's forcelets, which a baseline does not run on
            out["explanation"] = explanation_dict(traj, scene)
        print(json.dumps(out, allow_nan=False))
    else:
        print(describe(verdict))
        from workbench.verdict import rate_figures_line

        if rates := rate_figures_line(verdict):
            print(rates)
        if traj.plan is not None:
            print(describe_plan(traj))
        if traj.route is not None:
            print(describe_route(traj.route))
        if planner == "attractor" and verdict.outcome != "reached":  # why, in words (the JSON's "explanation")
            from scenes.explain import explain

            print(f"why: {explain(traj, scene).text}")
    return EXIT_REACHED if verdict.outcome == "reached" else EXIT_NOT_REACHED


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def verdict_dict(verdict, scene=None, traj=None) -> dict:
    """Verdict.as_dict() with inf and NaN as None (valid JSON), plus the scene's name and robot, and
    (when intermediate goals were on) the goals, their switch times and the planner's compute."""
    out = {k: _finite_or_none(v) for k, v in verdict.as_dict(rates=verdict.velocity_joint >= 0).items()}
    if scene is not None:
        out["scene"] = scene.name
        out["robot"] = scene.robot
    if traj is not None and traj.plan is not None:
        out["intermediate_goals"] = [[float(x) for x in g] for g in traj.goals]
        out["goal_switch_t"] = list(traj.goal_switch_t)
        out["planner"] = {"source": traj.plan.source, "compute_ms": 1000.0 * traj.plan.compute_s,
                          "rollouts": traj.plan.rollouts}
    if traj is not None and traj.route is not None:
        r = traj.route
        out["global_route"] = {"found": r.found, "failure": r.failure, "waypoints": len(r.waypoints_rad),
                               "goal_configurations": len(r.goals_rad), "compute_ms": 1000.0 * r.compute_s,
                               "validity_checks": r.validity_checks, "referee_checks": r.referee_checks}
    return out


def describe_route(route) -> str:
    """The global route in one line: found (waypoints, length) or why not, and its compute."""
    what = (f"{len(route.waypoints_rad)} waypoints, {route.length_rad():.2f} rad" if route.found
            else f"none ({route.failure}): the engine alone")
    return (f"global route: {what}; {len(route.goals_rad)} goal configurations, {1000.0 * route.compute_s:.0f} ms, "
            f"{route.validity_checks} validity checks ({route.referee_checks} by the referee)")


def explanation_dict(traj, scene) -> dict:
    """The verdict in words (:func:`scenes.explain.explain`), as JSON values (inf and NaN as None)."""
    from scenes.explain import explain

    return {k: _finite_or_none(v) for k, v in explain(traj, scene).as_dict().items()}


def describe_plan(traj) -> str:
    """One line on the intermediate goals, e.g. ``intermediate goals: 1 (planner; switched at 6.2 s),
    planner 41 ms over 3 rollouts``."""
    plan = traj.plan
    used = {"direct": "none needed", "none": "none found", "planner": "planner", "scene": "the scene's"}[plan.source]
    switched = ", ".join(f"{t:.1f}" for t in traj.goal_switch_t)
    when = f"; switched at {switched} s" if switched else ""
    return (f"intermediate goals: {len(traj.goals)} ({used}{when}), planner {1000.0 * plan.compute_s:.0f} ms "
            f"over {_plural(plan.rollouts, 'rollout')}")


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def describe(verdict) -> str:
    """One human line, e.g. ``reached in 12.3 s (min clearance 0.021 m, min joint margin 0.31 rad,
    0 clamp events)`` or ``collision at 4.2 s (hand_link)``."""
    clearance = ("no obstacles" if not math.isfinite(verdict.min_clearance_m)
                 else f"min clearance {verdict.min_clearance_m:.3f} m")
    margin = f"min joint margin {verdict.min_joint_margin_rad:.2f} rad"
    clamps = _plural(verdict.clamp_events, "clamp event")
    if verdict.outcome == "reached":
        return f"reached in {verdict.time_s:.1f} s ({clearance}, {margin}, {clamps})"
    if verdict.outcome == "collision":
        return f"collision at {verdict.time_s:.1f} s ({verdict.collision_link})"
    if verdict.outcome == "over_limits":
        quantity, ratio, joint, t_s = verdict.largest_rate()
        return (f"reached in {verdict.time_s:.1f} s, over the arm's rate limits ({quantity} {ratio:.2f} × its limit, "
                f"joint {joint + 1} at {t_s:.3f} s; {clearance}, {margin}, {clamps})")
    return (f"{verdict.outcome} at {verdict.time_s:.1f} s (final distance {verdict.final_distance_m:.3f} m, "
            f"gamma {verdict.final_gamma_rad:.3f} rad, {clearance}, {margin}, {clamps})")


def resampled_columns(traj, rate_hz: float) -> dict[str, np.ndarray]:
    """The movement at ``rate_hz`` as named columns: ``t_s``, then ``q_<joint>`` (rad), ``dq_<joint>``
    (rad/s) and ``ddq_<joint>`` (rad/s²) of every joint (forcelets.resample.resample)."""
    from forcelets.resample import resample

    # a diverged movement: its states up to the last finite one
    finite = np.isfinite(traj.q).all(axis=1) & np.isfinite(traj.dq).all(axis=1)
    rows = int(np.argmin(finite)) if not finite.all() else len(finite)
    samples = resample(traj.t[:rows], traj.q[:rows], traj.dq[:rows], rate_hz)
    names = traj.joint_names or tuple(f"joint{j + 1}" for j in range(traj.q.shape[1]))
    cols = {"t_s": samples.t_s}
    for prefix, values in (("q", samples.q_rad), ("dq", samples.dq_rad_s), ("ddq", samples.ddq_rad_s2)):
        for j, name in enumerate(names):
            cols[f"{prefix}_{name}"] = values[:, j]
    return cols


def write_resampled(traj, path: str | Path, rate_hz: float) -> Path:
    """Write the movement resampled at ``rate_hz`` (:func:`resampled_columns`) as CSV or NPZ, as
    :func:`write_trajectory` writes the recorded steps."""
    return _write_columns(resampled_columns(traj, rate_hz), Path(path))


def write_trajectory(traj, path: str | Path) -> Path:
    """Write Trajectory.columns() as CSV (a header row; floats exact, %.17g) or NPZ (a named array
    per column), chosen by the suffix; atomically (scenes.atomic_write)."""
    return _write_columns(traj.columns(), Path(path))


def _write_columns(cols: dict[str, np.ndarray], path: Path) -> Path:
    import scenes

    suffix = path.suffix.lower()
    if suffix == ".csv":
        names = list(cols)
        for name in names:
            if "," in name or '"' in name or "\n" in name:
                raise ValueError(f"column name {name!r} cannot go into a CSV header")
        table = np.column_stack([np.asarray(cols[n], dtype=float) for n in names])
        buf = io.StringIO()
        np.savetxt(buf, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
        data = buf.getvalue().encode("utf-8")
    elif suffix == ".npz":
        buf = io.BytesIO()
        np.savez(buf, **{n: np.asarray(v) for n, v in cols.items()})
        data = buf.getvalue()
    else:
        raise ValueError(f"a trajectory file ends in .csv or .npz, got '{path}'")
    scenes.atomic_write(path, data)
    return path
