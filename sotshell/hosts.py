"""Which host addresses stay on this machine: the servers (CORBA, the web view) listen on loopback unless told
otherwise, and say so when they are not."""

from __future__ import annotations

import ipaddress
import socket


def is_loopback(host: str) -> bool:
    """Whether every address `host` (an address or a name) resolves to is a loopback one (0.0.0.0, every
    interface, is not)."""
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        pass
    try:
        addrs = {info[4][0] for info in socket.getaddrinfo(host, None)}
        return bool(addrs) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addrs)
    except (OSError, ValueError):
        return False
