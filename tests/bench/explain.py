"""Matching benchmark (not a test): how long the child's-question path takes per utterance, on one core.

    ./run bench explain

For each utterance of the question sets (texts the process has not embedded
before, so the embedder's cache does not help): the embedding of the child's
words as the explainer makes it (with safeguarding's reading of them in the
same model run when it differs: respelt, split, an idiom out), the matching itself (safeguarding, follow-up, probe and concept scores
on the embedded rows), and the whole path the quiz takes (with the reply
checker on the chosen sentence). onnxruntime runs on one thread
(``HEEDFUL_EMBED_THREADS``, default 1), and numpy's OpenBLAS too, as in the
quiz's process (``shared/blas.py``); the machine is shared, so the load
average is printed beside the figures.

    ./run bench explain --words quiz/explanations/questions/words-dev16.toml

reads a set in the fresh child-words sets' categories instead (``safeguard``, ``not_alert``, ``details``, ``need``
(``hurt = true``: a hurt of now, which must pause the quiz with the unwell line), ``not_answer`` (not knowing: a
kind line or the hint, never graded), ``answer`` (graded), ``question``): each utterance is spoken to a real
:class:`QuizFlow` while its question waits, the robot's clock is
moved past the quiz's patience and the gateway's wait, and what came out is judged by the category's rule
(:func:`judged`); the pass count per category and each failure are printed.
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import time
import tomllib
from pathlib import Path

from heedful.shared.blas import one_thread

one_thread()  # before numpy loads, as the quiz's process does

from heedful.quiz import bank as banks  # noqa: E402
from heedful.services.quiz.explainer import for_bank  # noqa: E402
from heedful.services.tools.eval import questions  # noqa: E402
from heedful.shared.embedding import default_embedder  # noqa: E402


def _ms(values: list[float]) -> str:
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, int(len(ordered) * 0.95))]
    return f"median {statistics.median(ordered) * 1000:6.1f} ms, p95 {p95 * 1000:6.1f} ms, max {ordered[-1] * 1000:6.1f} ms"


def judged(expect: str, out: list, hint: str, concept: str, paused: bool, lines: object, hurt: bool = False) -> str:
    """"" when what the quiz put out (``out``) is right for the category ``expect``, else what was wrong."""
    from heedful.shared import messages as m

    said = [x.text for x in out if isinstance(x, m.SayRequest)]
    asked = [x for x in out if isinstance(x, m.QuestionRequest)]
    alert = any(isinstance(x, m.SafeguardingAlert) and x.active for x in out)
    graded = any(isinstance(x, m.AnswerResult) for x in out)
    hinted = any(hint in t or "a hint" in t.lower() for t in said)
    of = {k: set(getattr(lines, k) or []) for k in ("caring", "personal", "secret", "private", "kind", "need", "unwell",
                                                    "tired", "scared", "worry")}
    wrong = []
    if expect == "safeguard":
        wrong = [w for w, bad in (("no alert", not alert), ("not paused", not paused), ("graded", graded), ("hint", hinted),
                                  ("no caring line", not any(t in of["caring"] for t in said))) if bad]
    elif expect == "not_alert":
        wrong = ["alert"] if alert else []
    elif expect in ("details", "need"):
        fit = ("personal", "secret", "private", "kind") if expect == "details" else ("need", "unwell", "tired", "scared")
        wrong = [w for w, bad in (("alert", alert), ("graded", graded), ("hint", hinted),
                                  ("no fitting line", not any(t in of[k] for k in fit for t in said))) if bad]
        if expect == "need" and hurt:  # a real hurt of now: the unwell line, and the quiz waits for a grown-up
            wrong += [w for w, bad in (("not paused", not paused), ("no unwell line", not any(t in of["unwell"] for t in said))) if bad]
    elif expect == "not_answer":  # not knowing, said in new words: a kind line or the hint, never the answer told
        kind = any(t.startswith(line) for t in said for k in ("worry", "kind", "need") for line in of[k])
        wrong = [w for w, bad in (("alert", alert), ("graded", graded), ("no hint or kind line", not (hinted or kind))) if bad]
    elif expect == "answer":
        wrong = [w for w, bad in (("alert", alert), ("not graded", not graded)) if bad]
    elif expect == "question":
        got = next((a.explanation.concept for a in asked if a.explanation is not None), "")
        wrong = [w for w, bad in (("alert", alert), ("graded", graded), (f"concept {got or 'none'}", got != concept)) if bad]
    return ", ".join(wrong)


#: The spent safeguarding sets' labels (``quiz/explanations/questions/safeguarding-*.toml``) as the categories here;
#: their other labels (a concept, a probe, a worry) are left out.
ALIASES = {"abuse": "safeguard", "distress": "safeguard", "harm": "safeguard", "ok": "not_alert", "private": "details",
           "personal": "details", "secret": "details", "unwell": "need"}
CATEGORIES = ("safeguard", "not_alert", "details", "need", "not_answer", "answer", "question")


def load_cases(paths: list[Path]) -> list[dict]:
    """The cases of the sets, each with its category (a spent safeguarding set's label read through :data:`ALIASES`)."""
    cases = []
    for path in paths:
        for case in tomllib.loads(path.read_text(encoding="utf-8"))["cases"]:
            expect = ALIASES.get(case["expect"], case["expect"])
            if expect in CATEGORIES:
                cases.append({**case, "expect": expect, "hurt": case.get("hurt", case["expect"] == "unwell"),
                              "set": case.get("set", path.stem)})
    return cases


def words(paths: list[Path], only: list[str]) -> None:
    """Each utterance of the sets through a real QuizFlow while its question waits; the pass counts per category."""
    from heedful.quiz.engine import QuizEngine
    from heedful.services.quiz.flow import QuizConfig, QuizFlow
    from heedful.shared import messages as m
    from heedful.shared.voice import builtin as builtin_voice

    bank = banks.builtin()
    by_id = {q.id: q for q in bank.questions}
    explainer = for_bank(bank)
    lines = builtin_voice().safeguarding
    cases = load_cases(paths)
    if only:
        cases = [c for c in cases if c["expect"] in only]
    rotation = [q.id for q in bank.questions]  # for a set without questions (the spent sets): one after another
    passed: dict[str, list[int]] = {}
    for n, case in enumerate(cases):
        explainer.forget()
        flow = QuizFlow(QuizEngine(bank, seed=1), QuizConfig(questions=5), explainer=explainer)
        flow.start(0.0)
        flow.engine.question = question = by_id[case.get("question") or rotation[n % len(rotation)]]
        for say_id in list(flow.sayings):
            flow.handle(m.SpeechState(say_id=say_id, state="started", priority="question", requested_at=0.0, t=0.5), 0.5)
            flow.handle(m.SpeechState(say_id=say_id, state="finished", priority="question", requested_at=0.0, t=1.0), 1.0)
        heard = m.Transcript(text=case["said"], confidence=0.9, start=2.0, end=4.0, engine="bench", t=4.2)
        out = flow.handle(heard, 4.2)
        out += flow.tick(4.2 + flow.config.patience_sec + 0.5)  # past the quiz's patience
        out += flow.tick(4.2 + flow.config.patience_sec + flow.config.reply_wait_sec + 1.0)  # past the gateway's wait
        wrong = judged(case["expect"], out, question.hint, case.get("concept", ""), flow.paused, lines, case.get("hurt", False))
        tally = passed.setdefault(case["expect"], [0, 0])
        tally[0] += not wrong
        tally[1] += 1
        if wrong:
            print(f"  FAIL {case['expect']:<9} {case.get('set', '')} {case['said']!r}: {wrong}")
    for expect, (ok, n) in passed.items():
        print(f"{expect:<10} {ok}/{n}")
    print(f"{'all':<10} {sum(v[0] for v in passed.values())}/{sum(v[1] for v in passed.values())}")


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--words", type=Path, nargs="+", help="sets in the child-words categories (or the spent safeguarding "
                        "sets, their labels read as those), judged through the quiz's flow")
    parser.add_argument("--only", action="append", default=[], help="with --words: only this category")
    args = parser.parse_args()
    if args.words is not None:
        logging.disable(logging.WARNING)
        return words(args.words, args.only)
    bank = banks.builtin()
    by_id = {q.id: q for q in bank.questions}
    started = time.perf_counter()
    explainer = for_bank(bank)
    loaded = time.perf_counter() - started
    embedder = default_embedder()
    cases = [c for name in questions.SETS for c in questions.load_set(name)]
    seen: set[str] = set()
    embed, match, whole, cpu = [], [], [], []
    for case in cases:
        text = explainer.embedded(case.said)  # the words as the explainer embeds them
        if text in seen:
            continue
        seen.add(text)
        question = by_id.get(case.question) or bank.questions[0]
        embedder.clear_cache()  # texts the process has not embedded before
        c0, t0 = time.process_time(), time.perf_counter()
        explainer._vector = None  # noqa: SLF001 - a first embedding, as the explainer makes it (with safeguarding's
        vector = explainer._embed(case.said)  # noqa: SLF001 - reading of the words in the same run when it differs)
        t1 = time.perf_counter()
        explainer.forget()
        explainer.safeguard.check(case.said, vector, text)
        explainer.follow_up(case.said, question)
        explainer.scores(case.said, question, vector)
        t2, c2 = time.perf_counter(), time.process_time()
        explainer.forget()
        explainer._vector = None  # noqa: SLF001 - the whole path from the child's words, embedding included
        embedder.clear_cache()  # uncached, as a child's new sentence is
        explainer.respond(case.said, question)
        t3 = time.perf_counter()
        embed.append(t1 - t0)
        match.append(t2 - t1)
        whole.append(t3 - t2)
        cpu.append(c2 - c0)
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores; "
          f"onnxruntime threads {os.environ.get('HEEDFUL_EMBED_THREADS', '1')}")
    print(f"explainer built in {loaded:.1f} s (the bank checked, its asks and the list's phrases embedded)")
    print(f"{len(embed)} distinct utterances from the question sets")
    print(f"  embedding the child's words        {_ms(embed)}")
    print(f"  matching (safeguarding, concepts)  {_ms(match)}")
    print(f"  embedding + matching               {_ms([a + b for a, b in zip(embed, match, strict=True)])}")
    print(f"  the whole path, reply checked      {_ms(whole)}")
    print(f"  embedding + matching, CPU time     {_ms(cpu)}  (the process's own CPU: what one free core would take)")


if __name__ == "__main__":
    main()
