"""``heedful logger``: every session on the bus, on disk, crash-safe (Section III-E)."""
