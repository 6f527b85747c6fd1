"""The workbench's one door to the engine: scenes in, trajectories out.

Everything the app needs from the ``scenes`` package goes through here, so a
change there touches one small module.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import forcelets
import robots
import scenes
from scenes import Scene, SceneError

__all__ = ["MAX_FILE_BYTES", "Scene", "SceneError", "bundled_names", "default_scene", "dumps", "file_too_large",
           "load", "load_bundled", "loads", "robot_of", "save", "scene_gains", "simulate",
           "survey_case", "with_gains"]

MAX_FILE_BYTES = scenes.MAX_FILE_BYTES  # the scene reader's limit, which every upload is held to


def file_too_large(n_bytes: int | None = None) -> SceneError:
    """The scene reader's own error for a file over :data:`MAX_FILE_BYTES` (one wording)."""
    return scenes.io._too_large(n_bytes)


def simulate(scene: Scene, should_stop: Callable[[], bool] | None = None) -> forcelets.Trajectory:
    """Integrate a scene's movement; raises ``forcelets.Cancelled`` when ``should_stop`` says so."""
    return scenes.simulate(scene, should_stop=should_stop)


def robot_of(scene: Scene) -> robots.Robot:
    """The scene's robot model (cached per thread by ``scenes``)."""
    return scene.load_robot()


def scene_gains(scene: Scene) -> forcelets.Gains:
    return scene.gains()


def with_gains(scene: Scene, gains: forcelets.Gains) -> Scene:
    """The scene with exactly these gains (stored as overrides of the defaults)."""
    defaults = forcelets.Gains().flat()
    overrides = {k: v for k, v in gains.flat().items() if v != defaults[k]}
    return scene.with_changes(gain_overrides=overrides)


def default_scene() -> Scene:
    return scenes.load_bundled("default")


def bundled_names() -> list[str]:
    return list(scenes.bundled_names())


def load_bundled(name: str) -> Scene:
    return scenes.load_bundled(name)


def load(path: str | Path) -> Scene:
    return scenes.load(path)


def loads(text: str | bytes, fmt: str = "yaml") -> Scene:
    """Parse and validate scene text; raises ``SceneError`` with a message naming the key.

    Bytes are checked as a file is: the size limit and UTF-8, in the reader's words."""
    return scenes.loads(text, fmt)


def dumps(scene: Scene) -> str:
    return scenes.dumps(scene)


def save(scene: Scene, path: str | Path) -> None:
    """Write a scene file atomically."""
    scenes.save(scene, path)


def survey_case(case_id: str) -> Scene:
    """A survey case by id (``scenes.survey.case``); ValueError names a bad id."""
    from scenes import survey

    return survey.case(case_id)
