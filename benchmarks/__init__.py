"""Benchmarks of sotshell (and, in `python -m benchmarks`, of the libraries people use instead)."""
