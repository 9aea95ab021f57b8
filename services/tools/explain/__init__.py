"""``heedful explain``: the robot's answer to a child's question, without the bus (issue 27)."""
