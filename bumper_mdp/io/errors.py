"""Errors raised on bad input, each naming the field and the offending value."""

from typing import Any, Iterable, Optional


class InputError(ValueError):
    """Bad input: a file, a message or an argument that does not fit."""

    def __init__(self, field: str, value: Any, reason: str) -> None:
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f'{field}: {reason} (got {shown(value)})')


def shown(value: Any, limit: int = 120) -> str:
    """``repr(value)`` cut to ``limit`` characters: a hostile value never floods a log."""
    try:
        text = repr(value)
    except Exception:  # noqa: B902 - e.g. an int too long for repr
        text = f'<{type(value).__name__}>'
    return text if len(text) <= limit else f'{text[:limit]}... ({len(text)} chars)'


def printable(text: Any) -> str:
    r"""
    ``text`` with every control or format character escaped (``\x1b``, ``\u200b``).

    What a terminal shows must never be able to drive it: an escape sequence in a
    name heard on the network could move the cursor, clear the screen and write a
    line of its own. A NUL, a newline or a lone surrogate is escaped alike.
    """
    line = str(text)
    if line.isprintable():
        return line
    return ''.join(c if c.isprintable() else
                   f'\\x{ord(c):02x}' if ord(c) < 0x100 else f'\\u{ord(c):04x}'
                   if ord(c) < 0x10000 else f'\\U{ord(c):08x}' for c in line)


def loggable(text: Any, limit: int = 300) -> str:
    """
    ``text`` as a log line can always take it: cut, and control characters escaped.

    A lone surrogate (U+D800 alone, as JSON may hold) is a valid Python string but
    no valid UTF-8, and rclpy's logging raises on it; like an escape sequence or a
    NUL (which would cut the line), it is written escaped (:func:`printable`).
    """
    line = str(text)
    line = line if len(line) <= limit else f'{line[:limit]}... ({len(line)} chars)'
    return printable(line)


def bytes_over(text: str, limit: int) -> Optional[int]:
    """
    Return the size of ``text`` in UTF-8 bytes if it is over ``limit``, else None.

    Cheap for the common case: n characters are at most 4n bytes, so a short text is
    not encoded. A lone surrogate counts 3 bytes, as it is written (surrogatepass).
    """
    if 4 * len(text) <= limit:
        return None
    size = len(text.encode('utf-8', 'surrogatepass'))
    return size if size > limit else None


class ModelError(InputError):
    """A model file or model arrays that are not a valid controlled Markov chain."""


class MultichainError(ValueError):
    """A strategy whose chain has several closed classes: no unique stationary law."""

    def __init__(self, strategy: Iterable[int], classes: Iterable[Iterable[int]]) -> None:
        self.strategy = tuple(int(k) for k in strategy)
        self.classes = [sorted(int(s) for s in c) for c in classes]
        shown = '; '.join('{' + ', '.join(str(s + 1) for s in c) + '}'
                          for c in self.classes)
        super().__init__(
            f'strategy {tuple(k + 1 for k in self.strategy)} has {len(self.classes)} '
            f'closed classes of states ({shown}): its stationary distribution is not '
            'unique, so its mean payoff depends on the start state')
