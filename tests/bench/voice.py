"""The robot's voice under load (not a test), from recorded sessions.

    ./run demo && ./run bench voice            # the latest session
    ./run bench voice s-1234abcd s-5678ef01     # these sessions

Prints, per trigger: trigger to first audio, whether the reply was prepared
ahead, streamed or a fallback, and the model's first token and whole first
attempt; then p50s for the timed triggers (face_absent, no_movement,
no_answer) and for those that fire at once (hand raise, head turn and
struggling; issue 15's targets: 0.3 s and 1.0 s), and the fallback share. The demo runs every service on this machine,
so these are figures with the full load on.

"ahead" is how long replies made ahead for other triggers were being made while this one waited for its first audio
(from their ``llm.prepared`` records: made from ``t - made_sec`` to ``t``), so a reply slowed by background work
made ahead shows it; the last line sets the first audio of the replies that fire at once with such work beside those
without.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from heedful.shared.sessions import SessionStore  # noqa: E402

TIMED = ("face_absent", "no_movement", "no_answer")


def rows(records: list[dict]) -> list[dict]:
    """One row per trigger, joined with its response, its say requests, their first audio and the work made ahead
    meanwhile."""
    by_trigger: dict[str, dict] = {}
    made = [(r["msg"]["t"] - r["msg"]["made_sec"], r["msg"]["t"]) for r in records if r["msg"].get("message") == "llm.prepared"]
    say_to_trigger: dict[str, str] = {}
    # The triggers first: a reply made ahead is served within milliseconds, and the logger may take it before its trigger.
    for record in records:
        msg = record["msg"]
        if msg.get("message") == "engagement.trigger":
            by_trigger[msg["id"]] = dict(type=msg["type"], t=msg["t"], audio=None, text="", how="", first=None, whole=None)
    for record in records:
        msg = record["msg"]
        kind = msg.get("message")
        if kind == "llm.response" and msg["trigger_id"] in by_trigger:
            row = by_trigger[msg["trigger_id"]]
            if msg.get("partial"):
                row["streamed"] = True
                continue
            attempt = msg["attempts"][0] if msg["attempts"] else {}
            row.update(text=msg["text"], first=attempt.get("first_token_sec"), whole=attempt.get("elapsed_sec"),
                       how="fallback: " + msg["fallback_reason"] if msg["fallback_used"] else
                       "prepared" if msg.get("prepared") else "streamed" if row.get("streamed") else "model")
        elif kind == "speech.say" and msg.get("about") in by_trigger:
            say_to_trigger[msg["id"]] = msg["about"]
            if msg.get("fallback", "").startswith(("response_timeout", "refused")):
                by_trigger[msg["about"]].update(how="robot fallback: " + msg["fallback"], text=msg["text"])
        elif kind == "speech.state" and msg["state"] == "started" and msg["say_id"] in say_to_trigger:
            row = by_trigger[say_to_trigger[msg["say_id"]]]
            if row["audio"] is None and msg.get("started_at"):
                row["audio"] = msg["started_at"] - row["t"]
    for row in by_trigger.values():
        end = row["t"] + (row["audio"] or 0.0)
        row["ahead"] = sum(max(0.0, min(end, done) - max(row["t"], start)) for start, done in made)
    return list(by_trigger.values())


def p50(values: list[float]) -> str:
    return f"{statistics.median(values):.2f} s (n={len(values)})" if values else "–"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sessions", nargs="*")
    args = parser.parse_args()
    store = SessionStore()
    # The session that started last (ids are random: the last by name is any session).
    ids = [store.require(s) for s in args.sessions] or [s for s in [store.latest()] if s]
    if not ids:
        sys.exit("no sessions recorded: run ./run demo first")
    table = [row for session_id in ids for row in rows(list(store.records(session_id)))]
    print(f"sessions: {', '.join(ids)}")
    print(f"{'trigger':<12} {'to audio':>9} {'1st token':>10} {'attempt':>8} {'ahead':>7}  how / what was said")
    for row in table:
        show = lambda v: f"{v:.2f} s" if v is not None else "–"  # noqa: E731
        print(f"{row['type']:<12} {show(row['audio']):>9} {show(row['first']):>10} {show(row['whole']):>8} {show(row['ahead']):>7}"
              f"  {row['how']}: {row['text']}")
    timed = [r["audio"] for r in table if r["type"] in TIMED and r["audio"] is not None]
    active = [r["audio"] for r in table if r["type"] not in TIMED and r["audio"] is not None]
    fallbacks = sum("fallback" in r["how"] for r in table)
    print(f"\ntrigger -> first audio p50: timed triggers {p50(timed)} (target 0.3 s); "
          f"at once (hand raise, head turn, struggling) {p50(active)} (target 1.0 s)")
    print(f"model first token p50 {p50([r['first'] for r in table if r['first'] is not None])}, "
          f"whole first attempt p50 {p50([r['whole'] for r in table if r['whole'] is not None])}")
    beside = [r["audio"] for r in table if r["type"] not in TIMED and r["audio"] is not None and r["ahead"] > 0]
    alone = [r["audio"] for r in table if r["type"] not in TIMED and r["audio"] is not None and not r["ahead"]]
    print(f"at once, first audio p50 with work made ahead beside it {p50(beside)}, with none {p50(alone)}")
    print(f"fallbacks: {fallbacks} of {len(table)} triggers ({100 * fallbacks / max(1, len(table)):.0f}%, target at most 15%); "
          f"prepared ahead: {sum(r['how'] == 'prepared' for r in table)}; streamed: {sum(bool(r.get('streamed')) for r in table)}")


if __name__ == "__main__":
    main()
