"""The malformed-scene corpus as data, for any test that feeds bad scene files to the workbench.

>>> for path, fragment in cases(tmp_path):   # path: a bad scene file; fragment: in its error message
...     ...

Import it by path (tests/ is not a package), e.g.
``importlib.util.spec_from_file_location("corpus", Path(__file__).parent / "malformed" / "corpus.py")``.
"""

from __future__ import annotations

from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
MANIFEST = HERE / "EXPECTED.yaml"
OVERSIZED_NAME = "oversized.yaml"
OVERSIZED_FRAGMENT = "larger than 1000000 bytes"


def committed_cases() -> list[tuple[Path, str]]:
    """(file, fragment its error message must contain) for every file listed in EXPECTED.yaml."""
    expected = yaml.safe_load(MANIFEST.read_text(encoding="utf-8"))
    return [(HERE / name, fragment) for name, fragment in sorted(expected.items())]


def write_oversized(folder: Path) -> Path:
    """A syntactically valid scene of about 1.2 MB (a long comment): refused before parsing."""
    path = Path(folder) / OVERSIZED_NAME
    head = "robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0.0, 0.2]}\n"
    path.write_text(head + ("# padding padding padding padding padding padding padding padding\n" * 19_000),
                    encoding="utf-8")
    return path


def cases(tmp_dir: Path) -> list[tuple[Path, str]]:
    """Every case: the committed files and the oversized one, written into ``tmp_dir``."""
    return [*committed_cases(), (write_oversized(tmp_dir), OVERSIZED_FRAGMENT)]
