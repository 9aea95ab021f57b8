"""``heedful gateway``: the paper's LLM Responder (Sections III-D and IV), serving every robot."""
