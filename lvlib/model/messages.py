"""How error messages quote a vehicle's data: as typed in its file; the sign
rules of the data.

While a folder is loaded (:mod:`lvlib.io`), :data:`TYPED` holds, per file and
quantity, the header and the strings as typed, so that the model's validation
(:mod:`lvlib.model`) quotes a bad value in the user's own unit and spelling;
for a vehicle built in code it quotes the exact SI value.

:data:`SIGN_RULES` is the one table of the sign rules (mass > 0, EI > 0,
kappa >= 0, ...): the tables' reader checks them on the file's own values
(:mod:`lvlib.io.tables`), the lumped and distributed vehicles on their SI
arrays (:mod:`lvlib.model.vehicle`, :mod:`lvlib.model.distributed`).
"""

from __future__ import annotations

import reprlib
from collections.abc import Callable
from contextvars import ContextVar
from typing import NamedTuple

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


class SignRule(NamedTuple):
    """The sign rule of one quantity.

    Attributes
    ----------
    test : callable
        True where a value (a float, or elementwise an array) keeps the rule.
    message : str
        What the tables' reader says of a value that breaks it
        ("mass must be > 0").
    relation : str
        The rule itself, "> 0" or ">= 0", as the models' messages quote it.
    """

    test: Callable
    message: str
    relation: str


def _rule(noun: str, relation: str) -> SignRule:
    test = (lambda v: v > 0) if relation == "> 0" else (lambda v: v >= 0)
    return SignRule(test, f"{noun} must be {relation}", relation)


# Sign rules, by quantity (the names of lvlib.io.units.UNITS).  The reader
# checks them on the file's own values, so that the message quotes the
# number as typed; the same rules hold in SI, and the vehicles check them
# again for vehicles built in code.
SIGN_RULES: dict[str, SignRule] = {
    "mass": _rule("mass", "> 0"),
    "ei": _rule("EI", "> 0"),
    "kappa": _rule("kappa", ">= 0"),
    "cd_s": _rule("C_D S", ">= 0"),
    "diameter": _rule("the diameter", ">= 0"),
    "mass_per_length": _rule("the mass per length", ">= 0"),
    "dcd_s_dx": _rule("dC_D S/dx", ">= 0"),
    "k1": _rule("K1", ">= 0"),
    "k2": _rule("K2", "> 0"),
    "kga": _rule("kappa G A", "> 0"),
    "pitch_inertia": _rule("the pitch inertia", ">= 0"),
    "rotary_inertia": _rule("the rotary inertia rho I", ">= 0"),
}


def rename_columns(message: str, headers: dict[str, dict]) -> str:
    """``message`` with each "column q:" of a file it names (by file name) read
    "column h:", h the header as typed in that file (``headers``: file name ->
    quantity -> header, as :func:`lvlib.io.load_vehicle` keeps them)."""
    for fname, hdr in headers.items():
        if fname in message:
            for q, h in hdr.items():
                message = message.replace(f"column {q}:", f"column {h}:")
    return message
