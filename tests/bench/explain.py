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
"""

from __future__ import annotations

import os
import statistics
import time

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


def main() -> None:
    """Print the figures."""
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
