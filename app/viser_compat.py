"""The viser internals the app relies on, in one place, checked before the server starts.

viser's public API has no switch for some things a classroom server must refuse (a client's
request for a public share tunnel, for one). The app reaches into these internals of viser
1.1 (:data:`SUPPORTED_MINOR`); :func:`check` fails loudly, naming what is missing, if an
installed viser differs, and ``pyproject.toml`` pins viser to that minor version.
"""

from __future__ import annotations

from collections.abc import Callable

import viser
from viser import _messages

SUPPORTED_MINOR = (1, 1)
"""The viser minor version whose internals this module was written against."""

INTERNALS = (
    ("viser.ViserServer", "request_share_url"),
    ("viser.infra.WebsockServer", "register_handler"),
    ("viser.infra.WebsockServer", "unregister_handler"),
    ("viser._messages", "ShareUrlRequest"),
)
"""(owner, attribute) pairs the app uses that are not viser's public API."""

SERVER_INTERNALS = ("_websock_server",)
"""Attributes of a ``ViserServer`` instance the app uses (set in its ``__init__``)."""


class ViserMismatch(RuntimeError):
    """The installed viser is not the one whose internals the app relies on."""


def installed_minor() -> tuple[int, int]:
    """The (major, minor) version of the installed viser."""
    major, minor = viser.__version__.split(".")[:2]
    return int(major), int(minor)


def missing_internals(server: viser.ViserServer | None = None) -> list[str]:
    """The internals the installed viser lacks (of ``server`` too, if one is given)."""
    owners: dict[str, object] = {
        "viser.ViserServer": viser.ViserServer,
        "viser.infra.WebsockServer": viser.infra.WebsockServer,
        "viser._messages": _messages,
    }
    missing = [f"{o}.{a}" for o, a in INTERNALS if not hasattr(owners[o], a)]
    if server is not None:
        missing += [f"ViserServer().{a}" for a in SERVER_INTERNALS if not hasattr(server, a)]
    return missing


def check(server: viser.ViserServer | None = None) -> None:
    """Fail loudly unless the installed viser has every internal the app uses.

    Raises:
        ViserMismatch: Wrong minor version or a missing internal; the message says which.

    """
    minor = installed_minor()
    if minor != SUPPORTED_MINOR:
        want = ".".join(map(str, SUPPORTED_MINOR))
        raise ViserMismatch(
            f"gyrodemo's app needs viser {want}.x, found {viser.__version__}; "
            f"install it with `pip install 'viser~={want}.0'`"
        )
    missing = missing_internals(server)
    if missing:
        raise ViserMismatch(f"viser {viser.__version__} lacks {', '.join(missing)}")


def refuse_share_requests(server: viser.ViserServer, on_refused: Callable[[int], None]) -> None:
    """Make viser refuse every client's request for a public share tunnel.

    viser registers its ShareUrlRequest handler unconditionally in
    ``ViserServer.__init__``, whatever ``show_share_button`` says. Replace it by one that
    only reports the client id, and make ``request_share_url`` a no-op, so no code path
    opens a tunnel.
    """
    check(server)
    ws = server._websock_server
    ws.unregister_handler(_messages.ShareUrlRequest)  # drops every handler of this type
    ws.register_handler(_messages.ShareUrlRequest, lambda client_id, _msg: on_refused(client_id))
    server.request_share_url = lambda *args, **kwargs: None  # type: ignore[method-assign]
