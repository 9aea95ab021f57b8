"""Start-up benchmark (not a test): how long the quiz takes to get its explainer ready (issues 25, 27).

    ./run bench explain_start [runs]

The explainer embeds its fixed lists at start (the safeguarding phrasings,
ordinary talk, the explanation bank's asks: about a thousand texts), which the
phrase cache (``shared/embedding_cache.py``) keeps on disk between starts. Each
figure is a fresh process, as a start of the quiz service is, in a throwaway
cache folder (the models are read from the real models directory):

- cold: nothing cached (a first start on a new robot: phrases and checked lines);
- phrases cold: the checked lines kept, the phrase embeddings not (every start
  before the phrase cache);
- warm: both kept (every start after the first).

The machine is shared: the load average is printed beside each run, and the
figures are compared as ratios within one run of this benchmark.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from heedful.shared.embedding_cache import FOLDER
from heedful.shared.paths import models_dir

#: What one start does, timed in its own process.
START = """
import json, time
started = time.perf_counter()
from heedful.quiz import bank as banks
from heedful.services.quiz.explainer import for_bank
from heedful.shared.embedding import default_embedder
imported = time.perf_counter()
embedder = default_embedder()
loaded = time.perf_counter()
explainer = for_bank(banks.builtin())
ready = time.perf_counter()
print(json.dumps({"import": imported - started, "model": loaded - imported, "explainer": ready - loaded,
                  "total": ready - started, "embedded": embedder.texts_embedded}))
"""


def start(cache: Path) -> dict[str, float]:
    """One start of the explainer in a fresh process whose user cache is ``cache``."""
    # A cold start makes the phrase rows and the embedding weights' shared copy in ``cache`` (HEEDFUL_CACHE).
    env = {**os.environ, "HEEDFUL_CACHE": str(cache / "heedful"), "HEEDFUL_MODELS": str(models_dir())}
    done = subprocess.run([sys.executable, "-c", START], env=env, capture_output=True, text=True, timeout=600, check=True)
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["load"] = os.getloadavg()[0]
    return figures


def _line(name: str, runs: list[dict[str, float]]) -> str:
    total = statistics.median(r["total"] for r in runs)
    explainer = statistics.median(r["explainer"] for r in runs)
    embedded = int(statistics.median(r["embedded"] for r in runs))
    loads = " ".join(f"{r['load']:.2f}" for r in runs)
    return (f"  {name:13s} explainer ready in {explainer:5.2f} s, whole start {total:5.2f} s (median of {len(runs)}); "
            f"{embedded:4d} texts embedded; load {loads}")


def main() -> None:
    """Print the figures."""
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    cold, phrases_cold, warm = [], [], []
    with tempfile.TemporaryDirectory(prefix="heedful-start-") as root:
        for _ in range(runs):
            cache = Path(root) / "cache"
            shutil.rmtree(cache, ignore_errors=True)
            cold.append(start(cache))
            warm.append(start(cache))
            shutil.rmtree(cache / "heedful" / FOLDER)
            phrases_cold.append(start(cache))
    print(f"{os.cpu_count()} cores; onnxruntime threads {os.environ.get('HEEDFUL_EMBED_THREADS', '1')}")
    print(_line("cold", cold))
    print(_line("phrases cold", phrases_cold))
    print(_line("warm", warm))
    ratio = statistics.median(r["explainer"] for r in phrases_cold) / statistics.median(r["explainer"] for r in warm)
    print(f"  the phrase cache makes the explainer ready {ratio:.1f} times sooner")


if __name__ == "__main__":
    main()
