"""``heedful speech-in``: the child's voice to text (Section III-A). Audio never leaves memory."""
