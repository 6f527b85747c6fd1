"""MotionBenchMaker's Panda problems: ids, listing, reading, and a problem as a Scene (docs/MBM.md).

A problem id is ``<scenario>/<NNNN>`` (``bookshelf_small/0007``: the scenario without MBM's
``_panda``). The problems are read from the tar.bz2 (all its members into memory, once per process:
4 MB; nothing is extracted to disk) or from a directory laid out like it (``<scenario>_panda/
sceneNNNN.yaml`` and ``requestNNNN.yaml``, directly or under ``problems/``). :func:`problem_scene`
makes the engine's task of one: ``scenes.from_moveit`` (the goal configuration becomes its tool
point and grasp axis, so a goal on or beyond a joint limit is used only for its pose), the time
limit the survey's (60 s), and the treatment of docs/MBM.md § Treatment.
"""

from __future__ import annotations

import functools
import re
import tarfile
from dataclasses import dataclass
from pathlib import Path

from robots.description import DESCRIPTIONS_DIR
from scenes.io import load_data
from scenes.mbm.fetch import FetchError

__all__ = ["DURATION_S", "ROBOT", "ROBOT_DESCRIPTION", "SCENARIOS", "ProblemSet", "open_problems", "parse_id", "problem_id",
           "select"]

ROBOT = "panda"  # the robot the problems are written for (the results files' names)
# the Panda as MBM models it, its fingers 0.065 m open as the requests' start states give them, beyond the
# real hand's 0.04 m (robots/descriptions/panda_mbm.yaml; docs/MBM.md § Treatment): a problem's scene loads it
ROBOT_DESCRIPTION = str(DESCRIPTIONS_DIR / "panda_mbm.yaml")
SCENARIOS = ("bookshelf_small", "bookshelf_tall", "bookshelf_thin", "box", "cage", "table_pick",
             "table_under_pick")
DURATION_S = 60.0  # s, the time limit of every problem: the survey's (scenes/survey/design.py)
_ID = re.compile(r"^(?P<scenario>[a-z_]+)/(?P<number>\d{4})$")
_FILE = re.compile(r"^(?:.*/)?(?P<scenario>[a-z_]+)_panda/(?P<kind>scene|request)(?P<number>\d{4})\.yaml$")


def problem_id(scenario: str, number: int) -> str:
    return f"{scenario}/{number:04d}"


def parse_id(text: str) -> tuple[str, int]:
    """``"bookshelf_small/0007"`` → ``("bookshelf_small", 7)``; anything else: a ValueError naming it."""
    m = _ID.match(str(text))
    if not m or m.group("scenario") not in SCENARIOS:
        raise ValueError(f"{text!r} is not a MotionBenchMaker problem id: <scenario>/<NNNN> with the scenario one "
                         f"of {', '.join(SCENARIOS)} (e.g. bookshelf_small/0007)")
    return m.group("scenario"), int(m.group("number"))


@dataclass(frozen=True)
class ProblemSet:
    """The problems at ``path``: ``files`` maps a problem id to its (scene, request) texts' names."""

    path: Path
    files: dict[str, tuple[str, str]]
    _texts: dict[str, bytes] | None = None  # a tar's members, read once

    @property
    def ids(self) -> list[str]:
        """Every problem, in scenario order (:data:`SCENARIOS`), then by number."""
        return sorted(self.files, key=lambda i: (SCENARIOS.index(parse_id(i)[0]), parse_id(i)[1]))

    def texts(self, pid: str) -> tuple[bytes, bytes]:
        """The scene's and the request's YAML text of problem ``pid``."""
        if pid not in self.files:
            parse_id(pid)
            raise KeyError(f"no problem {pid} in {self.path}")
        scene, request = self.files[pid]
        if self._texts is not None:
            return self._texts[scene], self._texts[request]
        return (self.path / scene).read_bytes(), (self.path / request).read_bytes()

    def read(self, pid: str) -> tuple[dict, dict]:
        """Problem ``pid`` as two mappings: the ``moveit_msgs/PlanningScene`` and ``MotionPlanRequest``."""
        scene, request = self.texts(pid)
        return load_data(scene), load_data(request)


def _pair(names: list[str], where: Path) -> dict[str, tuple[str, str]]:
    found: dict[str, dict[str, str]] = {}
    for name in names:
        m = _FILE.match(name)
        if m and m.group("scenario") in SCENARIOS:
            found.setdefault(problem_id(m.group("scenario"), int(m.group("number"))), {})[m.group("kind")] = name
    files = {pid: (kinds["scene"], kinds["request"]) for pid, kinds in found.items() if len(kinds) == 2}
    half = sorted(set(found) - set(files))
    if half:
        raise FetchError(f"{where}: {half[0]} has a scene or a request file but not both")
    if not files:
        raise FetchError(f"{where}: no MotionBenchMaker problems in it (<scenario>_panda/sceneNNNN.yaml with "
                         f"requestNNNN.yaml)")
    return files


@functools.lru_cache(maxsize=4)
def open_problems(path: str | Path) -> ProblemSet:
    """The problems in a tar.bz2 or a directory (cached per process: a worker reads the archive once)."""
    path = Path(path).expanduser().resolve()
    if path.is_dir():
        names = [str(p.relative_to(path)) for p in path.rglob("*.yaml")]
        return ProblemSet(path, _pair(names, path))
    try:
        with tarfile.open(path, "r:*") as tar:
            texts = {}
            for member in tar:
                if member.isfile() and member.name.endswith(".yaml"):
                    texts[member.name] = tar.extractfile(member).read()
    except (OSError, tarfile.TarError) as exc:
        raise FetchError(f"{path}: cannot read it as the problems archive ({exc})") from None
    return ProblemSet(path, _pair(list(texts), path), texts)


def select(problems: ProblemSet, scenarios: list[str] | tuple[str, ...] | None = None,
           limit: int | None = None) -> list[str]:
    """The ids of ``scenarios`` (default: all), in order; with ``limit``, the first ``limit`` of them."""
    if scenarios:
        unknown = [s for s in scenarios if s not in SCENARIOS]
        if unknown:
            raise ValueError(f"unknown scenario {unknown[0]!r} (the scenarios: {', '.join(SCENARIOS)})")
    if limit is not None and limit < 0:
        raise ValueError(f"--limit needs a number ≥ 0, got {limit}")
    ids = [i for i in problems.ids if not scenarios or parse_id(i)[0] in scenarios]
    return ids if limit is None else ids[:limit]
