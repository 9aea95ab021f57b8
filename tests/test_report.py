"""The session report tells the session's story: read in headless Chromium as a
teacher would, and as a CSV a researcher would open."""

from __future__ import annotations

import csv
import itertools
import os
from pathlib import Path

import msgspec
import pytest

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.sessions import SessionStore
from heedful.shared.voice import builtin

from .browser import Browser, chromium_path
from .samples import context, observation

SESSION = "s-0123456789ab"
T0 = 1_800_000_000.0
MODEL_REPLY = "I see you looked away. Let's get back to the sum together!"
EXAMPLE = builtin().hand_raised.examples[0].reply
FALLBACK = builtin().face_absent.fallbacks[0]
TUTOR = "Good question! Think about counting on from the bigger number."


def demo_like_session(store: SessionStore) -> None:
    """A session shaped like a demo's: questions answered right and wrong, the child's talk
    (a question, "I don't get it.", a hint request), a trigger answered by the model, one by a
    near-copy of a voice-file example, one by a fallback, each with its speech, through the real logger."""
    from heedful.services.logger.recorder import Recorder

    recorder = Recorder(store, voice_dir=store.root.parent / "voice")
    encoder = msgspec.json.Encoder()
    keys = {m.SessionStarted: topics.SESSION_STARTED, m.QuestionAsked: topics.QUESTION, m.AnswerHeard: topics.ANSWER,
            m.AnswerResult: topics.RESULT, m.QuestionRequest: topics.QUESTION_REQUEST, m.QuestionReply: topics.QUESTION_REPLY,
            m.Trigger: topics.TRIGGER, m.LLMResponse: topics.RESPONSE, m.SpeechState: topics.SPEECH_STATE,
            m.Observation: topics.OBSERVATION}
    ids = itertools.count(1)

    def put(at: float, msg: m.Message, key: str | None = None) -> None:
        key = key or keys[type(msg)].key("marty-1")
        recorder.record(key, T0 + at, encoder.encode({"key": key, "at": T0 + at, "msg": msg}), msg)

    def say(at: float, text: str, priority: str, about: str, *, quiz: bool, fallback: str = "", sound_after: float = 0.4) -> None:
        say_id = f"say-{next(ids):04d}"
        put(at, m.SayRequest(id=say_id, text=text, priority=priority, about=about, fallback=fallback, t=T0 + at),  # type: ignore[arg-type]
            (topics.QUIZ_SAY if quiz else topics.ENGAGEMENT_SAY).key("marty-1"))
        start = T0 + at + sound_after
        put(at + sound_after, m.SpeechState(say_id=say_id, state="started", priority=priority, about=about,  # type: ignore[arg-type]
                                            requested_at=T0 + at, started_at=start, t=start))
        put(at + sound_after + 1.5, m.SpeechState(say_id=say_id, state="finished", priority=priority, about=about,  # type: ignore[arg-type]
                                                  requested_at=T0 + at, started_at=start, ended_at=start + 1.5, t=start + 1.5))

    def ask(at: float, number: int, qid: str, text: str) -> None:
        put(at, m.QuestionAsked(session_id=SESSION, question_id=qid, number=number, text=text, topic="addition", level=1, t=T0 + at))
        say(at, text, "question", qid, quiz=True)

    def heard(at: float, qid: str, text: str, kind: str, value: float | None = None) -> None:
        put(at, m.AnswerHeard(session_id=SESSION, question_id=qid, text=text, source="speech", kind=kind, value=value, t=T0 + at))  # type: ignore[arg-type]

    def result(at: float, qid: str, given: str, expected: str, correct: bool, feedback: str, took: float) -> None:
        put(at, m.AnswerResult(session_id=SESSION, question_id=qid, correct=correct, given=given, expected=expected,
                               feedback=feedback, response_sec=took, t=T0 + at))
        say(at, feedback, "feedback", qid, quiz=True)

    def fired(at: float, kind: str, text: str, *, fallback: str = "", prepared: bool = False, sound_after: float = 0.5) -> None:
        trigger_id = f"t-{next(ids):04d}"
        seen = observation(gaze_on_robot=0.1, head_yaw_deg=-48.0, face_detected=kind != "face_absent",
                           hand_raised=kind == "hand_raised", hand_raise_side="right" if kind == "hand_raised" else "none")
        put(at, m.Trigger(id=trigger_id, robot_id="marty-1", type=kind, priority=m.PRIORITY[kind], observation=seen,  # type: ignore[arg-type]
                          quiz=context(), t=T0 + at))
        put(at + 0.3, m.LLMResponse(
            id=f"r-{trigger_id}", trigger_id=trigger_id, robot_id="marty-1", trigger_type=kind, mode="grounded", text=text,  # type: ignore[arg-type]
            fallback_used=bool(fallback), fallback_reason=fallback, prepared=prepared, backend_id="llama.cpp-embedded",
            model="gemma-3-270m", received_at=T0 + at, total_sec=0.3, backend_sec=0.25, t=T0 + at + 0.3,
            attempts=[m.Attempt(number=1, temperature=0.5, raw=text, verdict="deadline" if fallback else "ok", elapsed_sec=0.25)]))
        say(at + 0.3, text, "engagement", trigger_id, quiz=False, fallback=f"gateway: {fallback}" if fallback else "",
            sound_after=sound_after - 0.3)

    put(0.0, m.SessionStarted(session_id=SESSION, bank="maths-7-14", t=T0))
    for second in range(0, 60, 2):
        put(float(second), observation(window_end=T0 + second, gaze_on_robot=0.2 if 20 <= second < 26 else 0.9,
                                       face_detected=not (40 <= second < 46)))
    ask(0.5, 1, "add-1-01", "What is 7 plus 5?")
    heard(5.0, "add-1-01", "twelve", "number", 12.0)
    result(5.0, "add-1-01", "12", "12", True, "Well done, that's correct! It's 12.", 3.1)
    ask(8.0, 2, "add-1-02", "What is 9 plus 8?")
    heard(10.0, "add-1-02", "Is it more than ten?", "question")
    put(10.0, m.QuestionRequest(id="ask-0001", robot_id="marty-1", utterance="Is it more than ten?", quiz=context(), t=T0 + 10))
    put(11.2, m.QuestionReply(id="rep-0001", request_id="ask-0001", robot_id="marty-1", text=TUTOR, source="model",
                              model="gemma-3-270m", received_at=T0 + 10, total_sec=1.2, t=T0 + 11.2))
    say(11.2, TUTOR, "engagement", "add-1-02", quiz=True)
    heard(15.0, "add-1-02", "I don't get it.", "dont_know")
    say(15.0, "Here's a hint: start at 9 and count on 8 more.", "feedback", "add-1-02", quiz=True)
    heard(19.0, "add-1-02", "sixteen", "number", 16.0)
    result(19.0, "add-1-02", "16", "17", False, "Nearly! The answer is 17.", 11.0)
    fired(22.0, "head_turned", MODEL_REPLY, sound_after=0.6)
    fired(30.0, "hand_raised", EXAMPLE, sound_after=0.3)
    fired(42.0, "face_absent", FALLBACK, fallback="deadline", sound_after=3.2)
    ask(50.0, 3, "add-1-03", "What is 6 plus 6?")
    heard(53.0, "add-1-03", "Can I have a hint?", "hint")
    say(53.0, "Here's a hint: double six.", "feedback", "add-1-03", quiz=True)
    recorder.close()


def test_the_story_has_every_question_trigger_and_turn_with_who_made_each_reply(tmp_path: Path) -> None:
    from heedful.services.tools.report.story import tell

    store = SessionStore(tmp_path / "sessions")
    demo_like_session(store)
    story = tell(store.records(SESSION), builtin())
    questions, triggers, talk = story.of("question"), story.of("trigger"), story.of("talk")
    assert [r.outcome for r in questions] == ["right", "wrong (it was 17)", "no answer"]
    assert questions[1].child == "“I don't get it.”; “sixteen” → 16" and questions[1].seconds == pytest.approx(11.0)
    assert [r.child for r in talk] == ["“Is it more than ten?”", "“I don't get it.”", "“Can I have a hint?”"]
    assert talk[0].robot == TUTOR and talk[0].seconds == pytest.approx(1.2) and "answered by the model" in talk[0].how
    assert talk[1].robot.startswith("Here's a hint") and "not knowing" in talk[1].outcome
    assert [r.robot for r in triggers] == [MODEL_REPLY, EXAMPLE, FALLBACK]
    assert [r.made_by for r in triggers] == ["model", "copy", "fallback"]
    assert [r.seconds for r in triggers] == [pytest.approx(0.6), pytest.approx(0.3), pytest.approx(3.2)]
    assert "the model had no fitting reply in time" in triggers[2].how and "deadline" not in triggers[2].how
    assert story.made_by() == {"model": 2, "copy": 1, "fallback": 1}
    assert [r.at_sec for r in story.rows] == sorted(r.at_sec for r in story.rows)


def test_a_reply_made_ahead_and_logged_before_its_trigger_is_still_told(tmp_path: Path) -> None:
    from heedful.services.tools.report.story import tell

    store = SessionStore(tmp_path / "sessions")
    demo_like_session(store)
    records = list(store.records(SESSION))
    # Served from a reply made ahead within milliseconds, the response and its say reach the logger first.
    late = [r for r in records if r["msg"].get("message") == "engagement.trigger"]
    records = [r for r in records if r not in late] + late
    triggers = tell(records, builtin()).of("trigger")
    assert [r.robot for r in triggers] == [MODEL_REPLY, EXAMPLE, FALLBACK]
    assert [r.outcome for r in triggers] == ["said"] * 3


def test_the_report_reads_as_a_story_in_headless_chromium(tmp_path: Path) -> None:
    from heedful.services.tools.report.render import render

    if chromium_path() is None and os.environ.get("CI") != "true":
        pytest.skip("chromium is not installed (./run setup installs it as root)")
    store = SessionStore(tmp_path / "sessions")
    demo_like_session(store)
    page = render(SESSION, store)
    assert page.stat().st_mode & 0o077 == 0 and (page.parent / "report.csv").stat().st_mode & 0o077 == 0
    with Browser(tmp_path / "chrome") as browser:
        browser.open(page.as_uri())
        text = browser.js("document.body.innerText")
        rows = browser.js("[...document.querySelectorAll('#timeline tr')].slice(1).map(r => [...r.cells].map(c => c.innerText))")
        empty = browser.js("[...document.querySelectorAll('h2')].filter(h => { const n = h.nextElementSibling;"
                           " return !n || n.tagName === 'H2' || (n.tagName === 'TABLE' && n.rows.length < 2); }).map(h => h.innerText)")
        images = browser.js("[...document.images].map(i => { const r = i.getBoundingClientRect();"
                            " return [r.top, r.bottom, r.left, r.right, i.naturalWidth]; })")
        linked = browser.js("decodeURIComponent(document.querySelector('a[download]').href.split(',').slice(1).join(','))")
        browser.screenshot(tmp_path / "report.png")
    # Every question with the child's words and the outcome; every trigger with what was said and how it was made.
    assert "What is 9 plus 8?" in text and "“sixteen” → 16" in text and "wrong (it was 17)" in text
    for said in (MODEL_REPLY, EXAMPLE, FALLBACK, TUTOR, "I don't get it.", "Can I have a hint?"):
        assert said in text, said
    assert "The child looked away" in text and "The child's face went out of view" in text and "The child raised a hand" in text
    assert "fallback from the voice file: the model had no fitting reply in time" in text
    assert "a near-copy of a voice-file example" in text
    assert "The robot's 4 replies to triggers and questions: 2 the model's own, 1 near-copy of a voice-file example, 1 fallback." in text
    for jargon in ("off_trigger", "head_turned", "face_absent", "fallback_used", "response_timeout", "gateway: deadline"):
        assert jargon not in text, jargon
    assert [r[0] for r in rows] == ["0:00", "0:08", "0:10", "0:15", "0:22", "0:30", "0:42", "0:50", "0:53"]
    assert not empty, f"empty sections: {empty}"
    assert len(images) >= 3 and all(width > 0 for *_, width in images), "a plot did not load"
    for (_top_a, bottom_a, *_), (top_b, *_rest) in zip(images, images[1:], strict=False):
        assert bottom_a <= top_b, "two plots overlap on the page"
    assert linked == (page.parent / "report.csv").read_bytes().decode(), "the page's CSV link is not the report's CSV"
    with (page.parent / "report.csv").open(newline="") as f:
        table = list(csv.reader(f))
    assert table[0] == ["at_sec", "kind", "what", "child", "outcome", "robot", "how", "seconds"]
    assert [row[2] for row in table[1:]] == [r[1] for r in rows] and [row[5] for row in table[1:]] == [r[4] for r in rows]


def test_no_two_labels_of_a_plot_overlap(tmp_path: Path) -> None:
    """Triggers a second apart used to print their names over each other above the plot."""
    from heedful.services.tools.report.figures import facts
    from heedful.services.tools.report.render import figures

    store = SessionStore(tmp_path / "sessions")
    demo_like_session(store)
    f = facts(list(store.records(SESSION)))
    f.triggers += [(22.5, "no_answer"), (23.0, "head_turned"), (23.2, "no_movement"), (23.4, "hand_raised")]
    import matplotlib.pyplot as plt

    for title, fig in figures(f):
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        texts = [t for t in fig.findobj(match=lambda a: hasattr(a, "get_text") and hasattr(a, "get_window_extent"))
                 if t.get_visible() and t.get_text().strip()]
        boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
        for (a, box_a), (b, box_b) in itertools.combinations(boxes, 2):
            assert not box_a.overlaps(box_b) or a == b, f"{title}: {a!r} overlaps {b!r}"
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is not None:
                inside = [other for other in fig.axes if legend.get_window_extent(renderer).overlaps(other.get_window_extent(renderer))]
                assert not inside, f"{title}: the legend covers a plot"
        plt.close(fig)


def test_a_malformed_record_is_skipped_never_the_story() -> None:
    from heedful.services.tools.report.story import tell

    records = [
        {"key": "heedful/marty-1/quiz/question", "at": 1.0, "msg": {"message": "quiz.question", "number": "x"}},
        {
            "key": "heedful/marty-1/quiz/question",
            "at": 2.0,
            "msg": {
                "message": "quiz.question",
                "question_id": "q-1",
                "number": 1,
                "text": "What is 2 plus 2?",
                "level": 1,
                "topic": "addition",
            },
        },
        {
            "key": "heedful/marty-1/quiz/answer",
            "at": 3.0,
            "msg": {"message": "quiz.answer", "question_id": "q-1", "kind": "number", "text": None, "value": float("nan")},
        },
        {"key": "heedful/marty-1/engagement/trigger", "at": None, "msg": {"message": "engagement.trigger"}},
        {
            "key": "heedful/marty-1/engagement/trigger",
            "at": 4.0,
            "msg": {"message": "engagement.trigger", "id": "t-1", "type": "head_turned", "observation": None, "quiz": "garbage", "t": 4.0},
        },
        {"key": "heedful/marty-1/speech_out/state", "at": 5.0, "msg": "not a dict"},
        {
            "key": "heedful/marty-1/quiz/result",
            "at": 6.0,
            "msg": {
                "message": "quiz.result",
                "question_id": "q-1",
                "correct": True,
                "given": "4",
                "expected": "4",
                "feedback": "Yes!",
                "response_sec": None,
            },
        },
    ]
    story = tell(records)
    assert [r.kind for r in story.rows] == ["question", "trigger"]
    assert story.rows[0].outcome == "right" and story.rows[0].seconds is None


def test_every_verdict_the_checks_can_give_has_plain_words_in_the_report() -> None:
    """A teacher reads why a reply was refused ("pressure", "other_trigger" showed as the code): every verdict
    the validator, the reply checker, the gateway and the tutor can return has a line in ``story.WHY``."""
    import re

    from heedful.services.tools.report.story import WHY, plain
    from heedful.shared.checker.semantic import BAD

    root = Path(__file__).resolve().parent.parent
    found: set[str] = set(BAD)
    for folder in ("shared", "services/gateway"):
        for path in (root / folder).rglob("*.py"):
            text = path.read_text(encoding="utf-8")
            found |= set(re.findall(r"(?:Verdict|Judged)\(\"([a-z_]+)\"", text))
            found |= set(re.findall(r"return \(?\"([a-z_]+)\", f?[\"']", text))
    found.discard("ok")
    assert {"pressure", "other_trigger", "off_moment", "unsafe"} <= found, "the scan finds the checker's verdicts"
    missing = sorted(v for v in found if v not in WHY)
    assert not missing, f"no plain words for {missing}"
    assert plain("refused_pressure") == "the robot refused the gateway's reply: " + WHY["pressure"]
