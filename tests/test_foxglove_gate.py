"""``heedful foxglove`` beyond loopback: the dashboard's password rule, TLS, a gate (issue 32).

Before: ``heedful foxglove --host 0.0.0.0`` served every child's words to
anyone who reached the port, with no login.
"""

from __future__ import annotations

import asyncio
import os
import shutil
import ssl
import subprocess
import sys
from pathlib import Path

import pytest

from heedful.shared.errors import ConfigError
from heedful.shared.passwords import read_password_file, weak_password

from .conftest import free_port
from .test_deploy import make_certificates

STRONG = "tangerine-otter-42-lamp"


def password_file(folder: Path, text: str, mode: int = 0o600) -> Path:
    path = folder / f"foxglove-password-{len(list(folder.glob('foxglove-password-*')))}"
    path.write_text(text + "\n")
    os.chmod(path, mode)
    return path


@pytest.mark.parametrize("text", ["changeme", "password", "1", "password1234", "aaaaaaaaaaaaaaaa", "set-on-the-laptop", "short-pw"])
def test_the_password_rule_refuses_placeholders_and_short_ones(tmp_path, text: str) -> None:
    assert weak_password(text)
    with pytest.raises(ConfigError, match="foxglove.password_file"):
        read_password_file(password_file(tmp_path, text), "foxglove.password_file", strict=True)


def test_the_password_rule_refuses_a_file_others_can_read(tmp_path) -> None:
    with pytest.raises(ConfigError, match="chmod 600"):
        read_password_file(password_file(tmp_path, STRONG, 0o644), "foxglove.password_file", strict=True)
    assert read_password_file(password_file(tmp_path, STRONG), "foxglove.password_file", strict=True) == STRONG


def foxglove(*args: str, env: dict[str, str], timeout: float = 30) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "heedful.services.cli", "foxglove", *args], env=env, capture_output=True,
                          text=True, timeout=timeout)


def test_beyond_loopback_without_a_good_password_or_tls_it_refuses_to_start(tmp_path, heedful_env, router) -> None:
    common = ["--host", "0.0.0.0", "--port", str(free_port()), "--connect", router]
    for extra, says in (([], "--password-file"),
                        (["--password-file", str(password_file(tmp_path, "changeme"))], "needs 12 or more"),
                        (["--password-file", str(password_file(tmp_path, "changeme-changeme"))], "placeholder"),
                        (["--password-file", str(password_file(tmp_path, STRONG, 0o644))], "chmod 600"),
                        (["--password-file", str(password_file(tmp_path, STRONG))], "--tls-cert")):
        done = foxglove(*common, *extra, env=heedful_env)
        assert done.returncode != 0 and says in done.stderr, (extra, done.stderr[-500:])
        assert "Traceback" not in done.stderr


def test_beyond_loopback_the_bridge_serves_only_who_gives_the_password_over_tls(tmp_path, heedful_env, router, spawn) -> None:
    if shutil.which("openssl") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("openssl is needed to make the test certificate")
        pytest.skip("openssl is not installed")
    import websockets
    from websockets.exceptions import InvalidStatus

    make_certificates(tmp_path)
    port = free_port()
    bridge = spawn("foxglove", "--host", "0.0.0.0", "--port", str(port), "--connect", router,
                   "--password-file", str(password_file(tmp_path, STRONG)),
                   "--tls-cert", str(tmp_path / "router.pem"), "--tls-key", str(tmp_path / "router-key.pem"))
    bridge.wait_stderr("password required", timeout=30)
    trust = ssl.create_default_context(cafile=str(tmp_path / "ca.pem"))

    async def attempt(query: str) -> str:
        try:
            async with asyncio.timeout(10), websockets.connect(f"wss://localhost:{port}/{query}", ssl=trust,
                                                                subprotocols=["foxglove.sdk.v1"]) as ws:
                first = await ws.recv()
                return f"open {ws.subprotocol} {first[:40]!r}"
        except InvalidStatus as exc:
            return f"refused {exc.response.status_code}"

    async def everything() -> list[str]:
        return [await attempt(""), await attempt("?password=changeme"), await attempt(f"?password={STRONG}")]

    nobody, wrong, right = asyncio.run(everything())
    assert nobody == "refused 401" and wrong == "refused 401"
    assert right.startswith("open foxglove.sdk.v1") and "serverInfo" in right, right

    async def plain() -> str:
        try:
            async with asyncio.timeout(5), websockets.connect(f"ws://localhost:{port}/?password={STRONG}"):
                return "open"
        except Exception as exc:  # noqa: BLE001 - any failure: no clear-text service there
            return type(exc).__name__

    assert asyncio.run(plain()) != "open"
    assert bridge.stop() == 0
