"""One rule for a login password that guards what the children say, beyond loopback.

The dashboard and the Foxglove bridge both serve the sessions live; listening
beyond this machine, each needs a password that is:

- at least :data:`MIN_PASSWORD` characters,
- not a placeholder or a first guess ("changeme", "password", "1", "aaaaaaaaaaaa"),
- read from a file only its owner can read (mode 0600), never from the command line.
"""

from __future__ import annotations

import hmac
import stat
from pathlib import Path

from .bus import PLACEHOLDERS
from .errors import ConfigError

MIN_PASSWORD = 12
#: The first guesses of anyone trying (templates' placeholders are ``bus.PLACEHOLDERS``).
WEAK_PASSWORDS = frozenset({"123456789012", "1234567890123", "qwertyuiopas", "letmeinletmein", "iloveyouiloveyou",
                            "administrator", "heedfulheedful", "passw0rdpassw0rd"})


def weak_password(password: str) -> str:
    """Why ``password`` is not good enough beyond loopback, or ``""`` when it is."""
    if len(password) < MIN_PASSWORD:
        return f"is {len(password)} characters: beyond loopback it needs {MIN_PASSWORD} or more"
    lowered = password.strip().lower()
    if lowered in WEAK_PASSWORDS or lowered.startswith(PLACEHOLDERS) or len(set(lowered)) <= 2:
        return "is a placeholder or a first guess, not a secret"
    return ""


def read_password_file(path: str | Path, field: str, *, strict: bool) -> str:
    """The password in ``path`` (its first line); ``strict`` (beyond loopback): the whole rule above.

    Raises ``ConfigError`` naming ``field`` and saying what to do.
    """
    file = Path(path)
    try:
        mode = file.stat().st_mode
        lines = file.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(field, f"cannot read {path}: {exc}") from exc
    password = lines[0].strip() if lines else ""
    if not password:
        raise ConfigError(field, f"{path} is empty")
    if strict:
        if mode & (stat.S_IRWXG | stat.S_IRWXO):
            raise ConfigError(field, f"{path} is mode {stat.S_IMODE(mode):04o}: others can read it; `chmod 600 {path}`")
        if problem := weak_password(password):
            raise ConfigError(field, f"the password in {path} {problem}")
    return password


def same_password(given: str, expected: str) -> bool:
    """Compare in constant time (no timing tells a guesser how much was right)."""
    return hmac.compare_digest(given.encode("utf-8"), expected.encode("utf-8"))
