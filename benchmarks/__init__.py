"""Benchmarks: ``make bench`` (``python -m benchmarks``) writes benchmarks/results.json and prints a table."""
