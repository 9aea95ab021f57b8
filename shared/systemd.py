"""systemd readiness and watchdog, without a dependency: ``sd_notify`` is one
datagram to ``$NOTIFY_SOCKET``. Outside systemd every call does nothing."""

from __future__ import annotations

import os
import socket
import threading
from collections.abc import Callable


def notify(state: str) -> bool:
    """Send ``READY=1``, ``WATCHDOG=1``, ``STOPPING=1`` ... to systemd, if it is listening."""
    address = os.environ.get("NOTIFY_SOCKET")
    if not address:
        return False
    if address.startswith("@"):
        address = "\0" + address[1:]
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as sock:
        try:
            sock.connect(address)
            sock.sendall(state.encode())
        except OSError:
            return False
    return True


def watchdog(healthy: Callable[[], bool], stop: threading.Event) -> threading.Thread | None:
    """Ping systemd's watchdog at half its interval while ``healthy()`` holds."""
    usec = int(os.environ.get("WATCHDOG_USEC", "0") or 0)
    if not usec or not os.environ.get("NOTIFY_SOCKET"):
        return None
    interval = usec / 2e6

    def ping() -> None:
        while not stop.wait(interval):
            if healthy():
                notify("WATCHDOG=1")

    thread = threading.Thread(target=ping, name="systemd-watchdog", daemon=True)
    thread.start()
    return thread
