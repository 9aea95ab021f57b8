"""``heedful sensing``: the paper's perception layer (Section III-A)."""
