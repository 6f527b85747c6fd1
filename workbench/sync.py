"""Which parts of the GUI mirror a scene: the vocabulary of :meth:`workbench.app.App.edit`.

An edit names the parts that show what it changed, besides the control that made it (which
already holds the new value). ``Sync.TARGET | Sync.TARGET_GIZMO`` is a flag; a misspelt part
(``Sync.TARGT``) raises AttributeError where a string key would have mirrored nothing.
"""

from __future__ import annotations

import enum


class Sync(enum.Flag):
    NONE = 0
    GAINS = enum.auto()  # the gain sliders (ranges widened to take in a value from a file)
    SWITCHES = enum.auto()  # the forcelet checkboxes and the damping and joint-limit dropdowns
    TARGET = enum.auto()  # the target's position and object-axis inputs
    TARGET_GIZMO = enum.auto()  # the target's gizmo in the 3D view
    FILE = enum.auto()  # the robot dropdown (and the title), the bundled-scene dropdown, the time limit
    OBSTACLES_REBUILD = enum.auto()  # every obstacle's gizmo, shape and folder, built anew
    OBSTACLE_INPUTS = enum.auto()  # each obstacle's centre, axis and size inputs
    OBSTACLE_GIZMOS = enum.auto()  # each obstacle's gizmo pose
    OBSTACLE_SHAPES = enum.auto()  # each obstacle's drawn size

    # every input that holds a scene value: what a failed edit puts back
    INPUTS = GAINS | SWITCHES | TARGET | FILE | OBSTACLE_INPUTS
    # a new scene (loaded, uploaded, a survey case): everything, the obstacles rebuilt
    WHOLE_SCENE = GAINS | SWITCHES | TARGET | TARGET_GIZMO | FILE | OBSTACLES_REBUILD
