"""The continuous limit of a distributed vehicle.

:func:`refine` extrapolates any quantity of the lumped models of a
:class:`DistributedVehicle` over doubled meshes (Richardson, with the observed
order) to a stated tolerance.  :func:`continuous` is the one way a solver
written for lumped :class:`Vehicle` objects also takes a distributed vehicle:
the same arguments reach the lumped solver on every mesh, the named result
fields are extrapolated, and the result carries an ``error_estimate``.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from ..accuracy import CONTINUOUS_RTOL
from ..errors import AccuracyWarning, VehicleDataError
from .distributed import DistributedVehicle
from .vehicle import Vehicle

__all__ = [
    "N_MAX",
    "N_START",
    "N_STATIONS_MIN",
    "ORDER",
    "RefinedValue",
    "continuous",
    "refine",
    "require_lumped",
    "stations_for_modes",
]


#: Stations of the first mesh of the refinement (about), and the most allowed.
N_START = 30
N_MAX = 2100
#: The lumped model's convergence order (consistent lumping; see the module).
ORDER = 2.0
#: Safety factor on the asymptotic error estimate of the extrapolated value.
_SAFETY = 2.0
#: Doublings beyond the first mesh that a converged refinement needs (four
#: meshes: two Richardson values to compare).
_DOUBLINGS = 3


@dataclass(frozen=True)
class RefinedValue:
    """A quantity of the continuous limit, extrapolated from doubled meshes.

    Attributes
    ----------
    value : ndarray
        Richardson-extrapolated value (the units of the quantity); complex for
        a complex quantity, whose real and imaginary parts are extrapolated
        separately.
    error_estimate : ndarray
        Estimated absolute error of ``value`` (see :func:`refine`).
    observed_order : ndarray
        Convergence order observed on the last three meshes (expect 2).
    n_stations : int
        Stations of the finest mesh used.
    converged : bool
        True when ``error_estimate <= rtol |value|`` for every component.
    levels : tuple of (int, ndarray)
        (stations, raw value) on every mesh, coarsest first.
    """

    value: np.ndarray
    error_estimate: np.ndarray
    observed_order: np.ndarray
    n_stations: int
    converged: bool
    levels: tuple


def refine(
    dv: DistributedVehicle,
    quantity: Callable[[Vehicle], ArrayLike],
    *,
    rtol: float = CONTINUOUS_RTOL,
    n_start: int = N_START,
    n_max: int = N_MAX,
    what: str = "quantity",
    counts: np.ndarray | None = None,
    lump: Callable[[np.ndarray], Vehicle] | None = None,
    partial: bool = False,
) -> RefinedValue:
    """Continuous limit of a quantity of the lumped vehicle, by mesh doubling.

    The quantity is evaluated on ``dv.lumped`` meshes whose every segment is
    subdivided 1, 2, 4 ... times as finely as the first (about ``n_start``
    stations).  From the last three values Q_{k-2}, Q_{k-1}, Q_k the observed
    order is p = log2((Q_{k-1} - Q_{k-2}) / (Q_k - Q_{k-1})) and the
    Richardson value R_k = Q_k + (Q_k - Q_{k-1}) / (2^p - 1).  The error
    estimate (asymptotic, not a bound: the true error is at most twice it on
    the checks of docs/accuracy.md) is |R_k - R_{k-1}| (the previous value's
    error, so conservative for R_k); once three R are known and they
    converge with an observed order r >= p + 1/2, it is twice the asymptotic
    estimate of R_k's own error, 2 |R_k - R_{k-1}| / (2^r - 1).  Refinement
    stops when it is below ``rtol |R_k|`` for every component, or before a
    mesh would exceed ``n_max`` stations; then a warning says the tolerance
    was not reached.

    Parameters
    ----------
    dv : DistributedVehicle
        The vehicle.
    quantity : callable
        Vehicle -> float or 1-D array (any units), real or complex (a
        component's imaginary part is then refined like its real part; its
        error estimate is the modulus of the two parts' estimates).
    rtol : float, optional
        Relative tolerance on the extrapolated value (default 1e-8).
    n_start, n_max : int, optional
        About how many stations the first mesh has, and the most any may have.
    what : str, optional
        Name of the quantity, for the warning.
    counts : ndarray of int, optional
        The first mesh's elements per segment (instead of ``n_start``).
    lump : callable, optional
        counts -> the lumped mesh (default ``dv.lumped(counts=counts)``; the
        continuous-limit decorator passes its own, which lumps each mesh
        once for the whole refinement).
    partial : bool, optional
        Refine each component by itself: a component whose estimate meets
        ``rtol`` stops there, with that mesh's extrapolated value, error
        estimate and order (what refining it alone gives), while the others
        go on; ``quantity`` is then called as ``quantity(v, wanted)``, with
        ``wanted`` None (every component) or a boolean mask of the raw
        components still refined, and may leave the others NaN.

    Returns
    -------
    RefinedValue
        Value, error estimate, observed order, finest mesh, convergence flag.
    """
    if not (rtol > 0 and math.isfinite(rtol)):
        raise ValueError(f"rtol must be a number > 0 (got {rtol!r})")
    counts = dv.segment_counts(n_start) if counts is None else np.asarray(counts)
    levels: list[tuple[int, np.ndarray]] = []
    rich: list[np.ndarray] = []
    order = np.full(1, np.nan)
    err = np.full(1, np.inf)
    cplx = False  # a complex quantity is refined as its real and imaginary parts
    # partial: the components settled so far, and their value, error, order
    settled = held = None
    while True:
        v = dv.lumped(counts=counts) if lump is None else lump(counts)
        if not partial:
            raw = quantity(v)
        elif settled is None or not settled.any():
            raw = quantity(v, None)
        else:
            m = settled.size // 2 if cplx else settled.size
            wanted = ~(settled[:m] & settled[m:]) if cplx else ~settled
            raw = quantity(v, wanted)
        raw = np.atleast_1d(np.asarray(raw))
        if np.iscomplexobj(raw) and not cplx:
            cplx = True  # the meshes before were real: zero imaginary parts
            levels = [(n, np.concatenate([a, 0.0 * a])) for n, a in levels]
            rich = [np.concatenate([a, 0.0 * a]) for a in rich]
            if settled is not None:
                settled = np.concatenate([settled, settled])
                held = [np.concatenate([a, 0.0 * a]) for a in held]
        q = np.concatenate([raw.real, raw.imag]) if cplx else raw.astype(float)
        levels.append((v.n_stations, q))
        if len(levels) >= 3:
            q0, q1, q2 = (lv[1] for lv in levels[-3:])
            d1, d2 = q1 - q0, q2 - q1
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = d1 / d2
                order = np.where(ratio > 1, np.log2(np.abs(ratio)), np.nan)
            # where the order is not observable (exact, or noise), use the
            # model's order; the error estimate below still judges the result
            p = np.where(np.isfinite(order), np.clip(order, 0.5, 8.0), ORDER)
            rich.append(q2 + d2 / (2.0**p - 1.0))
            if len(rich) >= 2:
                err = np.abs(rich[-1] - rich[-2])
            if len(rich) >= 3:
                # the extrapolated values converge too (order r, observed);
                # where r clearly exceeds p the asymptotic estimate of
                # R_k's own error is |R_k - R_{k-1}| / (2^r - 1), taken twice
                # for safety (the asymptotic estimate can be a little short)
                e1 = np.abs(rich[-2] - rich[-3])
                with np.errstate(divide="ignore", invalid="ignore"):
                    r = np.log2(e1 / err)
                    # (r <= 0 gives 1/0: such a component is not "fast" below)
                    shrink = _SAFETY / (2.0 ** np.clip(r, 0, 8.0) - 1.0)
                fast = np.isfinite(r) & (r >= p + 0.5)
                err = np.where(fast, err * np.minimum(shrink, 1.0), err)
            scale = np.maximum(np.abs(rich[-1]), np.abs(q2))
            exact = np.abs(d2) <= 4 * np.finfo(float).eps * scale
            ok = (err <= rtol * scale) | exact
            if len(rich) >= 2 and partial:
                if settled is None:
                    settled = np.zeros(q.size, dtype=bool)
                    held = [np.zeros(q.size) for _ in range(3)]
                new = ok & ~settled
                if cplx:  # a component settles when both of its parts have
                    m = q.size // 2
                    both = new[:m] | settled[:m], new[m:] | settled[m:]
                    new &= np.concatenate([both[0] & both[1]] * 2)
                now = (rich[-1], np.where(exact, np.abs(d2), err), order)
                for a, b in zip(held, now, strict=True):
                    a[new] = np.broadcast_to(b, q.shape)[new]
                settled |= new
                if settled.all():
                    return _refined(*held, levels, True, cplx)
            elif len(rich) >= 2 and np.all(ok):
                err = np.where(exact, np.abs(d2), err)
                return _refined(rich[-1], err, order, levels, True, cplx)
        if 2 * v.n_stations > n_max:
            break
        counts = 2 * counts
    value = rich[-1] if rich else levels[-1][1]
    if settled is not None:  # the settled components as they settled
        value, err, order = (
            np.where(settled, a, np.broadcast_to(b, value.shape))
            for a, b in zip(held, (value, err, order), strict=True)
        )
    warnings.warn(
        f"{dv.name}: the {what} did not reach rtol = {rtol:g} within "
        f"{levels[-1][0]} stations (estimated relative error "
        f"{np.max(err / np.maximum(np.abs(value), 1e-300)):.2g}); "
        "the value is the best extrapolation available",
        AccuracyWarning,
        stacklevel=4,
    )
    return _refined(value, err, order, levels, False, cplx)


def _refined(value, err, order, levels, converged, cplx) -> RefinedValue:
    """The RefinedValue; a complex quantity's parts joined again (its error the
    modulus of the parts' errors, its order the real part's where observed)."""
    if cplx:
        n = value.size // 2
        err, order = (np.broadcast_to(a, value.shape) for a in (err, order))
        value = value[:n] + 1j * value[n:]
        # the order observed on the real part, else on the imaginary part
        order = np.where(np.isfinite(order[:n]), order[:n], order[n:])
        err = np.hypot(err[:n], err[n:])
        levels = [(k, a[:n] + 1j * a[n:]) for k, a in levels]
    return RefinedValue(value, err, order, levels[-1][0], converged, tuple(levels))


def require_lumped(vehicle, what: str) -> None:
    """Refuse a distributed vehicle for a solver of lumped ones, in one line."""
    if not isinstance(vehicle, Vehicle):
        raise ValueError(
            f"{what} needs a lumped vehicle (got a {type(vehicle).__name__}); for "
            "a distributed vehicle, pass one of its meshes, dv.lumped(n)"
        )


#: The fewest stations a lumped mesh may have (``n_stations``): a free-free
#: beam of p stations has p - 2 elastic degrees of freedom, so 3 is the
#: smallest mesh with one.
N_STATIONS_MIN = 3


def _check_limit_options(rtol, n_stations) -> None:
    """Refuse, in one line, a continuous-limit option that would be dropped or
    misread: rtol with n_stations (one mesh has no tolerance), an n_stations
    that is not an integer >= 3 (segment_counts would round it to some mesh),
    an rtol that is not a finite number > 0."""
    if rtol is not None and n_stations is not None:
        raise ValueError(
            f"rtol and n_stations cannot be given together (got rtol={rtol!r}, "
            f"n_stations={n_stations!r}): n_stations solves one lumped mesh, "
            "without extrapolation or tolerance; rtol sets the tolerance of the "
            "continuous limit; give one of them"
        )
    if n_stations is not None and (
        isinstance(n_stations, bool)
        or not isinstance(n_stations, numbers.Integral)
        or n_stations < N_STATIONS_MIN
    ):
        raise ValueError(
            f"n_stations must be an integer >= {N_STATIONS_MIN} (got {n_stations!r})"
        )
    if rtol is not None and (
        isinstance(rtol, bool)
        or not isinstance(rtol, numbers.Real)
        or not (rtol > 0 and math.isfinite(rtol))
    ):
        raise ValueError(f"rtol must be a finite number > 0 (got {rtol!r})")


def stations_for_modes(arguments: Mapping[str, object]) -> int:
    """The fewest stations a lumped mesh needs for ``arguments["n_modes"]``
    elastic modes: n_modes + 2 (the two rigid-body modes of a free-free
    beam); 0 when n_modes is not a positive integer (the lumped solver then
    refuses it in its own words).  For the ``min_stations`` hook of
    :func:`continuous`."""
    n = arguments.get("n_modes")
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        return 0
    return int(n) + 2


def _vector(values: list) -> np.ndarray:
    out = np.concatenate([np.atleast_1d(np.asarray(v)) for v in values])
    return out if np.iscomplexobj(out) else out.astype(float)


#: Result fields that are a divergence dynamic pressure [Pa].
_DIVERGENCE = ("q_div", "q_div_Pa")


def _unsettled(
    dv: DistributedVehicle,
    field: str,
    value,
    n_with: int,
    n_without: int,
    what: str,
    q: float | None,
) -> str:
    """The message for a result that exists on one mesh and not on another:
    where it stands, why the limit is not established, and what to change."""
    try:
        shown = f"{float(value):.3g}"
    except (TypeError, ValueError):
        shown = "a value"
    headers = (dv.headers or {}).get("properties.csv") or {}
    lift = headers.get("dcna_s_dx", "dcna_s_dx")
    ei = headers.get("ei", "ei")
    where = f"{dv._where('properties.csv')}, columns {lift} and {ei}"
    unit = " Pa" if field in _DIVERGENCE else ""
    found = (
        f"{field} = {shown}{unit} on the {n_with}-station lumped mesh and none "
        f"on the {n_without}-station one"
    )
    if field in _DIVERGENCE:
        ratio = ""
        if q:
            ratio = f", {float(value) / q:.2g} times the flight q = {q:g} Pa"
        return (
            f"{where}: {dv.name} barely diverges ({found}{ratio}): its "
            "divergence is so weak that round-off decides on each mesh whether "
            f"it exists, so the {what} of the continuous vehicle is not "
            "established; to get an answer, change the lift distribution or EI "
            "so that the vehicle clearly diverges or clearly does not, or "
            "solve one lumped mesh (the n_stations argument of the API)"
        )
    return (
        f"{where}: {found}, so the {what} of the continuous vehicle is not "
        "established (the quantity is at the edge of existing for these "
        "data); to get an answer, change the lift distribution or EI, or solve "
        "one lumped mesh (the n_stations argument of the API)"
    )


class _Restart(Exception):
    """A resolution-limited field None on the refinement's first mesh was
    found on a finer one (:func:`continuous`): the refinement starts again
    from the coarsest mesh that found it."""


def continuous(
    *,
    refined: Mapping[str, str],
    what: str,
    rtol: float = CONTINUOUS_RTOL,
    n_max: int = N_MAX,
    n_max_per_first: int | None = 8,
    base: str = "coarse",
    lumped_only: Mapping[str, str] | None = None,
    exact: Callable[[dict], bool] | None = None,
    mesh_arguments: Callable[[DistributedVehicle, dict], Callable] | None = None,
    finish: Callable[[object, DistributedVehicle, dict], dict] | None = None,
    resolved: Mapping[str, str] | None = None,
    min_stations: Callable[[Mapping[str, object]], int] | None = None,
    partial: Callable[..., object] | None = None,
):
    """Let a solver of lumped Vehicles take a DistributedVehicle too.

    The decorated function keeps the solver's signature and adds two
    keyword-only arguments for distributed vehicles: ``rtol`` (the relative
    tolerance of the continuous limit, a finite number > 0; default ``rtol``
    here) or ``n_stations`` (an integer >= 3: solve the lumped vehicle of
    about that many stations instead, no extrapolation); giving both is an
    error, as one mesh has no tolerance.  A lumped vehicle goes straight to
    the solver; giving it ``rtol`` or ``n_stations`` is an error.

    For a distributed vehicle every other argument reaches the lumped solver on
    every mesh (so an option it cannot take is its own clear error), and:

    * each result field named in ``refined`` (field -> its ``error_estimate``
      key) that is not None on the first mesh is extrapolated by
      :func:`refine`; a field that is None there is confirmed None on a mesh
      four times finer, and a field that exists on one mesh and not another is
      a :class:`VehicleDataError` (the continuous limit is not defined);
    * the result is the solver's on the first mesh (``base="coarse"``, for
      results whose other fields are exact on every mesh) or the finest
      (``base="fine"``), with the extrapolated values and an
      ``error_estimate``: each key's estimated absolute error (an array for
      an array field; an asymptotic estimate, not a bound),
      ``observed_order`` (for one field; else a dict by key),
      ``n_stations`` (finest mesh), ``rtol`` and ``converged``.

    Parameters
    ----------
    refined : mapping of str to str
        Result field -> its key in ``error_estimate``.
    what : str
        Name of the quantity, for messages.
    rtol, n_max : float, int
        Default tolerance and the most stations of any mesh.
    n_max_per_first : int or None
        The cap is at least this many times the first mesh (8: three doublings
        beyond it, which Richardson needs), so that a finely tabulated vehicle
        is refined too; None keeps ``n_max`` as a hard cap (for a solver whose
        cost makes more stations impractical).
    base : {"coarse", "fine"}
        Which mesh's result carries the other fields.
    lumped_only : mapping of str to str, optional
        Arguments that apply to lumped vehicles only -> what to do instead,
        for the error message if one is given with a distributed vehicle.
    exact : callable, optional
        ``exact(arguments)`` True: the refined fields are exact on every mesh
        (no refinement; zero error estimate).
    mesh_arguments : callable, optional
        ``mesh_arguments(dv, arguments)`` returns ``f(v, counts) -> dict`` of
        further keyword arguments for the lumped solve on each mesh.
    finish : callable, optional
        ``finish(result, dv, arguments)`` returns fields to replace on the
        final result (derived fields, ones that have no meaning in the limit).
    resolved : mapping of str to str, optional
        Refined fields whose existence depends on the mesh's resolution ->
        the result field holding how far a mesh searched for them (a root
        above a mesh's reach is None there).  Where such a field is None on
        the first mesh and found on one four times finer beyond the first
        mesh's reach, the refinement starts from finer meshes (doubling)
        until the first mesh finds it.  Such a field is searched on every
        mesh of the refinement (``partial`` too), and where one finds it the
        refinement starts again from the coarsest mesh that did (beyond the
        first mesh's reach or within it: a mesh's own root can lie just
        beyond its reach while the limit's lies within it), keeping the
        meshes solved so far; a mesh past ``n_max``, or the field gone again
        on a finer mesh, is a VehicleDataError (the limit is not
        established).
    min_stations : callable, optional
        ``min_stations(arguments)`` (the arguments with their defaults) is the
        fewest stations the lumped solver takes for them, for example
        :func:`stations_for_modes` (n_modes + 2).  The first mesh (about
        ``N_START`` stations) is doubled until it has that many; where the
        three doublings beyond it that Richardson needs would then exceed the
        cap of the refinement (``n_max``, or ``n_max_per_first`` times the
        mesh of ``N_START`` stations), a ValueError says to give
        ``n_stations`` instead.
    partial : callable, optional
        ``partial(v, fields, **arguments)`` solves the lumped mesh ``v`` for
        the refined ``fields`` only (a frozenset of names in ``refined``):
        with it each refined field is refined by itself (:func:`refine`'s
        ``partial``), so that a field whose estimate has met the tolerance is
        not computed on the finer meshes the others still need.  Its result
        must hold every other field as the full solve has it, but for the
        refined fields not asked for, their ``resolved`` partners (taken from
        the finest mesh that solved the field) and what ``finish``
        recomputes.
    """

    def wrap(solve):
        sig = inspect.signature(solve)
        first = next(iter(sig.parameters))

        @functools.wraps(solve)
        def front(vehicle, *args, rtol: float | None = None, n_stations=None, **kw):
            if isinstance(vehicle, Vehicle):
                if rtol is not None or n_stations is not None:
                    given = "rtol" if rtol is not None else "n_stations"
                    raise ValueError(
                        f"{given} applies to distributed vehicles only (the "
                        f"continuous limit); {vehicle.name} is a lumped vehicle"
                    )
                with vehicle._honest_errors():  # said of a vehicle changed in code
                    return solve(vehicle, *args, **kw)
            if not isinstance(vehicle, DistributedVehicle):
                raise TypeError(
                    f"{solve.__name__} takes a Vehicle or a DistributedVehicle "
                    f"(got {type(vehicle).__name__})"
                )
            bound = sig.bind(vehicle, *args, **kw)
            arguments = dict(bound.arguments)
            del arguments[first]
            for name, instead in (lumped_only or {}).items():
                if arguments.get(name) is not None:
                    raise ValueError(
                        f"{name} applies to lumped vehicles only; {vehicle.name} "
                        f"is a distributed vehicle: {instead}"
                    )
            _check_limit_options(rtol, n_stations)
            tol = default_rtol if rtol is None else rtol
            needed = 0
            if min_stations is not None:
                full = sig.bind(vehicle, *args, **kw)
                full.apply_defaults()
                needed = min_stations(full.arguments)
            if arguments.get("joints") is False and vehicle.joint_x.size:
                # rigid joints, spread or point, before any mesh is lumped (a
                # spread joint is part of the meshes' EI, which the lumped
                # solver's joints=False cannot see)
                vehicle = vehicle.without_joints()
            return _solve_limit(vehicle, solve, arguments, tol, n_stations, needed)

        params = list(sig.parameters.values())
        kinds = inspect.Parameter.KEYWORD_ONLY
        extra = [
            inspect.Parameter("rtol", kinds, default=None, annotation="float | None"),
            inspect.Parameter(
                "n_stations", kinds, default=None, annotation="int | None"
            ),
        ]
        var_kw = [p for p in params if p.kind is inspect.Parameter.VAR_KEYWORD]
        plain = [p for p in params if p.kind is not inspect.Parameter.VAR_KEYWORD]
        front.__signature__ = sig.replace(parameters=plain + extra + var_kw)
        front.lumped = solve
        return front

    default_rtol = rtol

    def _first_mesh(dv, arguments, needed, lump) -> np.ndarray:
        """Elements per segment of the refinement's first mesh: about N_START
        stations, doubled until it has ``needed``."""
        counts = dv.segment_counts(N_START)
        natural = n = lump(counts).n_stations
        if n >= needed:
            return counts
        while n < needed:
            counts = 2 * counts
            n = lump(counts).n_stations
        cap = n_max
        if n_max_per_first is not None:
            cap = max(n_max, n_max_per_first * natural)
        if 2**_DOUBLINGS * n > cap:
            given = ", ".join(f"{k}={v!r}" for k, v in arguments.items())
            raise ValueError(
                f"{what} of {dv.name}: {given} needs lumped meshes of at least "
                f"{needed} stations; the continuous limit would start from a "
                f"{n}-station mesh and refine to {2**_DOUBLINGS} times as many "
                f"stations, past its cap of {cap}: to solve one lumped mesh "
                f"instead, give the n_stations argument of the API (an integer "
                f">= {needed})"
            )
        return counts

    def _solve_limit(dv, solve, arguments, tol, n_stations, needed):
        extra = (
            (lambda v, counts: {})
            if mesh_arguments is None
            else (mesh_arguments(dv, arguments))
        )

        # each mesh is solved once (for the fields asked; None: all of them)
        solved: dict[bytes, tuple[frozenset | None, object]] = {}
        lumped: dict[bytes, Vehicle] = {}  # ... and lumped once
        counts_of: dict[int, np.ndarray] = {}  # id of a mesh -> its counts
        # refined field -> (stations, key) of the finest mesh that solved it
        computed: dict[str, tuple[int, bytes]] = {}

        def lump(counts) -> Vehicle:
            counts = np.asarray(counts, dtype=int)
            key = counts.tobytes()
            if key not in lumped:
                lumped[key] = v = dv.lumped(counts=counts)
                counts_of[id(v)] = counts  # (lumped keeps v, so the id stays its own)
            return lumped[key]

        def at(counts, v=None, fields: frozenset | None = None):
            """The lumped solve of the mesh ``counts`` (for ``fields`` only
            where given, with ``partial``), once."""
            key = counts.tobytes()
            has = solved.get(key)
            short = has is not None and has[0] is not None  # solved in part
            if has is None or (short and (fields is None or fields - has[0])):
                v = lump(counts) if v is None else v
                more = extra(v, counts)
                try:
                    if fields is None or partial is None:
                        result, fields = solve(v, **arguments, **more), None
                    else:
                        result = partial(v, fields, **arguments, **more)
                except VehicleDataError as e:  # name the files dv has, not the mesh's
                    raise VehicleDataError(dv.mesh_message(str(e), v)) from None
                solved[key] = has = (fields, result)
                n = lump(counts).n_stations
                for f in refined if fields is None else fields:
                    if computed.get(f, (-1,))[0] < n:
                        computed[f] = (n, key)
            return has[1]

        def appears(result, fields) -> None:
            for f in fields:
                if getattr(result, f) is not None:
                    raise VehicleDataError(
                        _unsettled(
                            dv,
                            f,
                            getattr(result, f),
                            lump(4 * counts).n_stations,
                            lump(counts).n_stations,
                            what,
                            arguments.get("q", dv.dynamic_pressure),
                        )
                    )

        def done(result, values, estimate):
            result = replace(result, **values, error_estimate=estimate)
            if finish is not None:
                result = replace(result, **finish(result, dv, arguments))
            return result

        if n_stations is not None:
            return done(at(dv.segment_counts(n_stations)), {}, None)
        counts = _first_mesh(dv, arguments, needed, lump)

        def beyond_reach(coarse, counts) -> bool:
            """A resolution-limited field None here, found four times finer
            beyond this mesh's reach."""
            finer = 4 * counts
            if not resolved or lump(finer).n_stations > n_max:
                return False
            for f, searched in resolved.items():
                if getattr(coarse, f) is None:
                    value, reach = getattr(at(finer), f), getattr(coarse, searched)
                    if value is not None and reach is not None and abs(value) > reach:
                        return True
            return False

        def found_later(late, counts) -> np.ndarray | None:
            """The coarsest mesh finer than ``counts`` on which a field of
            ``late`` (resolution-limited, None on the mesh ``counts``) was
            found, to start the refinement from; None if none was."""
            n_first = lump(counts).n_stations
            found = []
            for key, (fs, r) in solved.items():
                mesh = np.frombuffer(key, dtype=counts.dtype)
                n = lump(mesh).n_stations
                for f in late:
                    if n > n_first and (fs is None or f in fs):
                        if getattr(r, f) is not None:
                            found.append((n, f, mesh))
            if not found:
                return None
            n, f, mesh = min(found, key=lambda nfm: nfm[0])
            if n > n_max:  # no refinement can start there
                raise VehicleDataError(
                    _unsettled(
                        dv,
                        f,
                        getattr(solved[mesh.tobytes()][1], f),
                        n,
                        n_first,
                        what,
                        arguments.get("q", dv.dynamic_pressure),
                    )
                )
            return mesh

        def quantity_of(coarse, counts, names, shapes, cuts, late):
            """The refined fields of a lumped mesh as one vector
            (:func:`refine`'s quantity) for the refinement from ``coarse``."""

            def quantity(v: Vehicle, wanted=None) -> np.ndarray:
                here = counts_of[id(v)]  # v is one of lump's meshes
                if wanted is None:
                    asked = names
                else:  # the fields with a component still refined
                    parts = np.split(wanted, cuts)
                    asked = [f for f, w in zip(names, parts, strict=True) if w.any()]
                fields = None if wanted is None else frozenset(asked + late)
                r = at(here, v, fields)
                if any(getattr(r, f) is not None for f in late):
                    raise _Restart  # found here: start the refinement here
                vals = [
                    getattr(r, f) if f in asked else np.full(shape, np.nan)
                    for f, shape in zip(names, shapes, strict=True)
                ]
                if any(val is None for val in vals):
                    gone = names[[val is None for val in vals].index(True)]
                    raise VehicleDataError(
                        _unsettled(
                            dv,
                            gone,
                            getattr(coarse, gone),
                            lump(counts).n_stations,
                            v.n_stations,
                            what,
                            arguments.get("q", dv.dynamic_pressure),
                        )
                    )
                return _vector(vals)

            return quantity

        while True:  # (a start from a finer first mesh goes round again)
            coarse = at(counts)
            while beyond_reach(coarse, counts):
                counts = 2 * counts
                coarse = at(counts)
            names = [f for f in refined if getattr(coarse, f) is not None]
            # a field None on the first mesh is confirmed None on one four
            # times finer (after the refinement, which usually solves that
            # mesh anyway); a resolution-limited one is searched on every
            # mesh, and where one finds it, the refinement starts again from
            # the coarsest such mesh (its reach there is the first's)
            absent = [f for f in refined if f not in names]
            late = [f for f in absent if f in (resolved or {})]
            if not names:
                at(4 * counts)
                restart = found_later(late, counts)
                if restart is not None:
                    counts = restart
                    continue
                appears(at(4 * counts), absent)
                return done(coarse, {}, None)
            shapes = [np.shape(getattr(coarse, f)) for f in names]
            if exact is not None and exact(arguments):
                values = {f: getattr(coarse, f) for f in names}
                errors = [np.zeros(shape) for shape in shapes]
                order = [np.full(shape, np.nan) for shape in shapes]
                n_fine, converged, result = 0, True, coarse
                break
            sizes = [int(np.prod(shape)) for shape in shapes]
            cuts = np.cumsum(sizes)[:-1]
            quantity = quantity_of(coarse, counts, names, shapes, cuts, late)

            cap = n_max
            if n_max_per_first is not None:
                cap = max(n_max, n_max_per_first * lump(counts).n_stations)
            try:
                res = refine(
                    dv,
                    quantity,
                    rtol=tol,
                    n_max=cap,
                    what=what,
                    counts=counts,
                    lump=lump,
                    partial=partial is not None,
                )
            except _Restart:
                # stopped on the first mesh that found a late field, before
                # the refinement could warn of a tolerance it will not need
                # (review finding: a discarded refinement's "did not reach
                # rtol" had been said, and raised under an "error" filter)
                counts = found_later(late, counts)
                continue
            finest = counts * 2 ** (len(res.levels) - 1)
            result = coarse if base == "coarse" else at(finest, fields=frozenset())
            if base != "coarse" and solved[finest.tobytes()][0] is not None:
                # the partners of the fields the finest mesh did not solve:
                # from the finest mesh that did
                done_here = solved[finest.tobytes()][0]
                result = replace(
                    result,
                    **{
                        searched: getattr(solved[computed[f][1]][1], searched)
                        for f, searched in (resolved or {}).items()
                        if f in refined and f not in done_here
                    },
                )
            # (with fewer than three meshes the order and the error are one
            # unknown, nan and inf, for every component)
            split = [
                np.split(np.broadcast_to(a, res.value.shape), cuts)
                for a in (res.value, res.error_estimate, res.observed_order)
            ]
            order = split[2]
            values = {
                f: (v[0].item() if shape == () else v)
                for f, v, shape in zip(names, split[0], shapes, strict=True)
            }
            errors = split[1]
            n_fine, converged = res.n_stations, res.converged
            break
        others = [f for f in absent if f not in late]
        if others:
            appears(at(4 * counts), others)
        keys = [refined[f] for f in names]

        def form(a, shape):
            return float(np.asarray(a).reshape(-1)[0]) if shape == () else np.asarray(a)

        estimate: dict = {
            k: form(e, shape) for k, e, shape in zip(keys, errors, shapes, strict=True)
        }
        orders = [form(o, shape) for o, shape in zip(order, shapes, strict=True)]
        estimate["observed_order"] = (
            orders[0] if len(keys) == 1 else dict(zip(keys, orders, strict=True))
        )
        estimate.update(n_stations=n_fine, rtol=tol, converged=converged)
        return done(result, values, estimate)

    return wrap
