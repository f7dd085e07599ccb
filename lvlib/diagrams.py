"""Schematic diagrams of the book's conventions: Axes in, Artists out.

Our counterparts of the paper's Figures 1 to 3, drawn with matplotlib so
that every symbol and positive direction is the book's (``book/notation.md``):

* :func:`draw_discrete_mass_system`: stations 0 ... p-1 from the tail,
  masses m_r at x_r, loads F_r and deflections y_r, positive along +y;
* :func:`draw_joint`: joint j at c_j between two stations, its rotational
  flexibility kappa_j and the slope jump kappa_j M(c_j);
* :func:`draw_element_forces`: one deflected station in the quasi-steady
  pull-up, its angle of attack alpha_r = v/U - (dy/dx)_r, the lift
  q C_r alpha_r (along -y) and the inertia load m_r U gammadot (along +y).

The conventions (method.md): x from the tail (station 0) forward, the
vehicle flies toward +x; deflections y are positive in the direction of the
loads F; the moment-curvature relation is y'' = M/EI with M the moment of
the loads forward of the section; F_r = m_r U gammadot - q C_r alpha_r, so a
positive angle of attack gives lift along -y and the path turns toward -y.

The drawings are schematic (not to scale).  Each function draws into the
given Axes, switches its frame off, and returns the artists it made.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = ["draw_discrete_mass_system", "draw_joint", "draw_element_forces"]

#: Colours of the diagrams: structure, loads, geometry (dimensions, angles).
INK, LOAD, GEOM, AERO = "black", "tab:red", "tab:blue", "tab:green"


def _arrow(ax: Axes, start, end, color=INK, lw=1.6, style="-|>", **kw):
    return ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops=dict(
            arrowstyle=style, color=color, lw=lw, shrinkA=0, shrinkB=0, **kw
        ),
    )


def _dimension(ax: Axes, start, end, text, offset=(0.0, 0.0), color=GEOM, fs=12):
    """A double-headed dimension line from `start` to `end`, labelled."""
    out = [_arrow(ax, start, end, color=color, lw=1.1, style="<|-|>")]
    mid = (0.5 * (start[0] + end[0]) + offset[0], 0.5 * (start[1] + end[1]) + offset[1])
    out.append(ax.text(*mid, text, color=color, fontsize=fs, ha="center", va="center"))
    return out


def _arc(ax: Axes, centre, radius, a0, a1, text, color=GEOM, fs=12, pad=1.18):
    """An angle arc from direction a0 to a1 [deg] with an arrowhead at a1."""
    from matplotlib.patches import FancyArrowPatch

    t = np.radians(np.linspace(a0, a1, 40))
    x = centre[0] + radius * np.cos(t)
    y = centre[1] + radius * np.sin(t)
    out = ax.plot(x[:-1], y[:-1], color=color, lw=1.1)
    out.append(
        ax.add_patch(
            FancyArrowPatch(
                (x[-2], y[-2]),
                (x[-1], y[-1]),
                arrowstyle="-|>",
                mutation_scale=10,
                color=color,
                lw=1.1,
            )
        )
    )
    tm = np.radians(0.5 * (a0 + a1))
    out.append(
        ax.text(
            centre[0] + pad * radius * np.cos(tm),
            centre[1] + pad * radius * np.sin(tm),
            text,
            color=color,
            fontsize=fs,
            ha="left",
            va="center",
        )
    )
    return out


def _axes_key(ax: Axes, origin, size=0.9, fs=12) -> list:
    """The +x (forward) and +y (loads, deflections) directions."""
    ox, oy = origin
    out = [_arrow(ax, (ox, oy), (ox + size, oy)), _arrow(ax, (ox, oy), (ox, oy + size))]
    out.append(ax.text(ox + size + 0.08, oy, "$+x$", fontsize=fs, va="center"))
    out.append(ax.text(ox, oy + size + 0.1, "$+y$", fontsize=fs, ha="center"))
    return out


def _finish(ax: Axes, xlim, ylim) -> None:
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")


def draw_discrete_mass_system(ax: Axes, *, fontsize: float = 12) -> list:
    """The discrete-mass vehicle (counterpart of the paper's Figure 1).

    Stations r = 0, 1, 2, ..., r, ..., p-1 from the tail (x = 0) to the nose;
    station r carries the mass m_r at x_r.  The deflected axis (solid) is drawn
    against the undeformed reference (dashed): y_r is the deflection of
    station r, y_0 and theta_0 the deflection and slope at station 0, and F_r
    the transverse load at station r, positive along +y like y.  The flight
    direction is +x.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into (a wide one, about 2.6 : 1).
    fontsize : float, optional
        Size of the labels [pt].

    Returns
    -------
    list
        The artists drawn.
    """
    fs = fontsize
    xs = np.array([0.0, 1.7, 3.4, 6.3, 9.6])
    names = ["0", "1", "2", "r", "p-1"]

    def y(x):
        return 0.35 + 0.1 * x + 0.0045 * x**2

    xx = np.linspace(0.0, xs[-1], 200)
    out = ax.plot([-0.3, xs[-1] + 0.3], [0, 0], color="0.55", lw=1.0, ls="--")
    out.append(
        ax.text(
            xs[-1] + 0.55,
            0.0,
            "undeformed\naxis",
            fontsize=fs - 1,
            va="center",
            color="0.35",
        )
    )
    out += ax.plot(xx, y(xx), color=INK, lw=2.2)
    for xr, name in zip(xs, names, strict=True):
        yr = y(xr)
        out.append(ax.plot([xr], [yr], "o", ms=12, color=INK, zorder=4)[0])
        last = name == names[-1]  # m_{p-1} below and right: "nose" is above
        out.append(
            ax.text(
                xr + 0.3 if last else xr - 0.15,
                yr - 0.2 if last else yr + 0.22,
                f"$m_{{{name}}}$",
                fontsize=fs,
                va="top" if last else "bottom",
                ha="left" if last else "right",
            )
        )
        out += ax.plot([xr, xr], [0, -0.12], color="0.4", lw=1.0)
        out.append(
            ax.text(xr, -0.25, name, fontsize=fs, ha="center", va="top", color="0.2")
        )
    for gap in ((xs[2] + xs[3]) / 2, (xs[3] + xs[4]) / 2):
        out.append(ax.text(gap, y(gap) + 0.25, "...", fontsize=fs, ha="center"))
    out.append(
        ax.text(
            -0.5, -0.25, "station", fontsize=fs - 1, color="0.35", ha="right", va="top"
        )
    )

    # station r: its deflection (dimensioned on its right) and its load
    xr, yr = xs[3], y(xs[3])
    out += _dimension(
        ax, (xr + 0.45, 0.0), (xr + 0.45, yr), "$y_r$", (0.35, -0.1), fs=fs
    )
    out.append(_arrow(ax, (xr, yr + 0.2), (xr, yr + 1.25), color=LOAD, lw=2.2))
    out.append(
        ax.text(xr + 0.15, yr + 1.0, "$F_r$", color=LOAD, fontsize=fs + 1, va="center")
    )
    out += _dimension(ax, (0.0, -1.05), (xr, -1.05), "$x_r$", (0.0, -0.3), fs=fs)

    # station 0: deflection y_0 and slope theta_0 of the tail
    y0 = y(0.0)
    out += _dimension(ax, (-0.45, 0.0), (-0.45, y0), "$y_0$", (-0.4, 0.0), fs=fs)
    slope = 0.1  # y'(0) of the curve above: the tangent is the true one
    out += ax.plot([0, 4.9], [y0, y0 + 4.9 * slope], color=GEOM, lw=0.9, ls=":")
    out += ax.plot([0, 4.9], [y0, y0], color=GEOM, lw=0.9, ls=":")
    out += _arc(
        ax,
        (0.0, y0),
        4.6,
        0.0,
        np.degrees(np.arctan(slope)),
        r"$\theta_0$",
        fs=fs,
        pad=1.03,
    )

    out.append(ax.text(0.0, 1.4, "tail", fontsize=fs, ha="center"))
    out.append(ax.text(xs[-1], 2.1, "nose", fontsize=fs, ha="center"))
    out.append(_arrow(ax, (6.9, 3.2), (9.4, 3.2), lw=1.8))
    out.append(ax.text(6.7, 3.2, "flight", fontsize=fs, ha="right", va="center"))
    out += _axes_key(ax, (-1.6, 2.3), fs=fs)
    _finish(ax, (-2.0, 12.0), (-1.7, 3.9))
    return out


def draw_joint(ax: Axes, *, fontsize: float = 12) -> list:
    """An elastic joint (counterpart of the paper's Figure 2).

    Joint j at x = c_j lies between stations r (aft) and r+1 (forward).
    Under a bending moment M(c_j) > 0 (the moment of the loads forward of the
    joint, here one load F_n at x_n > c_j, so M(c_j) = F_n (x_n - c_j)) the
    rotational spring of flexibility kappa_j [rad/(N m)] opens a kink: the
    slope just forward of the joint exceeds the slope just aft of it by
    kappa_j M(c_j).  A station exactly at c_j belongs to the aft side.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into (about 2.4 : 1).
    fontsize : float, optional
        Size of the labels [pt].

    Returns
    -------
    list
        The artists drawn.
    """
    fs = fontsize
    c = 5.0
    a_aft, a_fwd = np.radians(4.0), np.radians(17.0)
    yc = 0.6 + c * np.tan(a_aft)
    out = ax.plot([-0.3, 10.3], [0, 0], color="0.55", lw=1.0, ls="--")

    def aft(x):
        return 0.6 + x * np.tan(a_aft)

    def fwd(x):
        return yc + (x - c) * np.tan(a_fwd)

    out += ax.plot([0, c], [aft(0), aft(c)], color=INK, lw=3.0)
    out += ax.plot([c, 9.6], [fwd(c), fwd(9.6)], color=INK, lw=3.0)
    # the aft tangent continued: the slope jump is the angle to the forward part
    out += ax.plot([c, 8.6], [yc, aft(8.6)], color=GEOM, lw=1.0, ls=":")
    out += _arc(
        ax,
        (c, yc),
        3.1,
        np.degrees(a_aft),
        np.degrees(a_fwd),
        r"$\Delta\theta_j = \kappa_j\,M(c_j)$",
        fs=fs,
        pad=1.04,
    )
    # the rotational spring at the joint
    t = np.linspace(0, 4 * np.pi, 120)
    rad = 0.06 + 0.28 * t / t[-1]
    out += ax.plot(c + rad * np.cos(t), yc + rad * np.sin(t), color=INK, lw=1.2)
    out.append(ax.plot([c], [yc], "o", ms=6, color="white", mec=INK, zorder=5)[0])
    out.append(
        ax.text(c - 0.15, yc + 0.55, r"joint $j$, $\kappa_j$", fontsize=fs, ha="right")
    )
    # the bending moment at the joint, positive sense on either face
    for side, (a0, a1) in ((-1, (250, 110)), (1, (290, 70))):
        centre = (
            c + side * 0.75,
            yc + side * 0.75 * np.tan(a_aft if side < 0 else a_fwd),
        )
        th = np.radians(np.linspace(a0, a1, 30))
        out += ax.plot(
            centre[0] + 0.35 * np.cos(th[:-3]),
            centre[1] + 0.35 * np.sin(th[:-3]),
            color=LOAD,
            lw=1.3,
        )
        out.append(
            _arrow(
                ax,
                (centre[0] + 0.35 * np.cos(th[-3]), centre[1] + 0.35 * np.sin(th[-3])),
                (centre[0] + 0.35 * np.cos(th[-1]), centre[1] + 0.35 * np.sin(th[-1])),
                color=LOAD,
                lw=1.3,
            )
        )
    out.append(
        ax.text(
            c + 0.3,
            yc + 1.1,
            "$M(c_j) > 0$",
            color=LOAD,
            fontsize=fs,
            ha="left",
            va="bottom",
        )
    )
    # stations either side and the load forward of the joint
    for x, name, f in ((3.3, "r", aft), (6.6, "r+1", fwd)):
        out.append(ax.plot([x], [f(x)], "o", ms=11, color=INK, zorder=4)[0])
        out.append(
            ax.text(x, -0.25, name, fontsize=fs, ha="center", va="top", color="0.2")
        )
        out += ax.plot([x, x], [0, -0.12], color="0.4", lw=1.0)
    xn = 9.2
    out.append(
        _arrow(ax, (xn, fwd(xn) + 0.15), (xn, fwd(xn) + 1.1), color=LOAD, lw=2.0)
    )
    out.append(ax.text(xn + 0.15, fwd(xn) + 0.9, "$F_n$", color=LOAD, fontsize=fs))
    out += _dimension(ax, (0.0, -0.95), (c, -0.95), "$c_j$", (0.0, -0.25), fs=fs)
    out += ax.plot([c, c], [-1.1, yc - 0.1], color=GEOM, lw=0.8, ls=":")
    out.append(
        ax.text(0.0, -0.25, "0", fontsize=fs, ha="center", va="top", color="0.2")
    )
    out.append(ax.text(0.0, 1.0, "tail", fontsize=fs - 1, ha="center"))
    out.append(
        ax.text(
            10.3,
            -0.75,
            "a station at $x = c_j$\nbelongs to the aft side",
            fontsize=fs - 1,
            ha="right",
            va="top",
            color="0.3",
        )
    )
    out += _axes_key(ax, (-1.5, 1.6), fs=fs)
    _finish(ax, (-1.9, 10.6), (-1.7, 4.0))
    return out


def draw_element_forces(ax: Axes, *, fontsize: float = 12) -> list:
    """A deflected station and its loads in flight (the paper's Figure 3).

    The reference axis is the body's tangent at station 0.  The element at
    station r is tilted from it by its elastic slope (dy/dx)_r; the vehicle's
    velocity (flight speed U, transverse component v) makes the rigid angle
    of attack v/U with the reference axis, so the local angle of attack is
    alpha_r = v/U - (dy/dx)_r.  The lift q C_r alpha_r acts along -y, the
    inertia load m_r U gammadot of the steady pull-up along +y, and the
    path turns toward the lift at the rate gammadot; the net load is
    F_r = m_r U gammadot - q C_r alpha_r, positive along +y.

    Parameters
    ----------
    ax : matplotlib Axes
        Axes to draw into (about 1.6 : 1).
    fontsize : float, optional
        Size of the labels [pt].

    Returns
    -------
    list
        The artists drawn.
    """
    from matplotlib.patches import Polygon

    fs = fontsize
    slope, rigid = 7.0, 21.0  # deg: (dy/dx)_r and v/U, exaggerated
    out = ax.plot([-3.2, 5.4], [0, 0], color="0.55", lw=1.0, ls="--")
    out.append(
        ax.text(
            -3.3,
            -0.3,
            "reference\naxis",
            fontsize=fs - 1,
            color="0.35",
            ha="left",
            va="top",
        )
    )
    # the element: a short piece of the body along its local axis
    s = np.radians(slope)
    d, n = np.array([np.cos(s), np.sin(s)]), np.array([-np.sin(s), np.cos(s)])
    corners = [
        1.6 * d + 0.22 * n,
        -1.6 * d + 0.22 * n,
        -1.6 * d - 0.22 * n,
        1.6 * d - 0.22 * n,
    ]
    out.append(ax.add_patch(Polygon(corners, closed=True, color="0.8", ec=INK, lw=1.5)))
    out += ax.plot([0, 4.6 * d[0]], [0, 4.6 * d[1]], color=INK, lw=1.0, ls="-.")
    out.append(
        ax.text(4.7 * d[0], 4.7 * d[1], "element axis", fontsize=fs - 1, va="center")
    )
    out.append(ax.plot([0], [0], "o", ms=8, color=INK, zorder=5)[0])
    out.append(ax.text(-0.4, -0.45, "$m_r$", fontsize=fs, ha="right", va="top"))
    # velocity: U along the reference axis, v across it
    g = np.radians(rigid)
    tip = (4.2, 4.2 * np.tan(g))
    out.append(_arrow(ax, (0, 0), tip, color=GEOM, lw=2.0))
    out.append(ax.text(tip[0] + 0.1, tip[1] + 0.1, "velocity", fontsize=fs, color=GEOM))
    out.append(
        _arrow(ax, (tip[0], 0), tip, color=GEOM, lw=1.1, style="-|>", linestyle=":")
    )
    out.append(
        ax.text(
            tip[0] + 0.12, 0.7 * tip[1], "$v$", fontsize=fs, color=GEOM, va="center"
        )
    )
    out.append(
        ax.text(
            tip[0] + 0.1, -0.12, "$U$", fontsize=fs, color=GEOM, ha="left", va="top"
        )
    )
    # the slope's label below the axis, clear of the flight path above it
    arc = _arc(ax, (0, 0), 1.95, 0.0, slope, r"$(dy/dx)_r$", fs=fs, pad=1.0)
    arc[-1].set_position((1.9, -0.12))
    arc[-1].set_verticalalignment("top")
    out += arc
    out += _arc(ax, (0, 0), 3.35, 0.0, rigid, "$v/U$", fs=fs, pad=1.02)
    out += _arc(
        ax, (0, 0), 2.75, slope, rigid, r"$\alpha_r$", color=AERO, fs=fs + 1, pad=1.04
    )
    # loads at the station
    out.append(_arrow(ax, (0, -0.3), (0, -2.1), color=LOAD, lw=2.4))
    out.append(ax.text(0.15, -1.9, r"lift $q\,C_r\,\alpha_r$", color=LOAD, fontsize=fs))
    out.append(_arrow(ax, (-1.0, 0.3), (-1.0, 2.0), color=LOAD, lw=2.4))
    out.append(
        ax.text(
            -1.15,
            1.15,
            "inertia\n" r"$m_r U\dot\gamma$",
            color=LOAD,
            fontsize=fs,
            ha="right",
            va="center",
        )
    )
    out.append(
        ax.text(
            -3.2,
            -2.6,
            r"$F_r = m_r U\dot\gamma - q\,C_r\,\alpha_r$  (along $+y$)",
            fontsize=fs,
            va="top",
        )
    )
    # the flight path turns toward the lift
    th = np.linspace(np.radians(rigid + 90), np.radians(rigid + 50), 60)
    R = 6.0
    cx, cy = -R * np.cos(np.radians(rigid + 90)), -R * np.sin(np.radians(rigid + 90))
    px, py = cx + R * np.cos(th), cy + R * np.sin(th)
    keep = px > -3.3
    out += ax.plot(px[keep][:-1], py[keep][:-1], color="0.45", lw=1.2, ls="--")
    out.append(_arrow(ax, (px[-2], py[-2]), (px[-1], py[-1]), color="0.45", lw=1.2))
    out.append(
        ax.text(
            px[-1] + 0.15,
            py[-1] - 0.75,
            r"flight path, turning" "\n" r"at $\dot\gamma$ toward the lift",
            fontsize=fs - 1,
            color="0.3",
            va="top",
        )
    )
    out += _axes_key(ax, (-3.0, 2.3), fs=fs)
    _finish(ax, (-3.4, 7.4), (-3.2, 3.6))
    return out
