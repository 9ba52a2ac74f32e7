"""Benchmarks of sotshell (and, in `python -m benchmarks`, of the libraries people use instead)."""

from sotshell.blas import one_blas_thread

one_blas_thread()  # the BLAS policy of sotshell's entry points (sotshell/blas.py): every benchmark runs under it
