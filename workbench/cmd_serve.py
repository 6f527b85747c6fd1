"""``workbench serve [SCENE] [--host H] [--port P] [--light] [--save-delay S]``: the browser workbench."""

from __future__ import annotations

import argparse
import signal
import threading
import time
from pathlib import Path

import scenes


def register(sub) -> None:
    p = sub.add_parser("serve", help="start the browser workbench (the default command)")
    p.add_argument("scene", nargs="?", help="a scene file to open and keep updated as you edit "
                                            "(created from the default scene when it does not exist)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; the next free one if taken)")
    p.add_argument("--light", action="store_true", default=None,
                   help="no shadows and no environment map, for software WebGL "
                        "(also WORKBENCH_TEST_MODE=1)")
    p.add_argument("--save-delay", type=float, default=0.2, metavar="S",
                   help="seconds a lone edit waits before the scene file is written (default 0.2; "
                        "a second edit writes the newest at once, see workbench/saver.py)")
    p.set_defaults(func=_serve)


def _serve(args: argparse.Namespace) -> int:
    return serve(scene_path=args.scene, host=args.host, port=args.port, light=args.light,
                 save_delay_s=args.save_delay)


def serve(scene_path: str | None = None, host: str = "127.0.0.1", port: int = 8080,
          light: bool | None = None, save_delay_s: float = 0.2) -> int:
    """Start the app, print its URL, run until Ctrl-C or SIGTERM (which write the pending edit)."""
    from workbench.app import App

    if not save_delay_s >= 0:
        print(f"workbench: --save-delay must be a number of seconds >= 0, got {save_delay_s}", flush=True)
        return 2
    path = Path(scene_path) if scene_path else None
    if path is not None and path.exists():
        try:
            scenes.load(path)
        except Exception as exc:  # noqa: BLE001 - a bad file is the user's to fix
            print(f"workbench: cannot open {path}: {exc}", flush=True)
            return 2
    app = App(scene_path=path, host=host, port=port, light=light, save_debounce_s=save_delay_s)
    if threading.current_thread() is threading.main_thread():
        def _terminate(signum, frame):  # a kill writes the pending edit too
            raise KeyboardInterrupt

        signal.signal(signal.SIGTERM, _terminate)
    print(f"workbench: {app.url}", flush=True)
    if path is not None:
        print(f"workbench: editing {path} (saved as you edit)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
    return 0
