"""`sotshell sweep`: a script run over many parameter values on Dask, one row per run (see cli.py)."""
