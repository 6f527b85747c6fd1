"""``workbench serve [SCENE] [--host H] [--port P] [--light]``: the browser workbench."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("serve", help="start the browser workbench (the default command)")
    p.add_argument("scene", nargs="?", help="a scene file to open and keep updated as you edit "
                                            "(created from the default scene when it does not exist)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; the next free one if taken)")
    p.add_argument("--light", action="store_true", default=None,
                   help="no shadows and no environment map, for software WebGL "
                        "(also WORKBENCH_TEST_MODE=1)")
    p.set_defaults(func=_serve)


def _serve(args: argparse.Namespace) -> int:
    from workbench.app import serve

    return serve(scene_path=args.scene, host=args.host, port=args.port, light=args.light)
