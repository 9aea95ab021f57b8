"""``heedful marty``: gestures in step with speech on a Marty V2, or simulated."""
