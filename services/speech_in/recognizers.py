"""Speech-to-text engines behind one interface: Vosk (the Pi) and faster-whisper (a PC)."""

from __future__ import annotations

import json
import logging
import math
import platform
import re
import threading
from pathlib import Path
from typing import Protocol

import numpy as np

from heedful.shared.errors import SpeechError
from heedful.shared.models import model_path

from .vad import SAMPLE_RATE

log = logging.getLogger(__name__)

_SYMBOLS = [
    (re.compile(r"(?<=\d)\s*[x×*]\s*(?=\d)"), " times "),
    (re.compile(r"(?<=\d)\s*÷\s*(?=\d)"), " divided by "),
    (re.compile(r"(?<=\d)\s*\+\s*(?=\d)"), " plus "),
    (re.compile(r"(?<=\d)\s+-\s+(?=\d)"), " minus "),
    (re.compile(r"\s*=\s*"), " equals "),
]


#: Whisper writes a spoken number in two digit groups: "thirty three" as "30 3", "three hundred and
#: forty" as "300 and 40". Joined, they read as the child said them (the quiz would read 3 and 40).
_SPLIT_TENS = re.compile(r"\b([2-9]0) ([1-9])\b(?![.,]\d)")
_SPLIT_HUNDREDS = re.compile(r"\b([1-9]00) and ([1-9]\d?)\b(?![.,]\d)")
#: Whisper writes a decimal point after a number as "points" ("two points five") and a "nought" before one as "not"
#: ("not point seven five"): the quiz would read 5 and nothing. Only between numbers, and "not" only before "point".
_NUMBER_WORD = r"(?:\d+|zero|nought|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve|\w*teen|\w+ty)"
_POINTS = re.compile(rf"\b({_NUMBER_WORD}) points (?={_NUMBER_WORD}\b)", re.IGNORECASE)
#: ("Not" is a misheard "nought" only after a filler, "Um, not point seven five."; elsewhere it rules a number out: "It's
#: point two five, not point five", "It's not point five".)
_NOT_POINT = re.compile(r"(?:" + "|".join(rf"(?<=\b{f}{sep})" for f in ("um", "uh", "erm", "er", "ah", "hmm", "mm") for sep in (" ", ", "))
                        + r")not (?=point (?:\d|zero|one|two|three|four|five|six|seven|eight|nine)\b)", re.IGNORECASE)
#: Whisper looping on a short utterance: words written three times or more in a row ("49 49 49").
_LOOPED = re.compile(r"\b(\w[\w' ]*?)(?:[,]?\s+\1\b){2,}", re.IGNORECASE)
_SENTENCES = re.compile(r"(?:[^.?!]|(?<=\d)\.(?=\d))+(?:[.?!]+|$)")


def _once(text: str) -> str:
    """``text`` with a sentence written again straight after itself ("Is it? Is it?") written once."""
    kept: list[str] = []
    for sentence in _SENTENCES.findall(text):
        if not kept or _key(sentence) != _key(kept[-1]):
            kept.append(sentence)
    return " ".join(part.strip() for part in kept)


def _key(sentence: str) -> str:
    return re.sub(r"[^\w' ]+", "", sentence).strip().lower()


def normalise(text: str) -> str:
    """What recognisers write as maths symbols ("7x8", "3 + 4") in words, as a child says it; a
    number Whisper split in digit groups ("30 3", "300 and 40") joined; a decimal it wrote as
    "two points five" or "not point seven five" as a decimal; a phrase it wrote over and over
    ("Is it? Is it? Is it?") written once."""
    for pattern, words in _SYMBOLS:
        text = pattern.sub(words, text)
    text = _NOT_POINT.sub("nought ", _POINTS.sub(r"\1 point ", text))
    text = _SPLIT_TENS.sub(lambda m: str(int(m[1]) + int(m[2])), text)
    text = _SPLIT_HUNDREDS.sub(lambda m: str(int(m[1]) + int(m[2])), text)
    text = _once(_LOOPED.sub(r"\1", text))
    return re.sub(r"\s+", " ", text).strip()


class Recognizer(Protocol):
    name: str

    def transcribe(self, audio: np.ndarray) -> tuple[str, float]:
        """(text, confidence 0..1) for one utterance of float32 16 kHz audio."""


class VoskRecognizer:
    """Vosk (Kaldi): small, fast, good on a Raspberry Pi."""

    name = "vosk"

    def __init__(self, model: str) -> None:
        from vosk import KaldiRecognizer, Model, SetLogLevel

        SetLogLevel(-1)
        self._model = Model(str(model_path(model)))
        self._lock = threading.Lock()
        # One recogniser for every utterance (FinalResult resets it): a new one
        # spends about a second on its first decode, a warm one 0.04 s.
        self._recognizer = KaldiRecognizer(self._model, SAMPLE_RATE)
        self._recognizer.SetWords(True)
        self.transcribe(np.zeros(SAMPLE_RATE // 2, np.float32))

    def transcribe(self, audio: np.ndarray) -> tuple[str, float]:
        with self._lock:
            self._recognizer.AcceptWaveform((np.clip(audio, -1, 1) * 32767).astype("<i2").tobytes())
            result = json.loads(self._recognizer.FinalResult())
        words = result.get("result", [])
        confidence = sum(w.get("conf", 0.0) for w in words) / len(words) if words else 0.0
        return result.get("text", ""), float(confidence)


class VoiceCheck:
    """Whether a stretch of sound has a voice in it, by Silero VAD's own speech probability from a fresh state.

    Whisper writes words for sound with no voice in it, and its two scores do not tell: on 2 s of faint noise
    Whisper base had no-speech 0.39-0.91 with decodes of -1.8 to -5.2 ("I'm going to put the" on one BLAS thread
    and nothing on two, so which side of faster-whisper's rule a window fell came down to the threads' rounding;
    with speech-in's prompt, "I'm not sure if I can make it.", which the quiz reads as not knowing), and tiny.en
    0.76-0.96, writing the prompt's own words on at -0.7 ("I think it's, uh, twenty, twenty, ..."); a child's
    "Twelve." had 0.69 and -2.2, clean. Silero scores such noise near 0 and a voice near 1, the same on any thread.
    It is asked only where Whisper is in doubt (no-speech over :attr:`WhisperRecognizer.DOUBT`): a few windows of
    a millisecond or less each.
    """

    #: Silero's speech probability from which a window is voice (its authors' default).
    VOICED = 0.5

    def __init__(self, model: Path) -> None:
        from .vad import SileroDetector

        self._silero = SileroDetector(model)

    @classmethod
    def load(cls) -> VoiceCheck | None:
        """The check with the model store's Silero VAD; None where it is not fetched (Whisper's rule alone then)."""
        from heedful.shared.errors import ModelError

        try:
            return cls(model_path("silero_vad.onnx"))
        except (ModelError, OSError, RuntimeError) as exc:
            log.info("no voice check for Whisper's doubtful decodes: %s", exc)
            return None

    def heard(self, audio: np.ndarray) -> bool:
        """Whether any 32 ms window of ``audio`` (float32, 16 kHz) is voice; called under the recogniser's lock."""
        from .vad import WINDOW

        self._silero.reset()
        return any(self._silero.probability(audio[i:i + WINDOW]) >= self.VOICED for i in range(0, len(audio) - WINDOW + 1, WINDOW))


#: faster-whisper for one short utterance: greedy (beam 1), no timestamp tokens, and no
#: re-decoding at higher temperatures (a child's few words are not worth three passes).
WHISPER_FAST: dict[str, object] = {"beam_size": 1, "without_timestamps": True, "temperature": 0.0,
                                   "condition_on_previous_text": False, "vad_filter": False}


#: The most of a question's text put in Whisper's prompt (its previous-text slot holds 223 tokens; the fixed
#: prompt takes about 70; the bank's questions are under 120 characters).
QUESTION_CHARS = 240


class WhisperRecognizer:
    """faster-whisper (CTranslate2): more accurate, heavier; a PC's choice.

    Whisper reads 30 s of sound at a time, silence included: for a child's two
    seconds that is most of the work. An utterance shorter than
    ``SHORT_WINDOW_SEC`` is encoded on a window of that length instead
    (CTranslate2 takes a shorter input), then decoded greedily with no
    timestamps: 0.66 s became 0.18 s for 2.2 s of speech on this machine, with
    the same words (``./run bench speech``). Longer ones take the library's own
    path.
    """

    #: The encoder's window for short utterances (Whisper's own is 30 s).
    SHORT_WINDOW_SEC = 10.0
    #: faster-whisper's ``no_speech_threshold``, with its ``log_prob_threshold`` (-1.0).
    NO_SPEECH = 0.6
    #: From this no-speech probability, a decode the library's rule keeps is checked for voice (:class:`VoiceCheck`).
    DOUBT = 0.3

    def __init__(self, model: str, language: str, prompt: str = "") -> None:
        from faster_whisper import WhisperModel
        from faster_whisper.tokenizer import Tokenizer

        #: "whisper" and the model, as transcripts name their engine ("whisper" for the PC's base, as before).
        self.name = "whisper" if model == "faster-whisper-base" else f"whisper-{model.removeprefix('faster-whisper-')}"
        self._model = WhisperModel(str(model_path(model)), device="cpu", compute_type="int8", cpu_threads=2)
        # An English-only model (tiny.en) takes no language token.
        self._language = language if self._model.model.is_multilingual else None
        tokenizer = Tokenizer(self._model.hf_tokenizer, self._model.model.is_multilingual, task="transcribe", language=language)
        self._tokenizer = tokenizer
        # ``prompt`` is given as the text before this utterance (Whisper's previous-text slot, as
        # faster-whisper's ``initial_prompt``): the decoder writes on in its style.
        self._fixed = prompt.strip()
        self._initial = self._fixed or None
        self._prompt = self._tokens(self._initial)
        self._lock = threading.Lock()
        self._voice = VoiceCheck.load()
        # The first decode builds CTranslate2's caches (seconds); pay for it at start-up, not on the child's first words.
        self.transcribe(np.zeros(SAMPLE_RATE, np.float32))

    def _tokens(self, text: str | None) -> list[int]:
        """The decoder's prompt: ``text`` in the previous-text slot, then the start of the transcript."""
        before = [self._tokenizer.sot_prev, *self._tokenizer.encode(" " + text)] if text else []
        return [*before, *self._tokenizer.sot_sequence, self._tokenizer.no_timestamps]

    def hear_question(self, question: str) -> None:
        """The question the child is answering now, from the quiz (``quiz/question``): its words and numbers go
        before the fixed prompt in the previous-text slot, as the robot's words came before the child's. Only the
        question as the robot said it: speech-in never learns the accepted answer (``QuestionAsked`` does not carry
        it), so a wrong answer is never steered towards the right one. Empty: the fixed prompt alone."""
        words = " ".join(question.split())[:QUESTION_CHARS].strip()
        initial = " ".join(part for part in (words, self._fixed) if part) or None
        tokens = self._tokens(initial)
        with self._lock:
            self._initial, self._prompt = initial, tokens

    def transcribe(self, audio: np.ndarray) -> tuple[str, float]:
        audio = audio.astype(np.float32)
        with self._lock:
            if len(audio) <= (self.SHORT_WINDOW_SEC - 0.5) * SAMPLE_RATE:
                return self._short(audio)
            segments, _info = self._model.transcribe(audio, **WHISPER_FAST, language=self._language, initial_prompt=self._initial)
            segments = list(segments)
        text = " ".join(s.text.strip() for s in segments).strip()
        if not segments:
            return "", 0.0
        confidence = sum(math.exp(s.avg_logprob) for s in segments) / len(segments)
        return text, min(1.0, max(0.0, confidence))

    def _short(self, audio: np.ndarray) -> tuple[str, float]:
        """One utterance on a short window: encode, greedy decode, the library's no-speech rule."""
        import ctranslate2

        features = self._model.feature_extractor(audio)
        frames = int(self.SHORT_WINDOW_SEC * self._model.feature_extractor.sampling_rate // self._model.feature_extractor.hop_length)
        window = np.zeros((features.shape[0], frames), np.float32)  # faster-whisper pads features with zeros too
        window[:, : min(frames, features.shape[1])] = features[:, :frames]
        encoded = self._model.model.encode(ctranslate2.StorageView.from_array(window[None]), to_cpu=False)
        # A child says at most a few words a second: a decode running longer than that is Whisper
        # repeating itself ("49 49 49 ..."), which also costs a tenth of a second per ten tokens.
        max_length = len(self._prompt) + min(int(self.SHORT_WINDOW_SEC * 10), 12 + int(8 * len(audio) / SAMPLE_RATE))
        result = self._model.model.generate(encoded, [self._prompt], beam_size=1, max_length=max_length,
                                            return_scores=True, return_no_speech_prob=True, suppress_blank=True)[0]
        tokens = [t for t in result.sequences_ids[0] if t < self._tokenizer.eot]
        avg_logprob = result.scores[0] if result.scores else -10.0
        # faster-whisper's own rule (likely silence and a poor decode: nothing was said). A stricter one (no-speech
        # > 0.3 at -1.0, or any decode under -1.5) dropped a child's one-word answers ("Eighteen!" at -2.3, "Three."
        # at -2.2, clean), and the voice activity detector already keeps the room's noise out (``./run bench
        # listening``). Where it is in doubt, the sound is asked whether any voice is in it (:class:`VoiceCheck`).
        if result.no_speech_prob > self.NO_SPEECH and avg_logprob < -1.0:
            return "", 0.0
        text = self._tokenizer.decode(tokens).strip()
        if not re.search(r"\w", text):  # "...", ". .": Whisper wrote no word
            return "", 0.0
        if result.no_speech_prob > self.DOUBT and self._voice is not None and not self._voice.heard(audio):
            return "", 0.0
        return text, min(1.0, max(0.0, math.exp(avg_logprob)))


def on_arm() -> bool:
    """Whether this is an ARM board (a robot's Pi)."""
    return platform.machine().lower() in ("aarch64", "arm64", "armv7l")


def pick_engine(engine: str, *, vosk_model: str = "", whisper_model: str = "", edge_whisper_model: str = "") -> tuple[str, str]:
    """(engine, model) by the paper's platform rule, with English on a Pi offline.

    A PC runs faster-whisper ``whisper_model``. A Pi runs Vosk where its model
    is fetched (the English one has no offline source) and faster-whisper
    ``edge_whisper_model`` (tiny.en, from a registry package) otherwise.
    """
    from heedful.shared.models import ModelStore

    if engine == "vosk":
        return "vosk", vosk_model
    if engine == "whisper":
        return "whisper", whisper_model
    if not on_arm():
        return "whisper", whisper_model
    return ("vosk", vosk_model) if ModelStore().has(vosk_model) else ("whisper", edge_whisper_model)


def make_recognizer(engine: str, *, vosk_model: str, whisper_model: str, language: str, edge_whisper_model: str = "",
                    whisper_prompt: str = "") -> Recognizer:
    """The recogniser ``engine`` names ("auto", "vosk" or "whisper"), loaded and warmed up.

    ``whisper_prompt``: the text Whisper is told came before each utterance (see ``SpeechInConfig``).
    """
    chosen, model = pick_engine(engine, vosk_model=vosk_model, whisper_model=whisper_model, edge_whisper_model=edge_whisper_model)
    try:
        if chosen == "vosk":
            return VoskRecognizer(model)
        return WhisperRecognizer(model, language, whisper_prompt)
    except (OSError, RuntimeError) as exc:
        raise SpeechError(f"cannot load the {chosen} recogniser {model}: {exc}") from exc
