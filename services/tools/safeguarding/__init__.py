"""``heedful safeguarding``: train and measure safeguarding's learned reading of distress (issue 27)."""
