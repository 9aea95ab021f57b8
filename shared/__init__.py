"""Code every heedful service shares: the wire messages, the key scheme, the
Zenoh runtime, configuration and errors.

Where things are:

- ``messages/``: every struct that crosses the bus, one module per area;
- ``topics.py``: every key, which service publishes it and who consumes it;
- ``bus.py``: typed publish/subscribe over a Zenoh session;
- ``service.py``: the command-line runner each service's ``__main__`` calls;
- ``config.py``: loading and validating TOML config files;
- ``errors.py``: the exception hierarchy.
"""

import os

__version__ = "0.1.0"

# heedful's numpy work is small matrices, one reply or utterance at a time (the checker's head and neighbours, the
# caring reading, matching a question). OpenBLAS's own threads cost such work more than they give, most of all on a
# busy host, where they spin for cores the model servers and the other checks want: a reply's check took 57 ms (p50)
# with them and 13 ms without, at load 7 on two cores (issue 30; ``tests/bench/check_threads.py --blas``). Set before
# numpy loads (``heedful.services`` imports this package first); a value already in the environment is kept.
# Only OpenBLAS's (numpy's wheels carry it): OpenMP's setting would reach the recogniser and the model servers too.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
