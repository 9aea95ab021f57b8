"""``heedful quiz``: the adaptive quiz on the bus (the engine itself is ``heedful.quiz``)."""
