"""Hostile input to the JSON-lines commands, found on a second reading (twelfth session): one bad line is answered and
the stream goes on. On 4877747 and the merged tree a fraction over nought ("1/0", in a reply a model wrote, a question
or an answer) raised ZeroDivisionError in ``shared/numbers.py`` and ended ``heedful voice check`` and ``heedful
explain`` (exit 1, the rest of the input unanswered); so did a text with half a surrogate pair ("\\ud800", an escape
JSON allows), which reached the tokenizer."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

from heedful.shared.numbers import numbers

ROOT = Path(__file__).parents[1]
Q = "What is 7 plus 5?"


def _run(command: list[str], lines: list[str]) -> tuple[int, list[dict[str, object]], str]:
    done = subprocess.run([sys.executable, "-m", "heedful.services.cli", *command], input="\n".join(lines) + "\n",
                          capture_output=True, text=True, timeout=180, env=dict(os.environ), cwd=ROOT)
    return done.returncode, [json.loads(x) for x in done.stdout.splitlines()], done.stderr[-2000:]


def test_a_fraction_over_nought_is_no_number() -> None:
    assert numbers("think of 1/0 as a puzzle") == []
    assert numbers("five and 3/0") == [Fraction(5)]
    assert numbers("3/4 of it") == [Fraction(3, 4)] and numbers("5 1/2") == [Fraction(11, 2)]


def test_voice_check_answers_every_line_after_a_fraction_over_nought_or_half_a_character() -> None:
    good = {"trigger": "struggling", "text": "Let's count on together from the bigger number.", "question": Q, "answers": ["12"]}
    lines = [
        json.dumps({**good, "text": "Think of 1/0 as a puzzle: count on from seven."}),
        json.dumps({**good, "question": "What is 1/0?"}),
        json.dumps({**good, "answers": ["1/0"]}),
        json.dumps({**good, "trigger": "no_answer", "text": "Hello there \ud800 you are doing really well today"}),
        json.dumps(good),
    ]
    code, out, err = _run(["voice", "check"], lines)
    assert code == 0, err
    assert len(out) == len(lines), out
    assert out[3]["verdict"] == "bad_input" and "unicode" in str(out[3]["reason"]), out[3]
    assert out[4]["say"] is True, out[4]


def test_heedful_explain_answers_every_line_after_a_fraction_over_nought() -> None:
    lines = [json.dumps({"said": "is it 1/0", "question": Q, "answers": ["12"]}),
             json.dumps({"said": "what does plus mean", "question": "What is 1/0?", "answers": ["12"]}),
             json.dumps({"said": "what does plus mean", "question": Q, "answers": ["1/0"]}),
             json.dumps({"said": "what does plus mean", "question": Q, "answers": ["12"]})]
    code, out, err = _run(["explain"], lines)
    assert code == 0, err
    assert len(out) == len(lines) and out[-1]["concept"] == "plus", out
