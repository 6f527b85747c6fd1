"""``python -m scenes.survey --regenerate-starts [--robot NAME]``: solve the six start postures again."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scenes.survey import regenerate
from scenes.survey.posture import ARMS
from scenes.survey.starts import RESTARTS


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m scenes.survey",
                                description="The survey's start postures (run the survey with `workbench survey`).")
    p.add_argument("--regenerate-starts", action="store_true",
                   help="solve the six start postures again and rewrite scenes/data/survey_starts.yaml "
                        "(survey_starts_NAME.yaml for --robot NAME)")
    p.add_argument("--robot", default="cora", choices=sorted(ARMS),
                   help="whose starts (default cora; the others in the design scaled to their reach)")
    p.add_argument("--out", type=Path, default=None, help="write the starts file here instead")
    p.add_argument("--restarts", type=int, default=None, help="inverse-kinematics restarts per start")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    if not args.regenerate_starts:
        p.print_help()
        return 2
    regenerate.regenerate(args.out, restarts=args.restarts or RESTARTS, workers=args.workers, robot=args.robot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
