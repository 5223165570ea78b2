"""Arrivals and departures of browser tabs, with no departure lost.

viser runs every synchronous connect and disconnect callback on its own pool thread, in no
set order. A tab that closes while its arrival is still being handled (its panel built, its
View folder added) can have its departure handled first; the arrival then stores an entry
for a client that is gone, and every per-client table keeps it for good (seen: 50 tabs opened
and closed at once left 17 panels, their GUI handles and about 20 MB behind, and the server
believed a viewer was still watching, so the next one found the run long settled).
"""

from __future__ import annotations

from collections.abc import Callable

import viser

ClientCallback = Callable[[viser.ClientHandle], None]


def track(server: viser.ViserServer, arrived: ClientCallback, left: ClientCallback) -> None:
    """Call ``arrived`` for each new tab and ``left`` once it is gone, even if it left first.

    viser takes a client out of ``get_clients()`` before it runs the disconnect callbacks,
    so a client missing from it once ``arrived`` returns has left, and ``left`` may or may
    not have run before ``arrived`` stored anything: ``left`` runs (again) then.

    Args:
        server: The viser server.
        arrived: Sets up what the app keeps for one client.
        left: Drops all of it; must be idempotent (it may run twice for one client).

    """

    def _connected(client: viser.ClientHandle) -> None:
        arrived(client)
        if client.client_id not in server.get_clients():
            left(client)

    server.on_client_connect(_connected)
    server.on_client_disconnect(left)
