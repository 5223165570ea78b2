"""``gyrodemo serve``: its option checks and the command that starts the browser app.

The port, ``--max-sandboxes`` and ``--max-clients`` are argparse types; :func:`check_bind`
checks the address before anything starts.
"""

from __future__ import annotations

import argparse
import errno
import ipaddress
import socket
from pathlib import Path

from gyrodemo.cli.own_files import arm_from, is_scenario_file, scenario_from
from gyrodemo.messages import quote


def port_number(text: str) -> int:
    """``--port``: a TCP port, 1 to 65535 (an argparse type).

    Raises:
        argparse.ArgumentTypeError: Not a whole number, or outside 1..65535.

    """
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number from 1 to 65535, got {quote(text)}"
        ) from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be from 1 to 65535, got {quote(port)}")
    return port


def max_sandboxes(text: str) -> int:
    """``serve --max-sandboxes``: a whole number from 0 to 200."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (0 to 200)") from None
    if not 0 <= value <= 200:
        raise argparse.ArgumentTypeError(f"{value} is outside 0 to 200")
    return value


def max_clients(text: str) -> int:
    """``serve --max-clients``: a whole number from 1 to 2000."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (1 to 2000)") from None
    if not 1 <= value <= 2000:
        raise argparse.ArgumentTypeError(f"{value} is outside 1 to 2000")
    return value


def check_bind(host: str, port: int) -> None:
    """Check that ``serve`` can listen on ``host``:``port``, before anything starts.

    Args:
        host: An IPv4 or IPv6 address of this machine, ``0.0.0.0`` (every interface) or a
            host name that resolves to one.
        port: TCP port (1..65535, see :func:`port_number`).

    Raises:
        ValueError: ``port`` is not 1..65535; ``host`` is empty, not a valid address, or a
            name that does not resolve.
        OSError: No interface of this machine has that address, the port needs privileges,
            or it is in use; each with its own message.

    """
    if not 1 <= port <= 65535:
        raise ValueError(f"--port must be from 1 to 65535, got {quote(port)}")
    shown = quote(host)
    if not host.strip():
        raise ValueError(
            "--host is empty; give an address such as 127.0.0.1 (this machine only)"
            " or 0.0.0.0 (every interface)"
        )
    try:
        family = socket.AF_INET6 if ipaddress.ip_address(host).version == 6 else socket.AF_INET
        address: tuple[str, int] = (host, port)
    except ValueError:
        if all(part.isdigit() for part in host.split(".")):
            raise ValueError(
                f"--host {shown} is not a valid IPv4 address; give four numbers from 0 to 255"
                " (e.g. 127.0.0.1)"
            ) from None
        try:
            infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
        except (socket.gaierror, UnicodeError):
            raise ValueError(
                f"--host {shown} is neither an IP address nor a host name this machine can"
                " resolve; give an address such as 127.0.0.1 or 0.0.0.0"
            ) from None
        family, address = infos[0][0], (str(infos[0][4][0]), port)
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(address)
        except OSError as err:
            if err.errno == errno.EADDRINUSE:
                raise OSError(f"port {port} on {shown} is in use; pass --port N") from None
            if err.errno == errno.EACCES:
                raise OSError(
                    f"port {port} needs administrator rights on this machine;"
                    " pass a port from 1024 to 65535 (e.g. --port 8080)"
                ) from None
            if err.errno == errno.EADDRNOTAVAIL:
                raise OSError(
                    f"--host {shown}: no network interface of this machine has that address;"
                    " use 127.0.0.1 (this machine only) or 0.0.0.0 (every interface)"
                ) from None
            raise OSError(f"cannot listen on {shown} port {port}: {err.strerror}") from None


def cmd_serve(args: argparse.Namespace) -> int:
    """``gyrodemo serve``: check the address, then start the browser app until stopped.

    Raises:
        ValueError: A bad address, or an installed viser the app does not match.
        OSError: The address cannot be listened on (see :func:`check_bind`).

    """
    host = args.host if args.host is not None else ("0.0.0.0" if args.classroom else "127.0.0.1")
    check_bind(host, args.port)
    from gyrodemo.app.server import serve  # type: ignore[import-not-found]  # app/ is mapped in
    from gyrodemo.app.wire.viser_compat import ViserMismatch  # type: ignore[import-not-found]

    robot, scenario = args.robot, args.scenario
    if scenario is not None and is_scenario_file(scenario):
        from gyrodemo.app.lessons import own  # type: ignore[import-not-found]  # app/ mapped in

        path = Path(scenario).expanduser()
        scenario = scenario_from(scenario).name  # listed first, under its own title
        own.show_beside(path, scenario)  # its lesson, FILE.lesson.toml, if beside it
    arm = arm_from(args)
    if arm is not None:
        if robot is not None:
            raise ValueError("give --robot NAME or --urdf FILE, not both")
        robot = arm
    try:
        serve(
            robot=robot,
            scenario=scenario,
            host=host,
            port=args.port,
            classroom=args.classroom,
            passcode=args.passcode,
            max_sandboxes=args.max_sandboxes,
            max_clients=args.max_clients,
            demo=args.demo,
            local_presenter=not args.no_local_presenter,
            compile_in_background=True,
            status_every_s=args.status_every,
        )
    except ViserMismatch as err:  # a one-line error naming the viser it needs
        raise ValueError(str(err)) from None
    return 0
