"""Embeddings of fixed phrase lists, kept on disk between starts (issue 25).

The quiz embeds about a thousand phrasings when it starts (the safeguarding
list, ordinary talk, the explanation bank's asks): seconds of model time on a
Pi or a shared CPU, spent again at every start on texts that have not changed,
and paid by the first hand raise of a session. :class:`PhraseCache` keeps each
list's rows in the user's cache (``~/.cache/heedful/phrase-embeddings``).

A file is named by the embedding model's identity (its checksum and the
embedder's pooling, :attr:`Embedder.identity`) and a hash of the list's texts,
so another model, another pooling or a changed list never reads rows that were
made for something else. A changed list still reads the rows of its unchanged
phrases from the model's other files, so a teacher who edits one phrasing
waits for one phrasing. A file is written whole to a temporary name and moved
into place (``os.replace``), so a reader never sees half a file; a file that
cannot be read or does not hold what its name says (damaged, truncated, another
shape, not unit length) is logged and made again, never trusted and never a
crash. A cache that cannot be written costs the next start its seconds, nothing
else.
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .paths import cache_dir

log = logging.getLogger(__name__)

#: The folder under the user's cache.
FOLDER = "phrase-embeddings"
#: Files kept per folder; the least recently used beyond this are removed when a new one is written.
KEEP = 48
#: How many of the same model's other files a changed list reads unchanged phrases' rows from.
SALVAGE = 6


def default_folder() -> Path:
    """``phrase-embeddings`` in the cache folder (``$HEEDFUL_CACHE``, else ``~/.cache/heedful``)."""
    return cache_dir() / FOLDER


def texts_hash(texts: Sequence[str]) -> str:
    """A hash of the texts in order (a NUL cannot be in two texts' boundary unnoticed: it separates them)."""
    sha = hashlib.sha256()
    for text in texts:
        sha.update(text.encode("utf-8", "surrogatepass"))
        sha.update(b"\0")
    return sha.hexdigest()


class PhraseCache:
    """A folder of phrase-list embeddings, one ``.npz`` file per (model, list)."""

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = folder if folder is not None else default_folder()

    def path(self, identity: str, texts: Sequence[str]) -> Path:
        """The file that holds ``texts``' rows for the model ``identity``."""
        return self.folder / f"{identity[:16]}-{texts_hash(texts)[:24]}.npz"

    def rows(self, identity: str, texts: Sequence[str], embed: Callable[[list[str]], np.ndarray], dim: int) -> np.ndarray:
        """``texts``' rows, from the file when it holds them, else from ``embed`` (over the texts no file holds)
        and then kept. ``embed`` takes a list of texts and returns one unit-length float32 row of ``dim`` each."""
        if not texts:
            return np.zeros((0, dim), dtype=np.float32)
        path = self.path(identity, texts)
        found = self._read(path, identity, texts, dim)
        if found is not None:
            self._touch(path)
            log.debug("phrase embeddings: %d read from %s", len(texts), path)
            return found
        known = self._salvage(identity, dim, exclude=path)
        todo = list(dict.fromkeys(t for t in texts if t not in known))
        made = embed(todo) if todo else np.zeros((0, dim), dtype=np.float32)
        known.update(zip(todo, made, strict=True))
        rows = np.stack([known[t] for t in texts]).astype(np.float32, copy=False)
        log.info("phrase embeddings: %d of %d phrases embedded, the rest read from %s; kept in %s",
                 len(todo), len(texts), self.folder, path.name)
        self._write(path, identity, texts, rows)
        return rows

    # reading ----------------------------------------------------------------

    def _read(self, path: Path, identity: str, texts: Sequence[str], dim: int) -> np.ndarray | None:
        """The rows in ``path`` if it holds exactly ``texts`` for ``identity``; ``None`` (logged) otherwise."""
        try:
            identity_in, texts_in, rows = self._load(path)
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            log.warning("phrase embeddings in %s cannot be read (%s): embedding the phrases again", path, exc)
            return None
        problem = _problem(identity_in, texts_in, rows, identity, dim)
        if problem is None and list(texts_in) != list(texts):
            problem = "it holds other phrases"
        if problem is not None:
            log.warning("phrase embeddings in %s are not usable (%s): embedding the phrases again", path, problem)
            return None
        return rows

    @staticmethod
    def _load(path: Path) -> tuple[str, np.ndarray, np.ndarray]:
        with np.load(path, allow_pickle=False) as data:
            return str(data["identity"]), data["texts"], data["rows"]

    def _salvage(self, identity: str, dim: int, exclude: Path) -> dict[str, np.ndarray]:
        """Rows of the same model's most recently used other files, by text (a list with one phrase changed)."""
        known: dict[str, np.ndarray] = {}
        try:
            others = sorted((p for p in self.folder.glob(f"{identity[:16]}-*.npz") if p != exclude),
                            key=lambda p: p.stat().st_mtime, reverse=True)[:SALVAGE]
        except OSError:
            return known
        for other in others:
            try:
                identity_in, texts_in, rows = self._load(other)
            except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
                continue  # a damaged neighbour is only not read; its own list remakes it
            if _problem(identity_in, texts_in, rows, identity, dim) is None:
                for text, row in zip(texts_in.tolist(), rows, strict=True):
                    known.setdefault(text, row)
        return known

    # writing ----------------------------------------------------------------

    def _write(self, path: Path, identity: str, texts: Sequence[str], rows: np.ndarray) -> None:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            handle, temp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp", dir=self.folder)
            try:
                with os.fdopen(handle, "wb") as out:
                    np.savez(out, identity=np.array(identity), texts=np.array(list(texts), dtype=str), rows=rows)
                    out.flush()
                    os.fsync(out.fileno())
                os.replace(temp, path)
            except BaseException:
                Path(temp).unlink(missing_ok=True)
                raise
        except OSError as exc:  # a read-only or full cache only costs the next start its seconds
            log.warning("cannot keep phrase embeddings in %s: %s", self.folder, exc)
            return
        self._prune()

    def _touch(self, path: Path) -> None:
        try:
            os.utime(path)  # most recently used: kept when the folder is pruned
        except OSError:
            pass

    def _prune(self) -> None:
        try:
            files = sorted(self.folder.glob("*.npz"), key=lambda p: p.stat().st_mtime, reverse=True)
            for old in files[KEEP:]:
                old.unlink(missing_ok=True)
        except OSError as exc:
            log.debug("cannot prune %s: %s", self.folder, exc)


def _problem(identity_in: str, texts: np.ndarray, rows: np.ndarray, identity: str, dim: int) -> str | None:
    """What is wrong with a file's contents for model ``identity``, or ``None``."""
    if identity_in != identity:
        return "made by another model"
    if texts.ndim != 1 or rows.ndim != 2 or rows.shape != (len(texts), dim) or rows.dtype != np.float32:
        return f"rows of shape {rows.shape} {rows.dtype} for {len(texts)} phrases"
    if not np.all(np.isfinite(rows)) or not np.allclose(np.linalg.norm(rows, axis=1), 1.0, atol=1e-3):
        return "rows that are not unit length"
    return None
