"""Where heedful keeps things on a machine. Nothing here is inside the repo."""

from __future__ import annotations

import os
from pathlib import Path


def models_dir() -> Path:
    """Model files: ``$HEEDFUL_MODELS``, else ``~/.cache/heedful/models``."""
    env = os.environ.get("HEEDFUL_MODELS")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "heedful" / "models"


def cache_dir() -> Path:
    """What may be thrown away and made again: ``$HEEDFUL_CACHE``, else ``$XDG_CACHE_HOME/heedful``, else
    ``~/.cache/heedful``."""
    env = os.environ.get("HEEDFUL_CACHE")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "heedful"


def data_dir() -> Path:
    """Session logs and reports: ``$HEEDFUL_DATA``, else ``~/.local/share/heedful``."""
    env = os.environ.get("HEEDFUL_DATA")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share") / "heedful"
