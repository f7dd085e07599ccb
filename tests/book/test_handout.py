"""The handout edition (``make book-exercises``) holds no solution anywhere.

The text that only the solutions contain is read from the notebooks
(``solution_text.py``: the bodies of the ``{solution}`` directives, and the
prose, code and outputs between ``{solution-start}`` and ``{solution-end}``),
so the test follows every new or edited solution.  Then

* control: the book with the solutions (``make book``, ``book/_build/html``)
  shows at least ``MIN_FOUND`` of those phrases and code lines, and its search
  index has at least ``MIN_FOUND`` of the words that only solutions use; the
  ones it does not show (a phrase that renders differently) are not used;
* every file of the handout edition, whatever its kind (pages, ``_sources``
  copies, notebooks, the search index, scripts, images), contains none of
  those phrases and code lines; no notebook or notebook source is in it at all;
* its search index (``searchindex.js``) contains none of the solution-only
  words (stemmed as Sphinx stems them);
* and its pages still have every exercise (their labels' numbers), so the
  check is not passed by an empty build;
* printed (``make pdf``), a chapter has none of its solutions' text; printed
  as the instructor's key (``make pdf-key``), it has them and says so.

The handout is built here into a temporary folder, with the configuration
that ``make book-exercises`` uses (``book/_ext/exercises_config.py``), unless
``book/_build/exercises/html`` is newer than every source of the book.
Skipped without ``make book`` (``LVLIB_REQUIRE_BROWSER=1``: fails instead, as
the other book tests).
"""

from __future__ import annotations

import functools
import io
import json
import os
import re
import subprocess
import sys
import unicodedata
from pathlib import Path

import make_pdf  # book/_ext/make_pdf.py (on the path through conftest.py)
import pytest
import solution_text as st
from book_contract import BOOK, toc_pages
from pypdf import PdfReader

HTML = BOOK / "_build" / "html"
HANDOUT = BOOK / "_build" / "exercises" / "html"
REQUIRE = os.environ.get("LVLIB_REQUIRE_BROWSER", "") not in ("", "0")
JUPYTER_BOOK = Path(sys.executable).parent / "jupyter-book"
MIN_FOUND = 0.8  # of the solution-only phrases, lines and words, in the full build

NOTEBOOKS = [BOOK / f"{p}.ipynb" for p in toc_pages()]
NOTEBOOKS = [p for p in NOTEBOOKS if p.is_file()]


@functools.cache
def _elsewhere() -> str:
    """The book's text outside the solutions: its markdown pages,
    bibliography and configuration, and every notebook's text outside its
    solutions (a phrase found there is not solution-only)."""
    files = [*BOOK.glob("*.md"), BOOK / "references.bib", BOOK / "_config.yml"]
    texts = [f.read_text(encoding="utf-8") for f in files]
    texts += ["\n".join(st.split_notebook(st.load(p)).rest) for p in NOTEBOOKS]
    return st.normalise("\n".join(texts))


@pytest.fixture(scope="module")
def solutions() -> dict[str, list[str]]:
    """Solution-only phrases and code lines per notebook, and the stems."""
    elsewhere = _elsewhere()
    found = {}
    for path in NOTEBOOKS:
        nb = st.load(path)
        found[path.stem] = st.solution_phrases(nb, elsewhere) + st.solution_code_lines(
            nb, elsewhere
        )
    return found


@pytest.fixture(scope="module")
def stems() -> set[str]:
    return st.solution_stems([st.load(p) for p in NOTEBOOKS], _elsewhere())


def _sources_mtime() -> float:
    files = [p for p in BOOK.rglob("*") if "_build" not in p.parts and p.is_file()]
    return max(p.stat().st_mtime for p in files)


def _oldest(folder: Path) -> float:
    return min(p.stat().st_mtime for p in folder.rglob("*.html"))


@pytest.fixture(scope="module")
def handout(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The built handout edition: make book-exercises' folder if it is
    current, else a fresh build with the same configuration."""
    if HANDOUT.is_dir() and any(HANDOUT.glob("*.html")):
        if _oldest(HANDOUT) > _sources_mtime():
            return HANDOUT
    root = tmp_path_factory.mktemp("handout")
    config = root / "_config.yml"
    subprocess.run(
        [sys.executable, str(BOOK / "_ext" / "exercises_config.py"), str(config)],
        check=True,
    )
    cmd = [str(JUPYTER_BOOK), "build", str(BOOK), "--builder", "html", "--all"]
    cmd += ["--warningiserror", "--config", str(config), "--path-output", str(root)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return root / "_build" / "html"


@pytest.fixture(scope="module")
def full_pages() -> dict[str, str]:
    if not (HTML / "index.html").is_file():
        if REQUIRE:
            pytest.fail(f"no built book at {HTML} (LVLIB_REQUIRE_BROWSER is set)")
        pytest.skip(f"no built book at {HTML}: run make book first")
    return {
        p.stem: st.page_text(p.read_text(encoding="utf-8")) for p in HTML.glob("*.html")
    }


# files that hold no text (images, fonts); a leaked figure of a solution would
# be an image no page uses, which test_handout_images_are_used catches
BINARY = {".png", ".jpg", ".jpeg", ".gif", ".ico", ".woff", ".woff2", ".ttf", ".eot"}


def _file_text(path: Path) -> str:
    """Any file as normalised text: a page without its tags, a notebook or
    JSON file as the strings it holds, anything else decoded as it is."""
    if path.suffix.lower() in BINARY:
        return ""
    raw = path.read_bytes().decode("utf-8", errors="ignore")
    if path.suffix in (".html", ".htm"):
        return st.page_text(raw) + " " + st.normalise(raw)
    if path.suffix in (".ipynb", ".json"):
        try:
            strings: list[str] = []

            def walk(node: object) -> None:
                if isinstance(node, str):
                    strings.append(node)
                elif isinstance(node, dict):
                    for v in node.values():
                        walk(v)
                elif isinstance(node, list):
                    for v in node:
                        walk(v)

            walk(json.loads(raw))
            return st.normalise("".join(strings)) + " " + st.normalise(raw)
        except ValueError:
            pass
    return st.normalise(raw)


def _index_terms(folder: Path) -> set[str]:
    text = (folder / "searchindex.js").read_text(encoding="utf-8")
    index = json.loads(text[text.index("(") + 1 : text.rindex(")")])
    return set(index["terms"])


def _visible(solutions: dict[str, list[str]], pages: dict[str, str]) -> list[str]:
    """The solution-only strings that the full build shows on their page."""
    return [s for page, found in solutions.items() for s in found if s in pages[page]]


def test_full_build_shows_the_solutions(
    solutions: dict[str, list[str]], full_pages: dict[str, str], stems: set[str]
) -> None:
    """Control: the strings searched for are what the solutions render to."""
    total = sum(len(v) for v in solutions.values())
    shown = _visible(solutions, full_pages)
    assert total >= 100, f"only {total} solution-only strings: extraction broken?"
    missing = [s for v in solutions.values() for s in v if s not in shown]
    assert len(shown) >= MIN_FOUND * total, (
        f"{len(shown)} of {total} solution strings found in the full build; "
        f"missing, e.g.: {missing[:5]}"
    )
    terms = _index_terms(HTML)
    assert len(stems) >= 10
    assert len(stems & terms) >= MIN_FOUND * len(stems), sorted(stems - terms)


def test_no_solution_in_any_file_of_the_handout(
    solutions: dict[str, list[str]], full_pages: dict[str, str], handout: Path
) -> None:
    wanted = _visible(solutions, full_pages)
    words = {s: set(re.findall(r"\w+", s)) for s in wanted}
    leaks = []
    for path in sorted(p for p in handout.rglob("*") if p.is_file()):
        text = _file_text(path)
        present = set(re.findall(r"\w+", text))
        for s in wanted:
            if words[s] <= present and s in text:
                leaks.append(f"{path.relative_to(handout)}: {s[:70]!r}")
    assert not leaks, f"{len(leaks)} solution strings in the handout:\n" + "\n".join(
        leaks[:20]
    )


def test_handout_has_no_notebook_sources(handout: Path) -> None:
    copies = [
        p.relative_to(handout)
        for p in handout.rglob("*")
        if p.suffix == ".ipynb" or "_sources" in p.parts
    ]
    assert not copies, f"notebook or page sources in the handout: {copies[:5]}"
    pages = "".join(p.read_text(encoding="utf-8") for p in handout.glob("*.html"))
    assert "download-notebook-button" not in pages
    assert "download-source-button" not in pages


def test_handout_search_index_has_no_solution_word(
    stems: set[str], handout: Path
) -> None:
    leaked = stems & _index_terms(handout)
    assert not leaked, f"solution-only words in the handout's search index: {leaked}"


def test_handout_keeps_every_exercise(handout: Path) -> None:
    """Every exercise label of the notebooks is on its handout page."""
    for path in NOTEBOOKS:
        labels = re.findall(r":label:\s*(ex-[\w-]+)", path.read_text(encoding="utf-8"))
        page = (handout / f"{path.stem}.html").read_text(encoding="utf-8")
        missing = [label for label in labels if f'id="{label}"' not in page]
        assert not missing, f"{path.stem}: exercises not in the handout: {missing}"
        assert "Solution to Exercise" not in page, f"{path.stem}: a solution title"


def test_handout_images_are_used(handout: Path) -> None:
    """Every image of ``_images`` is shown on some page of the handout, so no
    figure drawn in a solution is left in the folder."""
    pages = "".join(p.read_text(encoding="utf-8") for p in handout.glob("*.html"))
    images = sorted((handout / "_images").glob("*"))
    unused = [p.name for p in images if f"_images/{p.name}" not in pages]
    assert not unused, f"images no handout page shows: {unused}"


# ------------------------------------------------------- the PDFs: handout, key


def _flat(text: str) -> str:
    """Text without whitespace or ligatures (PDF text re-flows lines, and the
    fonts print "fi", "ffi" as one glyph)."""
    return re.sub(r"\s+", "", unicodedata.normalize("NFKC", st.normalise(text)))


def _need_browser() -> None:
    exe = make_pdf.find_chromium()
    if not (Path(exe).is_file() and os.access(exe, os.X_OK)):
        if REQUIRE:
            pytest.fail(f"no browser at {exe} (LVLIB_REQUIRE_BROWSER is set)")
        pytest.skip(f"no browser at {exe} (apt-get install chromium)")


@pytest.mark.parametrize("page", ["07_verification"])
def test_key_prints_the_solutions_and_the_handout_pdf_does_not(
    page: str, solutions: dict[str, list[str]], full_pages: dict[str, str]
) -> None:
    """One chapter printed as ``make pdf`` prints it and as ``make pdf-key``
    does: the key has the chapter's solution text and its banner, the
    ordinary PDF has neither, and both have the exercises."""
    _need_browser()
    wanted = _visible({page: solutions[page]}, full_pages)
    assert len(wanted) >= 10
    texts = {}
    with make_pdf.serve(HTML) as site, make_pdf.chromium() as tab:
        for key in (False, True):
            _, data = make_pdf.print_page(tab, f"{site}/{page}.html", key=key)
            reader = PdfReader(io.BytesIO(data))
            texts[key] = _flat(" ".join(p.extract_text() for p in reader.pages))
    in_key = [s for s in wanted if _flat(s) in texts[True]]
    in_plain = [s for s in wanted if _flat(s) in texts[False]]
    assert len(in_key) >= MIN_FOUND * len(wanted), (
        f"{len(in_key)} of {len(wanted)} solution strings in the key; missing: "
        f"{[s for s in wanted if s not in in_key][:5]}"
    )
    assert not in_plain, f"solution text in the ordinary PDF: {in_plain[:5]}"
    assert _flat(make_pdf.KEY_BANNER) in texts[True]
    assert _flat(make_pdf.KEY_BANNER) not in texts[False]
    for text in texts.values():
        assert _flat("Exercise") in text and _flat("Solution to Exercise") in text


# a glue key as the prose quotes it: {glue:text}`key:.2f`, {glue}`key`
GLUE_KEY = re.compile(r"\{glue(?::\w+)?\}`([\w-]+)")
# cells whose code no edition shows (their outputs, a glue, show nothing either)
UNSHOWN_CODE = {"remove-cell", "remove-input"}


def _solution_only_keys(nb: dict, elsewhere: str) -> set[str]:
    split = st.split_notebook(nb)
    used = set(GLUE_KEY.findall("\n".join(split.solution_prose)))
    return (
        used
        - set(GLUE_KEY.findall("\n".join(split.rest)))
        - set(re.findall(r"\.ipynb::([\w-]+)", elsewhere))
    )


def _shown_code_cells(nb: dict):
    """(index, source) of the code cells whose code a page shows, folded or
    not (``hide-input`` is only folded), outside gated solutions."""
    gated = False
    for i, cell in enumerate(nb.get("cells", [])):
        text = "".join(cell.get("source", ""))
        if cell.get("cell_type") == "markdown":
            for line in text.splitlines():
                m = st.OPEN.match(line.strip())
                if m and m["name"] in ("solution-start", "solution-end"):
                    gated = m["name"] == "solution-start"
            continue
        tags = set(cell.get("metadata", {}).get("tags", []))
        if not gated and not tags & UNSHOWN_CODE:
            yield i, text


def test_no_solution_number_is_computed_in_shown_code() -> None:
    """A number that only a solution quotes (a glue key used in no other prose)
    is computed in a cell whose code no edition shows (``remove-cell``, or
    ``remove-input`` for a pure glue), or inside a gated solution.  Folded
    code (``hide-input``) is on the handout's page: a student who opens it
    reads the formula of the answer.  Only keys written as literals
    (``glue("key", ...)``) are found.  Needs no build."""
    elsewhere = "".join(p.read_text(encoding="utf-8") for p in BOOK.glob("*.md"))
    leaks = []
    checked = 0
    for path in NOTEBOOKS:
        nb = json.loads(path.read_text(encoding="utf-8"))
        keys = _solution_only_keys(nb, elsewhere)
        checked += len(keys)
        for i, text in _shown_code_cells(nb):
            found = sorted(k for k in keys if f'"{k}"' in text)
            if found:
                leaks.append(f"{path.name}, cell {i}: {', '.join(found)}")
    assert checked >= 20, f"only {checked} solution-only glue keys: extraction broken?"
    assert not leaks, "solution numbers computed in shown code:\n" + "\n".join(leaks)
