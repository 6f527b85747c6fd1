"""Fast arm poses for playback: the URDF joint frames' quaternions for a whole trajectory at once.

``ViserUrdf.update_cfg`` walks yourdfpy's scene graph per call (≈ 3 ms). A
revolute joint's frame relative to its parent is ``origin · Rot(axis, θ)``:
its translation never changes, so a frame is one quaternion per step,
``q_origin ⊗ exp(θ · axis)``, computed for every row of a trajectory in one
vectorised go (``viser.transforms.SO3``). Playback then only assigns one ``wxyz`` per joint.
A locked joint (the Panda's two finger joints, held open at 0.04 m) and a joint that mimics one
is placed once, at its locked value, like a fixed joint: it costs playback nothing. Joints the
fast path does not know (a moving prismatic joint, a mimic of a moving joint) fall back to
``update_cfg``.

viser internal: the joint frames' handles are ``ViserUrdf._joint_frames``, one per joint of
``urdf.joint_map`` in its order (per loaded scene: visual, then collision);
tests/test_viser_internals.py holds the installed viser to that.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import viser
import yourdfpy
from viser import transforms as vtf
from viser.extras import ViserUrdf


class Poser:
    """Sets a ViserUrdf's joint frames for a joint-angle vector, or a precomputed trajectory row."""

    def __init__(self, viser_urdf: ViserUrdf, urdf: yourdfpy.URDF, joint_names: tuple[str, ...],
                 locked: Mapping[str, float] | None = None):
        """``urdf`` is the model ``viser_urdf`` was built from; ``joint_names`` the robot's joints in q
        order; ``locked`` the joints held at a value (name -> rad or m), out of q."""
        self._urdf_view = viser_urdf
        locked = dict(locked or {})
        frames: list[viser.SceneNodeHandle] = list(getattr(viser_urdf, "_joint_frames", []))
        joints = list(urdf.joint_map.values())
        self.frame_of_link: dict[str, viser.SceneNodeHandle] = {}  # child link name -> its frame handle
        self._moving: list[tuple[viser.SceneNodeHandle, int]] = []  # (frame handle, index into q)
        origins, axes = [], []
        self.fast = len(frames) == len(joints) and len(frames) > 0
        for joint, frame in zip(joints, frames):
            self.frame_of_link[joint.child] = frame
            held = joint.name in locked or (joint.mimic is not None and joint.mimic.joint in locked)
            if joint.type in ("revolute", "continuous") and joint.mimic is None and joint.name in joint_names:
                axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
                origin = np.asarray(joint.origin if joint.origin is not None else np.eye(4), dtype=float)
                self._moving.append((frame, joint_names.index(joint.name)))
                origins.append(origin[:3, :3])
                axes.append(axis / np.linalg.norm(axis))
            elif joint.type != "fixed" and not held:
                self.fast = False
        self._q_index = np.array([j for _, j in self._moving], dtype=int)
        self._origin = vtf.SO3.from_matrix(np.array(origins).reshape(-1, 3, 3))  # (M,) frames' fixed rotations
        self._axis = np.array(axes).reshape(-1, 3)  # (M, 3) unit joint axes
        # yourdfpy's configuration (its actuated joints: no mimics): locked values, 0 elsewhere
        actuated = list(urdf.actuated_joint_names)
        self._cfg0 = np.array([float(locked.get(name, 0.0)) for name in actuated])
        self._cfg_slot = np.array([actuated.index(name) if name in actuated else -1 for name in joint_names],
                                  dtype=int)  # where each joint of q goes in it
        # place every frame once: fixed and locked joints (and translations) never change afterwards
        viser_urdf.update_cfg(self._cfg0)

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """yourdfpy's configuration vector for joint values ``q`` (locked joints at their values)."""
        cfg = self._cfg0.copy()
        q = np.asarray(q, dtype=float)
        ok = self._cfg_slot >= 0
        cfg[self._cfg_slot[ok]] = q[ok]
        return cfg

    def quaternions(self, q: np.ndarray) -> np.ndarray:
        """(N, M, 4) quaternions (w, x, y, z) of the M moving joint frames for joint angles ``q`` (N, n) or (n,)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        theta = q[:, self._q_index]  # (N, M)
        turn = vtf.SO3.exp(theta[:, :, None] * self._axis[None, :, :])
        return (self._origin @ turn).wxyz  # broadcast over the N rows

    def apply(self, wxyz_row: np.ndarray | None = None, q: np.ndarray | None = None) -> None:
        """Pose the arm: from a row of :meth:`quaternions` (fast) or from joint angles ``q``."""
        if not self.fast:
            self._urdf_view.update_cfg(self.configuration(q))
            return
        if wxyz_row is None:
            wxyz_row = self.quaternions(q)[0]
        for (frame, _), wxyz in zip(self._moving, wxyz_row):
            frame.wxyz = wxyz
