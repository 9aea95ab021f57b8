"""``heedful speech-out``: the robot's voice (Section III-E)."""
