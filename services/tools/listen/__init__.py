"""``heedful listen``: speech-in's voice activity, end of turn and recogniser on WAV files."""
