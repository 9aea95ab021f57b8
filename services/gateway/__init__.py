"""``heedful gateway``: the paper's LLM Responder (Sections III-D and IV), serving every robot."""

from heedful.shared.blas import one_thread

one_thread()  # before anything here loads numpy
