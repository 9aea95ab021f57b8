"""The quiz engine and its question banks."""
