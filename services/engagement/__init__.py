"""``heedful engagement``: the paper's Engagement Manager (Section III-C)."""
