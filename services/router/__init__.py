"""``heedful router``: a Zenoh router, so no separate zenohd is needed."""
