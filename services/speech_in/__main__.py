"""``heedful speech-in``: microphone (or WAV) -> voice activity -> end of turn -> text.

Publishes ``speech_in/transcript`` for each utterance, ``speech_in/voice``
when one starts (and when one ends with no words: the quiz waits on a child
who speaks again after words it holds), and ``speech_in/energy`` for the
sensing service. While the robot is talking (``speech_out/state``)
the input is ignored, so the robot never answers its own voice.
"""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Presence, Received
from heedful.shared.config import override
from heedful.shared.errors import SpeechError
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from .config import SpeechInConfig
from .recognizers import Recognizer, make_recognizer, normalise
from .sources import mic_blocks, wav_blocks
from .turns import Segmenter, segmenter_for, voice_changes
from .vad import SAMPLE_RATE, Utterance, rms

log = logging.getLogger(__name__)

#: Put on the work queue when the source has no more sound.
END = object()


class Listener:
    """Blocks in, transcripts and energy out; half-duplex with the robot's voice."""

    def __init__(self, config: SpeechInConfig, recognizer: Recognizer, bus: Bus, segmenter: Segmenter | None = None) -> None:
        self.config = config
        self.recognizer = recognizer
        self.vad = segmenter or segmenter_for(config, recognizer)
        self.transcripts = bus.publisher(topics.TRANSCRIPT)
        self.energy = bus.publisher(topics.SPEECH_ENERGY)
        self.voice = bus.publisher(topics.VOICE)
        self.bus = bus
        #: Say ids of what the robot is saying now, with when each started.
        self.robot_talking: dict[str, float] = {}
        self.error: BaseException | None = None
        self.quiet_until = 0.0
        self.work: Inbox[tuple[Utterance, float] | object] = Inbox()
        self._lock = threading.Lock()

    def on_speech_state(self, item: Received[m.SpeechState]) -> None:
        """Zenoh callback: track when the robot is talking."""
        with self._lock:
            if item.msg.state == "started":
                self.robot_talking[item.msg.say_id] = time.time()
                if len(self.robot_talking) > 16:  # one voice: a flood of "started" cannot grow this
                    del self.robot_talking[next(iter(self.robot_talking))]
            else:
                self.robot_talking.pop(item.msg.say_id, None)
                self.quiet_until = time.time() + self.config.echo_tail_sec

    def on_question(self, item: Received[m.QuestionAsked]) -> None:
        """Zenoh callback: the quiz asked a question; the recogniser hears the child's answer with its words."""
        hear = getattr(self.recognizer, "hear_question", None)
        if self.config.question_prompt and hear is not None:
            hear(item.msg.text)

    def on_speaker(self, item: Received[Presence]) -> None:
        """Zenoh callback: speech-out died or restarted, so nothing it was saying goes on."""
        with self._lock:
            if self.robot_talking:
                log.warning("speech-out went away or restarted; listening again")
            self.robot_talking.clear()

    def deaf(self) -> bool:
        """Whether the robot is talking (or its echo may still be heard)."""
        now = time.time()
        with self._lock:
            for say_id, started in list(self.robot_talking.items()):
                if now - started > self.config.robot_speech_max_sec:
                    log.warning("the robot's utterance %s never ended; listening again", say_id)
                    del self.robot_talking[say_id]
            return bool(self.robot_talking) or now < self.quiet_until

    def listen(self, blocks, stop: threading.Event) -> None:  # noqa: ANN001 - iterator of blocks
        """Source thread: run voice activity detection and publish energy."""
        zero = time.time()
        next_energy = 0.0
        try:
            for block in blocks:
                if stop.is_set():
                    break
                opened = self.vad.open_since
                if self.deaf():
                    self.vad.reset()
                    self.vad.position += len(block) / SAMPLE_RATE
                    self.voiced(opened, [], zero)
                    continue
                level = rms(block)
                if self.vad.position >= next_energy:
                    next_energy = self.vad.position + 1.0 / self.config.energy_hz
                    self.energy.put(m.SpeechEnergy(energy=min(1.0, level * 10), voiced=self.vad.speaking, t=time.time()))
                closed = self.vad.feed(block)
                self.voiced(opened, closed, zero)
                for utterance in closed:
                    self.work.put((utterance, zero))
            for utterance in self.vad.flush():
                self.work.put((utterance, zero))
        except Exception as exc:  # noqa: BLE001 - a dead microphone ends the service, non-zero, for systemd to restart
            log.error("the sound source failed: %s", exc)
            self.error = exc
        finally:
            self.work.put(END)

    def voiced(self, opened: float | None, closed: list[Utterance], zero: float) -> None:
        """Say that an utterance started, or that the one open before this block (from ``opened``) ended with no words.

        ``closed``: the utterances this block completed (their words are still to come, or not: :meth:`recognise`).
        """
        for state, start in voice_changes(opened, self.vad.open_since, closed):
            self.voice.put(m.VoiceActivity(state=state, start=zero + start, t=time.time()))  # type: ignore[arg-type]

    def recognise(self, utterance: Utterance, zero: float) -> None:
        """Speech-to-text for one utterance (on the service thread, off the audio thread)."""
        ended_at = zero + utterance.end
        text, confidence = utterance.heard or self.recognizer.transcribe(utterance.audio)
        text = normalise(text)
        now = time.time()
        if not text:
            self.voice.put(m.VoiceActivity(state="dropped", start=zero + utterance.start, t=now))  # nothing written
            return
        transcript = m.Transcript(text=text[:2000], confidence=confidence, start=zero + utterance.start, end=ended_at,
                                  engine=self.recognizer.name, latency_sec=max(0.0, now - ended_at), t=now)
        # What a child said stays out of the journal at INFO.
        log.info("heard %d characters (%s, %.2f, %.2f s after speech)", len(text), self.recognizer.name, confidence, transcript.latency_sec)
        log.debug("heard: %s", text)
        self.transcripts.put(transcript)
        self.bus.count("transcripts")


def run(config: SpeechInConfig, bus: Bus, stop: threading.Event) -> None:
    """Listen until ``stop`` (or until a WAV source ends)."""
    recognizer = make_recognizer(config.engine, vosk_model=config.vosk_model, whisper_model=config.whisper_model,
                                 language=config.language, edge_whisper_model=config.edge_whisper_model,
                                 whisper_prompt=config.whisper_prompt)
    listener = Listener(config, recognizer, bus)
    bus.subscribe(topics.SPEECH_STATE, listener.on_speech_state)
    bus.subscribe(topics.QUESTION, listener.on_question)
    bus.watch("speech_out", listener.on_speaker)
    blocks = wav_blocks(Path(config.path), config.realtime) if config.source == "wav" else mic_blocks(stop)
    source = threading.Thread(target=listener.listen, args=(blocks, stop), name="speech-in-source", daemon=True)
    source.start()
    log.info("listening (%s) with %s, %s voice activity, end of turn by %s", config.source, recognizer.name,
             config.detector, config.end_of_turn)
    while not stop.is_set():
        item = listener.work.get(timeout=0.1)
        if item is END:
            break
        if item is not None:
            with bus.handling(topics.TRANSCRIPT.key(bus.robot_id)):
                listener.recognise(*item)
    source.join(timeout=2)
    if listener.error is not None:
        raise SpeechError(f"the sound source failed: {listener.error}") from listener.error


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--wav", help="listen to a WAV file instead of the microphone")
    parser.add_argument("--engine", choices=["auto", "vosk", "whisper"])
    parser.add_argument("--vosk-model", help="a Vosk model in the models directory")
    parser.add_argument("--language", help="language code for Whisper")
    parser.add_argument("--whisper-model", help="a faster-whisper model in the models directory (faster-whisper-tiny.en on a Pi)")
    parser.add_argument("--detector", choices=["silero", "energy"], help="voice activity detector")
    parser.add_argument("--end-of-turn", choices=["smart-turn+words", "smart-turn", "words", "silence"],
                        help="what decides that the child has finished")


def apply(config: SpeechInConfig, args: argparse.Namespace) -> SpeechInConfig:
    return override(config, source="wav" if args.wav else None, path=args.wav or None, engine=args.engine or None,
                    vosk_model=args.vosk_model or None, language=args.language or None,
                    whisper_model=args.whisper_model or None, detector=args.detector or None, end_of_turn=args.end_of_turn or None)


SERVICE = Service(name="speech_in", summary="Turn the child's speech into transcripts.", config_type=SpeechInConfig,
                  run=run, add_arguments=add_arguments, apply=apply)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful speech-in``."""
    return run_service(SERVICE, argv)
