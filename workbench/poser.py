"""Fast arm poses for playback: the URDF joint frames' quaternions for a whole trajectory at once.

``ViserUrdf.update_cfg`` walks yourdfpy's scene graph per call (≈ 3 ms). A
revolute joint's frame relative to its parent is ``origin · Rot(axis, θ)``:
its translation never changes, so a frame is one quaternion per step,
``q_origin ⊗ q_axis(θ)``, computed for every row of a trajectory in one
vectorised go. Playback then only assigns eight ``wxyz``. Joints the fast path
does not know (prismatic, mimic) fall back to ``update_cfg``.
"""

from __future__ import annotations

import numpy as np

from workbench.edits import wxyz_from_matrix


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z), broadcasting over leading axes."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


class Poser:
    """Sets a ViserUrdf's joint frames for a joint-angle vector, or a precomputed trajectory row."""

    def __init__(self, viser_urdf, joint_names: tuple[str, ...]):
        self._urdf_view = viser_urdf
        urdf = viser_urdf._urdf
        frames = list(getattr(viser_urdf, "_joint_frames", []))
        joints = list(getattr(viser_urdf, "_joint_map_values", []))
        self.frame_of_link = {}  # child link name -> its frame handle
        self._moving = []  # (frame handle, index into q, q_origin, axis)
        self.fast = len(frames) == len(joints) and len(frames) > 0
        for joint, frame in zip(joints, frames):
            self.frame_of_link[joint.child] = frame
            if joint.type in ("revolute", "continuous") and joint.mimic is None and joint.name in joint_names:
                axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
                axis = axis / np.linalg.norm(axis)
                origin = np.asarray(joint.origin if joint.origin is not None else np.eye(4))
                self._moving.append((frame, joint_names.index(joint.name), wxyz_from_matrix(origin[:3, :3]),
                                     axis))
            elif joint.type != "fixed":
                self.fast = False
        self._urdf = urdf
        self._n = len(joint_names)
        # place every frame once (translations and fixed joints never change afterwards)
        viser_urdf.update_cfg(np.zeros(len(urdf.actuated_joint_names)))

    def quaternions(self, q: np.ndarray) -> np.ndarray:
        """(N, M, 4) quaternions of the M moving joint frames for joint angles ``q`` (N, n) or (n,)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.empty((q.shape[0], len(self._moving), 4))
        for m, (_, j, q_origin, axis) in enumerate(self._moving):
            half = 0.5 * q[:, j]
            rot = np.concatenate([np.cos(half)[:, None], np.sin(half)[:, None] * axis[None, :]], axis=1)
            out[:, m] = quat_mul(q_origin[None, :], rot)
        return out

    def apply(self, wxyz_row: np.ndarray | None = None, q: np.ndarray | None = None) -> None:
        """Pose the arm: from a row of :meth:`quaternions` (fast) or from joint angles ``q``."""
        if not self.fast:
            self._urdf_view.update_cfg(np.asarray(q, dtype=float))
            return
        if wxyz_row is None:
            wxyz_row = self.quaternions(q)[0]
        for (frame, _, _, _), wxyz in zip(self._moving, wxyz_row):
            frame.wxyz = wxyz
