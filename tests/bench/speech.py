"""Speech benchmark (not a test): Piper's time to first audio and real-time
factor; time from the end of speech to the final transcript for Whisper and Vosk;
the silence that ends an utterance, against a child's pauses.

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

from heedful.services.speech_in.recognizers import VoskRecognizer  # noqa: E402
from heedful.services.speech_in.sources import read_wav, to_16k  # noqa: E402
from heedful.services.speech_out.synth import PiperSynth  # noqa: E402

QUESTION = "What is seven times eight? Take your time and tell me when you are ready."
FEEDBACK = "Well done, that's right!"


def p50(values: list[float]) -> float:
    return statistics.median(values)


def whisper_latency(piper: PiperSynth, repeats: int) -> None:
    """End of speech -> transcript for a 2 s question: the earlier settings against the fast ones, in one run."""
    from faster_whisper import WhisperModel

    from heedful.services.speech_in.recognizers import WHISPER_FAST
    from heedful.shared.models import model_path

    audio = to_16k(np.concatenate(list(piper.chunks("Is it more than ten? I think so."))), piper.sample_rate)
    seconds = len(audio) / 16000
    model = WhisperModel(str(model_path("faster-whisper-base")), device="cpu", compute_type="int8", cpu_threads=2)
    earlier = {"beam_size": 1, "condition_on_previous_text": False}
    cold_start = time.perf_counter()
    list(model.transcribe(audio, language="en", **earlier)[0])
    cold = time.perf_counter() - cold_start
    rows = []
    for label, options in (("earlier settings", earlier), ("fast settings", WHISPER_FAST)):
        wall, cpu, text = [], [], ""
        for _ in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            segments, _ = model.transcribe(audio, language="en", **options)
            text = " ".join(s.text.strip() for s in segments)
            wall.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        rows.append((label, p50(wall), p50(cpu), text))
    # What speech-in does now: the same model on a 10 s window (WhisperRecognizer).
    from heedful.services.speech_in.recognizers import WhisperRecognizer

    recognizer = WhisperRecognizer("faster-whisper-base", "en")
    wall, cpu, text = [], [], ""
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        text = recognizer.transcribe(audio)[0]
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    rows.append((f"{recognizer.SHORT_WINDOW_SEC:g} s window", p50(wall), p50(cpu), text))
    print(f"Whisper base (int8, 2 threads), end of speech to transcript for {seconds:.1f} s of speech:")
    print(f"  first decode of a cold model {cold:.2f} s (now paid at start-up)")
    for label, wall, cpu, text in rows:
        print(f"  {label:16} warm p50 {wall:.2f} s wall, {cpu:.2f} s CPU -> {text!r}")
    print(f"  ratio fast / earlier (wall, same run): {rows[1][1] / rows[0][1]:.2f}; short window / earlier: {rows[2][1] / rows[0][1]:.2f};"
          " target <= 0.5 s; earlier figure 1.92 s for 1 s of speech (cold, before issue 16)")
    print("  (wall time is shared with other work on this machine: CPU time / 2 threads is the idle-machine estimate)")


def end_of_utterance(piper: PiperSynth) -> None:
    """How much silence must end an utterance so that a child's pause does not cut it in two."""
    from heedful.services.speech_in.config import SpeechInConfig
    from heedful.services.speech_in.turns import Segmenter
    from heedful.services.speech_in.vad import SAMPLE_RATE, EnergyDetector

    def voice(text: str) -> np.ndarray:
        return to_16k(np.concatenate(list(piper.chunks(text))), piper.sample_rate)

    first, second = voice("Is it more than"), voice("ten?")
    quiet = np.zeros(SAMPLE_RATE // 2, np.float32)
    pauses = (0.5, 0.75, 1.0)
    print("End of utterance: pieces heard from Piper's 'Is it more than ... ten?' with a pause inserted")
    print("  end_silence_sec  " + "  ".join(f"pause {p:.2f} s" for p in pauses))
    for end in (0.5, 0.8, 1.0, 1.2, 1.3, 1.5):
        counts = []
        for pause in pauses:
            audio = np.concatenate([quiet, first, np.zeros(int(pause * SAMPLE_RATE), np.float32), second, *[quiet] * 4])
            vad = Segmenter(EnergyDetector(), end_silence_sec=end)
            found = [u for i in range(0, len(audio), 480) for u in vad.feed(audio[i:i + 480])] + vad.flush()
            counts.append(len(found))
        mark = "  <- default" if end == SpeechInConfig().end_silence_sec else ""
        print(f"  {end:15.1f}  " + "  ".join(f"{c:12d}" for c in counts) + mark)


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

    whisper_latency(piper, args.repeats)
    end_of_utterance(piper)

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
        print(
            f"Vosk small (Korean model): end of speech to transcript p50 {p50(times):.3f} s "
            f"for {len(ko) / 16000:.1f} s of speech -> {text!r}"
        )
    else:
        print("Vosk: espeak-ng is not installed, so there is no speech to measure it on")
    print("Paper, Table II (PC): question speech 3.91 s, feedback 1.72 s, STT 0.93 s (Whisper); Pi: STT 0.08 s (Vosk)")


if __name__ == "__main__":
    main()
