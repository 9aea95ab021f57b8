"""``heedful listen FILE.wav...``: what speech-in would hear in WAV files, one JSON line per utterance.

    heedful listen answer.wav                        # speech-in's own settings (and the host file's [speech_in])
    heedful listen --recognizer whisper-tiny.en *.wav  # the Pi's recogniser
    heedful listen --detector energy --end-of-turn silence a.wav   # the earlier listening, to compare

The same voice activity detector, end-of-turn model and recogniser as the
speech-in service, built from the same config, run on each file as fast as
the machine goes (16-bit WAV, any rate, mono or stereo: resampled to 16 kHz
mono). Each line is ``{"file", "start", "end", "text"}`` with times in
seconds from the start of the file; an utterance the recogniser finds no
words in is not printed. Nothing is written or sent.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from pathlib import Path

from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import Recognizer, make_recognizer, normalise
from heedful.services.speech_in.sources import read_wav, wav_blocks
from heedful.services.speech_in.turns import Segmenter, segmenter_for
from heedful.shared import config as cfg
from heedful.shared.config import override
from heedful.shared.errors import HeedfulError
from heedful.shared.service import SECTIONS, setup_logging

log = logging.getLogger(__name__)

#: ``--recognizer`` names: (engine, Whisper model or "" for the config's).
RECOGNIZERS = {
    "auto": ("auto", ""),
    "vosk": ("vosk", ""),
    "whisper": ("whisper", ""),
    "whisper-base": ("whisper", "faster-whisper-base"),
    "whisper-tiny.en": ("whisper", "faster-whisper-tiny.en"),
}


def listen(path: Path, segmenter: Segmenter, recognizer: Recognizer) -> list[dict[str, object]]:
    """The utterances heard in one file, as the JSON lines print them."""
    segmenter.reset()
    segmenter.position = 0.0
    found = [u for block in wav_blocks(path, realtime=False) for u in segmenter.feed(block)] + segmenter.flush()
    lines = []
    for utterance in found:
        text = normalise((utterance.heard or recognizer.transcribe(utterance.audio))[0])
        if text:
            lines.append({"file": str(path), "start": round(utterance.start, 2), "end": round(utterance.end, 2), "text": text})
    return lines


def configure(args: argparse.Namespace) -> SpeechInConfig:
    """speech-in's config (the host file's ``[speech_in]`` table) with the command line's choices."""
    host = cfg.read_host_file(args.config, SECTIONS)
    config = cfg.load_section(host, "speech_in", SpeechInConfig)
    engine, model = RECOGNIZERS[args.recognizer] if args.recognizer else (None, "")
    return override(config, engine=engine, whisper_model=model or None, detector=args.detector,
                    end_of_turn=args.end_of_turn, language=args.language)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful listen``."""
    parser = argparse.ArgumentParser(prog="heedful listen", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE.wav")
    parser.add_argument("--recognizer", choices=sorted(RECOGNIZERS),
                        help="auto: speech-in's rule (Vosk or tiny.en on a Pi, base on a PC); default: the config's engine")
    parser.add_argument("--detector", choices=["silero", "energy"], help="voice activity detector (default: the config's)")
    parser.add_argument("--end-of-turn", choices=["smart-turn+words", "smart-turn", "words", "silence"],
                        help="what ends an utterance (default: the config's)")
    parser.add_argument("--language", help="language code for a multilingual Whisper model")
    parser.add_argument("--config", type=Path, help="host config file (default: $HEEDFUL_CONFIG)")
    parser.add_argument("--log-level", default="WARNING")
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    try:
        for path in args.files:  # a bad file is named before seconds go into loading the models
            read_wav(path)
        config = configure(args)
        recognizer = make_recognizer(config.engine, vosk_model=config.vosk_model, whisper_model=config.whisper_model,
                                     language=config.language, edge_whisper_model=config.edge_whisper_model,
                                     whisper_prompt=config.whisper_prompt)
        segmenter = segmenter_for(config, recognizer)
        for path in args.files:
            for line in listen(path, segmenter, recognizer):
                print(json.dumps(line), flush=True)
    except HeedfulError as exc:
        log.error("%s", exc)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main())
