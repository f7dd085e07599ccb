"""The book's figure helpers keep its conventions (lvlib.plotting, lvlib.diagrams).

* ``book_style`` sets PNG figures to at least 150 dpi;
* ``plot_modes`` draws modes that differ in line style and marker, not only
  in colour (issue 8: Figures 5 to 7 could not be read in grey);
* every figure of the book's notebooks is drawn for a phone too: at most
  4.6 in wide, no text below 11 pt, a PNG at most 712 px wide (the browser
  test measures the same figures in Chromium at 390 px);
* the three diagrams mark every symbol the chapters use, and their arrows
  point the way the book's sign conventions say (method.md): loads F and
  deflections y along +y, the lift q C_r alpha_r along -y, the inertia load
  m_r U gammadot along +y, flight toward +x, stations numbered from the tail;
  a positive bending moment at a joint turns the forward part up (the slope
  jump kappa_j M is positive), as y'' = M/EI says.
"""

from __future__ import annotations

import base64
import io
import json
import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from book_contract import BOOK, toc_pages  # noqa: E402
from matplotlib.text import Annotation  # noqa: E402
from PIL import Image  # noqa: E402

import lvlib  # noqa: E402
from lvlib import diagrams, plotting  # noqa: E402


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_book_style_sets_150_dpi() -> None:
    with matplotlib.rc_context():
        applied = plotting.book_style()
        assert matplotlib.rcParams["figure.dpi"] >= 150
        assert matplotlib.rcParams["savefig.dpi"] >= 150
        assert applied["font.size"] >= 11


def test_modes_differ_in_style_and_marker(ax) -> None:
    vehicle = lvlib.load_vehicle(lvlib.data_path("uniform_beam"))
    modes = lvlib.free_free_modes(vehicle, n_modes=3)
    lines = plotting.plot_modes(ax, modes)[1:]  # [0] is the zero line
    assert len(lines) == 3
    looks = {(line.get_linestyle(), line.get_marker()) for line in lines}
    assert len(looks) == 3, looks
    assert len({line.get_linestyle() for line in lines}) == 3
    assert len({line.get_marker() for line in lines}) == 3


def _texts(artists) -> list:
    return [a for a in artists if hasattr(a, "get_text") and a.get_text()]


def _arrows(artists) -> list[tuple[np.ndarray, np.ndarray, object]]:
    """(tail, head, colour) of every arrow (an empty-text Annotation)."""
    out = []
    for a in artists:
        if isinstance(a, Annotation) and not a.get_text():
            out.append(
                (np.asarray(a.xyann, float), np.asarray(a.xy, float), a.arrow_patch)
            )
    return out


def _arrow_near(artists, label: str) -> np.ndarray:
    """Direction (unit vector) of the arrow with an end nearest the label."""
    text = next(t for t in _texts(artists) if label in t.get_text())
    pos = np.asarray(text.get_position(), float)
    arrows = _arrows(artists)
    tail, head, _ = min(
        arrows, key=lambda a: min(np.hypot(*(a[0] - pos)), np.hypot(*(a[1] - pos)))
    )
    d = head - tail
    return d / np.hypot(*d)


SYMBOLS = {
    "draw_discrete_mass_system": [
        "$m_{r}$",
        "$m_{0}$",
        "$m_{p-1}$",
        "$F_r$",
        "$y_r$",
        "$x_r$",
        "$y_0$",
        r"$\theta_0$",
        "$+x$",
        "$+y$",
        "flight",
    ],
    "draw_joint": [
        r"$\kappa_j$",
        "$c_j$",
        r"\kappa_j\,M(c_j)",
        "$M(c_j) > 0$",
        "$F_n$",
        "aft side",
    ],
    "draw_element_forces": [
        r"\alpha_r",
        "$v/U$",
        "$v$",
        "$U$",
        "$(dy/dx)_r$",
        r"q\,C_r\,\alpha_r",
        r"m_r U\dot\gamma",
        r"\dot\gamma",
        "$m_r$",
        "reference axis",
    ],
}


@pytest.mark.parametrize("name", sorted(SYMBOLS))
def test_diagram_marks_every_symbol(name: str, ax) -> None:
    artists = getattr(diagrams, name)(ax)
    assert artists and all(a.axes is ax for a in artists if hasattr(a, "axes"))
    assert not ax.axison
    # a label broken over two lines still names its phrase
    text = " ".join(" ".join(t.get_text().split()) for t in _texts(artists))
    missing = [s for s in SYMBOLS[name] if s not in text]
    assert not missing, f"{name} lacks {missing}"


@pytest.mark.parametrize("name", sorted(SYMBOLS))
def test_diagram_text_is_at_least_11_pt(name: str, ax) -> None:
    """The browser test's phone check (figures drawn at 0.48 of their 150 dpi
    PNG width or more) gives 11 CSS px for 11 pt text: none may be smaller."""
    sizes = {
        t.get_text(): t.get_fontsize() for t in _texts(getattr(diagrams, name)(ax))
    }
    small = {k: v for k, v in sizes.items() if v < 11}
    assert not small, small


def test_discrete_mass_directions(ax) -> None:
    artists = diagrams.draw_discrete_mass_system(ax)
    up = _arrow_near(artists, "$F_r$")
    assert up[1] > 0.99, "F_r must point along +y"
    assert _arrow_near(artists, "flight")[0] > 0.99, "flight toward +x"
    stations = {
        t.get_text(): t.get_position()[0]
        for t in _texts(artists)
        if t.get_text() in ("0", "1", "2", "r", "p-1")
    }
    order = sorted(stations, key=stations.get)
    assert order == ["0", "1", "2", "r", "p-1"], "stations numbered from the tail"


def test_element_force_directions(ax) -> None:
    artists = diagrams.draw_element_forces(ax)
    assert _arrow_near(artists, "lift")[1] < -0.99, "lift along -y"
    assert _arrow_near(artists, "inertia")[1] > 0.99, "inertia load along +y"
    velocity = _arrow_near(artists, "velocity")
    assert velocity[0] > 0 and velocity[1] > 0, "v > 0 with a positive alpha_r"


def test_joint_slope_jump_has_the_sign_of_the_moment(ax) -> None:
    artists = diagrams.draw_joint(ax)
    assert _arrow_near(artists, "$F_n$")[1] > 0.99  # F_n > 0: M(c_j) > 0
    beams = [
        a
        for a in artists
        if hasattr(a, "get_linewidth")
        and getattr(a, "get_xydata", None) is not None
        and a.get_linewidth() >= 3
    ]
    (aft, fwd) = sorted(beams, key=lambda line: line.get_xydata()[0, 0])
    slope = [
        np.diff(b.get_xydata()[:, 1])[0] / np.diff(b.get_xydata()[:, 0])[0]
        for b in (aft, fwd)
    ]
    assert slope[1] > slope[0], "positive moment: the forward part turns up"


# ------------------------------------------------- the notebooks' figure cells

#: Widest figure PNG that a 390 px phone (342 px of column) shows at 0.48 of
#: its size or more, the browser test's MIN_FIGURE_SCALE_PHONE: 11 pt text at
#: 150 dpi (22.9 px) then stays at 11 CSS px or more.
MAX_PNG_WIDTH = 712
SMALL_FONT = re.compile(
    r"fontsize=(?:(\d+(?:\.\d+)?)\b|\"(xx-small|x-small|small)\")"
    r"|(?:labelsize|font\.size\"?\]?\s*[=:])\s*(\d+(?:\.\d+)?)"
)


def figure_cell_problems(cell: dict) -> list[str]:
    """Why a notebook cell's figure would not be legible on a phone."""
    source = "".join(cell.get("source", ""))
    problems = []
    for m in SMALL_FONT.finditer(source):
        size = m.group(1) or m.group(3)
        if m.group(2) or (size and float(size) < 11):
            problems.append(f"text below 11 pt: {m.group(0)}")
    for m in re.finditer(r"figsize=\((\d+(?:\.\d+)?),", source):
        if float(m.group(1)) > 4.6:
            problems.append(f"figure wider than 4.6 in: {m.group(0)}")
    for out in cell.get("outputs", []):
        png = out.get("data", {}).get("image/png")
        if png:
            width = Image.open(io.BytesIO(base64.b64decode(png))).size[0]
            if width > MAX_PNG_WIDTH:
                problems.append(f"PNG {width} px wide > {MAX_PNG_WIDTH}")
            image = cell.get("metadata", {}).get("mystnb", {}).get("image", {})
            if "compact-figure" not in str(image.get("classes", "")):
                problems.append("figure without the compact-figure class")
    return problems


def test_figure_cell_check_catches_a_desktop_figure() -> None:
    png = io.BytesIO()
    Image.new("RGB", (1000, 400), "white").save(png, format="PNG")
    cell = {
        "source": "fig, ax = plt.subplots(figsize=(8, 4))\nax.legend(fontsize=8)\n"
        'ax.set_title("t", fontsize="small")\nplt.rcParams["font.size"] = 10',
        "metadata": {"mystnb": {"image": {"alt": "a figure"}}},
        "outputs": [{"data": {"image/png": base64.b64encode(png.getvalue())}}],
    }
    problems = "\n".join(figure_cell_problems(cell))
    for expected in (
        "fontsize=8",
        'fontsize="small"',
        'font.size"] = 10',
        "figsize=(8,",
        "PNG 1000 px wide",
        "without the compact-figure class",
    ):
        assert expected in problems, (expected, problems)
    good = "fig, ax = plt.subplots(figsize=(4.6, 4))\nax.legend(fontsize=11)"
    assert not figure_cell_problems({"source": good})


@pytest.mark.parametrize(
    "page", [p for p in toc_pages() if (BOOK / f"{p}.ipynb").is_file()]
)
def test_notebook_figures_fit_a_phone(page: str) -> None:
    """Every figure cell of the book: 4.6 in wide at most, no text below
    11 pt, its stored PNG at most MAX_PNG_WIDTH px wide, and the
    compact-figure class that keeps it at its old size on a wide screen."""
    notebook = json.loads((BOOK / f"{page}.ipynb").read_text(encoding="utf-8"))
    problems = [
        f"cell {i}: {p}"
        for i, cell in enumerate(notebook["cells"])
        if cell["cell_type"] == "code"
        for p in figure_cell_problems(cell)
    ]
    sources = "".join(
        "".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code"
    )
    has_png = '"image/png"' in json.dumps(notebook["cells"])
    base = re.search(r"font\.size\"?\]?\s*[=:]\s*(\d+)", sources)
    if has_png and "book_style()" not in sources and not base:
        problems.append("matplotlib's base font (10 pt) left as it is: set font.size")
    assert not problems, "\n".join(problems)


# --------------------------------------------- figure data under nbval (issue 21)


def _curves(ax, y_scale: float = 1.0, log: bool = False) -> None:
    """A figure with a line, a scatter with sizes, a filled band and bars."""
    x = np.linspace(0.0, 10.0, 201)
    y = np.exp(-0.2 * x) * np.cos(x) * y_scale
    if log:
        ax.semilogy(x, np.exp(x) * y_scale, label="growth")
    else:
        ax.plot(x, y, label="decay")
    ax.scatter(x[::20], np.abs(y[::20]) + 1, s=10 + 40 * x[::20] / 10)
    ax.fill_between(x, 0, np.abs(y) * 0.5 + 0.1)
    ax.bar([1.0, 2.0], [0.3, 0.6], width=0.4)


def _digest(draw) -> str:
    fig, ax = plt.subplots()
    try:
        draw(ax)
        return plotting.figure_digest(fig)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("log", [False, True])
def test_figure_digest_ignores_round_off(log: bool) -> None:
    """Every data value scaled by 1 + 1e-12 (round-off far above what the
    solvers' results differ by between machines): the same digest, the same
    text, line by line."""
    base = _digest(lambda ax: _curves(ax, log=log))
    same = _digest(lambda ax: _curves(ax, y_scale=1 + 1e-12, log=log))
    assert base == same
    assert base.count("\n") >= 5  # figure, axes, line, scatter, band, 2 bars


@pytest.mark.parametrize("log", [False, True])
def test_figure_digest_sees_a_changed_curve(log: bool) -> None:
    """One point of one curve moved by 1e-3 of the axis span (a pixel and a
    half at most on a 4.6 in figure, and nearly invisible on it) changes the
    digest, and only the line of that curve."""

    def moved(ax) -> None:
        _curves(ax, log=log)
        line = ax.get_lines()[0]
        y = line.get_ydata().copy()
        lo, hi = ax.get_ylim()
        if log:
            y[100] *= (hi / lo) ** 1e-3
        else:
            y[100] += 1e-3 * (hi - lo)
        line.set_ydata(y)

    base = _digest(lambda ax: _curves(ax, log=log)).splitlines()
    changed = _digest(moved).splitlines()
    assert len(base) == len(changed)
    differ = [k for k, (a, b) in enumerate(zip(base, changed, strict=True)) if a != b]
    assert differ == [2], (base, changed)  # line 2: the first curve


def test_figure_digest_at_a_coarser_resolution() -> None:
    """resolution=1e-2 (book chapter 3's convergence plot, whose finest
    points carry round-off of a few tenths of a percent): a point of a
    log-log curve moved by 1e-3 decade keeps the digest; moved by 5e-2 of the
    span it changes it; a resolution outside (0, 1) is refused."""

    def draw(ax, factor=1.0, point=3):
        h = np.logspace(-4, 0, 9)
        e = 0.05 * h**2
        e[point] *= factor
        ax.loglog(h, e, "o")

    def digest(**kw):
        fig, ax = plt.subplots()
        try:
            draw(ax, **kw)
            return plotting.figure_digest(fig, resolution=1e-2)
        finally:
            plt.close(fig)

    base = digest()
    decades = 8.0  # the data's span, nearly the axes' (a margin either side)
    assert digest(factor=10.0**1e-3) == base
    assert digest(factor=10.0 ** (5e-2 * decades)) != base
    fig, _ = plt.subplots()
    try:
        with pytest.raises(ValueError, match="resolution"):
            plotting.figure_digest(fig, resolution=0.0)
    finally:
        plt.close(fig)


def test_figure_digest_sees_sizes_labels_and_bars() -> None:
    """A scatter's marker sizes (relative to the largest: one marker 1 %
    larger), a bar's height and a legend label are data too: each change
    shows in the digest."""
    base = _digest(_curves)

    def sizes(ax) -> None:
        _curves(ax)
        area = ax.collections[0].get_sizes().copy()
        area[3] *= 1.01
        ax.collections[0].set_sizes(area)

    def bar(ax) -> None:
        _curves(ax)
        ax.patches[-1].set_height(0.61)

    def label(ax) -> None:
        _curves(ax)
        ax.get_lines()[0].set_label("decay, 2 %")

    for change in (sizes, bar, label):
        assert _digest(change) != base, change.__name__


def _glued(output: dict) -> str | None:
    return output.get("data", {}).get("application/papermill.record/text/plain")


#: Chapters whose figures are not yet under nbval: their check is a strict
#: expected failure, so that a name cannot be left here once its chapter
#: passes.  Empty: every chapter's figures are digested.
DIGEST_PENDING: frozenset[str] = frozenset()


@pytest.mark.parametrize(
    "page",
    [
        pytest.param(
            p,
            marks=pytest.mark.xfail(reason="chapter being rewritten", strict=True),
        )
        if p in DIGEST_PENDING
        else p
        for p in toc_pages()
        if (BOOK / f"{p}.ipynb").is_file()
    ],
)
def test_every_figure_is_checked_by_nbval(page: str) -> None:
    """nbval skips PNG outputs: a figure's data is compared only through the
    text of lvlib.plotting.figure_digest, glued (hidden from the page) in the
    cell that draws it.  Every cell with a figure must store one digest per
    figure, and the digest must be that of a drawn figure."""
    notebook = json.loads((BOOK / f"{page}.ipynb").read_text(encoding="utf-8"))
    problems = []
    for i, cell in enumerate(notebook["cells"]):
        if cell["cell_type"] != "code":
            continue
        outs = cell.get("outputs", [])
        n_png = sum("image/png" in o.get("data", {}) for o in outs)
        digests = [g for o in outs if (g := _glued(o)) and "figure " in g[:10]]
        if len(digests) != n_png:
            problems.append(f"cell {i}: {n_png} figures, {len(digests)} digests")
        problems += [
            f"cell {i}: a digest of no data: {d[:80]}"
            for d in digests
            if " n=" not in d and "texts" not in d
        ]
    assert not problems, "\n".join(problems)
