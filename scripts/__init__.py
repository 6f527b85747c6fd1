"""Maintenance scripts of the repository (not installed): ``python -m scripts.NAME``."""
