"""The viser workbench: CoRA in the browser."""

from __future__ import annotations

import time

import numpy as np
import viser
import yourdfpy
from viser.extras import ViserUrdf

import robots


def serve(scene_path: str | None = None, host: str = "127.0.0.1", port: int = 8080) -> int:
    robot = robots.load("cora")
    server = viser.ViserServer(host=host, port=port, verbose=False)
    urdf = yourdfpy.URDF.load(str(robot.urdf_path))
    viser_urdf = ViserUrdf(server, urdf, root_node_name="/robot")
    viser_urdf.update_cfg(np.zeros(robot.n_joints))
    server.scene.add_grid("/table", width=2.0, height=2.0, cell_size=0.1)
    print(f"workbench: http://{host}:{server.get_port()}", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        server.stop()
    return 0
