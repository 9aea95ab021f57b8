"""numpy's BLAS on one thread, for the processes whose numpy work is one small product at a time (issue 30).

The gateway's reply checks (the checker head's softmax and its vote of the nearest training replies, a
one-row product against a bank of about 4,000) and the quiz's readings (caring, matching a question) are
small matrices, one reply or utterance at a time. OpenBLAS's own threads cost such work more than they give,
most of all on a busy host, where they spin for cores the model servers and the other checks want: a reply's
check took 57 ms (p50) with them and 13 ms without, at load 7 on two cores (``tests/bench/check_threads.py
--blas``).

Only those processes, and only OpenBLAS's setting: speech-in's recogniser on a Pi (CTranslate2's aarch64
build) carries an OpenBLAS of its own that reads the same variable, and OpenMP's would reach the model
servers. Call :func:`one_thread` before numpy loads (a package's ``__init__``); a value already in the
environment is kept.
"""

from __future__ import annotations

import os


def one_thread() -> None:
    """Give numpy's OpenBLAS one thread in this process and its children, unless the environment says otherwise."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
