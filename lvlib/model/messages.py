"""How error messages quote a vehicle's data: as typed in its file.

While a folder is loaded (:mod:`lvlib.io`), :data:`TYPED` holds, per file and
quantity, the header and the strings as typed, so that the model's validation
(:mod:`lvlib.model`) quotes a bad value in the user's own unit and spelling;
for a vehicle built in code it quotes the exact SI value.
"""

from __future__ import annotations

import reprlib
from contextvars import ContextVar

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = _SHORT.maxlong = 40
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxtuple, _SHORT.maxdict = 2, 4, 4, 4


def quote(obj: object) -> str:
    """``repr(obj)`` cut to about 40 characters, for error messages."""
    try:
        return _SHORT.repr(obj)
    except (ValueError, RecursionError):  # e.g. an int with too many digits
        return f"<a very long {type(obj).__name__}>"


def cut(text: str) -> str:
    """Text typed by the user, cut to about 40 characters, for messages."""
    return text if len(text) <= 40 else text[:37] + "..."


def fmt(value: float) -> str:
    """A number in a message: the shortest text that reads back to it."""
    s = repr(float(value))
    return s[:-2] if s.endswith(".0") else s


# While load_vehicle builds a Vehicle: file name -> quantity -> (header, the
# strings as typed), so that _validate quotes values in the user's own unit.
TYPED: ContextVar[dict | None] = ContextVar("TYPED", default=None)


def as_typed(fname: str, q: str, i: int, value: float) -> str:
    """Value i of quantity q as typed in fname while a folder is being loaded
    (else, for a vehicle built in code, the exact SI value)."""
    typed = TYPED.get() or {}
    strings = typed.get(fname, {}).get(q, (None, None))[1]
    return fmt(value) if strings is None else cut(strings[i])


def typed_position(fname: str, i: int, value: float, q: str = "x") -> str:
    """Position i of column q (x, x_aft, x_fwd) as typed, with its unit:
    '50 in', '22.8000001 m'."""
    typed = TYPED.get() or {}
    header = typed.get(fname, {}).get(q, (f"{q}_m",))[0]
    return f"{as_typed(fname, q, i, value)} {header.rsplit('_', 1)[1]}"
