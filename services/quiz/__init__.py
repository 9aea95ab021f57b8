"""``heedful quiz``: the adaptive quiz on the bus (the engine itself is ``heedful.quiz``)."""

from heedful.shared.blas import one_thread

one_thread()  # before anything here loads numpy
