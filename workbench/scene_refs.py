"""What a scene argument names: a scene file, a bundled scene, or a MotionBenchMaker problem (``mbm:<id>``).

``workbench run`` and ``workbench serve`` take it on the command line, the *Scene* tab's id field takes an
``mbm:`` id too. An MBM problem (``mbm:bookshelf_small/0007``) is read from the problems the ``--problems``
option names (a tar.bz2, or a directory like tests/fixtures/mbm/problems), else from the user cache, fetched
once (scenes/mbm/fetch.py), and made the engine's task as the benchmark makes it
(:func:`scenes.mbm.treatment.problem_scene`: the 60 s limit, the robot's own intermediate-goals switch).
It is not a file of the user's: the workbench serves it as it serves a bundled scene, with no file to save
into (*Download* keeps the edits).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import scenes

__all__ = ["MBM_PREFIX", "ServeTarget", "goal_seeds", "is_mbm", "load_scene", "mbm_scene", "serve_target"]

MBM_PREFIX = "mbm:"


class ServeTarget(NamedTuple):
    """What ``workbench serve REF`` shows: ``scene`` (None: the file's, or the default scene where the file
    is new) and the file it keeps updated (None: none, as for an MBM problem)."""

    scene: scenes.Scene | None
    path: Path | None


def is_mbm(ref: str) -> bool:
    return str(ref).strip().lower().startswith(MBM_PREFIX)


def _numbers(problems, scenario: str) -> str:
    from scenes.mbm import parse_id

    numbers = [parse_id(pid)[1] for pid in problems.ids if parse_id(pid)[0] == scenario]
    if not numbers:
        return f"none of {scenario}"
    shown = ", ".join(f"{n:04d}" for n in numbers[:12])
    return f"{scenario} {shown}" + (f" … {numbers[-1]:04d} ({len(numbers)} problems)" if len(numbers) > 12 else "")


def mbm_scene(ref: str, problems: str | Path | None = None) -> scenes.Scene:
    """The Scene of MBM problem ``ref`` (``mbm:bookshelf_small/0007``, or the id without ``mbm:``), named
    ``mbm:<id>``, from ``problems`` (None: the user cache, fetched once). A bad id, a problem the set does
    not hold, or problems that cannot be had: a :class:`scenes.SceneError` that says which, and lists the
    scenarios."""
    from scenes import mbm
    from scenes.codec import default_switches
    from scenes.mbm.problems import ROBOT
    from scenes.mbm.treatment import problem_scene

    text = str(ref).strip()
    pid = text[len(MBM_PREFIX):].strip() if is_mbm(text) else text
    try:
        scenario, number = mbm.parse_id(pid)
    except ValueError as exc:
        raise scenes.SceneError(str(exc)) from None
    pid = mbm.problem_id(scenario, number)
    try:
        problem_set = mbm.open_problems(mbm.problems_path(problems))
    except mbm.FetchError as exc:
        raise scenes.SceneError(f"cannot read MotionBenchMaker's problems: {exc}") from None
    if pid not in problem_set.files:
        raise scenes.SceneError(f"no MotionBenchMaker problem {pid} in {problem_set.path} (it has "
                                f"{_numbers(problem_set, scenario)}; the scenarios: {', '.join(mbm.SCENARIOS)})")
    goals = default_switches(ROBOT).intermediate_goals
    try:
        scene, exclusion, _ = problem_scene(problem_set, pid, intermediate_goals=goals)
    except scenes.SceneError as exc:
        raise scenes.SceneError(f"MotionBenchMaker problem {pid}: {exc}") from None
    description = f"MotionBenchMaker problem {pid} ({problem_set.path}). {scene.description}"
    if exclusion is not None:
        description += f"\nNote: the benchmark excludes it: {exclusion.reason}"
    return scene.with_changes(description=description)


def goal_seeds(scene: scenes.Scene, problems: str | Path | None = None) -> tuple:
    """The global route's first goal seed for a scene of an MBM problem (named ``mbm:<id>``, the switch on):
    the request's goal configuration (rad), as ``workbench benchmark mbm`` passes it; () for any other scene.
    A seed only starts the goal search (forcelets/planning/goal_ik.py): a target dragged since still gets
    its own solution from it."""
    name = scene.name or ""
    if not scene.switches.global_route or not is_mbm(name):
        return ()
    from scenes import mbm
    from scenes.mbm.treatment import goal_configuration

    try:
        pid = mbm.problem_id(*mbm.parse_id(name[len(MBM_PREFIX):].strip()))
        problem_set = mbm.open_problems(mbm.problems_path(problems))
        if pid not in problem_set.files:
            return ()
        return (goal_configuration(problem_set.read(pid)[1], scene.load_robot().joint_names),)
    except (ValueError, KeyError, mbm.FetchError):  # not a problem's name after all: no seed
        return ()


def load_scene(ref: str, problems: str | Path | None = None) -> scenes.Scene:
    """``workbench run``'s scene: an ``mbm:`` id, an existing file, or a bundled scene's name."""
    if is_mbm(ref):
        return mbm_scene(ref, problems)
    path = Path(ref)
    if not path.exists() and path.suffix == "" and ref in scenes.bundled_names():
        return scenes.load_bundled(ref)
    return scenes.load(path)


def serve_target(ref: str | None, problems: str | Path | None = None) -> ServeTarget:
    """``workbench serve``'s scene: none (the default scene, no file), an ``mbm:`` id (that problem, no file),
    or a scene file to keep updated (read now when it exists: a bad one is a SceneError; created from the
    default scene when it does not)."""
    if ref is None or not str(ref).strip():
        return ServeTarget(None, None)
    if is_mbm(ref):
        return ServeTarget(mbm_scene(ref, problems), None)
    path = Path(ref)
    return ServeTarget(scenes.load(path) if path.exists() else None, path)
