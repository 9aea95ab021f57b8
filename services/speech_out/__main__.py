"""``heedful speech-out``: says what the engagement service and the quiz ask it to.

Subscribes to this robot's ``engagement/say``, ``quiz/say`` and
``engagement/stop``, ``engagement/prepare`` (sound made ahead, not played),
``marty/estop`` (silence at once), ``quiz/context`` (what a reply must not
give away: every say is checked here, see ``guard.py``) and
``engagement/trigger`` (what a refused reply was for, so its fallback fits);
publishes ``speech_out/state`` for every utterance.
"""

from __future__ import annotations

import argparse
import logging
import threading
from collections.abc import Sequence
from pathlib import Path

from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.config import override
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.paths import data_dir
from heedful.shared.service import Service
from heedful.shared.service import main as run_service
from heedful.shared.voice import chosen as chosen_voice

from .config import SpeechOutConfig
from .guard import SayGuard
from .sinks import DeviceSink, Sink, WavSink, has_output_device
from .speaker import Speaker
from .synth import PiperSynth, Synth
from .system_voice import SystemSynth

log = logging.getLogger(__name__)


def make_sink(config: SpeechOutConfig) -> Sink:
    """The sound device, or WAV files where there is none (or when asked)."""
    if config.output == "device" or (config.output == "auto" and has_output_device()):
        return DeviceSink(config.block_ms)
    folder = Path(config.wav_dir) if config.wav_dir else data_dir() / "speech-out"
    log.info("no sound device in use; writing the robot's voice to %s", folder)
    return WavSink(folder, config.block_ms)


def run(config: SpeechOutConfig, bus: Bus, stop: threading.Event) -> None:
    """Speak until ``stop``."""
    synth: Synth
    if config.engine == "system":
        synth = SystemSynth(config.system_voice, length_scale=config.length_scale, language=config.language)
    else:
        synth = PiperSynth(config.voice, length_scale=config.length_scale)
    # The host's voice file: a say refused on the robot is replaced by one of its fallbacks.
    guard = SayGuard(max_chars=config.max_say_chars, fallbacks=Fallbacks(chosen_voice().fallbacks()), robot_id=bus.robot_id,
                     count=bus.count)
    speaker = Speaker(synth, make_sink(config), bus.publisher(topics.SPEECH_STATE).put,
                      per_priority=config.queue_per_priority, ttl_sec=config.say_ttl_sec, guard=guard, max_say_sec=config.max_say_sec)
    bus.keep_alive(speaker.thread)

    # Where a say came from decides how it is read (guard.py); handing it over only queues it.
    bus.subscribe(topics.ENGAGEMENT_SAY, lambda item: speaker.say(item.msg, item.at, "engagement"))
    bus.subscribe(topics.QUIZ_SAY, lambda item: speaker.say(item.msg, item.at, "quiz"))
    bus.subscribe(topics.TRIGGER, lambda item: guard.on_trigger(item.msg))
    # Stopping only sets an event, so it is safe to do from the Zenoh callback.
    bus.subscribe(topics.STOP_SPEECH, lambda item: speaker.stop(item.msg))
    # A reply prepared for a pending trigger: its sound is made ahead, not played.
    bus.subscribe(topics.SPEECH_PREPARE, lambda item: speaker.prepare(item.msg))
    # The quiz's question and its answers: a reply that gives one away is not said.
    bus.subscribe(topics.QUIZ_CONTEXT, lambda item: guard.on_context(item.msg))
    # An emergency stop silences the robot too (a release changes nothing here).
    bus.subscribe(topics.ESTOP, lambda item: item.msg.engaged and speaker.emergency_stop(item.msg.reason))
    log.info("speaking with %s at %d Hz", config.voice if config.engine == "piper" else "the system voice", synth.sample_rate)
    # The liveliness token is speech-out's announcement: a new one after a restart
    # tells the quiz, engagement and speech-in to drop what they waited for.
    bus.ready()
    stop.wait()
    speaker.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--wav-dir", help="write the voice to WAV files in this folder instead of a sound device")
    parser.add_argument("--voice", help="Piper voice (a model name)")
    parser.add_argument("--system-voice", action="store_true", help="speak with the PC's own voice (pyttsx3: SAPI5, espeak-ng)")


def apply(config: SpeechOutConfig, args: argparse.Namespace) -> SpeechOutConfig:
    return override(config, output="wav" if args.wav_dir else None, wav_dir=args.wav_dir or None, voice=args.voice or None,
                    engine="system" if args.system_voice else None)


SERVICE = Service(name="speech_out", summary="Say what the robot has to say, with Piper.", config_type=SpeechOutConfig,
                  run=run, add_arguments=add_arguments, apply=apply, announces_ready=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful speech-out``."""
    return run_service(SERVICE, argv)
