"""Planners: what chooses a movement's route, or moves the arm instead of the attractor dynamics, and
is judged by the engine's step (forcelets/stepper.py); not forcelets themselves. ``detour``: the
intermediate goals of a movement that needs a detour (docs/EQUATIONS.md § Intermediate goals);
``pink``: the pink baseline to compare with (the optional extra ``baselines``)."""
