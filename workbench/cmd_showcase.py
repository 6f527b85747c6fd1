"""``workbench showcase NAME [--out DIR] [--scene FILE]`` and ``workbench showcase --list``.

The paper's three showcase experiments (scenes/showcases/, one module each): ``damping``
(Fig. 4), ``coupling`` (Fig. 5) and ``joint-limits`` (Fig. 6); and two beyond the paper:
``intermediate-goals`` (one goal frees a trapped arm) and ``reactive`` (a moving obstacle).
Runs the showcase's variants on its bundled scene, writes DIR/NAME.png (the figure) and
DIR/NAME.json (every variant's verdict, the measured numbers and each claim, with the date and
git commit), and prints its summary line (e.g. ``damping: state T1 s, permanent T2 s (RATIOx)``)
with one line per claim.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

EXIT_ALL_HOLD = 0
EXIT_CLAIM_FAILS = 1
EXIT_BAD_INPUT = 2

EPILOG = """\
exit status:
  0  every claim of the showcase holds (for "all": of every showcase)
  1  it ran, and at least one claim does not hold
  2  bad input: an unknown showcase, an invalid --scene, an unwritable --out
     (the reason is printed to stderr as "error: <message>")
"""


def register(sub) -> None:
    from scenes.showcases import names

    p = sub.add_parser(
        "showcase", help="reproduce a showcase (the paper's Figs. 4-6, and two beyond it) and check its claims",
        description=__doc__.split("\n\n")[1], epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("name", metavar="NAME", nargs="?", choices=[*names(), "all"],
                   help=f"one of: {', '.join(names())}; or all")
    p.add_argument("--list", action="store_true", help="list the showcases and exit")
    p.add_argument("--out", default="showcase-out", metavar="DIR", type=Path,
                   help="where NAME.png and NAME.json go (default ./showcase-out)")
    p.add_argument("--scene", metavar="FILE", type=Path,
                   help="run the showcase's variants and claims on this scene file instead of its bundled scene")
    p.set_defaults(func=_showcase, _parser=p)


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _list() -> int:
    from scenes.showcases import SHOWCASES

    for sc in SHOWCASES.values():
        variants = ", ".join(sc.variants)
        print(f"{sc.name:<18} {sc.figure}  {sc.title} (scene {sc.scene}; variants: {variants})")
    return EXIT_ALL_HOLD


def _showcase(args: argparse.Namespace) -> int:
    import forcelets
    import scenes
    from scenes import showcases

    if args.list:
        return _list()
    if args.name is None:
        args._parser.print_usage(sys.stderr)
        return _error("give a showcase NAME (or --list)")
    chosen = showcases.names() if args.name == "all" else [args.name]
    scene = None
    if args.scene is not None:
        if len(chosen) > 1:
            return _error("--scene needs one showcase NAME, not all")
        try:
            scene = scenes.load(args.scene)
        except scenes.SceneError as exc:
            return _error(str(exc))
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return _error(f"--out: cannot create '{args.out}': {exc.strerror or exc}")
    status = EXIT_ALL_HOLD
    for name in chosen:
        try:
            result, png, js = showcases.reproduce(name, args.out, scene)
        except scenes.SceneError as exc:
            return _error(str(exc))
        except (ValueError, forcelets.Cancelled) as exc:  # the engine refused the scene
            return _error(f"{name}: {exc}")
        except OSError as exc:
            return _error(f"--out: cannot write into '{args.out}': {exc.strerror or exc}")
        print(result.summary())
        for claim in result.claims:
            print(f"  {'ok  ' if claim.holds else 'FAIL'} {claim.text}")
        print(f"  wrote {png} and {js}")
        if not result.ok:
            status = EXIT_CLAIM_FAILS
    return status
