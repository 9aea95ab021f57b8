"""The heedful processes, one package each; ``heedful <name>`` runs one.

Each ``services/<name>/__main__.py`` parses its options and calls one ``run``;
the logic lives in a class that takes its collaborators in its constructor.
"""
