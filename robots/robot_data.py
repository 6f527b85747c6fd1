"""Where robot files live: the installed ``example-robot-data`` wheel and ``package://`` URIs.

``example-robot-data`` is a data-only wheel: its URDFs, SRDFs and meshes sit under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/``. Its folder is found at
run time from the distribution's own file list (``importlib.metadata``), with the
interpreter's install paths as a fallback, never from a hard-coded site-packages path.
"""

from __future__ import annotations

import functools
import importlib.metadata
import sysconfig
from pathlib import Path

ERD_DISTRIBUTION = "example-robot-data"
ERD_PACKAGE = "example-robot-data"  # the package name its URDFs use in package:// URIs


class RobotDataError(LookupError):
    """A robot file could not be located."""


@functools.cache
def erd_share_dir() -> Path:
    """The ``share`` folder that holds ``example-robot-data/robots/`` (a ``package://`` root)."""
    candidates = []
    try:
        dist = importlib.metadata.distribution(ERD_DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        for f in dist.files or ():
            parts = Path(str(f)).parts
            if ERD_PACKAGE in parts and "robots" in parts:
                k = parts.index(ERD_PACKAGE)
                candidates.append(Path(str(dist.locate_file(Path(*parts[:k])))))
                break
    for key in ("purelib", "platlib", "data"):
        candidates.append(Path(sysconfig.get_paths()[key]) / "cmeel.prefix" / "share")
    for share in candidates:
        if (share / ERD_PACKAGE / "robots").is_dir():
            return share.resolve()
    raise RobotDataError(
        f"the robot data package '{ERD_DISTRIBUTION}' is not installed "
        f"(pip install {ERD_DISTRIBUTION}); looked in: {', '.join(map(str, candidates))}"
    )


def resolve_uri(uri: str, base_dir: Path, package_dirs: tuple[Path, ...] = ()) -> Path:
    """The file a URDF/description reference names: ``package://PKG/rest``, ``file://...``, or a path.

    A relative path is taken from ``base_dir``. ``package://PKG/rest`` is looked for as
    ``D/PKG/rest`` in each of ``package_dirs``, then in ``base_dir`` and its parents (also as
    ``D/rest`` where ``D`` itself is named ``PKG``), then in the example-robot-data share folder.
    The first existing file wins; if none exists, :class:`RobotDataError` names the URI.
    """
    if uri.startswith("file://"):
        path = Path(uri[len("file://") :])
        return path if path.is_absolute() else base_dir / path
    if not uri.startswith("package://"):
        path = Path(uri)
        return path if path.is_absolute() else base_dir / path
    pkg, _, rest = uri[len("package://") :].partition("/")
    if not pkg or not rest:
        raise RobotDataError(f"malformed package URI '{uri}' (expected package://PACKAGE/path)")
    roots = [*package_dirs]
    for d in (base_dir, *base_dir.parents):
        roots.append(d)
        if d.name == pkg:
            candidate = d / rest
            if candidate.exists():
                return candidate
    try:
        roots.append(erd_share_dir())
    except RobotDataError:
        pass
    for root in roots:
        candidate = Path(root) / pkg / rest
        if candidate.exists():
            return candidate
    raise RobotDataError(
        f"cannot resolve '{uri}': no folder '{pkg}' holding '{rest}' in {', '.join(str(r) for r in roots[:4])}, ..."
    )
