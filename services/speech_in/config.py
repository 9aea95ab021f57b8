"""The ``[speech_in]`` table of a host config file."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from heedful.shared.config import Settings


class SpeechInConfig(Settings, frozen=True, kw_only=True):
    """Where sound comes from and which recogniser hears it."""

    #: "auto": on an ARM board (the Pi) Vosk where its model is fetched, else faster-whisper
    #: ``edge_whisper_model``; elsewhere (a PC) faster-whisper ``whisper_model``, as in the paper.
    engine: Literal["auto", "vosk", "whisper"] = "auto"
    vosk_model: str = "vosk-model-small-en-us-0.15"
    whisper_model: str = "faster-whisper-base"
    #: English on the Pi offline: tiny.en comes from a registry package (the Vosk English model does not).
    edge_whisper_model: str = "faster-whisper-tiny.en"
    language: str = "en"
    #: faster-whisper: the text the decoder is told came before each utterance. Whisper writes on in
    #: the style of what came before; written as a child thinking aloud, it keeps the "um", the
    #: "and" and the "is" a child stops on ("Twelve plus five is..."), which the words end-of-turn
    #: check needs to hear a pause as a pause (left to itself it writes "Well, plus 5." and the
    #: child is cut off). Empty: no prompt. Measured with ``./run bench listening`` (issue 28).
    #: Before it, the quiz's own words (issue 28, round 10): the teens and tens tiny.en confuses and the requests
    #: the quiz knows, as a list. Whisper then writes the quiz's words where it wrote others ("Eddie IV." for
    #: "Eighty four.", "taking..." for "Eighteen.", "Lower, please." in babble for "Slower please."). On utterances cut
    #: perfectly from 10 dB babble and fan (tiny.en): 69% -> 76% of the bench's own and corrections sets (127,
    #: spent) and 75% -> 79% of a set written this round (53); every teen and ten listed gave 74% and 74%,
    #: numbers alone 70%.
    whisper_prompt: str = ("A maths quiz: thirteen, thirty, fourteen, forty, eighteen, eighty, a hint, a clue, skip, slower,"
                           " say it again. Um, so, like, it's... hmm, and then, uh, fifty... no wait, I think it's, um, twelve.")
    #: faster-whisper: the question the quiz asked (``quiz/question``) goes before ``whisper_prompt`` in the same slot,
    #: the robot's words before the child's. Its words and numbers only: the message carries no answer. Off: on
    #: utterances cut perfectly from 10 dB babble and fan, each after a question of the bank or "What is A plus B?"
    #: (never holding its answer), tiny.en's intent was 156/204 without it and 155/204 with it (the bench's own set
    #: 79% -> 78%, fresh10b 70% -> 68%, fresh10 79% -> 81%; after the fixed prompt or as "The robot asked: ...",
    #: 79% -> 79%), base's 81% -> 81% (the bench's set), and base's decode p50 0.27 -> 0.60 s; through speech-in's
    #: whole path on a set written for round 11 (tune11), intent 61% -> 55% (issue 28, round 11).
    #: A child answers with a number the question does not hold.
    question_prompt: bool = False
    #: "mic" (the default input device) or "wav" (a file, for tests and demos).
    source: Literal["mic", "wav"] = "mic"
    path: str = ""
    realtime: bool = True
    #: Voice activity: "silero" (Silero VAD, gated by loudness over the room's level) or
    #: "energy" (loudness over the noise floor alone). Chosen by ``./run bench listening``.
    detector: Literal["silero", "energy"] = "silero"
    vad_model: str = "silero_vad.onnx"
    #: Silero's speech probability at which a window is speech (its authors' default).
    vad_threshold: Annotated[float, Meta(gt=0.15, lt=1)] = 0.5
    #: Silero: a window opens an utterance only this many times louder than the room's loud moments
    #: (the 99th percentile of its levels, read from how uneven the room is: the babble behind the
    #: child, a fan), and keeps one open from ``vad_hold_factor`` times.
    vad_open_factor: Annotated[float, Meta(ge=0.5, le=100)] = 1.15
    vad_hold_factor: Annotated[float, Meta(ge=0.5, le=100)] = 1.0
    #: Energy: RMS (0..1 full scale) above the noise floor times this factor is speech.
    vad_factor: Annotated[float, Meta(gt=1, le=100)] = 3.0
    vad_min_rms: Annotated[float, Meta(gt=0, le=1)] = 0.01
    #: When the child has finished: "words" (after ``pause_sec`` of quiet the recogniser writes the
    #: utterance down, started 0.1 s into the pause, and it is finished unless its last words
    #: cannot end a sentence: "Is it more than...", "um", "let me think"), "smart-turn+words"
    #: (and Pipecat's Smart Turn model hears a finished voice), "smart-turn" (the model alone) or
    #: "silence" (``end_silence_sec`` of quiet, whatever was said). Measured on Piper's voice in
    #: babble at 10 dB (``./run bench listening``, 98 utterances, tiny.en, load 10): end of speech
    #: -> transcript p50 0.58 s with "words", 1.24 s with "smart-turn+words", 1.68 s with
    #: "silence" (at load 5: 0.44 / 0.82 / 1.55 s); pairs of turns 1.5 s apart merged 12.5% / 18.8% / 18.8%; intent 57% / 58% / 62%;
    #: but utterances with a pause inside cut in two 44% / 39% / 36%. Since the words check waits on a
    #: sentence broken off before its verb or object ("I need.", "How do I?") and on counting aloud,
    #: "words" cuts 11.8% of them on the bench's tune half (35.3% before) and 10.5% on its held-out
    #: half (26.3% before), close p50 unchanged (tiny.en, 10 dB, load 4-6). Since Whisper is told a
    #: child thinking aloud came before (``whisper_prompt``), a sum with no result, a hedge, "point"
    #: or a helper verb with nothing after waits, and words the quiz cannot read yet are heard out
    #: to the bound (not 1 s): cut 11.8% -> 0% (tune, in-sample), 60% -> 15% (heldout-listen6,
    #: in-sample), 48% -> 28% (a fresh set, run once before and once after); pairs merged 0% ->
    #: 12.5%, 12.5% -> 25%, 25% -> 0%; transcript p50 0.28-0.32 s (load 4-9). Since a part of a number
    #: or a sum said over a pause waits, counting announced waits, and a number that can go on is
    #: heard out to ``again_after_sec`` (2.5 s): cut 20% -> 10% (heldout-listen7, in-sample), 24% ->
    #: 20% (a fresh set, run once before and once after; energy 24%), close p50 unchanged on the
    #: audio's clock. "smart-turn+words" measured again on the three spent held-out sets (in-sample: the
    #: rules were written from them; c9be508, tiny.en, 10 dB, load 6): cut in two 13% of the paused
    #: utterances against 18% with "words", but pairs merged 37.5% against 25%, transcript p50
    #: 0.51-0.64 s against 0.33-0.41 s, intent 65% against 66%: "words" stays. Smart Turn does not hear the end in
    #: babble: at 10 dB its P(finished) at the pauses inside utterances was as high as at their ends (median 0.94
    #: against 0.93, heldout-listen10 and 12). Since words the quiz cannot read wait only when they come from under
    #: half a second of the child's voice, and a round number only when it is all that was said (issue 28, round 12):
    #: transcript p50 0.64 -> 0.43 s, pairs merged 50% -> 20%, cut 20% -> 20% of the paused ones, intent 66% ->
    #: 71% (listening_fresh11, not tuned on; tiny.en, 10 dB, load 7-10).
    end_of_turn: Literal["smart-turn+words", "smart-turn", "words", "silence"] = "words"
    turn_model: str = "smart-turn-v3.2-cpu.onnx"
    #: Quiet after which the end of turn is asked; a finished answer is closed then. 0.2 s cut
    #: Piper's comma pauses in two at 10 dB (the voice dips under the room's level).
    pause_sec: Annotated[float, Meta(ge=0.064, le=1)] = 0.3
    #: The longest quiet an unfinished utterance is waited for ("Is it more than... um... ten?").
    max_pause_sec: Annotated[float, Meta(gt=0.2, le=10)] = 3.0
    #: The words check: a pause after a number that can go on ("Fifty...", "A hundred...", "Three
    #: quarters...") is judged again after this much quiet, not closed at once. A thinking pause
    #: lasts up to 2 s (issue 28); heard out 1 s, "three quarters... of forty" was cut in two
    #: (heldout-listen7). Only an answer ending on a round number or a part waits so long.
    again_after_sec: Annotated[float, Meta(ge=0.2, le=5)] = 2.5
    #: Smart Turn's P(finished) from which an utterance is closed (Pipecat's 0.5).
    finished_above: Annotated[float, Meta(gt=0, lt=1)] = 0.5
    #: Silence that ends an utterance without the model. Children pause mid-sentence: measured on
    #: Piper speech ("Is it more than ... ten?"), 1.2 s keeps a 1.0 s pause in one utterance,
    #: 1.0 s does not (``./run bench speech``); 1.3 s leaves a margin.
    end_silence_sec: Annotated[float, Meta(gt=0, le=5)] = 1.3
    #: Less voice than this (windows over the room's level) is a cough or a door, not words. At 10 dB
    #: a child's "Eighteen." had 0.19 s of such windows (`./run bench listening`).
    min_speech_sec: Annotated[float, Meta(gt=0, le=5)] = 0.15
    max_speech_sec: Annotated[float, Meta(gt=1, le=60)] = 15.0
    #: Speech energy is published this often.
    energy_hz: Annotated[float, Meta(gt=0, le=50)] = 10.0
    #: After the robot stops talking, its echo is ignored for this long.
    echo_tail_sec: Annotated[float, Meta(ge=0, le=5)] = 0.3
    #: The robot is taken as silent this long after it started an utterance whose end
    #: never came (speech-out died mid-sentence): speech-in is never deaf for good.
    robot_speech_max_sec: Annotated[float, Meta(gt=0, le=600)] = 60.0
