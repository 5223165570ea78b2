"""One device is one student: the key by which a class counts votes, sandboxes, guesses.

A device is the address its connections come from: every tab and window of one laptop or
phone shares it (on a LAN where each device has its own address, as a classroom's Wi-Fi
gives). The server's own machine is the exception: each of its tabs is its own device (the
lecturer's projector and laptop windows, and every test browser), since no student connects
from it. Behind a reverse proxy every browser comes from the proxy's address; the limits per
device then cannot tell students apart (see docs/classroom.md).
"""

from __future__ import annotations

import viser

from .viser_compat import LOOPBACK_HOSTS, remote_host

Device = str
"""A device's key: its address, or "this machine, tab N"."""


def device_of(server: viser.ViserServer, client_id: int) -> Device | None:
    """The device ``client_id`` connects from (None if it has left)."""
    host = remote_host(server, client_id)
    if host is None:
        return None
    return local_tab(client_id) if host in LOOPBACK_HOSTS else host


def local_tab(client_id: int) -> Device:
    """The device key of a tab on the server's own machine (each tab its own)."""
    return f"this machine, tab {client_id}"
