"""``heedful voice``: check replies with the reply checker (shared/checker/) and retrain its head."""
