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

__version__ = "0.1.0"
