"""Strict reading of a vehicle's files: regular files inside the folder, CSV
tables with units in their headers, numbers from TOML.

CSV files are read strictly: lines end at ``\n``, ``\r\n`` or ``\r`` only
(a form feed, NEL or U+2028 inside a label is part of the label); a quoted
field must close on its own line; a line holds at most 100,000 characters and
a field at most 1,000.  A line whose first non-blank character is ``#`` is a
comment, anywhere in the file (for provenance notes, or to comment out a row).
So that a label starting with ``#`` can never make a row vanish as a comment,
a ``label`` column must not be the first column.

Each vehicle file must be a regular file inside the folder: a directory, FIFO,
device, dangling symbolic link, symbolic-link loop, or a symbolic link that
leads outside the vehicle folder is an error naming the file (a FIFO is never
opened for blocking reads).  Error messages quote values as typed in the file,
cut to about 40 characters.

A number is a plain decimal numeral of ASCII digits (:func:`parse_number`):
an optional sign, digits with an optional decimal point (``2.5``, ``.004``,
``0.``) and an optional exponent (``7.E7``, ``1e-3``).  Python's ``float``
would also take digit-group underscores (``1_5`` for 15, perhaps a typo for
1.5) and non-ASCII digits (full-width or Arabic-Indic digits); they are refused.
"""

from __future__ import annotations

import csv
import errno
import math
import os
import re
import stat
from pathlib import Path

import numpy as np

from ..errors import VehicleDataError
from ..model.messages import SIGN_RULES, cut, quote
from .units import REQUIRED, UNITS

MAX_LINE = 100_000  # characters in one CSV line (below csv's own field limit)
MAX_FIELD = 1_000  # characters in one CSV field (a label, a number)
MAX_FILE = 256 * 2**20  # bytes in one vehicle file (p = 10^6 stations is ~50 MB)
_LINE_BREAK = re.compile(r"\r\n|\r|\n")  # not str.splitlines: see the docstring
# a plain decimal numeral, ASCII digits only ([0-9], not \d, which is Unicode)
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
# the non-finite words float() reads; callers refuse or keep them as before
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def parse_number(text: str) -> float:
    """A number from a plain decimal numeral, strictly.

    Parameters
    ----------
    text : str
        The numeral, without surrounding blanks: ``[+-]digits[.digits]``
        (or ``.digits``, or ``digits.``) and an optional exponent
        ``(e|E)[+-]digits``, ASCII digits only.  The words ``nan``, ``inf``
        and ``infinity`` (any case, with a sign) are read as ``float`` reads
        them, so that each caller keeps its own rule for non-finite values.

    Returns
    -------
    float
        The value (dimensionless: the caller knows its unit).

    Raises
    ------
    ValueError
        For anything else: digit-group underscores, non-ASCII digits,
        hexadecimal, decimal commas, blanks.
    """
    if _DECIMAL.fullmatch(text) or _NON_FINITE.fullmatch(text):
        return float(text)
    raise ValueError(f"not a plain decimal numeral: {text!r}")


def os_reason(e: OSError) -> str:
    """Why an OS call failed, in words (no errno numbers, no path echoed)."""
    if isinstance(e, PermissionError):
        return "permission denied"
    if e.errno == errno.ELOOP:
        return "a symbolic-link loop"
    return e.strerror or type(e).__name__


def read_text(path: Path, required: bool = True) -> str | None:
    """The text of one vehicle file, or None for a missing optional file.

    Only a regular file inside the vehicle folder is read: anything else that
    exists under the name is an error naming it, never "no file".  The file
    is opened without blocking and its type checked on the open descriptor, so
    a FIFO cannot hang the loader.
    """
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        if required:
            raise VehicleDataError(f"{path}: file not found") from None
        return None
    except PermissionError:  # lstat needs only search permission on the folder
        raise VehicleDataError(
            f"{path}: cannot access (permission denied: the folder is not searchable)"
        ) from None
    except OSError as e:
        raise VehicleDataError(f"{path}: cannot access ({os_reason(e)})") from None
    if stat.S_ISLNK(st.st_mode):
        try:
            target = Path(os.path.realpath(path, strict=True))
        except FileNotFoundError:
            raise VehicleDataError(
                f"{path}: a dangling symbolic link (its target does not exist)"
            ) from None
        except OSError as e:
            raise VehicleDataError(f"{path}: cannot open ({os_reason(e)})") from None
        if not target.is_relative_to(os.path.realpath(path.parent)):
            raise VehicleDataError(
                f"{path}: a symbolic link to a file outside the vehicle folder "
                "(refused; copy the file into the folder)"
            )
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        raise VehicleDataError(f"{path}: cannot open ({os_reason(e)})") from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            raise VehicleDataError(f"{path}: is a directory, not a file")
        if not stat.S_ISREG(mode):
            raise VehicleDataError(
                f"{path}: not a regular file (a FIFO, socket or device)"
            )
        size = os.fstat(fd).st_size
        if size > MAX_FILE:
            raise VehicleDataError(
                f"{path}: the file has {size} bytes (at most {MAX_FILE})"
            )
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read()
    except OSError as e:
        raise VehicleDataError(f"{path}: cannot read ({os_reason(e)})") from None
    finally:
        os.close(fd)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise VehicleDataError(
            f"{path}: not UTF-8 text ({e.reason} at byte {e.start})"
        ) from None


def csv_rows(text: str, path: Path) -> list[list[str]]:
    """Header and data rows of a CSV text, comment and blank lines dropped.

    Each line is parsed on its own and strictly: a quote left open is an
    error with its row, never a field that swallows the following rows.
    """
    rows: list[list[str]] = []
    for line in _LINE_BREAK.split(text):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        where = f"{path}, row {len(rows)}" if rows else f"{path}, header row"
        if len(line) > MAX_LINE:
            raise VehicleDataError(
                f"{where}: the line has {len(line)} characters (at most {MAX_LINE})"
            )
        try:
            parsed = list(csv.reader([line], strict=True))
        except csv.Error as e:
            raise VehicleDataError(
                f"{where}: malformed CSV ({e}; a quoted field must be closed "
                "on its own line)"
            ) from None
        fields = parsed[0] if parsed else []
        for f in fields:
            if len(f) > MAX_FIELD:
                raise VehicleDataError(
                    f"{where}: a field has {len(f)} characters (at most "
                    f"{MAX_FIELD}): {quote(f)}"
                )
        rows.append(fields)
    return rows


#: The files of one lumped vehicle folder (a column in the wrong one is named).
_LUMPED_FILES = ("stations.csv", "stiffness.csv", "joints.csv")


def _header_hint(header: str, fname: str) -> str:
    """What an unknown header of ``fname`` should have been, in words.

    A header naming a known quantity without its unit (``kga``) or with an
    unknown one (``kga_kN``) gets that quantity's headers; a header of another
    file of the same kind of folder gets that file; else every header of the
    file is listed.
    """
    units = UNITS[fname]
    known = {q for q, factor in units.values() if factor is not None}
    matches = [q for q in known if header == q or header.startswith(q + "_")]
    if matches:
        q = max(matches, key=len)
        names = [h for h, (qq, _) in units.items() if qq == q]
        return (
            f"the unit is part of the header: {q} is given as one of {', '.join(names)}"
        )
    if fname in _LUMPED_FILES:
        for other in _LUMPED_FILES:
            if other != fname and header in UNITS[other]:
                return f"{header} is a column of {other}, not of {fname}"
    if fname == "properties.csv" and header.startswith("pitch_inertia"):
        return (
            "a distributed vehicle gives its pitch inertia per unit length, "
            "rho I: rotary_inertia_kg_m or rotary_inertia_lbs2"
        )
    return f"expected one of {', '.join(units)}"


def read_csv(path: Path, required: bool = True) -> dict[str, np.ndarray] | None:
    """Read one of the CSV tables, converting to SI.

    Returns a dict quantity -> array, or None for a missing optional file.
    The key ``"_headers"`` maps quantity -> header and ``"_typed"`` quantity
    -> (header, the stripped strings as typed), for messages.
    """
    fname = path.name
    text = read_text(path, required)
    if text is None:
        return None
    units = UNITS[fname]
    rows = csv_rows(text, path)
    if not rows:
        raise VehicleDataError(f"{path}: no header row")
    header = [h.strip() for h in rows[0]]
    quantities: dict[str, tuple[int, str, float]] = {}
    for j, h in enumerate(header):
        if h not in units:
            raise VehicleDataError(
                f"{path}, column {quote(h)}: unknown header; {_header_hint(h, fname)}"
            )
        q, factor = units[h]
        if q in quantities:
            raise VehicleDataError(
                f"{path}, column {h}: {q} is given twice ({quantities[q][1]} and {h})"
            )
        quantities[q] = (j, h, factor)
    if header and header[0] == "label":
        raise VehicleDataError(
            f"{path}, column label: the label column must not come first (a row "
            "whose label starts with '#' would be read as a comment); move it "
            "after the numbers"
        )
    for q in REQUIRED[fname]:
        if q not in quantities:
            names = [h for h, (qq, _) in units.items() if qq == q]
            raise VehicleDataError(
                f"{path}: missing column {q} (one of {', '.join(names)})"
            )
    data = rows[1:]
    if not data:
        raise VehicleDataError(f"{path}: no data rows")
    out: dict[str, np.ndarray] = {}
    for i, row in enumerate(data):
        if len(row) != len(header):
            raise VehicleDataError(
                f"{path}, row {i + 1}: {len(row)} fields, header has {len(header)}"
            )
    for q, (j, h, factor) in quantities.items():
        if factor is None:
            out[q] = tuple(row[j].strip() for row in data)
            continue
        vals = np.empty(len(data))
        for i, row in enumerate(data):
            s = row[j].strip()
            try:
                val = parse_number(s)
            except ValueError:
                raise VehicleDataError(
                    f"{path}, row {i + 1}, column {h}: {quote(s)} is not a number"
                ) from None
            if not math.isfinite(val):
                raise VehicleDataError(
                    f"{path}, row {i + 1}, column {h}: {quote(s)} is not a finite "
                    "number"
                )
            rule = SIGN_RULES.get(q)
            if rule is not None and not rule[0](val):
                raise VehicleDataError(
                    f"{path}, row {i + 1}, column {h}: {rule[1]} (got {cut(s)})"
                )
            vals[i] = val * factor
            if not math.isfinite(vals[i]) or (vals[i] == 0) != (val == 0):
                raise VehicleDataError(
                    f"{path}, row {i + 1}, column {h}: {cut(s)} is out of the "
                    "double-precision range once converted to SI"
                )
        out[q] = vals
    out["_headers"] = {q: h for q, (_, h, _) in quantities.items()}  # type: ignore[assignment]
    out["_typed"] = {  # type: ignore[assignment]
        q: (h, tuple(row[j].strip() for row in data))
        for q, (j, h, _) in quantities.items()
    }
    return out


def number(table: dict, key: str, where: str) -> float | None:
    if key not in table:
        return None
    val = table[key]
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise VehicleDataError(f"{where}: {key} must be a number (got {quote(val)})")
    try:
        return float(val)
    except OverflowError:
        raise VehicleDataError(
            f"{where}: {key} is too large for double precision (got {quote(val)})"
        ) from None
