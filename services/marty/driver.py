"""The robot behind one interface: martypy on a real Marty (WiFi, USB, the Pi's
expansion serial, or martypy's byte-recording "test" link), or a simulation
that logs what it would do. An absent or unplugged robot is a status, not a crash."""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from heedful.shared import messages as m

log = logging.getLogger(__name__)

Report = Callable[[m.RobotStatus], None]


class SimDriver:
    """No robot: log each command."""

    method = "sim"

    def __init__(self, report: Report) -> None:
        self.sent: list[tuple[str, dict[str, Any]]] = []
        report(m.RobotStatus(connection="simulated", method="sim", battery=None, detail="no robot attached", t=time.time()))

    def send(self, command: str, args: dict[str, Any]) -> bool:
        self.sent.append((command, args))
        log.info("sim: %s(%s)", command, ", ".join(f"{k}={v!r}" for k, v in args.items()))
        return True

    def stop(self) -> None:
        log.info("sim: stop")

    def close(self) -> None:
        pass


class MartyDriver:
    """A Marty V2 through martypy, reconnecting on its own."""

    def __init__(self, method: str, locator: str, report: Report, *, reconnect_sec: float = 5.0) -> None:
        self.method = method
        self.locator = locator or ("/dev/ttyAMA0" if method == "exp" else "")
        self.report = report
        self.reconnect_sec = reconnect_sec
        self.marty: Any = None
        self._lock = threading.Lock()
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._keep_connected, name="marty-connection", daemon=True)
        self._thread.start()

    def _status(self, connection: str, detail: str = "", battery: float | None = None) -> None:
        self.report(m.RobotStatus(connection=connection, method=self.method, battery=battery, detail=detail[:300], t=time.time()))  # type: ignore[arg-type]

    def _device_gone(self) -> bool:
        # A USB or expansion serial port vanishes when the cable comes out;
        # martypy itself keeps saying it is connected.
        return self.method in ("usb", "exp") and not os.path.exists(self.locator)

    def _keep_connected(self) -> None:
        from martypy import Marty, MartyConnectException

        while not self._closed.is_set():
            if self.marty is None:
                if self._device_gone():
                    self._status("disconnected", f"{self.locator} is not there")
                    self._closed.wait(self.reconnect_sec)
                    continue
                self._status("connecting", self.locator)
                try:
                    marty = Marty(self.method, self.locator, blocking=False)
                except (MartyConnectException, OSError, ValueError) as exc:
                    self._status("disconnected", f"{type(exc).__name__}: {exc}")
                    self._closed.wait(self.reconnect_sec)
                    continue
                with self._lock:
                    self.marty = marty
                self._status("connected", self.locator, self._battery())
            elif self._device_gone():
                log.warning("Marty's port %s went away", self.locator)
                self._drop()
                self._status("disconnected", f"{self.locator} went away")
                continue
            else:
                self._status("connected", self.locator, self._battery())
            self._closed.wait(min(2.0, self.reconnect_sec))

    def _battery(self) -> float | None:
        try:
            value = self.marty.get_battery_remaining() if self.marty else None
            return None if value is None else max(0.0, min(1.0, float(value) / 100.0))
        except Exception:  # noqa: BLE001 - a missing reading is not an error worth stopping for
            return None

    def _drop(self) -> None:
        with self._lock:
            marty, self.marty = self.marty, None
        if marty is not None:
            try:
                marty.close()
            except Exception:  # noqa: BLE001 - it is already gone
                pass

    def send(self, command: str, args: dict[str, Any]) -> bool:
        """Send one command; False when there is no robot to send it to."""
        with self._lock:
            marty = self.marty
        if marty is None:
            return False
        try:
            getattr(marty, command)(**args)
            return True
        except Exception as exc:  # noqa: BLE001 - martypy raises several kinds; all mean "lost it"
            log.warning("Marty did not take %s: %s", command, exc)
            self._drop()
            self._status("disconnected", f"{type(exc).__name__}: {exc}")
            return False

    def stop(self) -> None:
        with self._lock:
            marty = self.marty
        if marty is not None:
            try:
                marty.stop()
            except Exception:  # noqa: BLE001
                pass

    def test_output(self) -> list[bytes]:
        """What martypy's "test" link recorded (the RIC frames), for tests."""
        with self._lock:
            return list(self.marty.get_test_output()["buf"]) if self.marty else []

    def close(self) -> None:
        self._closed.set()
        self._drop()
