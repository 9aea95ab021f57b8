"""Speech benchmark (not a test): Piper's time to first audio and real-time
factor; time from the end of speech to the final transcript for Whisper and Vosk.

    ./run bench speech [--repeats N]

Whisper hears English from Piper; Vosk is measured on the Korean model with
Korean speech from espeak-ng (the English Vosk model has no offline source),
so its figure shows the engine's cost, not English accuracy.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402

from heedful.services.speech_in.recognizers import VoskRecognizer, WhisperRecognizer  # noqa: E402
from heedful.services.speech_in.sources import read_wav, to_16k  # noqa: E402
from heedful.services.speech_out.synth import PiperSynth  # noqa: E402

QUESTION = "What is seven times eight? Take your time and tell me when you are ready."
FEEDBACK = "Well done, that's right!"


def p50(values: list[float]) -> float:
    return statistics.median(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    piper = PiperSynth("en_US-joe-medium")
    print("Piper (en_US-joe-medium), sentence by sentence:")
    for label, text in (("question", QUESTION), ("feedback", FEEDBACK)):
        first, rtf, length = [], [], 0.0
        for _ in range(args.repeats):
            start = time.perf_counter()
            chunks = []
            for chunk in piper.chunks(text):
                if not chunks:
                    first.append(time.perf_counter() - start)
                chunks.append(chunk)
            total = time.perf_counter() - start
            length = sum(len(c) for c in chunks) / piper.sample_rate
            rtf.append(total / length)
        print(f"  {label:8} first audio p50 {p50(first) * 1000:6.0f} ms   real-time factor {p50(rtf):.2f}   ({length:.2f} s of speech)")

    audio = to_16k(np.concatenate(list(piper.chunks("Fifty six."))), piper.sample_rate)
    whisper = WhisperRecognizer("faster-whisper-base", "en")
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        text, _ = whisper.transcribe(audio)
        times.append(time.perf_counter() - start)
    print(f"Whisper base (int8, 2 threads): end of speech to transcript p50 {p50(times):.2f} s for {len(audio) / 16000:.1f} s of speech -> {text!r}")

    if shutil.which("espeak-ng"):
        with tempfile.TemporaryDirectory() as tmp:
            wav = Path(tmp) / "ko.wav"
            subprocess.run(["espeak-ng", "-v", "ko", "-w", str(wav), "오십육"], check=True)
            ko = read_wav(wav)
        vosk = VoskRecognizer("vosk-model-small-ko-0.22")
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            text, _ = vosk.transcribe(ko)
            times.append(time.perf_counter() - start)
        print(f"Vosk small (Korean model): end of speech to transcript p50 {p50(times):.3f} s for {len(ko) / 16000:.1f} s of speech -> {text!r}")
    else:
        print("Vosk: espeak-ng is not installed, so there is no speech to measure it on")
    print("Paper, Table II (PC): question speech 3.91 s, feedback 1.72 s, STT 0.93 s (Whisper); Pi: STT 0.08 s (Vosk)")


if __name__ == "__main__":
    main()
