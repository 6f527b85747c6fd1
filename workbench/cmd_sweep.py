"""``workbench sweep --gain NAME=LO:HI:N [--gain NAME2=LO:HI:N] [--limit N | --sample N --seed S] [--workers K]
[--scheduler ADDRESS] [--out DIR]``.

The survey (or its first N cases, or a random sample) at every point of a grid of engine gains
(scenes/sweep.py). Writes DIR/sweep.json (per point: gains, reached, failure classes) and
DIR/sweep.png (a line for one gain, a heat map for two, the defaults marked). Finished points are
kept in DIR/points/: started again with the same arguments, a sweep computes only the rest.
"""

from __future__ import annotations

import argparse
import sys
import time


def register(sub) -> None:
    p = sub.add_parser("sweep", help="run the survey at every point of a grid of gains",
                       description=__doc__.split("\n\n")[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--gain", action="append", required=True, metavar="NAME=LO:HI:N",
                   help="a gain (forcelets.Gains.names()) and N values from LO to HI; give it once or twice")
    sel = p.add_mutually_exclusive_group()
    sel.add_argument("--limit", type=int, metavar="N", help="only the first N cases (in index order)")
    sel.add_argument("--sample", type=int, metavar="N", help="a random sample of N cases (see --seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    p.add_argument("--robot", default="cora", metavar="NAME", help="the robot (default cora)")
    p.add_argument("--workers", type=int, default=None, metavar="K",
                   help="local worker processes (default: the CPU count); ignored with --scheduler")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a Dask scheduler address (e.g. tcp://10.0.0.5:8786): run on that cluster")
    p.add_argument("--chunk-size", type=int, default=None, metavar="M", help="cases per task (default 50)")
    p.add_argument("--out", default="sweep-out", metavar="DIR",
                   help="where sweep.json, sweep.png and the finished points go (default ./sweep-out)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)


def _sweep(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from scenes import survey, sweep
    from workbench.cmd_survey import executor_of

    try:
        axes = [sweep.parse_gain_axis(text) for text in args.gain]
        if len(axes) > 2:
            raise ValueError(f"--gain: one or two gains, got {len(axes)}")
        points = sweep.grid(axes)
        if args.workers is not None and args.workers < 1:
            raise ValueError("--workers needs a number ≥ 1")
        selection = survey.select(limit=args.limit, sample=args.sample, seed=args.seed, robot=args.robot)
    except ValueError as exc:
        print(f"workbench sweep: {exc}", file=sys.stderr)
        return 2
    client, executor, workers, where = executor_of(args)
    print(f"sweep: {len(points)} points x {len(selection)} movements on {where} -> {args.out}", flush=True)
    t0 = time.perf_counter()
    reused = []
    try:
        with tqdm(total=len(points) * len(selection), unit="mvt", disable=args.no_progress, file=sys.stderr,
                  smoothing=0.05) as bar:
            record = sweep.run_sweep(axes, selection, args.out, executor=executor, workers=workers,
                                     chunk_size=args.chunk_size or survey.CHUNK_SIZE, progress=bar.update,
                                     robot=args.robot, on_point=lambda k, rec, was: reused.append(was),
                                     selection_text=_selection(args, len(selection)), command=_command(args))
    except KeyboardInterrupt:
        print("sweep: interrupted; the finished points are kept, run it again to go on", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            client.close()
    for line in sweep.sweep_lines(record):
        print(line)
    kept = sum(reused)
    print(f"wall time {time.perf_counter() - t0:.1f} s ({kept} of {len(points)} points kept from an earlier run); "
          f"wrote {args.out}/sweep.json and {args.out}/sweep.png")
    return 0


def _selection(args: argparse.Namespace, n: int) -> dict:
    if args.sample is not None:
        return {"kind": "sample", "n": n, "seed": args.seed}
    if args.limit is not None:
        return {"kind": "limit", "n": n}
    return {"kind": "all", "n": n}


def _command(args: argparse.Namespace) -> str:
    """The command line that regenerates the sweep's record (its result, not where it ran)."""
    words = ["workbench sweep", *(f"--gain {g}" for g in args.gain)]
    if args.sample is not None:
        words.append(f"--sample {args.sample} --seed {args.seed}")
    elif args.limit is not None:
        words.append(f"--limit {args.limit}")
    if args.robot != "cora":
        words.append(f"--robot {args.robot}")
    return " ".join(words)
