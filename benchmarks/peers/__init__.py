"""The peers sotshell is compared with, each optional (the `bench` extra): pink (`pin-pink`), mink, DAQP.

Each module here writes one peer as its documentation shows; `benchmarks.engines.ENGINES` names them and
says which modules each needs, so that a peer that is not installed is reported as such.
"""

from __future__ import annotations

PEERS: dict[str, str] = {"pink": "pin-pink", "mink": "mink", "daqp": "daqp"}
"""Peer engine -> the PyPI distribution that provides it."""
