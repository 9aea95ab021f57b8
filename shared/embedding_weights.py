"""The embedding model's weights as one file that every process maps (issue 28: the edge's memory).

The registry's all-MiniLM-L6-v2 holds int8 weights, each turned back into
float by a ``Cast`` and a ``Mul``. onnxruntime folds those when it loads the
model, so every process that embeds (the quiz for its explanations and
safeguarding, speech-out for its last guard, the gateway) made its own float
copy of all 22.5 M weights: about 150 MiB of private memory each, most of it
the 30,522-word table of which a reply reads a few dozen rows.

:func:`shared_model` folds them once and keeps the result in the user's cache
(``embedding-weights`` in ``$HEEDFUL_CACHE``, else ``~/.cache/heedful``): the graph in ``model.onnx`` and
every weight in ``weights.bin`` beside it (ONNX external data). onnxruntime
maps an external data file into memory instead of reading it, so the weights
live in the page cache, one copy for all the processes that load them, and
only the pages a process touches count towards it (the word table's rows of
the words it has read). The graph onnxruntime runs is the same and so are its
outputs, to the bit (``test_embedding.py``).

The folder is named by the model's checksum and onnxruntime's version, and
holds the sha256 of both files: at every load the files are checked against
it (a damaged or half-written copy is made again, never run), and a cache that
cannot be written leaves the caller on the model as shipped, which only costs
memory. The fold uses onnxruntime's basic optimisations only (constant
folding: standard ONNX operators, no machine-specific kernels), so the copy
does not depend on the CPU it was made on.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import shutil
import tempfile
from pathlib import Path

from .models import digest
from .paths import cache_dir

log = logging.getLogger(__name__)

#: The folder under the user's cache.
FOLDER = "embedding-weights"
#: The weights' file beside the graph (the name the graph refers to them by).
WEIGHTS = "weights.bin"
#: What each file should hash to, written last when a copy is made.
SUMS = "sha256.json"
#: Initializers at least this large go to the weights file; the small ones (shapes, scales) stay in the graph.
EXTERNAL_MIN_BYTES = 1024
#: How a copy is made (the optimisation level, the size above): part of its folder's name, so a copy made
#: another way is not read.
FORMAT = "basic-ext1024-v1"
#: The lock file processes that start together take while one of them makes the copy.
LOCK = ".lock"


def default_folder() -> Path:
    """``embedding-weights`` in the cache folder (``$HEEDFUL_CACHE``, else ``~/.cache/heedful``)."""
    return cache_dir() / FOLDER


def _sound(folder: Path) -> bool:
    """Whether ``folder`` holds a whole copy: both files present and hashing to what was written when it was made."""
    try:
        sums = json.loads((folder / SUMS).read_text())
        return all(digest(folder / name) == sums[name] for name in ("model.onnx", WEIGHTS))
    except (OSError, ValueError, KeyError, TypeError):
        return False


def shared_model(onnx_path: Path, checksum: str, folder: Path | None = None) -> Path | None:
    """The path of ``onnx_path``'s folded copy with its weights in a mapped file, made now if it is not there.

    ``checksum``: the model's verified sha256 (it names the copy, so another model
    never loads this one's weights). ``None`` when no copy can be had (the cache
    cannot be written, onnxruntime cannot save one, a copy is there that this
    user cannot replace): logged; the caller then loads ``onnx_path`` itself.
    Processes that start together wait for one another (a lock file in the
    folder): one makes the copy, the others load it.
    """
    import onnxruntime as ort

    root = folder if folder is not None else default_folder()
    here = root / f"{checksum[:16]}-ort{ort.__version__}-{FORMAT}"
    if _sound(here):
        return here / "model.onnx"
    try:
        root.mkdir(parents=True, exist_ok=True)
        lock = (root / LOCK).open("a")
    except OSError as exc:
        log.warning("cannot keep the embedding weights in %s (%s): each process loads its own copy", root, exc)
        return None
    with lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if _sound(here):  # made by another process while this one waited
            return here / "model.onnx"
        for other in root.iterdir():  # half-made copies (a build killed), other models' and versions' copies
            if other.is_dir() and other != here:
                shutil.rmtree(other, ignore_errors=True)
        if here.exists():
            log.warning("the embedding weights in %s are damaged or half made: making them again", here)
            shutil.rmtree(here, ignore_errors=True)
            if here.exists():
                log.warning("cannot replace %s (owned by uid %s): each process loads its own copy", here, _owner(here))
                return None
        if not _build(onnx_path, root, here):
            return None
    log.info("embedding weights folded once into %s: the processes that embed share them", here)
    return here / "model.onnx"


def _build(onnx_path: Path, root: Path, here: Path) -> bool:
    """Fold ``onnx_path`` into ``here`` (made in a temporary folder, then renamed into place); False (logged) if it fails."""
    import onnxruntime as ort

    building = None
    try:
        building = Path(tempfile.mkdtemp(prefix=".building-", dir=root))
        options = ort.SessionOptions()
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_BASIC
        options.optimized_model_filepath = str(building / "model.onnx")
        options.add_session_config_entry("session.optimized_model_external_initializers_file_name", WEIGHTS)
        options.add_session_config_entry("session.optimized_model_external_initializers_min_size_in_bytes",
                                         str(EXTERNAL_MIN_BYTES))
        ort.InferenceSession(str(onnx_path), options, providers=["CPUExecutionProvider"])
        sums = {name: digest(building / name) for name in ("model.onnx", WEIGHTS)}
        (building / SUMS).write_text(json.dumps(sums))
        os.rename(building, here)
        return True
    except Exception as exc:  # onnxruntime's errors have no common public base; OSError from the files
        if building is not None:
            shutil.rmtree(building, ignore_errors=True)
        log.warning("cannot make the shared embedding weights in %s (%s): each process loads its own copy", root, exc)
        return False


def _owner(path: Path) -> int | str:
    try:
        return path.stat().st_uid
    except OSError:
        return "?"
