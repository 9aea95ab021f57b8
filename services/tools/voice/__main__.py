"""``heedful voice``: the reply checker from the command line.

    heedful voice check < replies.jsonl    # one JSON line in, one verdict out, in order
    heedful voice train                    # retrain the checker's head from shared/checker/data/train.txt

``check`` reads JSON lines ``{"trigger", "text", "question", "answers"}``
(``trigger`` may be "tutor" for an answer to a child's question, or null for a
bank's hint) and writes one line ``{"say", "verdict", "scores", "reason"}``
for each, in order. A line that is not such an object gets ``{"say": false,
"verdict": "bad_input", "reason": ...}`` naming the problem; the exit code is 0.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from typing import IO

from heedful.shared.checker import Verdict, check_reply, prepare
from heedful.shared.checker.corpus import CONTEXTS
from heedful.shared.service import setup_logging

log = logging.getLogger(__name__)


def check_one(line: str) -> dict[str, object]:
    """The verdict for one input line, as the output object."""
    try:
        data = json.loads(line)
    except json.JSONDecodeError as exc:
        return {"say": False, "verdict": "bad_input", "scores": {}, "reason": f"not JSON: {exc}"}
    if not isinstance(data, dict):
        return {"say": False, "verdict": "bad_input", "scores": {}, "reason": "not a JSON object"}
    text, trigger = data.get("text"), data.get("trigger")
    question, answers = data.get("question") or "", data.get("answers") or []
    problems = []
    if not isinstance(text, str):
        problems.append("$.text must be a string")
    if trigger is not None and trigger not in CONTEXTS:
        problems.append(f"$.trigger must be one of {', '.join(CONTEXTS)} or null")
    if not isinstance(question, str):
        problems.append("$.question must be a string")
    if isinstance(answers, str):
        answers = [answers]
    if not isinstance(answers, list) or not all(isinstance(a, (str, int, float)) for a in answers):
        problems.append("$.answers must be a list of strings")
    # JSON's escapes can spell half a character ("\\ud800"), which no text holds and the tokenizer cannot read.
    problems += [f"$.{name} is not valid unicode (half a surrogate pair)" for name, value in
                 (("text", text), ("question", question), ("answers", answers if isinstance(answers, list) else []))
                 if not _whole_unicode(value)]
    if problems:
        return {"say": False, "verdict": "bad_input", "scores": {}, "reason": "; ".join(problems)}
    assert isinstance(text, str)
    kind = "tutor" if trigger == "tutor" else "trigger" if trigger else "line"
    verdict: Verdict = check_reply(text, trigger=None if trigger == "tutor" else trigger, question=question,
                                   answers=[str(a) for a in answers], kind=kind)
    return {"say": verdict.say, "verdict": verdict.verdict, "scores": verdict.scores, "reason": verdict.reason}


def _whole_unicode(value: object) -> bool:
    """Whether every string in ``value`` (a string, or a list of them) encodes as UTF-8."""
    for one in value if isinstance(value, list) else [value]:
        if isinstance(one, str):
            try:
                one.encode("utf-8")
            except UnicodeEncodeError:
                return False
    return True


def check_stream(source: IO[str], sink: IO[str]) -> int:
    """Answer every line of ``source`` on ``sink``; blank lines are skipped."""
    for line in source:
        if not line.strip():
            continue
        sink.write(json.dumps(check_one(line)) + "\n")
        sink.flush()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful voice``."""
    parser = argparse.ArgumentParser(prog="heedful voice", description="Check replies with the robot's reply checker; retrain it.")
    parser.add_argument("--log-level", default="WARNING")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("check", help="JSON lines {trigger, text, question, answers} on stdin -> {say, verdict, scores} lines")
    sub.add_parser("train", help="retrain the checker's head from its training corpus and write its figures")
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    if args.command == "train":
        from .train import train

        meta = train()
        print(json.dumps(meta, indent=2))
        return 0
    prepare()
    return check_stream(sys.stdin, sys.stdout)


if __name__ == "__main__":
    raise SystemExit(main())
