"""Text from the bus in the journal: one line per record, never a forged one.

A child's words, a reason in an emergency stop, a key or an error's detail can
hold a newline, a carriage return, an ANSI escape or a bidirectional override;
written as they are, they would start a fake journal line or hide one. Every
log line goes through :class:`OneLineFormatter` (``setup_logging`` installs it),
which escapes them with :func:`loggable`; code that builds a line of its own
from bus text calls :func:`loggable` itself.
"""

from __future__ import annotations

import logging
import re
import traceback

#: Control characters (C0, DEL, C1), line and paragraph separators, zero-width and bidi controls.
_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u200b-\u200f\u202a-\u202e\u2060-\u2069\ufeff]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(match: re.Match[str]) -> str:
    char = match.group(0)
    return _NAMED.get(char) or (f"\\x{ord(char):02x}" if ord(char) < 0x100 else f"\\u{ord(char):04x}")


def loggable(text: object, max_chars: int | None = None) -> str:
    """``text`` on one line with every control character escaped (``\\n``, ``\\x1b``, ``\\u202e``), cut to ``max_chars``."""
    value = str(text)
    if max_chars is not None and len(value) > max_chars:
        value = value[:max_chars] + "..."
    return _UNSAFE.sub(_escape, value)


class OneLineFormatter(logging.Formatter):
    """A formatter whose message part is always one line: its arguments (bus text) escaped.

    The traceback of ``log.exception`` still follows on its own lines (our
    code's frames), but each exception's own message, which may quote bus
    text, is escaped onto one line.
    """

    def formatMessage(self, record: logging.LogRecord) -> str:  # noqa: N802 - logging's name
        record.message = loggable(record.message)
        return super().formatMessage(record)

    def formatException(self, ei) -> str:  # noqa: ANN001, N802 - logging's name and exc_info triple
        if ei[1] is None:
            return super().formatException(ei)
        return "".join(_traceback(traceback.TracebackException(ei[0], ei[1], ei[2]))).rstrip("\n")


def _traceback(te: traceback.TracebackException) -> list[str]:
    """``te`` formatted as Python does, chained causes first, with every exception message on one line."""
    lines: list[str] = []
    if te.__cause__ is not None:
        lines += [*_traceback(te.__cause__), "\nThe above exception was the direct cause of the following exception:\n\n"]
    elif te.__context__ is not None and not te.__suppress_context__:
        lines += [*_traceback(te.__context__), "\nDuring handling of the above exception, another exception occurred:\n\n"]
    if te.stack:
        lines += ["Traceback (most recent call last):\n", *te.stack.format()]
    lines.append(loggable("".join(te.format_exception_only()).rstrip("\n")) + "\n")
    return lines
