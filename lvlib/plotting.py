"""Figure functions for the book: Axes in, Artists out.

Nothing here computes physics; each function draws results that the solvers
returned.  matplotlib is imported lazily so that the solvers do not need it.
:func:`book_style` sets the book's figure defaults (150 dpi, type sizes that
stay readable on a phone).  Curves that must be told apart (the modes of
:func:`plot_modes`) differ in line style and marker as well as in colour.
Text sizes are relative ("medium", the base size), so they follow the
notebook's ``font.size``; a figure is legible on a 390 px phone when it is
at most 4.6 in wide and no text is below 11 pt (tests/book/test_browser.py).
"""

from __future__ import annotations

import hashlib
from typing import TYPE_CHECKING

import numpy as np

from .model import Vehicle
from .stability import LENGTH_FRACTION, STABILITY_INDEX_LIMIT
from .structure import Modes

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "BOOK_STYLE",
    "book_style",
    "plot_vehicle",
    "plot_modes",
    "plot_stability_index",
    "plot_static_margin",
    "plot_rocket_property",
    "plot_rocket_modes",
    "plot_along_flight",
    "figure_digest",
    "FigureDigest",
    "DIGEST_RESOLUTION",
]

#: The book's matplotlib settings (see :func:`book_style`).  A 4.6 in wide
#: figure at 150 dpi is 690 px; shown 342 px wide on a 390 px phone, its
#: 11 pt text is 11 CSS px tall, its 12 pt text 12 px.
BOOK_STYLE: dict[str, object] = {
    "figure.dpi": 150,
    "savefig.dpi": 150,
    "figure.figsize": (4.6, 3.2),
    "figure.constrained_layout.use": True,
    "font.size": 12,
    "axes.titlesize": 13,
    "axes.labelsize": 12,
    "xtick.labelsize": 11,
    "ytick.labelsize": 11,
    "legend.fontsize": 11,
    "lines.linewidth": 1.8,
    "lines.markersize": 5,
    "axes.grid": False,
}

#: Colour of the stiffness curve and its axis: a dark orange, 4.6:1 on white
#: (matplotlib's tab:orange is 2.5:1, too pale for the axis labels).
EI_COLOUR = "#c45100"

#: Line style and marker of the i-th mode: told apart without colour too.
MODE_STYLES = (("-", "o"), ("--", "s"), ("-.", "^"), (":", "D"), ("-", "v"))

_QUANTITY = {
    "deflection": ("deflection", "deflection $y_r$ [m] (max $|y|$ = 1 m)", 1.0),
    "slope": ("slope", r"slope $\theta_r$ [rad per unit $y_{max}$]", 1.0),
    "moment": ("moment", r"bending moment $M_s$ [MN m per m of $y_{max}$]", 1e-6),
}


def book_style() -> dict[str, object]:
    """Apply the book's figure defaults to matplotlib's rcParams.

    Call it in a notebook's first cell, after ``import matplotlib.pyplot``
    (the inline backend sets its own defaults when pyplot is imported): PNG
    figures at 150 dpi (``figure.dpi``, which the inline backend uses, and
    ``savefig.dpi``), a 4.6 in x 3.2 in figure, a 12 pt base font and
    constrained layout.

    Returns
    -------
    dict
        The settings applied (:data:`BOOK_STYLE`).
    """
    import matplotlib as mpl

    mpl.rcParams.update(BOOK_STYLE)
    return dict(BOOK_STYLE)


def plot_vehicle(ax: Axes, vehicle: Vehicle, *, numbers: bool = True) -> list:
    """Discrete-mass representation (the paper's Figure 4).

    Stations are black dots on the vehicle axis, the area of each dot
    proportional to its mass (plus a small floor so that the lightest stay
    visible); elastic joints are blue dots on the same axis, with a dotted
    blue line up through the stiffness curve.  The stiffness EI(x) is drawn
    on a logarithmic twin axis, scaled to the upper part of the panel so that
    it never crosses the row of masses.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    vehicle : Vehicle
        The vehicle.
    numbers : bool, optional
        Label every station with its number r (black, above the axis; labels
        of closely spaced stations are staggered) and every joint with its
        number u = 1, 2, ... (blue, below the axis).

    Returns
    -------
    list
        The artists drawn.  The EI line lives on a twin of ``ax``; its
        ``axes`` attribute gives that twin.
    """
    x, m = vehicle.x, vehicle.mass
    span = float(x[-1] - x[0])
    # vehicle axis at y = 0, 42 % of the way up; EI above it, legend below
    y_lo, y_hi = -2.2, 3.0
    ax.set_ylim(y_lo, y_hi)
    axis_fraction = -y_lo / (y_hi - y_lo)
    out = [ax.axhline(0.0, color="0.6", lw=1.0, zorder=1)]
    size = 12 + 288 * m / m.max()  # marker area [pt^2]
    out.append(
        ax.scatter(
            x,
            np.zeros_like(x),
            s=size,
            color="black",
            zorder=3,
            label="masses (area ~ mass)",
        )
    )
    jx = vehicle.joint_x
    if jx.size:
        for c in jx:
            out.append(
                ax.axvline(
                    c,
                    ymin=axis_fraction,
                    ymax=1.0,
                    color="tab:blue",
                    lw=0.8,
                    ls=":",
                    zorder=0,
                )
            )
        out.append(
            ax.scatter(
                jx,
                np.zeros_like(jx),
                s=40,
                color="tab:blue",
                marker="o",
                edgecolor="white",
                linewidth=0.8,
                zorder=4,
                label="elastic joints",
            )
        )
    if numbers:
        # more than 12 stations: every fifth one and the last, so that the
        # numbers stay legible on a 4.6 in figure
        named = [
            r for r in range(x.size) if x.size <= 12 or r % 5 == 0 or r == x.size - 1
        ]
        crowded = 0.04 * span
        high = False
        for i, r in enumerate(named):
            xr = x[r]
            # stagger a label that would touch its left neighbour's
            high = i > 0 and xr - x[named[i - 1]] < crowded and not high
            lift = 0.5 * np.sqrt(size[r]) + (12 if high else 3)
            out.append(
                ax.annotate(
                    str(r),
                    (xr, 0.0),
                    xytext=(0, lift),
                    textcoords="offset points",
                    ha="center",
                    va="bottom",
                    fontsize="medium",
                )
            )
        low = False
        for u, c in enumerate(jx, start=1):
            # stagger a joint number that would touch its left neighbour's
            low = u > 1 and c - jx[u - 2] < crowded and not low
            out.append(
                ax.annotate(
                    str(u),
                    (c, 0.0),
                    xytext=(0, -25 if low else -12),
                    textcoords="offset points",
                    ha="center",
                    va="top",
                    fontsize="medium",
                    color="tab:blue",
                )
            )
    ax.set_yticks([])
    ax.set_xlabel("station position x from the aft end [m]")
    twin = ax.twinx()
    ex, ei = vehicle.ei_x, vehicle.ei
    if vehicle.interpolation == "step":
        xs = np.append(ex, max(x[-1], ex[-1]))
        ei_lines = twin.step(
            xs,
            np.append(ei, ei[-1]),
            where="post",
            color=EI_COLOUR,
            lw=1.4,
            label="stiffness EI",
        )
    else:
        ei_lines = twin.plot(ex, ei, color=EI_COLOUR, lw=1.4, label="stiffness EI")
    out += ei_lines
    twin.set_yscale("log")
    # the EI curve fills the axis fraction 0.5 ... 0.95 (log scale)
    lo, hi = np.log10(ei.min()), np.log10(ei.max())
    width = max(hi - lo, 0.5)
    bottom = lo - width * 0.5 / 0.45
    top = bottom + width / 0.45
    twin.set_ylim(10.0**bottom, 10.0**top)
    # decade ticks, and the spine, only over the range EI actually spans
    decades = np.arange(np.floor(lo), np.ceil(hi) + 1)
    decades = decades[(decades >= bottom) & (decades <= top)]
    twin.set_yticks(10.0**decades)
    twin.minorticks_off()
    if decades.size > 1:
        twin.spines["right"].set_bounds(10.0 ** decades[0], 10.0 ** decades[-1])
    twin.set_ylabel(r"EI [N m$^2$]", color=EI_COLOUR)
    twin.tick_params(axis="y", colors=EI_COLOUR)
    handles, labels = ax.get_legend_handles_labels()
    legend = ax.legend(
        handles + ei_lines,
        labels + [ei_lines[0].get_label()],
        loc="lower center",
        ncol=2,
        fontsize="medium",
        frameon=False,
        handletextpad=0.3,
        columnspacing=1.0,
    )
    for handle in legend.legend_handles:
        if hasattr(handle, "set_sizes"):
            handle.set_sizes([60.0])
    out.append(legend)
    return out


def plot_modes(
    ax: Axes,
    modes: Modes,
    quantity: str = "deflection",
    n: int | None = None,
    *,
    legend: bool = True,
) -> list:
    """Mode shapes, slopes or bending moments (the paper's Figures 5 to 7).

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    modes : Modes
        Result of :func:`lvlib.free_free_modes`.
    quantity : {"deflection", "slope", "moment"}
        What to draw, per station.
    n : int, optional
        Number of modes to draw (default all).
    legend : bool, optional
        Draw a legend (default True); off for panels sharing one legend.

    Returns
    -------
    list
        The Line2D artists.  Mode i (from 0) is drawn with line style and
        marker ``MODE_STYLES[i]`` (solid/circles, dashed/squares,
        dash-dot/triangles, ...) as well as its own colour.
    """
    attr, label, scale = _QUANTITY[quantity]
    data = getattr(modes, attr)
    k = modes.n_modes if n is None else min(n, modes.n_modes)
    out = [ax.axhline(0.0, color="0.7", lw=0.8)]
    for i in range(k):
        ls, marker = MODE_STYLES[i % len(MODE_STYLES)]
        out += ax.plot(
            modes.x,
            scale * data[i],
            ls=ls,
            marker=marker,
            ms=4,
            lw=1.6,
            label=rf"mode {i + 1}: $\omega$ = {modes.omega[i]:.2f} rad/s",
        )
    ax.set_xlabel("station position x from the aft end [m]")
    ax.set_ylabel(label)
    if legend:
        ax.legend(fontsize="medium", frameon=False)
    return out


def plot_stability_index(
    ax: Axes,
    sweep: pd.DataFrame,
    *,
    divergence_cna_s0: float | None = None,
    nominal_cna_s0: float | None = None,
    neutral_cna_s0: float | None = None,
    mark_unstable: bool = True,
) -> list:
    """q/q_div against the tail-panel coefficient (the paper's Figure 8).

    Where the sweep's ``statically_stable`` column is False the rigid vehicle
    is statically unstable and q/q_div says nothing about its safety; with
    ``mark_unstable`` (the default) the curve is not drawn there, the range is
    shaded and the neutral-stability point (rigid margin 0) is marked.  A
    sweep that is stable throughout is drawn exactly as without it.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    sweep : pandas.DataFrame
        Result of :func:`lvlib.sweep_cna_s0`.
    divergence_cna_s0, nominal_cna_s0 : float, optional
        C_0 values to mark [m^2/rad]: where q/q_div = 1, and the nominal design.
    neutral_cna_s0 : float, optional
        Exact C_0 of neutral stability [m^2/rad]; by default it is interpolated
        linearly in the rigid margin between the sweep rows around the change
        of ``statically_stable``.
    mark_unstable : bool, optional
        Mask, shade and mark the statically unstable range (default True).

    Returns
    -------
    list
        The artists drawn.
    """
    c, s = sweep["cna_s0_m2"], sweep["q_over_q_div"]
    if mark_unstable and "statically_stable" in sweep:
        s = s.where(sweep["statically_stable"].astype(bool))  # NaN: not drawn
    out = ax.plot(c, s, color="black", lw=1.6, label="q/q$_{div}$")
    if mark_unstable:
        out += _mark_unstable(
            ax, sweep, neutral_cna_s0, "rigid vehicle unstable: q/q$_{div}$ meaningless"
        )
    out.append(ax.axhline(1.0, color="tab:red", ls="--", lw=1.0, label="divergence"))
    out.append(
        ax.axhline(
            STABILITY_INDEX_LIMIT,
            color="tab:green",
            ls=":",
            lw=1.2,
            label="criterion q/q$_{div}$ = 1/2",
        )
    )
    for c0, color, text in (
        (divergence_cna_s0, "tab:red", "divergence"),
        (nominal_cna_s0, "tab:blue", "nominal"),
    ):
        if c0 is not None:
            y = float(np.interp(c0, c, s))
            out.append(ax.axvline(c0, color=color, ls=":", lw=1.0))
            out += ax.plot(
                [c0],
                [y],
                "o",
                color=color,
                label=f"{text}: C$_0$ = {c0:.2f}, q/q$_{{div}}$ = {y:.4f}",
            )
    ax.set_xlabel(r"zeroth-panel $C_{N_\alpha}S_0$ [m$^2$/rad]")
    ax.set_ylabel(r"stability index $q/q_{div}$")
    ax.legend(fontsize="medium", frameon=False)
    return out


def plot_static_margin(
    ax: Axes,
    sweep: pd.DataFrame,
    *,
    length: float | None = None,
    max_diameter: float | None = None,
    marks: tuple[float, ...] = (),
    neutral_cna_s0: float | None = None,
    mark_unstable: bool = True,
) -> list:
    """Rigid and flexible static margin against C_0 (the paper's Figure 9).

    With ``mark_unstable`` (the default) the range where the sweep's
    ``statically_stable`` column is False (rigid margin <= 0) is shaded and
    the neutral-stability point is marked; a sweep that is stable throughout
    is drawn exactly as without it.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    sweep : pandas.DataFrame
        Result of :func:`lvlib.sweep_cna_s0` (with a flight dynamic pressure).
    length, max_diameter : float, optional
        Draw the criteria L/15 and D_max [m].
    marks : tuple of float
        C_0 values at which to mark the rigid margin [m^2/rad].
    neutral_cna_s0 : float, optional
        Exact C_0 of neutral stability [m^2/rad]; by default interpolated
        from the sweep (see :func:`plot_stability_index`).
    mark_unstable : bool, optional
        Shade and mark the statically unstable range (default True).

    Returns
    -------
    list
        The artists drawn.
    """
    c = sweep["cna_s0_m2"]
    rig = sweep["static_margin_rigid_m"]
    out = ax.plot(c, rig, color="black", lw=1.6, label="rigid $x_{sm,rig}$")
    if mark_unstable:
        out += _mark_unstable(
            ax, sweep, neutral_cna_s0, "statically unstable ($x_{sm,rig}$ < 0)"
        )
    flex = sweep["static_margin_flexible_m"]
    if np.isfinite(flex).any():
        out += ax.plot(
            c,
            flex,
            color="tab:purple",
            lw=1.4,
            ls="--",
            label="flexible $x_{sm}$ at flight q",
        )
    out.append(ax.axhline(0.0, color="0.6", lw=0.8))
    if length is not None:
        out.append(
            ax.axhline(
                length * LENGTH_FRACTION,
                color="tab:green",
                ls=":",
                label=f"L/15 = {length * LENGTH_FRACTION:.3f} m",
            )
        )
    if max_diameter is not None:
        out.append(
            ax.axhline(
                max_diameter,
                color=EI_COLOUR,
                ls="-.",
                label=f"D$_{{max}}$ = {max_diameter:.3f} m",
            )
        )
    for c0 in marks:
        y = float(np.interp(c0, c, rig))
        out += ax.plot([c0], [y], "o", color="tab:red")
        out.append(
            ax.annotate(
                f"{y:.2f} m at C$_0$ = {c0:.2f}",
                (c0, y),
                xytext=(6, -12),
                textcoords="offset points",
                fontsize="medium",
            )
        )
    ax.set_xlabel(r"zeroth-panel $C_{N_\alpha}S_0$ [m$^2$/rad]")
    ax.set_ylabel("static margin [m]")
    ax.legend(fontsize="medium", frameon=False)
    return out


def _mark_unstable(
    ax: Axes, sweep: pd.DataFrame, neutral_cna_s0: float | None, label: str
) -> list:
    """Shade where a C_0 sweep is statically unstable; mark the neutral points.

    The ranges of C_0 where ``statically_stable`` is False are shaded (one
    legend entry, ``label``) and every change of stability is marked by a
    vertical line at the C_0 where the rigid margin is zero: ``neutral_cna_s0``
    when it lies between the two rows, else linear interpolation of the rigid
    margin between them.  Nothing is drawn for a sweep without the column or
    one that is stable throughout.
    """
    if "statically_stable" not in sweep:
        return []
    order = np.argsort(sweep["cna_s0_m2"].to_numpy(dtype=float), kind="stable")
    c = sweep["cna_s0_m2"].to_numpy(dtype=float)[order]
    rig = sweep["static_margin_rigid_m"].to_numpy(dtype=float)[order]
    stable = sweep["statically_stable"].to_numpy(dtype=bool)[order]
    if stable.all():
        return []

    def crossing(i: int) -> float:
        lo, hi = c[i], c[i + 1]
        if neutral_cna_s0 is not None and lo <= neutral_cna_s0 <= hi:
            return float(neutral_cna_s0)
        return float(lo + (hi - lo) * rig[i] / (rig[i] - rig[i + 1]))

    neutral = [crossing(i) for i in np.flatnonzero(stable[1:] != stable[:-1])]
    edges = [float(c[0]), *neutral, float(c[-1])]
    out: list = []
    for k in range(len(edges) - 1):
        # the ranges between edges alternate, starting with row 0's state
        if (k % 2 == 0) != bool(stable[0]):
            out.append(
                ax.axvspan(
                    edges[k],
                    edges[k + 1],
                    color="0.88",
                    zorder=0,
                    label=label if len(out) == 0 else "_nolegend_",
                )
            )
    for x0 in neutral:
        out.append(
            ax.axvline(
                x0,
                color="0.3",
                lw=1.0,
                label=rf"neutral stability $x_{{sm,rig}}$ = 0: C$_0$ = {x0:.3f}",
            )
        )
    return out


#: Resolution of :func:`figure_digest`, as a fraction of each axis's visible
#: span (of its decades on a logarithmic axis): a 4.6 in figure at 150 dpi
#: spans at most about 600 px, so 1e-4 of the span is a twentieth of a pixel.
DIGEST_RESOLUTION = 1e-4


class FigureDigest(str):
    """The text of :func:`figure_digest`: a ``str`` shown as itself.

    Its repr is the text, so that the output that IPython (and a glue) stores
    for it is one line per artist, and nbval shows a changed curve as a
    changed line.
    """

    def __repr__(self) -> str:
        return str(self)

    def _repr_pretty_(self, p: object, cycle: bool) -> None:
        p.text(str(self))


def figure_digest(fig: Figure, resolution: float = DIGEST_RESOLUTION) -> FigureDigest:
    """A short text that changes whenever a plotted curve of `fig` changes.

    Notebooks store their figures as PNG, which nbval does not compare; gluing
    this text (``glue(name, figure_digest(fig), display=False)``: stored as a
    text output, compared by nbval, not shown in the book) makes the plotted
    data part of what nbval checks.

    Every data coordinate (the points of each line, the offsets and sizes of
    each scatter, the vertices of each patch and polygon, the values of each
    image) is rounded to :data:`DIGEST_RESOLUTION` of its axis's visible span
    (of the span in decades, on a logarithmic axis) and hashed; the text lists
    each artist with its number of points, its range on both axes at that
    resolution and its hash, and the hash of all texts and labels.

    A change that moves any point by a twentieth of a pixel or more changes
    the text.  Round-off (relative 1e-16 to 1e-10 between machines and BLAS
    kernels) does not, unless a value lies within the round-off of a rounding
    boundary: for n points with relative noise e the chance is about
    ``n * e / DIGEST_RESOLUTION``, below 1e-6 for a thousand points at
    e = 1e-13.  Quantities that are round-off themselves (a residual of
    1e-15) are not reproducible and must not be plotted with a digest.

    Parameters
    ----------
    fig : matplotlib Figure
        The figure, after everything has been drawn into it.
    resolution : float, optional
        The rounding, as a fraction of each axis's span (default
        :data:`DIGEST_RESOLUTION`).  A figure whose data carry more
        round-off than ``resolution`` times the span (a convergence plot
        down to where round-off is a percent of the error) takes a coarser
        one, about ten times the round-off, so that its digest is the same
        on every machine.

    Returns
    -------
    FigureDigest
        A ``str``: one line per axes and per artist, newline-separated.
    """
    if not 0 < resolution < 1:
        raise ValueError(f"resolution must be in (0, 1) (got {resolution!r})")
    width, height = fig.get_size_inches()
    axes = [ax for ax in fig.axes if ax.get_visible()]
    lines = [f"figure {width:.3g} x {height:.3g} in, {len(axes)} axes"]
    for k, ax in enumerate(axes):
        lines += _axes_digest(ax, f"axes {k}", resolution)
    texts = [t.get_text() for t in fig.texts]
    for legend in fig.legends:
        texts += [t.get_text() for t in legend.get_texts()]
    if texts:
        lines.append(f"figure texts {len(texts)} #{_hash_text(texts)}")
    return FigureDigest("\n".join(lines))


def _hash(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a, dtype=np.int64)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:10]


def _hash_text(texts: list[str]) -> str:
    return hashlib.sha256("\x00".join(texts).encode()).hexdigest()[:10]


class _Axis:
    """Rounds one axis's data coordinates to ``resolution`` of its span."""

    def __init__(
        self, scale: str, limits: tuple[float, float], resolution: float
    ) -> None:
        self.log = scale == "log"
        lo, hi = sorted(float(v) for v in limits)
        if self.log:
            lo, hi = np.log10(max(lo, 1e-300)), np.log10(max(hi, 1e-300))
        self.step = (hi - lo) * resolution or 1.0

    def round(self, values: np.ndarray) -> np.ndarray:
        """Integers; non-finite values (and values <= 0 on a log axis) as a
        sentinel, as matplotlib leaves them out of the plot."""
        v = np.asarray(values, dtype=float).ravel()
        out = np.full(v.shape, np.iinfo(np.int64).min, dtype=np.int64)
        if self.log:
            ok = np.isfinite(v) & (v > 0)
            out[ok] = np.round(np.log10(v[ok]) / self.step)
        else:
            ok = np.isfinite(v)
            out[ok] = np.round(v[ok] / self.step)
        return out

    def value(self, q: int) -> str:
        v = q * self.step
        return f"{10.0**v:.4g}" if self.log else f"{v:.4g}"

    def span(self, q: np.ndarray) -> str:
        q = q[q != np.iinfo(np.int64).min]
        if not q.size:
            return "[]"
        return f"[{self.value(int(q.min()))}, {self.value(int(q.max()))}]"


def _axes_digest(ax: Axes, name: str, resolution: float) -> list[str]:
    from matplotlib.collections import Collection, PathCollection
    from matplotlib.image import AxesImage
    from matplotlib.patches import FancyArrowPatch, Patch

    ax_x = _Axis(ax.get_xscale(), ax.get_xlim(), resolution)
    ax_y = _Axis(ax.get_yscale(), ax.get_ylim(), resolution)
    xlim = ax_x.span(ax_x.round(ax.get_xlim()))
    ylim = ax_y.span(ax_y.round(ax.get_ylim()))
    out = [f"{name}: x {ax.get_xscale()} {xlim}, y {ax.get_yscale()} {ylim}"]

    def xy(kind: str, label: str, points: np.ndarray, *extra: np.ndarray) -> None:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        qx, qy = ax_x.round(points[:, 0]), ax_y.round(points[:, 1])
        tag = f" {label!r}" if label and not label.startswith("_") else ""
        out.append(
            f"  {kind}{tag} n={len(points)} x{ax_x.span(qx)} y{ax_y.span(qy)} "
            f"#{_hash(qx, qy, *extra)}"
        )

    for line in ax.get_lines():
        xy("line", line.get_label(), line.get_xydata())
    for coll in ax.collections:
        if isinstance(coll, PathCollection):
            # a scatter: one marker placed at each offset, with its size
            sizes = np.asarray(coll.get_sizes(), dtype=float)
            top = sizes.max() if sizes.size and sizes.max() > 0 else 1.0
            rel = np.round(sizes / top / resolution)
            xy("scatter", coll.get_label(), coll.get_offsets(), rel)
        elif isinstance(coll, Collection):
            paths = [p.vertices for p in coll.get_paths()]
            verts = np.concatenate(paths) if paths else np.empty((0, 2))
            xy(type(coll).__name__, coll.get_label(), verts)
    for patch in ax.patches:
        if not isinstance(patch, Patch) or isinstance(patch, FancyArrowPatch):
            continue
        verts = patch.get_patch_transform().transform(patch.get_path().vertices)
        xy(type(patch).__name__, patch.get_label(), verts)
    for image in ax.get_images():
        if isinstance(image, AxesImage):
            arr = np.ma.filled(np.ma.asarray(image.get_array(), dtype=float), np.nan)
            lo, hi = image.get_clim()
            step = (hi - lo) * resolution or 1.0
            q = np.where(np.isfinite(arr), np.round(arr / step), 0)
            out.append(f"  image {arr.shape} #{_hash(q)}")
    texts = [t.get_text() for t in ax.texts]
    legend = ax.get_legend()
    if legend is not None:
        texts += [t.get_text() for t in legend.get_texts()]
    if texts:
        out.append(f"  texts {len(texts)} #{_hash_text(texts)}")
    return out


# -- a rocket read from OpenRocket and its flight (lvlib report) ---------------------


def plot_rocket_property(ax: Axes, rocket, quantity: str = "mass") -> list:
    """A property of an OpenRocket design along its length, from the nose tip.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    rocket : lvlib.io.ork.OrkRocket
        The design (its dry rows; the motor is not in them).
    quantity : {"mass", "ei", "lift"}
        Mass per length [kg/m], bending stiffness EI [N m^2] (log scale) or
        the Barrowman lift distribution d(C_N_alpha S)/dx [m^2/(rad m)] at
        the rocket's ``mach``.  Joints are marked as vertical dotted lines.

    Returns
    -------
    list
        The artists drawn.
    """
    x = rocket.x
    spec = {
        "mass": (rocket.mass_per_length, "dry mass per length [kg/m]", "black"),
        "ei": (rocket.ei, r"bending stiffness $EI$ [N m$^2$]", EI_COLOUR),
        "lift": (
            rocket.dcna_s_dx,
            r"lift $dC_{N_\alpha}S/dx$ [m$^2$/(rad m)]",
            "tab:blue",
        ),
    }
    if quantity not in spec:
        raise ValueError(f"quantity must be mass, ei or lift (got {quantity!r})")
    y, label, colour = spec[quantity]
    out = ax.plot(x, y, color=colour, lw=1.6)
    if quantity == "ei":
        ax.set_yscale("log")
    for j in rocket.joints:
        out.append(ax.axvline(j.x, color="tab:purple", ls=":", lw=1.2))
    ax.set_xlabel("distance from the nose tip [m]")
    ax.set_ylabel(label)
    return out


def plot_rocket_modes(ax: Axes, modes: Modes, length: float, n: int = 3) -> list:
    """Free-free mode shapes of a rocket, drawn from the nose tip.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    modes : Modes
        :func:`lvlib.free_free_modes` of the rocket's vehicle (x from the
        tail, as lvlib's vehicles measure it).
    length : float
        Body length L [m]: the nose-tip distance is L - x.
    n : int
        Number of modes drawn.

    Returns
    -------
    list
        The Line2D artists (mode i in ``MODE_STYLES[i]``).
    """
    out = [ax.axhline(0.0, color="0.7", lw=0.8)]
    for i in range(min(n, modes.n_modes)):
        ls, marker = MODE_STYLES[i % len(MODE_STYLES)]
        out += ax.plot(
            length - modes.x,
            modes.deflection[i],
            ls=ls,
            marker=marker,
            markevery=max(1, modes.x.size // 12),
            ms=4,
            lw=1.6,
            label=f"mode {i + 1}: {modes.frequency_hz[i]:.1f} Hz",
        )
    ax.set_xlabel("distance from the nose tip [m]")
    ax.set_ylabel("deflection (max |y| = 1)")
    ax.legend(fontsize="medium", frameon=False)
    return out


def plot_along_flight(ax: Axes, along, quantity: str) -> list:
    """One along-flight curve of :func:`lvlib.trajectory.along_flight`.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into.
    along : lvlib.trajectory.AlongFlight
        The result.
    quantity : {"q_over_q_div", "margin", "flutter", "frequency", "q"}
        q/q_div with the criterion 1/2; rigid and flexible static margins
        [calibers] (with OpenRocket's stored margin where the file has it);
        the fin-flutter margin V_f / V with 1 marked; the bending frequencies
        [Hz]; the dynamic pressure [kPa] and thrust [N].

    Returns
    -------
    list
        The artists drawn.
    """
    t = along.t
    out: list = []
    if quantity == "q_over_q_div":
        out += ax.plot(t, along.q_over_q_div, color="black", label="q/q$_{div}$")
        out.append(
            ax.axhline(
                STABILITY_INDEX_LIMIT,
                color="tab:green",
                ls=":",
                lw=1.2,
                label="criterion 1/2",
            )
        )
        ax.set_ylabel(r"stability index $q/q_{div}$")
        ax.set_ylim(bottom=0.0)
    elif quantity == "margin":
        out += ax.plot(t, along.static_margin_rigid, color="black", label="rigid")
        out += ax.plot(
            t,
            along.static_margin_flexible,
            color="tab:red",
            ls="--",
            label="flexible",
        )
        sm = along.stored.get("stability_margin")
        if sm is not None and np.isfinite(sm).any():
            out += ax.plot(t, sm, color="tab:blue", ls=":", label="OpenRocket (stored)")
        ax.set_ylabel("static margin [calibers]")
    elif quantity == "flutter":
        out += ax.plot(t, along.flutter_margin, color="black", label="$V_f/V$")
        out.append(ax.axhline(1.0, color="tab:red", ls="--", lw=1.0, label="flutter"))
        ax.set_yscale("log")
        ax.set_ylabel("fin flutter margin $V_f/V$")
    elif quantity == "frequency":
        for i in range(along.omega.shape[1]):
            ls, marker = MODE_STYLES[i % len(MODE_STYLES)]
            out += ax.plot(
                t,
                along.omega[:, i] / (2 * np.pi),
                ls=ls,
                marker=marker,
                ms=3,
                label=f"mode {i + 1}",
            )
        ax.set_ylabel("bending frequency [Hz]")
    elif quantity == "q":
        out += ax.plot(t, along.q / 1e3, color="black", label="q [kPa]")
        tw = ax.twinx()
        out += tw.plot(t, along.thrust, color=EI_COLOUR, ls="--", label="thrust [N]")
        tw.set_ylabel("thrust [N]", color=EI_COLOUR)
        ax.set_ylabel("dynamic pressure q [kPa]")
    else:
        raise ValueError(f"unknown quantity {quantity!r}")
    ax.set_xlabel("time [s]")
    if quantity != "q":
        ax.legend(fontsize="medium", frameon=False)
    return out
