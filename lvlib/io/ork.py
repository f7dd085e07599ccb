r"""Read OpenRocket designs (``.ork``) into a flexible-vehicle description.

An ``.ork`` file is a ZIP archive holding one XML document, ``rocket.ork``
(OpenRocket also accepts the XML plain or gzipped, and so does
:func:`read_ork`).  The XML holds the component tree, materials (a density
only) and, optionally, stored simulations.  :func:`read_ork` returns an
:class:`OrkRocket`: the components with absolute positions, masses (volume
times density, with OpenRocket's overrides), a mass-per-length distribution,
the bending stiffness EI from the tube walls and lvlib's material table
(``materials.toml``), the elastic joints at tube interfaces, the Barrowman
lift distribution and the stored flight histories.  :func:`to_distributed`
turns it into lvlib's :class:`~lvlib.distributed.DistributedVehicle`.

Coordinates.  Everything in an :class:`OrkRocket` is measured **from the nose
tip aft** (x_nose, as OpenRocket does).  lvlib's vehicles measure from the
tail forward; :func:`to_distributed` converts with x_tail = L - x_nose (L the
length of the body) and reverses the rows.

Positions (checked against OpenRocket's public source, ``AxialMethod`` and
``RocketComponent.setAfter``): body components (nose cone, body tube,
transition) of a stage stack one after the other from the stage's top; the
stages stack the same way from the nose.  Every other component is placed
relative to its parent's top by its ``<axialoffset method=...>``: ``top``
(offset from the parent's top to its own top), ``middle`` (offset between the
two middles), ``bottom`` (offset between the two bottoms) and ``absolute``
(from the nose tip).  Line instances (rings, lugs, rail buttons) repeat at
``instanceseparation``.

Masses (OpenRocket stores none unless overridden): volume times density per
component: shells of revolution integrated with the wall thickness normal to
the surface, shoulders and their caps included; fins from the planform area
times thickness, tabs and fillets; recovery devices from their surface and line
densities.  ``overridemass`` replaces a component's own mass (an assembly's
override sits at its children's CG), ``overridecg`` moves its CG to the given
distance from its top, and ``overridesubcomponentsmass`` /
``overridesubcomponentscg`` (or the older ``overridesubcomponents``, both)
make the override stand for the whole subtree, as OpenRocket's
``MassCalculation`` does.  Each component's mass is spread over its own axial
extent (a uniform, linear or, for shells, sliced distribution); an override
that moves the CG keeps the mass in that extent with a linear density of the
right centroid where one exists (centroid in the middle third), else the mass
becomes a point mass at the CG.  The motor's mass is not in the design: it
comes from a stored simulation's "Motor mass" history, spread uniformly over
the motor (its length and the mount's overhang are in the file).

Stiffness: EI(x) = sum of E (pi/4)(R_o^4 - R_i^4) over the shells at x: body
tubes, nose cones and transitions (their wall), couplers and nose or
transition shoulders (in parallel with the tube over their overlap: the
coupler is assumed bonded or tightly fitted, the slip of the fit being lumped
into the joint), and coaxial inner tubes when ``bonded_inner_tubes`` (the
centering rings are assumed to bond them to the body; of a cluster mount only
its centre tube counts, where the layout has one, and off-axis tubes never
do).  Fins, rings, bulkheads and the motor casing add no stiffness.
E comes from ``materials.toml`` by the material's name; an unknown material
of a component whose stiffness is used is an error naming the component, and
``materials=`` adds or overrides entries.

Joints: every interface between consecutive body components spanned by a
coupler or a shoulder is an elastic joint of rotational flexibility kappa
[rad/(N m)].  The default, an **assumption** and not a measurement, makes the
joint as flexible as one diameter of the adjoining tube:
kappa = D / (E I)_tube, with the weaker of the two tubes.  Slip-fit hobby
joints are rarely stiffer than that and often softer; a ring-down (tap) test
of the real rocket is the way to calibrate it, and ``joint_kappa=`` overrides
it (one value for all joints, or a mapping by joint label or index).  An
interface with nothing spanning it is taken as continuous (the same tube drawn
in two parts) and listed in :attr:`OrkRocket.notes`.

Lift (Barrowman as OpenRocket implements it, ``SymmetricComponentCalc`` and
``FinSetCalc``): a nose cone or transition contributes d(C_N_alpha S)/dx =
2 dA/dx along its length (so C_N_alpha S = 2 (A_aft - A_fore), the CP at
(L A_aft - V)/(A_aft - A_fore)); a body tube nothing; OpenRocket's body-lift
term (Galejs, K = 1.1) is quadratic in alpha, its slope at alpha = 0 vanishes
and lvlib drops it.  A fin set contributes (N/2) C_N_alpha1 S (1 + tau) times
the fin-fin interference factor of OpenRocket (0.948, 0.913, 0.854, 0.81 for
5-8 fins, 0.75 beyond), tau = r/(s + r); C_N_alpha1 S is Diederich's
2 pi s^2 / (1 + sqrt(1 + (1 - M^2)(s^2/(A cos Gamma_c))^2)) up to Mach 0.9,
2 A/beta from Mach 1.5 (the linear term of Busemann's expansion; OpenRocket
tabulates 2/beta at steps of 0.1 in Mach and interpolates linearly), and the
quartic through the two ends' values and slopes (zero curvature at 0.9) in
between.  N/2 is the roll average of sum sin^2 over the fins (exact for three
or more fins).  The fin's CP lies at the mean aerodynamic chord's leading edge
plus k(M) MAC: k = 1/4 to Mach 0.5, (AR beta - 0.67)/(2 AR beta - 1) from
Mach 2 (AR = 2 s^2/A), and the quintic with OpenRocket's six end conditions in
between.  The fin's C_N_alpha S is spread uniformly over the widest interval
of its root chord centred on that CP, so its total and its moment are exact.
Slender-body theory: the body terms ignore Mach, as OpenRocket does.

Limits, stated: trapezoidal, elliptical and free-form fin sets are read (tube
fins, pods and parallel boosters are not: a clear error); fins on a
transition use the radius at their root's leading edge; a cluster motor mount
(one of OpenRocket's named layouts, :data:`CLUSTER_TUBES`; any other name is
an error) adds the mass of all its tubes at the mount's axial place, and
stiffness from its centre tube only; the motor mass is spread uniformly over
the motor (the propellant's real burn-back is not in the file).

Security and bounds: the file is read from its path only (nothing else is
opened; the XML may not have a DTD, entities or external references, via
:mod:`defusedxml`); its size, the decompressed size, the ZIP entry count, the
element count and the nesting depth are capped (``MAX_*`` below); every error
is one :class:`~lvlib.vehicle.VehicleDataError` line naming the file, the
element (its path in the XML) and what is wrong.  Numbers are plain decimal
numerals (:func:`lvlib.io.tables.parse_number`: no digit-group underscores,
no non-ASCII digits).  What would otherwise reach the checks of
:class:`~lvlib.model.DistributedVehicle` (whose messages name a vehicle
folder's files) is checked here against the .ork: the reference diameter
(> 0, and within :data:`REFERENCE_FACTOR` of the body's largest diameter when
custom), a design with mass, finite masses and tabulated values, body and
motor lengths, and the stored flight columns lvlib uses (magnitudes >= 0,
bounded so that q = rho V^2 / 2 cannot overflow).
"""

from __future__ import annotations

import gzip
import io
import math
import re
import tomllib
import warnings
import zipfile
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from xml.etree.ElementTree import Element, ParseError

import numpy as np

from ..errors import VehicleDataError
from ..model import DistributedVehicle
from .tables import parse_number

__all__ = [
    "Barrowman",
    "FlightHistory",
    "Joint",
    "Material",
    "Motor",
    "OrkComponent",
    "OrkRocket",
    "default_materials",
    "read_ork",
    "to_distributed",
]

#: Largest file read [bytes] (the archive or the XML as stored).
MAX_FILE_BYTES = 64 * 2**20
#: Largest decompressed XML [bytes].
MAX_XML_BYTES = 128 * 2**20
#: Most entries in the ZIP archive.
MAX_ZIP_ENTRIES = 1000
#: Most XML elements in the document.
MAX_ELEMENTS = 500_000
#: Deepest nesting of XML elements.
MAX_DEPTH = 100
#: Most components in the rocket.
MAX_COMPONENTS = 5000
#: Slices of a nose cone or transition in the distributions.
SHELL_SLICES = 12
#: Components shorter than this fraction of the rocket are point masses.
POINT_FRACTION = 0.01
#: An integer as the file may write it: ASCII digits and an optional sign.
_INTEGER = re.compile(r"[+-]?[0-9]+")
#: Grid quantum [m]: positions are snapped to it so that equal sums agree.
_QUANTUM = 1e-9
#: Gauss-Legendre nodes on [0, 1] for the shell integrals.
_GL_T, _GL_W = np.polynomial.legendre.leggauss(8)
_GL_T, _GL_W = 0.5 * (_GL_T + 1.0), 0.5 * _GL_W

_BODY = ("nosecone", "bodytube", "transition")
_FINS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")
_INNER = (
    "innertube",
    "tubecoupler",
    "engineblock",
    "centeringring",
    "bulkhead",
    "masscomponent",
    "parachute",
    "streamer",
    "shockcord",
    "launchlug",
    "railbutton",
)
_UNSUPPORTED = {
    "tubefinset": "tube fin sets",
    "podset": "pod sets",
    "parallelstage": "parallel (booster) stages",
    "boosterset": "parallel (booster) stages",
}
#: OpenRocket's motor-mount cluster configurations, as its files name them
#: in ``<clusterconfiguration>``: the number of tubes, and whether one of them
#: sits at the cluster's centre.  From OpenRocket's list of configurations
#: (``ClusterConfiguration``), by the geometry each name stands for: a row
#: of 1 to 4 tubes side by side ("single", "double", "3-row", "4-row"); a
#: ring of N tubes round an empty centre ("N-ring"); a centre tube inside a
#: ring of N, so N + 1 tubes ("N-star", N = 3 to 6); a 3 x 3 square grid
#: (9 tubes, the middle one central); and a centre tube inside a ring of 8
#: ("9-star", 9 tubes).  In every layout the tubes' centroid is the cluster's
#: centre (rows and grids are symmetric, rings evenly spaced), so the
#: cluster's CG lies on the mount's axis, at the tubes' common mid-length.
#: The ring tubes' offsets add sum m r^2 / 2 to the pitch inertia, which the
#: beam model leaves out as it does each tube's own cross-section (for a
#: "3-star" of 38 mm tubes in a 1.3 m rocket, 8e-4 of its pitch inertia).
CLUSTER_TUBES: Mapping[str, tuple[int, bool]] = MappingProxyType(
    {
        "single": (1, True),
        "double": (2, False),
        "3-row": (3, True),
        "4-row": (4, False),
        "3-ring": (3, False),
        "4-ring": (4, False),
        "5-ring": (5, False),
        "6-ring": (6, False),
        "3-star": (4, True),
        "4-star": (5, True),
        "5-star": (6, True),
        "6-star": (7, True),
        "9-grid": (9, True),
        "9-star": (9, True),
    }
)
#: Components whose stiffness (E) or shear modulus (G) lvlib uses.
_NEEDS_MODULI = ("nosecone", "bodytube", "transition", "tubecoupler", "innertube")


# -- errors and XML access ------------------------------------------------------


def _clip(text: object, n: int = 40) -> str:
    s = " ".join(str(text).split())
    return repr(s if len(s) <= n else s[: n - 3] + "...")


class _Ctx:
    """The file being read (for messages) and the reader's options."""

    def __init__(self, src: str):
        self.src = src

    def err(self, path: str, what: str) -> VehicleDataError:
        return VehicleDataError(f"{self.src}: {path}: {what}")


class _Node:
    """An XML element with its path, and checked accessors."""

    __slots__ = ("el", "path", "ctx")

    def __init__(self, el: Element, path: str, ctx: _Ctx):
        self.el, self.path, self.ctx = el, path, ctx

    @property
    def tag(self) -> str:
        return self.el.tag

    def children(self, tag: str | None = None) -> list[_Node]:
        out, seen, total = [], {}, {}
        kids = [c for c in self.el if isinstance(c.tag, str)]
        for c in kids:
            total[c.tag] = total.get(c.tag, 0) + 1
        for c in kids:
            seen[c.tag] = seen.get(c.tag, 0) + 1
            if tag is None or c.tag == tag:
                sub = f"[{seen[c.tag]}]" if total[c.tag] > 1 else ""
                out.append(_Node(c, f"{self.path}/{c.tag}{sub}", self.ctx))
        return out

    def child(self, tag: str, required: bool = False) -> _Node | None:
        found = self.children(tag)
        if not found:
            if required:
                raise self.ctx.err(self.path, f"missing element <{tag}>")
            return None
        return found[0]

    def text(self, tag: str, default: str | None = None) -> str | None:
        c = self.child(tag)
        if c is None:
            return default
        return (c.el.text or "").strip()

    def number(
        self,
        tag: str,
        default: float | None = None,
        *,
        required: bool = True,
        minimum: float | None = 0.0,
        auto: float | None = None,
    ) -> float | None:
        """The element's number; 'auto' takes its number, or ``auto``."""
        c = self.child(tag)
        if c is None:
            if default is not None or not required:
                return default
            raise self.ctx.err(self.path, f"missing element <{tag}>")
        raw = (c.el.text or "").strip()
        s = raw
        if s.lower().startswith("auto"):
            s = s[4:].strip()
            if not s:
                if auto is None:
                    raise self.ctx.err(
                        c.path, "'auto' value cannot be resolved from its neighbours"
                    )
                return auto
        try:
            v = parse_number(s)
        except ValueError:
            raise self.ctx.err(c.path, f"{_clip(raw)} is not a number") from None
        if not math.isfinite(v):
            raise self.ctx.err(c.path, f"{_clip(raw)} is not a finite number")
        if minimum is not None and v < minimum:
            raise self.ctx.err(c.path, f"must be >= {minimum:g} (got {v:g})")
        return v

    def integer(self, tag: str, default: int, *, minimum: int = 1) -> int:
        c = self.child(tag)
        if c is None:
            return default
        raw = (c.el.text or "").strip()
        try:
            # ASCII digits only: int() would take "1_0" and non-ASCII digits
            if not _INTEGER.fullmatch(raw):
                raise ValueError(raw)
            v = int(raw)
        except ValueError:
            raise self.ctx.err(c.path, f"{_clip(raw)} is not an integer") from None
        if v < minimum or v > 10_000:
            raise self.ctx.err(c.path, f"must be between {minimum} and 10000 (got {v})")
        return v

    def flag(self, tag: str, default: bool = False) -> bool:
        t = self.text(tag)
        if t is None:
            return default
        if t.lower() in ("true", "false"):
            return t.lower() == "true"
        raise self.ctx.err(f"{self.path}/{tag}", f"{_clip(t)} is not true or false")


# -- reading the file, bounded ----------------------------------------------------


def _read_bounded(stream, limit: int, ctx: _Ctx, what: str) -> bytes:
    out = bytearray()
    while True:
        chunk = stream.read(min(1 << 20, limit + 1 - len(out)))
        if not chunk:
            return bytes(out)
        out += chunk
        if len(out) > limit:
            raise ctx.err(
                what, f"decompresses to more than {limit // 2**20} MiB (refused)"
            )


def _xml_bytes(path: Path, ctx: _Ctx) -> bytes:
    try:
        size = path.stat().st_size
        if not path.is_file():
            raise ctx.err("file", "is not a regular file")
        if size > MAX_FILE_BYTES:
            raise ctx.err(
                "file", f"is larger than {MAX_FILE_BYTES // 2**20} MiB (refused)"
            )
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ctx.err("file", f"cannot be read ({e.strerror or e})") from None
    if raw[:4] == b"PK\x03\x04" or raw[:4] == b"PK\x05\x06":
        try:
            zf = zipfile.ZipFile(io.BytesIO(raw))
            infos = zf.infolist()
        except (zipfile.BadZipFile, ValueError, EOFError, NotImplementedError) as e:
            raise ctx.err("zip", f"not a readable ZIP archive ({e})") from None
        if len(infos) > MAX_ZIP_ENTRIES:
            raise ctx.err("zip", f"{len(infos)} entries (more than {MAX_ZIP_ENTRIES})")
        names = [i.filename for i in infos]
        if "rocket.ork" in names:
            info = infos[names.index("rocket.ork")]
        else:
            orks = [i for i in infos if i.filename.lower().endswith(".ork")]
            if len(orks) != 1:
                raise ctx.err("zip", "no rocket.ork entry in the archive")
            info = orks[0]
        if info.flag_bits & 0x1:
            raise ctx.err(f"zip/{info.filename}", "is encrypted")
        try:
            with zf.open(info) as f:
                return _read_bounded(f, MAX_XML_BYTES, ctx, f"zip/{info.filename}")
        except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError) as e:
            raise ctx.err(
                f"zip/{info.filename}", f"cannot be decompressed ({e})"
            ) from None
        except (RuntimeError, ValueError) as e:
            raise ctx.err(f"zip/{info.filename}", f"cannot be read ({e})") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as f:
                return _read_bounded(f, MAX_XML_BYTES, ctx, "gzip")
        except (OSError, EOFError, zlib.error) as e:
            raise ctx.err("gzip", f"cannot be decompressed ({e})") from None
    return raw


def _parse_xml(data: bytes, ctx: _Ctx) -> Element:
    import defusedxml
    from defusedxml.ElementTree import iterparse

    count = depth = 0
    root = None
    try:
        for event, el in iterparse(
            io.BytesIO(data),
            events=("start", "end"),
            forbid_dtd=True,
            forbid_entities=True,
            forbid_external=True,
        ):
            if event == "start":
                count += 1
                depth += 1
                if root is None:
                    root = el
                if count > MAX_ELEMENTS:
                    raise ctx.err("xml", f"more than {MAX_ELEMENTS} elements (refused)")
                if depth > MAX_DEPTH:
                    raise ctx.err(
                        "xml", f"elements nested deeper than {MAX_DEPTH} (refused)"
                    )
            else:
                depth -= 1
    except ParseError as e:
        line, col = getattr(e, "position", (0, 0))
        raise ctx.err(f"xml line {line}, column {col}", "not well-formed XML") from None
    except defusedxml.DTDForbidden:
        raise ctx.err(
            "xml", "has a DTD (refused: DTDs and entities are not allowed)"
        ) from None
    except defusedxml.EntitiesForbidden:
        raise ctx.err("xml", "declares entities (refused)") from None
    except defusedxml.ExternalReferenceForbidden:
        raise ctx.err("xml", "refers to an external resource (refused)") from None
    except defusedxml.DefusedXmlException as e:
        raise ctx.err("xml", f"refused ({type(e).__name__})") from None
    except (LookupError, UnicodeError) as e:
        # an XML declaration naming an unknown or wrong encoding
        raise ctx.err("xml", f"cannot be decoded ({e})") from None
    if root is None:
        raise ctx.err("xml", "empty document")
    return root


# -- materials ---------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """A material: the file's name and density, and lvlib's moduli.

    Attributes
    ----------
    name : str
        Name as stored in the file.
    kind : str
        ``"bulk"`` (density in kg/m^3), ``"surface"`` (kg/m^2) or ``"line"``
        (kg/m), as OpenRocket stores it.
    density : float
        Density in the unit of ``kind``.
    youngs_modulus, shear_modulus : float or None
        E and G [Pa] from lvlib's table (or the user's), None if unknown.
    source : str
        Where E and G come from (the table entry's key and basis).
    """

    name: str
    kind: str
    density: float
    youngs_modulus: float | None = None
    shear_modulus: float | None = None
    source: str = ""


def _norm(name: str) -> str:
    return " ".join(name.split()).casefold()


def default_materials() -> dict[str, dict]:
    """lvlib's material table (``materials.toml``), keyed by entry.

    Returns
    -------
    dict
        ``{key: {"names": [...], "E_Pa": E, "G_Pa": G, "basis": ...,
        "source": ..., "note": ...}}`` (SI).
    """
    path = Path(__file__).with_name("materials.toml")
    return tomllib.loads(path.read_text(encoding="utf-8"))["materials"]


def _moduli_table(overrides: Mapping[str, Mapping] | None) -> dict[str, tuple]:
    table: dict[str, tuple] = {}
    for key, e in default_materials().items():
        for n in e["names"]:
            table[_norm(n)] = (
                float(e["E_Pa"]),
                float(e["G_Pa"]),
                f"lvlib materials.toml [{key}] ({e['basis']})",
            )
    for name, e in (overrides or {}).items():
        try:
            E, G = float(e["E_Pa"]), float(e["G_Pa"])
        except (KeyError, TypeError, ValueError):
            raise ValueError(
                f"materials[{name!r}] needs numbers 'E_Pa' and 'G_Pa' (got {e!r})"
            ) from None
        if not (E > 0 and G > 0 and math.isfinite(E) and math.isfinite(G)):
            raise ValueError(f"materials[{name!r}]: E_Pa and G_Pa must be > 0")
        table[_norm(name)] = (E, G, str(e.get("source", "user override")))
    return table


# -- geometry of shells of revolution ---------------------------------------------


def _shape_radius(shape: str, param: float, x, L: float, R: float) -> np.ndarray:
    """Radius at x (0 at the tip) of a nose shape of length L and base radius R.

    The standard profiles: conical R x/L; ogive a circular arc through the
    tip and the base whose centre lies at x = L/k on the far side of the
    axis (k = 1: tangent ogive, k -> 0: cone; centre offset y0 from the arc
    passing through both ends); ellipsoid R sqrt(1 - (1 - x/L)^2); power
    series R (x/L)^n; parabolic series R (2 u - K u^2)/(2 - K); Haack
    series R sqrt((theta - sin(2 theta)/2 + C sin^3 theta)/pi) with
    theta = arccos(1 - 2 x/L).
    """
    u = np.clip(np.asarray(x, dtype=float) / L, 0.0, 1.0)
    if shape == "conical":
        return R * u
    if shape == "ogive":
        k = param
        if k < 1e-6:
            return R * u
        lam = L / k
        y0 = (2 * lam * L - L * L - R * R) / (2 * R)
        rho2 = lam * lam + y0 * y0
        return np.sqrt(np.maximum(rho2 - (lam - u * L) ** 2, 0.0)) - y0
    if shape == "ellipsoid":
        return R * np.sqrt(np.maximum(2 * u - u * u, 0.0))
    if shape == "power":
        if param <= 1e-5:
            return np.where(u > 1e-5, R, 0.0)
        return R * u**param
    if shape == "parabolic":
        return R * (2 * u - param * u * u) / (2 - param)
    if shape == "haack":
        theta = np.arccos(np.clip(1 - 2 * u, -1.0, 1.0))
        v = theta - 0.5 * np.sin(2 * theta) + param * np.sin(theta) ** 3
        return R * np.sqrt(np.maximum(v, 0.0) / math.pi)
    raise KeyError(shape)


@dataclass(frozen=True)
class _Shell:
    """Radius r(s) of a nose cone or transition, s from its fore end."""

    length: float
    r_fore: float
    r_aft: float
    shape: str
    param: float
    clipped: bool

    def radius(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        L, r1, r2 = self.length, self.r_fore, self.r_aft
        if L <= 0 or r1 == r2:
            return np.full(s.shape, max(r1, r2))
        x = s if r1 < r2 else L - s
        lo, hi = min(r1, r2), max(r1, r2)
        if self.clipped and lo > 0 and self.shape in ("ellipsoid", "power", "haack"):
            c = self._clip_length(lo, hi)
            return _shape_radius(self.shape, self.param, c + x, c + L, hi)
        return lo + _shape_radius(self.shape, self.param, x, L, hi - lo)

    def _clip_length(self, lo: float, hi: float) -> float:
        # the c with hi * y((c)/(c + L)) = lo, by bisection (y increasing)
        L = self.length
        a, b = 0.0, L

        def y(c):
            return float(_shape_radius(self.shape, self.param, c, c + L, hi))

        for _ in range(60):
            if y(b) >= lo:
                break
            a, b = b, 2 * b
        for _ in range(100):
            m = 0.5 * (a + b)
            a, b = (a, m) if y(m) > lo else (m, b)
        return 0.5 * (a + b)

    def slope(self, s: np.ndarray) -> np.ndarray:
        h = 1e-6 * max(self.length, 1e-9)
        s = np.clip(np.asarray(s, dtype=float), h, self.length - h)
        return (self.radius(s + h) - self.radius(s - h)) / (2 * h)


# -- components --------------------------------------------------------------------


@dataclass(frozen=True)
class OrkComponent:
    """One component of the design, placed on the rocket.

    Attributes
    ----------
    kind : str
        The XML element name (``"bodytube"``, ``"trapezoidfinset"``, ...).
    name : str
        The component's name in the file.
    path : str
        Its path in the XML (for messages).
    stage : int
        Stage index, 0 the top stage.
    x_top, length : float
        Axial position of its fore end from the nose tip, and its axial
        length [m].
    mass : float
        Its own mass [kg] (children excluded; after overrides).
    x_cg : float
        Its own centre of gravity from the nose tip [m] (NaN if massless).
    material : Material or None
        Its (main) material.
    geometry : Mapping
        The dimensions lvlib used (SI), read-only.
    """

    kind: str
    name: str
    path: str
    stage: int
    x_top: float
    length: float
    mass: float
    x_cg: float
    material: Material | None
    geometry: Mapping = field(default_factory=dict)


@dataclass(frozen=True)
class Joint:
    """An elastic joint at a tube interface.

    Attributes
    ----------
    x : float
        Position from the nose tip [m].
    kappa : float
        Rotational flexibility [rad/(N m)].
    label : str
        ``"<fore component> / <aft component>"``.
    spanned_by : str
        The coupler or shoulder spanning it.
    default : bool
        True if kappa is lvlib's default assumption (not overridden).
    """

    x: float
    kappa: float
    label: str
    spanned_by: str
    default: bool


@dataclass(frozen=True)
class Motor:
    """A motor of a flight configuration (the file gives no mass for it).

    Attributes
    ----------
    designation, config_id : str
        Motor designation and the flight configuration it belongs to.
    x_fore, x_aft : float
        Its extent from the nose tip [m] (aft end = mount end + overhang).
    diameter : float
        Its diameter [m].
    mount : str
        Path of the mount in the XML.
    stage : int
        Stage of the mount.
    count : int
        Motors of this kind side by side: one in each tube of a cluster
        mount (OpenRocket puts the configuration's motor in every tube), else 1.
    """

    designation: str
    config_id: str
    x_fore: float
    x_aft: float
    diameter: float
    mount: str
    stage: int
    count: int = 1


@dataclass(frozen=True)
class FlightHistory:
    """One data branch of a stored OpenRocket simulation (SI units).

    The named fields are None where the file has no such column; ``columns``
    holds every column under the file's own names.  "Air density" is computed
    as p / (R T) with R = 287.058 J/(kg K) when only pressure and temperature
    are stored.

    Attributes
    ----------
    simulation, branch, config_id, path : str
        Simulation name, branch name, its flight configuration, XML path.
    time : ndarray
        Time [s].
    altitude, velocity, mach, air_density, thrust, drag, mass, motor_mass,
    x_cg, x_cp, stability_margin, angle_of_attack : ndarray or None
        Altitude [m], total velocity [m/s], Mach number, air density
        [kg/m^3], thrust [N], drag [N], mass [kg], motor mass [kg], CG and CP
        from the nose tip [m], stability margin [calibers], angle of attack
        [rad].
    columns : Mapping[str, ndarray]
        All columns.
    events : tuple of (str, float)
        Flight events (type, time [s]).
    """

    simulation: str
    branch: str
    config_id: str
    path: str
    time: np.ndarray
    columns: Mapping
    events: tuple = ()
    altitude: np.ndarray | None = None
    velocity: np.ndarray | None = None
    mach: np.ndarray | None = None
    air_density: np.ndarray | None = None
    thrust: np.ndarray | None = None
    drag: np.ndarray | None = None
    mass: np.ndarray | None = None
    motor_mass: np.ndarray | None = None
    x_cg: np.ndarray | None = None
    x_cp: np.ndarray | None = None
    stability_margin: np.ndarray | None = None
    angle_of_attack: np.ndarray | None = None

    @property
    def dynamic_pressure(self) -> np.ndarray | None:
        """q = rho V^2 / 2 [Pa], where density and velocity are stored."""
        if self.air_density is None or self.velocity is None:
            return None
        return 0.5 * self.air_density * self.velocity**2

    def at(self, name: str, t: float) -> float:
        """A named field interpolated linearly in time (NaN rows skipped)."""
        v = getattr(self, name)
        if v is None:
            raise VehicleDataError(f"{self.path}: no {name} column in the flight data")
        ok = np.isfinite(v) & np.isfinite(self.time)
        if not ok.any():
            raise VehicleDataError(f"{self.path}: the {name} column holds no numbers")
        return float(np.interp(t, self.time[ok], v[ok]))


@dataclass(frozen=True)
class Barrowman:
    """Barrowman normal-force slopes of the rigid rocket at one Mach number.

    Attributes
    ----------
    mach : float
        Mach number.
    reference_diameter, reference_area : float
        OpenRocket's reference length [m] and area [m^2].
    labels : tuple of str
        Paths of the contributing components.
    cna_s : ndarray
        C_N_alpha S of each [m^2/rad].
    x_cp : ndarray
        CP of each from the nose tip [m].
    """

    mach: float
    reference_diameter: float
    reference_area: float
    labels: tuple
    cna_s: np.ndarray
    x_cp: np.ndarray

    @property
    def total_cna_s(self) -> float:
        """Total C_N_alpha S [m^2/rad]."""
        return float(self.cna_s.sum())

    @property
    def cna(self) -> float:
        """Total C_N_alpha on the reference area [1/rad]."""
        return self.total_cna_s / self.reference_area

    @property
    def x_cp_total(self) -> float:
        """CP of the rocket from the nose tip [m]."""
        return float(self.cna_s @ self.x_cp / self.cna_s.sum())


# -- piecewise-linear distributions ----------------------------------------------
#
# A distribution is a list of pieces (a, b, va, vb): the value varies linearly
# from va at a to vb at b, zero outside.  Mass per length, lift per length and
# EI are all kept this way; summing on the common breakpoints is exact.


def _integrals(p) -> tuple[float, float]:
    a, b, va, vb = p
    h = b - a
    return 0.5 * h * (va + vb), h * (va * (2 * a + b) + vb * (a + 2 * b)) / 6.0


def _total(pieces) -> tuple[float, float]:
    m = mx = 0.0
    for p in pieces:
        i0, i1 = _integrals(p)
        m += i0
        mx += i1
    return m, (mx / m if m > 0 else math.nan)


def _uniform(a: float, b: float, m: float) -> list:
    return [(a, b, m / (b - a), m / (b - a))] if m > 0 else []


def _linear(a: float, b: float, m: float, c: float) -> list:
    """Mass m on [a, b] with centroid c (linear density; needs the middle third)."""
    h = b - a
    g = 12.0 * m * (c - 0.5 * (a + b)) / h**3  # slope of the density
    mid = m / h
    return [(a, b, mid - 0.5 * g * h, mid + 0.5 * g * h)]


def _place(pieces, m: float, c: float, lo: float, hi: float, width: float) -> list:
    """Mass m with centroid c, keeping the shape of ``pieces`` where possible."""
    if m <= 0:
        return []
    m0, c0 = _total(pieces)
    if m0 > 0 and abs(c0 - c) <= 1e-12 * max(1.0, abs(c)):
        return [(a, b, va * m / m0, vb * m / m0) for a, b, va, vb in pieces]
    if hi - lo > 0 and lo + (hi - lo) / 3 <= c <= hi - (hi - lo) / 3:
        return _linear(lo, hi, m, c)
    half = min(c - lo, hi - c)
    if half <= 0:
        half = 0.5 * width
    return _uniform(c - half, c + half, m)


def _scale(pieces, m: float) -> list:
    m0, _ = _total(pieces)
    return [(a, b, va * m / m0, vb * m / m0) for a, b, va, vb in pieces] if m0 else []


def _fit_slices(xs: np.ndarray, density) -> list:
    """Linear pieces per slice matching each slice's integral and moment.

    A non-negative linear density on a slice has its centroid in the slice's
    middle third.  Where the true centroid lies outside it (the slice at a
    pointed tip, whose density grows like x^2 where the wall is solid), the
    centroid is clamped to the nearest admissible point and the moment left
    over is carried into the next slice, so the total mass and first moment
    stay exact and the density stays positive next to the tip.
    """
    out = []
    carry = 0.0
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        t = a + (b - a) * _GL_T
        w = (b - a) * _GL_W
        f = density(t)
        m = float(w @ f)
        if m <= 0:
            continue
        c = (float(w @ (f * t)) + carry) / m
        h = b - a
        cc = min(max(c, a + h / 3), b - h / 3)
        carry = m * (c - cc)
        out += _linear(a, b, m, cc)
    return out


def _middle_third(a: float, b: float, c: float) -> bool:
    return a + (b - a) / 3 <= c <= b - (b - a) / 3


# -- the reader ------------------------------------------------------------------


@dataclass
class _Raw:
    """A component while the tree is read (mutable, internal)."""

    node: _Node
    kind: str
    name: str
    stage: int
    x_top: float
    length: float
    parent: _Raw | None
    material: Material | None = None
    geom: dict = field(default_factory=dict)
    pieces: list = field(default_factory=list)  # own mass (before overrides)
    children: list = field(default_factory=list)
    shell: _Shell | None = None
    r_fore: float = 0.0
    r_aft: float = 0.0
    thickness: float = 0.0
    filled: bool = False


class _Reader:
    def __init__(self, root: _Node, ctx: _Ctx, opts: dict):
        self.root, self.ctx, self.opts = root, ctx, opts
        self.count = 0
        self.comps: list[_Raw] = []
        self.motors: list[tuple] = []  # (raw mount, node motor, overhang)
        self.notes: list[str] = []

    # -- materials
    def material(self, node: _Node, tag: str = "material") -> Material | None:
        c = node.child(tag)
        if c is None:
            return None
        kind = c.el.get("type", "bulk")
        if kind not in ("bulk", "surface", "line"):
            raise self.ctx.err(c.path, f"material type {_clip(kind)} is not known")
        dens = c.el.get("density")
        try:
            d = parse_number(dens.strip())
        except (AttributeError, ValueError):
            raise self.ctx.err(
                c.path, f"material density {_clip(dens)} is not a number"
            ) from None
        if not (math.isfinite(d) and d >= 0):
            raise self.ctx.err(c.path, f"material density must be >= 0 (got {d:g})")
        name = (c.el.text or "").strip()
        E = G = None
        src = ""
        hit = self.opts["moduli"].get(_norm(name))
        if hit is not None:
            E, G, src = hit
        return Material(name, kind, d, E, G, src)

    # -- the tree
    def read(self) -> None:
        rocket = self.root.child("rocket", required=True)
        subs = rocket.child("subcomponents")
        stages = [] if subs is None else subs.children()
        x = 0.0
        stage_index = 0
        for st in stages:
            if st.tag in _UNSUPPORTED:
                raise self.ctx.err(
                    st.path, f"{_UNSUPPORTED[st.tag]} are not supported by lvlib"
                )
            if st.tag != "stage":
                raise self.ctx.err(st.path, f"unknown component <{st.tag}> in <rocket>")
            raw = _Raw(st, "stage", st.text("name", "") or "", stage_index, x, 0, None)
            self.count_one(st)
            self.comps.append(raw)
            self.body_chain(raw)
            x += raw.length
            stage_index += 1
        if not any(c.kind in _BODY for c in self.comps):
            raise self.ctx.err(
                f"{rocket.path}/subcomponents", "the rocket has no body component"
            )

    def count_one(self, node: _Node) -> None:
        self.count += 1
        if self.count > MAX_COMPONENTS:
            raise self.ctx.err(node.path, f"more than {MAX_COMPONENTS} components")

    def body_chain(self, stage: _Raw) -> None:
        subs = stage.node.child("subcomponents")
        items = [] if subs is None else subs.children()
        pos = stage.x_top
        prev: _Raw | None = None
        nodes = []
        for n in items:
            if n.tag in _UNSUPPORTED:
                raise self.ctx.err(
                    n.path, f"{_UNSUPPORTED[n.tag]} are not supported by lvlib"
                )
            if n.tag not in _BODY:
                raise self.ctx.err(
                    n.path,
                    f"unknown component <{n.tag}> in a stage (expected a "
                    "nose cone, body tube or transition)",
                )
            nodes.append(n)
        for i, n in enumerate(nodes):
            self.count_one(n)
            raw = self.body(
                n, stage, pos, prev, nodes[i + 1] if i + 1 < len(nodes) else None
            )
            stage.children.append(raw)
            pos += raw.length
            prev = raw
        stage.length = pos - stage.x_top

    def _radius_hint(self, prev: _Raw | None, nxt: _Node | None) -> float | None:
        if prev is not None:
            return prev.r_aft
        if nxt is not None:
            for tag in ("radius", "foreradius"):
                c = nxt.child(tag)
                if c is not None:
                    s = (c.el.text or "").strip().lower().replace("auto", "").strip()
                    try:
                        return parse_number(s)
                    except ValueError:
                        pass
        return None

    def body(self, n: _Node, stage: _Raw, pos: float, prev, nxt) -> _Raw:
        name = n.text("name", "") or n.tag
        L = n.number("length")
        raw = _Raw(n, n.tag, name, stage.stage, pos, L, stage)
        raw.material = self.material(n)
        if raw.material is None:
            raise self.ctx.err(n.path, "missing element <material>")
        th = (n.text("thickness") or "").strip().lower()
        raw.filled = th == "filled"
        hint = self._radius_hint(prev, nxt)
        if n.tag == "bodytube":
            R = n.number("radius", auto=hint)
            raw.r_fore = raw.r_aft = R
            raw.shell = _Shell(L, R, R, "conical", 0.0, False)
        else:
            shape = (n.text("shape") or "conical").lower()
            try:
                _shape_radius(shape, 0.5, 0.5, 1.0, 1.0)
            except KeyError:
                raise self.ctx.err(
                    f"{n.path}/shape", f"unknown shape {_clip(shape)}"
                ) from None
            default_param = {"ogive": 1.0, "power": 0.5, "parabolic": 1.0}.get(
                shape, 0.0
            )
            param = n.number("shapeparameter", default_param, required=False)
            if shape in ("ogive", "power", "parabolic") and param > 1:
                raise self.ctx.err(
                    f"{n.path}/shapeparameter", f"must be <= 1 (got {param:g})"
                )
            if n.tag == "nosecone":
                r_aft = n.number("aftradius", auto=hint)
                r_fore = 0.0
                if n.flag("isflipped"):
                    r_fore, r_aft = r_aft, 0.0
            else:
                r_fore = n.number("foreradius", auto=hint)
                nxt_hint = self._radius_hint(None, nxt)
                r_aft = n.number("aftradius", auto=nxt_hint)
            raw.r_fore, raw.r_aft = r_fore, r_aft
            raw.shell = _Shell(L, r_fore, r_aft, shape, param, n.flag("shapeclipped"))
        if not raw.filled:
            raw.thickness = n.number("thickness")
            if raw.thickness <= 0:
                raise self.ctx.err(f"{n.path}/thickness", "must be > 0 (got 0)")
        else:
            raw.thickness = max(raw.r_fore, raw.r_aft)
        if L <= 0:
            raise self.ctx.err(f"{n.path}/length", "must be > 0 (got 0)")
        if L < _QUANTUM:
            raise self.ctx.err(
                f"{n.path}/length", f"must be at least {_QUANTUM:g} m (got {L:g})"
            )
        raw.geom = {
            "length": L,
            "fore_radius": raw.r_fore,
            "aft_radius": raw.r_aft,
            "thickness": raw.thickness,
            "filled": raw.filled,
        }
        if n.tag != "bodytube":
            raw.geom.update(shape=raw.shell.shape, shape_parameter=raw.shell.param)
        raw.pieces = self.shell_mass(raw)
        self.shoulders(raw)
        self.comps.append(raw)
        if n.child("motormount") is not None:
            self.motor_mount(raw)
        self.inner(raw)
        return raw

    def shell_mass(self, raw: _Raw) -> list:
        rho = raw.material.density
        L, t, sh = raw.length, raw.thickness, raw.shell
        if raw.kind == "bodytube":
            R = raw.r_fore
            ri = 0.0 if raw.filled else max(R - t, 0.0)
            return _uniform(
                raw.x_top, raw.x_top + L, rho * math.pi * (R * R - ri * ri) * L
            )

        def density(x):
            s = x - raw.x_top
            r = sh.radius(s)
            if raw.filled:
                ri = 0.0 * r
            else:
                ri = np.maximum(r - t * np.sqrt(1.0 + sh.slope(s) ** 2), 0.0)
            return rho * math.pi * (r * r - ri * ri)

        xs = raw.x_top + L * np.linspace(0.0, 1.0, 4 * SHELL_SLICES + 1)
        return _fit_slices(xs, density)

    def shoulders(self, raw: _Raw) -> None:
        n, rho = raw.node, raw.material.density
        for side in ("fore", "aft"):
            if raw.kind == "nosecone" and side == "fore":
                continue
            Ls = n.number(f"{side}shoulderlength", 0.0, required=False)
            if Ls <= 0:
                continue
            Rs = n.number(f"{side}shoulderradius", 0.0, required=False)
            ts = n.number(f"{side}shoulderthickness", 0.0, required=False)
            ri = max(Rs - ts, 0.0)
            if side == "aft":
                a, b = raw.x_top + raw.length, raw.x_top + raw.length + Ls
            else:
                a, b = raw.x_top - Ls, raw.x_top
            raw.pieces += _uniform(a, b, rho * math.pi * (Rs * Rs - ri * ri) * Ls)
            if n.flag(f"{side}shouldercapped"):
                tc = min(ts, Ls)
                ca, cb = (b - tc, b) if side == "aft" else (a, a + tc)
                raw.pieces += _uniform(ca, cb, rho * math.pi * ri * ri * tc)
            raw.geom[f"{side}_shoulder"] = (a, b, Rs, ri)

    # -- inner and external components of a body component or inner tube
    def inner(self, parent: _Raw) -> None:
        subs = parent.node.child("subcomponents")
        if subs is None:
            return
        for n in subs.children():
            if n.tag in _UNSUPPORTED:
                raise self.ctx.err(
                    n.path, f"{_UNSUPPORTED[n.tag]} are not supported by lvlib"
                )
            if n.tag not in _INNER and n.tag not in _FINS:
                raise self.ctx.err(n.path, f"unknown component <{n.tag}>")
            self.count_one(n)
            raw = self.component(n, parent)
            parent.children.append(raw)
            self.comps.append(raw)
            if n.tag == "innertube":
                if n.child("motormount") is not None:
                    self.motor_mount(raw)
                self.inner(raw)
            elif n.tag in ("tubecoupler",) and n.child("subcomponents") is not None:
                self.inner(raw)

    def position(self, n: _Node, parent: _Raw, length: float) -> float:
        c = n.child("axialoffset") or n.child("position")
        if c is None:
            return parent.x_top
        method = c.el.get("method") or c.el.get("type") or "top"
        raw = (c.el.text or "").strip()
        try:
            off = parse_number(raw)
        except ValueError:
            raise self.ctx.err(c.path, f"{_clip(raw)} is not a number") from None
        if not math.isfinite(off):
            raise self.ctx.err(c.path, f"{_clip(raw)} is not a finite number")
        Lp = parent.length
        rel = {
            "top": off,
            "middle": off + 0.5 * (Lp - length),
            "bottom": off + Lp - length,
        }
        if method == "absolute":
            return off
        if method not in rel:
            raise self.ctx.err(c.path, f"unknown position method {_clip(method)}")
        return parent.x_top + rel[method]

    def parent_inner_radius(self, parent: _Raw, x: float) -> float:
        if parent.kind in _BODY:
            r = float(parent.shell.radius(np.array(x - parent.x_top)))
            return 0.0 if parent.filled else max(r - parent.thickness, 0.0)
        return max(parent.geom.get("inner_radius", 0.0), 0.0)

    def parent_outer_radius(self, parent: _Raw, x: float) -> float:
        if parent.kind in _BODY:
            return float(parent.shell.radius(np.array(x - parent.x_top)))
        return parent.geom.get("outer_radius", 0.0)

    def component(self, n: _Node, parent: _Raw) -> _Raw:
        tag = n.tag
        name = n.text("name", "") or tag
        if tag in _FINS:
            return self.finset(n, parent, name)
        if tag in ("masscomponent", "parachute", "streamer", "shockcord"):
            L = n.number("packedlength", 0.0, required=False)
        elif tag == "railbutton":
            L = n.number("outerdiameter", 0.0, required=False)
        else:
            L = n.number("length")
        x = self.position(n, parent, L)
        raw = _Raw(n, tag, name, parent.stage, x, L, parent)
        raw.material = self.material(n)
        mid = x + 0.5 * L
        count = n.integer("instancecount", 1)
        sep = n.number("instanceseparation", 0.0, required=False, minimum=None)
        m = 0.0
        g: dict = {"length": L, "instances": count}
        if tag in ("innertube", "tubecoupler", "engineblock", "launchlug"):
            tag_r = "radius" if tag == "launchlug" else "outerradius"
            auto = self.parent_inner_radius(parent, mid)
            Ro = n.number(tag_r, auto=auto)
            t = n.number("thickness")
            Ri = max(Ro - t, 0.0)
            clusters = 1
            if tag == "innertube":
                typed = n.text("clusterconfiguration") or "single"
                if typed.lower() not in CLUSTER_TUBES:
                    raise self.ctx.err(
                        f"{n.path}/clusterconfiguration",
                        f"{_clip(typed)} is not one of OpenRocket's cluster "
                        f"configurations ({', '.join(CLUSTER_TUBES)})",
                    )
                clusters, centred = CLUSTER_TUBES[typed.lower()]
                g["cluster"] = clusters
                radial = n.number("radialposition", 0.0, required=False, minimum=None)
                # the cluster's tube on its own axis (single, 3-row, N-star,
                # 9-grid) lies on the rocket's axis unless the mount is offset
                g["coaxial"] = centred and radial == 0.0
            g.update(outer_radius=Ro, inner_radius=Ri, thickness=t)
            m = self.rho(raw) * math.pi * (Ro * Ro - Ri * Ri) * L * clusters
        elif tag in ("centeringring", "bulkhead"):
            Ro = n.number("outerradius", auto=self.parent_inner_radius(parent, mid))
            Ri = 0.0
            if tag == "centeringring":
                Ri = n.number("innerradius", auto=self.ring_inner_auto(parent, x, L))
            if Ri > Ro:
                raise self.ctx.err(
                    f"{n.path}/innerradius", f"inner radius {Ri:g} m > outer {Ro:g} m"
                )
            g.update(outer_radius=Ro, inner_radius=Ri)
            m = self.rho(raw) * math.pi * (Ro * Ro - Ri * Ri) * L
        elif tag == "masscomponent":
            m = n.number("mass")
        elif tag == "parachute":
            D = n.number("diameter")
            m = self.rho(raw) * math.pi * D * D / 4
            lm = self.material(n, "linematerial")
            if lm is not None:
                m += (
                    n.integer("linecount", 0, minimum=0)
                    * n.number("linelength", 0.0, required=False)
                    * lm.density
                )
        elif tag == "streamer":
            m = self.rho(raw) * n.number("striplength") * n.number("stripwidth")
        elif tag == "shockcord":
            m = self.rho(raw) * n.number("cordlength", 0.0, required=False)
        elif tag == "railbutton":
            Do = n.number("outerdiameter")
            Di = n.number("innerdiameter", 0.0, required=False)
            H = n.number("height", 0.0, required=False)
            hb = n.number("baseheight", 0.0, required=False)
            hf = n.number("flangeheight", 0.0, required=False)
            hs = max(H - hb - hf, 0.0)
            # three coaxial cylinders (base, screw neck, flange): an approximation
            m = self.rho(raw) * math.pi / 4 * (Do * Do * (hb + hf) + Di * Di * hs)
        raw.geom = g
        width = max(L, 1e-4)
        for i in range(count):
            a = x + i * sep
            raw.pieces += _uniform(a, a + width, m)
        return raw

    def rho(self, raw: _Raw) -> float:
        if raw.material is None:
            raise self.ctx.err(raw.node.path, "missing element <material>")
        return raw.material.density

    def ring_inner_auto(self, parent: _Raw, x: float, L: float) -> float:
        best = 0.0
        subs = parent.node.child("subcomponents")
        for n in [] if subs is None else subs.children("innertube"):
            try:
                Lt = n.number("length")
                xt = self.position(n, parent, Lt)
                Ro = n.number("outerradius")
            except VehicleDataError:
                continue
            if xt < x + L and xt + Lt > x:
                best = max(best, Ro)
        return best

    def finset(self, n: _Node, parent: _Raw, name: str) -> _Raw:
        if parent.kind not in _BODY:
            raise self.ctx.err(n.path, "a fin set must be attached to a body component")
        t = n.number("thickness")
        N = n.integer("instancecount", n.integer("fincount", 3))
        if n.tag == "trapezoidfinset":
            cr = n.number("rootchord")
            ct = n.number("tipchord")
            s = n.number("height")
            sw = n.number("sweeplength", 0.0, required=False, minimum=None)
            pts = np.array([[0, 0], [sw, s], [sw + ct, s], [cr, 0]], float)
        elif n.tag == "ellipticalfinset":
            cr = n.number("rootchord")
            s = n.number("height")
            th = np.linspace(0, math.pi, 65)
            pts = np.column_stack([0.5 * cr * (1 - np.cos(th)), s * np.sin(th)])
        else:
            fp = n.child("finpoints", required=True)
            rows = []
            for p in fp.children("point"):
                try:
                    rows.append(
                        (
                            parse_number(p.el.get("x", "").strip()),
                            parse_number(p.el.get("y", "").strip()),
                        )
                    )
                except ValueError:
                    raise self.ctx.err(p.path, "point needs numbers x and y") from None
            if len(rows) < 3 or not np.all(np.isfinite(rows)):
                raise self.ctx.err(fp.path, "a free-form fin needs >= 3 finite points")
            pts = np.array(rows)
            pts[:, 0] -= pts[0, 0]
            cr = float(pts[-1, 0])
        if cr <= 0:
            raise self.ctx.err(n.path, "the fin's root chord must be > 0")
        x = self.position(n, parent, cr)
        raw = _Raw(n, n.tag, name, parent.stage, x, cr, parent)
        raw.material = self.material(n)
        geo = _fin_geometry(pts)
        if geo["area"] <= 0 or geo["span"] <= 0:
            raise self.ctx.err(n.path, "the fin has no area")
        r_body = self.parent_outer_radius(parent, x)
        geo.update(count=N, thickness=t, body_radius=r_body, root_chord=cr)
        rho = self.rho(raw)
        # mass per axial length: thickness x density x fins x spanwise extent
        xs, h = geo["x_nodes"], geo["height_at_x"]
        raw.pieces = [
            (x + a, x + b, rho * t * N * ha, rho * t * N * hb)
            for a, b, ha, hb in zip(xs[:-1], xs[1:], h[:-1], h[1:], strict=True)
            if b > a
        ]
        tab_h = n.number("tabheight", 0.0, required=False)
        tab_l = n.number("tablength", 0.0, required=False)
        if tab_h > 0 and tab_l > 0:
            a = x + max(0.0, 0.5 * (cr - tab_l))
            raw.pieces += _uniform(a, a + min(tab_l, cr), rho * t * N * tab_h * tab_l)
        rf = n.number("filletradius", 0.0, required=False)
        fm = self.material(n, "filletmaterial")
        if rf > 0 and fm is not None:
            mf = fm.density * N * 2 * rf * rf * (1 - math.pi / 4) * cr
            raw.pieces += _uniform(x, x + cr, mf)
        raw.geom = {k: v for k, v in geo.items() if k not in ("x_nodes", "height_at_x")}
        return raw

    def motor_mount(self, raw: _Raw) -> None:
        mm = raw.node.child("motormount")
        overhang = mm.number("overhang", 0.0, required=False, minimum=None)
        for m in mm.children("motor"):
            self.motors.append((raw, m, overhang))


def _fin_geometry(pts: np.ndarray) -> dict:
    """Planform quantities of a fin outline (x aft, y spanwise, root on y = 0).

    Strip integration in y: chord c(y) (TE - LE), area A = int c dy, MAC =
    int c^2 dy / A, its leading edge x_LE,MAC = int x_LE c dy / A and span
    position, and cos Gamma_c of the mid-chord line averaged over the span;
    and the spanwise height h(x) of the fin at every axial station (for the
    mass per length).
    """
    x, y = pts[:, 0], pts[:, 1]
    span = float(y.max())
    closed = np.vstack([pts, pts[:1]])
    xa, ya = closed[:, 0], closed[:, 1]
    area = 0.5 * abs(float(np.sum(xa[:-1] * ya[1:] - xa[1:] * ya[:-1])))
    ny = 400
    ys = (np.arange(ny) + 0.5) / ny * span
    lead, trail = np.full(ny, np.inf), np.full(ny, -np.inf)
    for (x1, y1), (x2, y2) in zip(closed[:-1], closed[1:], strict=True):
        if y1 == y2:
            continue
        lo, hi = min(y1, y2), max(y1, y2)
        sel = (ys >= lo) & (ys < hi)
        xi = x1 + (ys[sel] - y1) * (x2 - x1) / (y2 - y1)
        lead[sel] = np.minimum(lead[sel], xi)
        trail[sel] = np.maximum(trail[sel], xi)
    ok = np.isfinite(lead) & np.isfinite(trail)
    c = np.where(ok, trail - lead, 0.0)
    lead = np.where(ok, lead, 0.0)
    dy = span / ny
    a_strip = float(c.sum() * dy)
    mac = float((c * c).sum() * dy / a_strip) if a_strip > 0 else 0.0
    mac_lead = float((lead * c).sum() * dy / a_strip) if a_strip > 0 else 0.0
    mac_span = float((ys * c).sum() * dy / a_strip) if a_strip > 0 else 0.0
    mid = lead + 0.5 * c
    dmid = np.diff(mid[ok])
    cos_gamma = float(np.mean(dy / np.hypot(dmid, dy))) if dmid.size else 1.0
    if len(pts) == 4 and pts[0, 1] == 0 and pts[-1, 1] == 0:
        # trapezoid: closed forms (the strips above agree to O(1/ny^2))
        sw, s = pts[1, 0], pts[1, 1]
        ct, cr = pts[2, 0] - pts[1, 0], pts[3, 0]
        area = 0.5 * (cr + ct) * s
        mac = 2.0 / 3.0 * (cr + ct - cr * ct / (cr + ct))
        mac_span = s * (cr + 2 * ct) / (3 * (cr + ct))
        mac_lead = sw * mac_span / s
        cos_gamma = s / math.hypot(sw + 0.5 * ct - 0.5 * cr, s)
    # spanwise height at axial stations: the fin cut at x = const
    xn = np.unique(np.concatenate([x, np.linspace(x.min(), x.max(), 33)]))
    h = np.zeros(xn.size)
    for i, xq in enumerate(xn):
        ylo, yhi = np.inf, -np.inf
        for (x1, y1), (x2, y2) in zip(closed[:-1], closed[1:], strict=True):
            if min(x1, x2) <= xq <= max(x1, x2):
                yi = y1 if x1 == x2 else y1 + (xq - x1) * (y2 - y1) / (x2 - x1)
                if x1 == x2:
                    ylo, yhi = min(ylo, y1, y2), max(yhi, y1, y2)
                else:
                    ylo, yhi = min(ylo, yi), max(yhi, yi)
        h[i] = max(yhi - ylo, 0.0) if np.isfinite(ylo) else 0.0
    # scale so that the axial integral equals the area exactly
    hx = float(np.sum(0.5 * (h[1:] + h[:-1]) * np.diff(xn)))
    if hx > 0:
        h = h * area / hx
    return {
        "area": area,
        "span": span,
        "mac": mac,
        "mac_lead": mac_lead,
        "mac_span": mac_span,
        "cos_gamma_midchord": cos_gamma,
        "aspect_ratio": 2 * span * span / area if area > 0 else 0.0,
        "x_nodes": xn,
        "height_at_x": h,
    }


# -- Barrowman ---------------------------------------------------------------------

#: OpenRocket's fin-fin interference factors for 5 to 8 fins (0.75 beyond).
_FIN_INTERFERENCE = {5: 0.948, 6: 0.913, 7: 0.854, 8: 0.81}


def _fin_cna1_s(geo: dict, mach: float) -> float:
    """C_N_alpha S of one fin without interference [m^2/rad] (module docstring)."""
    s, A, cg = geo["span"], geo["area"], geo["cos_gamma_midchord"]
    k2 = (s * s / (A * cg)) ** 2

    def sub(M):
        S = math.sqrt(1 + (1 - M * M) * k2)
        return 2 * math.pi * s * s / (1 + S), 2 * math.pi * s * s * M * k2 / (
            S * (1 + S) ** 2
        )

    def sup(M):
        b = math.sqrt(M * M - 1)
        return 2 * A / b, -2 * A * M / b**3

    if mach <= 0.9:
        return sub(mach)[0]
    if mach >= 1.5:
        return sup(mach)[0]
    (v0, d0), (v1, d1) = sub(0.9), sup(1.5)
    # quartic p with p(0.9)=v0, p'(0.9)=d0, p''(0.9)=0, p(1.5)=v1, p'(1.5)=d1
    a, b = 0.9, 1.5
    rows = [
        [a**k for k in range(5)],
        [k * a ** (k - 1) if k else 0 for k in range(5)],
        [k * (k - 1) * a ** (k - 2) if k > 1 else 0 for k in range(5)],
        [b**k for k in range(5)],
        [k * b ** (k - 1) if k else 0 for k in range(5)],
    ]
    coef = np.linalg.solve(np.array(rows, float), np.array([v0, d0, 0, v1, d1]))
    return float(sum(c * mach**k for k, c in enumerate(coef)))


def _fin_cp_fraction(ar: float, mach: float) -> float:
    """CP position along the MAC as a fraction of it (module docstring)."""

    def f(M):
        b = math.sqrt(M * M - 1)
        return (ar * b - 0.67) / (2 * ar * b - 1)

    if mach <= 0.5:
        return 0.25
    if mach >= 2.0:
        return f(mach)
    b2 = math.sqrt(3.0)
    f2 = f(2.0)
    d2 = 0.34 * ar * (2.0 / b2) / (2 * ar * b2 - 1) ** 2

    # quintic with p(.5)=.25, p'(.5)=0, p(2)=f(2), p'(2)=f'(2), p''(2)=p'''(2)=0
    def der(x, k, d):
        if k < d:
            return 0.0
        return math.perm(k, d) * x ** (k - d)

    rows = [[der(0.5, k, 0) for k in range(6)], [der(0.5, k, 1) for k in range(6)]]
    rows += [[der(2.0, k, d) for k in range(6)] for d in range(4)]
    coef = np.linalg.solve(np.array(rows), np.array([0.25, 0, f2, d2, 0, 0]))
    return float(sum(c * mach**k for k, c in enumerate(coef)))


# -- the result --------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OrkRocket:
    """An OpenRocket design read by :func:`read_ork` (SI, x from the nose tip).

    The distributions are tabulated as rows like lvlib's distributed format:
    ``x`` non-decreasing from the nose tip (0) to the aft end of the body,
    each value varying linearly between rows, a repeated x being a step (its
    two rows the fore and aft sides).  Mass per length, EI and the lift per
    length are tabulated without the motor, on the same rows.

    Attributes
    ----------
    name, source : str
        The rocket's name; the file read.
    components : tuple of OrkComponent
        Every component (stages included, massless).
    length : float
        Length of the body (nose tip to the aft end of the last body
        component) [m].
    reference_diameter : float
        OpenRocket's reference length (by default the largest body diameter)
        [m].
    x, mass_per_length, ei, dcna_s_dx, diameter : ndarray
        Rows [m], dry mass per length [kg/m] (point masses included as narrow
        blocks of their own length), EI [N m^2], d(C_N_alpha S)/dx
        [m^2/(rad m)] at ``mach`` and the body's outer diameter [m].
    mach : float
        Mach number of ``dcna_s_dx``.
    point_masses : tuple of (float, float, str)
        The components shorter than ``POINT_FRACTION`` of the length: (x_cg
        [m], mass [kg], path); already in ``mass_per_length``.
    joints : tuple of Joint
        Elastic joints.
    motors : tuple of Motor
        The motors of every flight configuration.
    flights : tuple of FlightHistory
        The stored simulations' data branches.
    unsimulated : tuple of str
        Simulations stored without data.
    default_config : str
        The default flight configuration's id ("" if none).
    notes : tuple of str
        What the reader assumed that a user should know.
    """

    name: str
    source: str
    components: tuple
    length: float
    reference_diameter: float
    x: np.ndarray
    mass_per_length: np.ndarray
    ei: np.ndarray
    dcna_s_dx: np.ndarray
    diameter: np.ndarray
    mach: float
    point_masses: tuple
    joints: tuple
    motors: tuple
    flights: tuple
    unsimulated: tuple
    default_config: str
    notes: tuple
    _pieces: Mapping = field(default_factory=dict, repr=False)

    @property
    def dry_mass(self) -> float:
        """Mass without the motor [kg]."""
        return float(sum(c.mass for c in self.components))

    @property
    def dry_cg(self) -> float:
        """CG without the motor, from the nose tip [m]."""
        m = np.array([c.mass for c in self.components])
        x = np.array([c.x_cg if c.mass > 0 else 0.0 for c in self.components])
        return float(m @ x / m.sum())

    def barrowman(self, mach: float = 0.0) -> Barrowman:
        """The rigid rocket's Barrowman slopes at a Mach number.

        Parameters
        ----------
        mach : float, optional
            Mach number (default 0).

        Returns
        -------
        Barrowman
            Per-component C_N_alpha S [m^2/rad] and CP [m from the nose tip].
        """
        labels, cna, xcp = [], [], []
        for c, pieces in self._lift_pieces(mach):
            m, x = _total(pieces)
            if m != 0:
                labels.append(c.path)
                cna.append(m)
                xcp.append(x if np.isfinite(x) else _moment(pieces) / m)
        dref = self.reference_diameter
        return Barrowman(
            float(mach),
            dref,
            math.pi * dref * dref / 4,
            tuple(labels),
            np.array(cna),
            np.array(xcp),
        )

    def _lift_pieces(self, mach: float):
        out = []
        for c in self.components:
            p = self._pieces["lift"].get(c.path)
            if p is not None:
                out.append((c, p))
            elif c.kind in _FINS:
                out.append((c, self._fin_pieces(c, mach)))
        return out

    def _fin_pieces(self, c: OrkComponent, mach: float) -> list:
        g = c.geometry
        n_int = self._pieces["fin_interference"][c.path]
        k = 1.0 if n_int <= 4 else _FIN_INTERFERENCE.get(n_int, 0.75)
        tau = g["body_radius"] / (g["span"] + g["body_radius"])
        cna_s = 0.5 * g["count"] * _fin_cna1_s(g, mach) * k * (1 + tau)
        xcp = (
            c.x_top
            + g["mac_lead"]
            + _fin_cp_fraction(g["aspect_ratio"], mach) * g["mac"]
        )
        lo, hi = self._pieces["fin_root"][c.path]
        half = min(xcp - lo, hi - xcp)
        if half <= 0:
            raise VehicleDataError(
                f"{self.source}: {c.path}: the fin's centre of pressure at Mach "
                f"{mach:g} ({xcp:.4g} m) lies outside its root on the body "
                f"({lo:.4g} to {hi:.4g} m); lvlib cannot attach its lift"
            )
        return [(xcp - half, xcp + half, cna_s / (2 * half), cna_s / (2 * half))]

    def at_mach(self, mach: float) -> OrkRocket:
        """The same rocket with ``dcna_s_dx`` tabulated at another Mach number."""
        return _tabulate(replace(self, mach=float(mach)))

    def flight(self, which: int | str | None = None) -> FlightHistory:
        """A stored flight history by index or simulation name.

        Raises
        ------
        VehicleDataError
            If the file stores no such simulation data.
        """
        if not self.flights:
            extra = (
                f" (simulations without data: {', '.join(self.unsimulated)})"
                if self.unsimulated
                else ""
            )
            raise VehicleDataError(
                f"{self.source}: simulations: no stored flight data{extra}; run the "
                "simulation in OpenRocket and save the file with its data"
            )
        if which is None:
            return self.flights[0]
        if isinstance(which, int):
            if not 0 <= which < len(self.flights):
                raise VehicleDataError(
                    f"{self.source}: simulations: no flight number {which} "
                    f"(the file has {len(self.flights)})"
                )
            return self.flights[which]
        for f in self.flights:
            if f.simulation == which:
                return f
        if which in self.unsimulated:
            raise VehicleDataError(
                f"{self.source}: simulation {which!r} has no stored flight data"
            )
        raise VehicleDataError(f"{self.source}: no simulation named {which!r}")

    def motor_pieces(self, motor_mass: float, config_id: str | None = None) -> list:
        """Motor mass spread uniformly over the motors of a configuration.

        ``motor_mass`` [kg] is the mass of all the configuration's motors
        (a cluster mount's motors included).  Several motors share it in
        proportion to their volumes, a cluster mount's counted once per tube
        (an assumption: the file gives no motor masses); a cluster's motors
        sit side by side over one axial extent.
        """
        cfg = self.default_config if config_id is None else config_id
        ms = [m for m in self.motors if m.config_id == cfg] or list(self.motors)
        if not ms:
            if motor_mass > 0:
                raise VehicleDataError(
                    f"{self.source}: the design has no motor to carry a motor "
                    f"mass of {motor_mass:g} kg"
                )
            return []
        vols = np.array([m.count * m.diameter**2 * (m.x_aft - m.x_fore) for m in ms])
        if not vols.sum() > 0:  # no diameters in the file: by length alone
            vols = np.array([m.count * (m.x_aft - m.x_fore) for m in ms])
        out = []
        L = self.length
        for m, v in zip(ms, vols, strict=True):
            share = motor_mass * v / vols.sum()
            a, b = m.x_fore, m.x_aft
            c = 0.5 * (a + b)
            lo, hi = max(a, 0.0), min(b, L)
            if lo == a and hi == b:
                out += _uniform(a, b, share)
            elif lo < c < hi:
                out += _place([], share, c, lo, hi, max(1e-4, 1e-3 * L))
            else:
                raise VehicleDataError(
                    f"{self.source}: {m.mount}: the motor's CG ({c:.4g} m) lies "
                    f"outside the body (0 to {L:.4g} m)"
                )
        return out


def _moment(pieces) -> float:
    return sum(_integrals(p)[1] for p in pieces)


def _snap(v: float) -> float:
    return round(v / _QUANTUM) * _QUANTUM


def _tabulate(r: OrkRocket, extra_mass: Sequence = ()) -> OrkRocket:
    """Tabulate mass, EI, lift and diameter on common rows (exact sums)."""
    P = r._pieces
    mass = list(P["mass"]) + list(extra_mass)
    lift = [p for _, ps in r._lift_pieces(r.mach) for p in ps]
    ei, dia = P["ei"], P["diameter"]
    pts = {_snap(0.0), _snap(r.length)}
    for group in (mass, lift, ei, dia):
        for a, b, *_ in group:
            pts.add(_snap(a))
            pts.add(_snap(b))
    for j in r.joints:
        pts.add(_snap(j.x))
    bp = np.array(sorted(p for p in pts if -1e-12 <= p <= r.length + 1e-9))
    n = bp.size - 1
    h = np.diff(bp)

    def table(group, *, constant=False, density=True):
        # a piece maps onto the rows between its snapped ends; a density is
        # rescaled by its length over the snapped length so that its integral
        # is kept exactly (its moment moves by at most the quantum)
        fore, aft = np.zeros(n), np.zeros(n)
        for a, b, va, vb in group:
            i0 = int(np.searchsorted(bp, _snap(a) - 0.5 * _QUANTUM))
            i1 = int(np.searchsorted(bp, _snap(b) - 0.5 * _QUANTUM))
            if i1 <= i0:
                continue
            sa, sb = bp[i0], bp[i1]
            if constant or va == vb:
                v = va if constant or not density else va * (b - a) / (sb - sa)
                fore[i0:i1] += v
                aft[i0:i1] += v
            else:
                fac = (b - a) / (sb - sa) if density else 1.0
                g = (vb - va) * fac / (sb - sa)
                xa, xb = bp[i0:i1], bp[i0 + 1 : i1 + 1]
                fore[i0:i1] += va * fac + g * (xa - sa)
                aft[i0:i1] += va * fac + g * (xb - sa)
        return fore, aft

    x = np.repeat(bp, 2)[1:-1]

    def rows(fa):
        return np.column_stack(fa).reshape(-1)

    mu = rows(table(mass))
    mu = np.maximum(mu, 0.0)  # round-off of the linear fits only
    c = rows(table(lift))
    eif, eia = table(ei, constant=True)
    d = rows(table(dia, density=False))
    bad = np.flatnonzero((eif <= 0) & (h > 0))
    if bad.size:
        raise VehicleDataError(
            f"{r.source}: no stiffness between {bp[bad[0]]:.4g} and "
            f"{bp[bad[0] + 1]:.4g} m from the nose tip (no tube wall there)"
        )
    _check_finite(r, x, {"mass per length": mu, "EI": rows((eif, eia)), "lift": c})
    return replace(
        r, x=x, mass_per_length=mu, ei=rows((eif, eia)), dcna_s_dx=c, diameter=d
    )


def _check_finite(r: OrkRocket, x: np.ndarray, tables: dict) -> None:
    """Every tabulated value finite, else one line naming the components there
    (a size or density so large or small that double precision overflows)."""
    for what, a in tables.items():
        bad = np.flatnonzero(~np.isfinite(a))
        if not bad.size:
            continue
        xb = float(x[bad[0]])
        tol = 1e-9 * max(r.length, 1.0)
        # the shortest first: the most specific component there
        there = [
            c.path
            for c in sorted(r.components, key=lambda c: c.length)
            if c.x_top - tol <= xb <= c.x_top + c.length + tol and c.kind != "stage"
        ]
        raise VehicleDataError(
            f"{r.source}: the {what} at {xb:.4g} m from the nose tip is not a "
            "finite number (a dimension, density or mass beyond double "
            "precision?) in: " + (", ".join(there[:3]) or "no component")
        )


# -- simulations -------------------------------------------------------------------

_COLUMNS = {
    "altitude": ("altitude",),
    "velocity": ("total velocity",),
    "mach": ("mach number",),
    "air_density": ("air density",),
    "thrust": ("thrust",),
    "drag": ("drag force",),
    "mass": ("mass",),
    "motor_mass": ("motor mass", "propellant mass"),
    "x_cg": ("cg location",),
    "x_cp": ("cp location",),
    "stability_margin": ("stability margin calibers", "stability margin"),
    "angle_of_attack": ("angle of attack",),
}


#: Bounds of the stored columns lvlib uses (NaN is "no value" and passes):
#: magnitudes, so >= 0; and an overflow guard far beyond any flight, so that
#: q = rho V^2 / 2 and Mach powers stay finite (Mach: OpenRocket's fin
#: polynomials are evaluated at it; Mach 100 is four times re-entry speed).
_FLIGHT_RULES = {
    "velocity": (0.0, 1e100),
    "mach": (0.0, 100.0),
    "air_density": (0.0, 1e100),
    "thrust": (0.0, 1e100),
    "mass": (0.0, 1e100),
    "motor_mass": (0.0, 1e100),
}


def _colkey(name: str) -> str:
    for z in ("\u200b", "\ufeff", "\u200c", "\u200d"):
        name = name.replace(z, "")
    return " ".join(name.split()).casefold()


def _simulations(root: _Node, ctx: _Ctx) -> tuple[list, list]:
    sims = root.child("simulations")
    flights, empty = [], []
    for sim in [] if sims is None else sims.children("simulation"):
        name = sim.text("name", "") or sim.path
        cond = sim.child("conditions")
        cfg = (cond.text("configid", "") if cond is not None else "") or ""
        fd = sim.child("flightdata")
        branches = [] if fd is None else fd.children("databranch")
        if not branches:
            empty.append(name)
            continue
        for br in branches:
            flights.append(_branch(br, name, cfg, ctx))
    return flights, empty


def _branch(br: _Node, sim: str, cfg: str, ctx: _Ctx) -> FlightHistory:
    types = br.el.get("types")
    if not types:
        raise ctx.err(br.path, "a data branch without a 'types' attribute")
    names = [t.strip() for t in types.split(",")]
    keys = [_colkey(t) for t in names]
    if "time" not in keys:
        raise ctx.err(br.path, "the data branch has no Time column")
    rows, where = [], []
    for p in br.children("datapoint"):
        where.append(p.path)
        parts = (p.el.text or "").split(",")
        if len(parts) != len(names):
            raise ctx.err(p.path, f"{len(parts)} values for {len(names)} columns")
        try:
            rows.append([parse_number(v.strip()) for v in parts])
        except ValueError:
            bad = next(v for v in parts if not _is_float(v))
            raise ctx.err(p.path, f"{_clip(bad)} is not a number") from None
    if not rows:
        raise ctx.err(br.path, "the data branch holds no data points")
    data = np.array(rows, dtype=float)
    data[~np.isfinite(data)] = np.nan
    cols = {n: data[:, i] for i, n in enumerate(names)}
    bykey = {k: data[:, i] for i, k in enumerate(keys)}
    t = bykey["time"]
    if np.isnan(t).any() or np.any(np.diff(t) < 0):
        raise ctx.err(br.path, "the Time column must hold increasing numbers")
    named = {}
    for f, aliases in _COLUMNS.items():
        for a in aliases:
            if a in bykey:
                named[f] = bykey[a]
                break
    for f, a in named.items():
        rule = _FLIGHT_RULES.get(f)
        if rule is None:
            continue
        lo, hi = rule
        with np.errstate(invalid="ignore"):
            bad = np.flatnonzero(~np.isnan(a) & ((a < lo) | (a > hi)))
        if bad.size:
            i = int(bad[0])
            col = names[keys.index(next(k for k in _COLUMNS[f] if k in bykey))]
            raise ctx.err(
                where[i],
                f"column {col!r}: must be {'>= 0 and ' if lo == 0 else ''}"
                f"<= {hi:g} (got {a[i]:g})",
            )
    # absolute pressure [Pa] and temperature [K] (OpenRocket stores SI): the
    # flutter margin takes the pressure, and without an "Air density" column
    # the density is p / (R T); zero or below (a temperature typed in deg C)
    # would give a negative density, a q dropped as "none" and a flight
    # reported at q = 0
    for key in ("air pressure", "air temperature"):
        if key not in bykey:
            continue
        a = bykey[key]
        with np.errstate(invalid="ignore"):
            bad = np.flatnonzero(~np.isnan(a) & ~((a > 0) & (a <= 1e100)))
        if bad.size:
            i = int(bad[0])
            col = names[keys.index(key)]
            unit = "Pa" if key == "air pressure" else "K"
            raise ctx.err(
                where[i],
                f"column {col!r}: must be > 0 and <= 1e+100 (an absolute value "
                f"in {unit}; got {a[i]:g})",
            )
    if "air_density" not in named and {"air pressure", "air temperature"} <= set(bykey):
        named["air_density"] = bykey["air pressure"] / (
            287.058 * bykey["air temperature"]
        )
    events = []
    for ev in br.children("event"):
        try:
            t_ev = parse_number(ev.el.get("time", "nan").strip())
            events.append((ev.el.get("type", ""), t_ev))
        except ValueError:
            raise ctx.err(ev.path, "event time is not a number") from None
    for a in named.values():
        a.flags.writeable = False
    t.flags.writeable = False
    return FlightHistory(
        simulation=sim,
        branch=br.el.get("name", ""),
        config_id=cfg,
        path=f"{ctx.src}: {br.path}",
        time=t,
        columns=MappingProxyType(cols),
        events=tuple(events),
        **named,
    )


def _is_float(v: str) -> bool:
    try:
        parse_number(v.strip())
    except ValueError:
        return False
    return True


# -- the public reader -------------------------------------------------------------


def read_ork(
    path: str | Path,
    *,
    materials: Mapping[str, Mapping] | None = None,
    joint_kappa: float | Mapping[str | int, float] | None = None,
    bonded_inner_tubes: bool = True,
    mach: float = 0.0,
) -> OrkRocket:
    """Read an OpenRocket design (``.ork``: ZIP, gzip or plain XML).

    Parameters
    ----------
    path : str or Path
        The file.
    materials : mapping, optional
        ``{material name: {"E_Pa": E, "G_Pa": G, "source": text}}``: adds to
        or overrides lvlib's material table (SI).
    joint_kappa : float or mapping, optional
        Rotational flexibility of the joints [rad/(N m)]: one value for all,
        or ``{joint label or index: kappa}`` for some (the others keep the
        default D/(EI)_tube, see the module).
    bonded_inner_tubes : bool, optional
        Whether coaxial inner tubes add their EI (default True).
    mach : float, optional
        Mach number of the tabulated lift distribution (default 0).

    Returns
    -------
    OrkRocket
        The design, x measured from the nose tip.

    Raises
    ------
    VehicleDataError
        One line naming the file, the element and what is wrong.
    """
    path = Path(path)
    ctx = _Ctx(str(path))
    if not (math.isfinite(mach) and mach >= 0):
        raise ValueError(f"mach must be a number >= 0 (got {mach!r})")
    data = _xml_bytes(path, ctx)
    root_el = _parse_xml(data, ctx)
    if root_el.tag != "openrocket":
        raise ctx.err(root_el.tag, "the document is not an OpenRocket design")
    root = _Node(root_el, "openrocket", ctx)
    rd = _Reader(root, ctx, {"moduli": _moduli_table(materials)})
    rd.read()
    comps, mass_pieces = _finish(rd)
    body = [c for c in rd.comps if c.kind in _BODY]
    length = max(c.x_top + c.length for c in body)
    rocket_node = root.child("rocket")
    dref = _reference(rocket_node, body, ctx)
    _check_mass(comps, rd, ctx)
    ei_pieces, dia_pieces, joints, notes = _stiffness(
        rd, body, bonded_inner_tubes, joint_kappa
    )
    lift = {}
    for c in body:
        if c.kind != "bodytube":
            lift[c.node.path] = _body_lift(c)
    fin_root, fin_int = {}, {}
    for c in rd.comps:
        if c.kind in _FINS:
            lo, hi = max(c.x_top, 0.0), min(c.x_top + c.length, length)
            fin_root[c.node.path] = (lo, hi)
            fin_int[c.node.path] = (
                sum(
                    o.geom["count"]
                    for o in c.parent.children
                    if o.kind in _FINS
                    and o.x_top < c.x_top + c.length - 0.005
                    and o.x_top + o.length > c.x_top + 0.005
                )
                or c.geom["count"]
            )
    motors = []
    for mount, m, overhang in rd.motors:
        L = m.number("length")
        if L <= 0:
            raise ctx.err(f"{m.path}/length", "must be > 0 (got 0)")
        d = m.number("diameter", 0.0, required=False)
        aft = mount.x_top + mount.length + overhang
        motors.append(
            Motor(
                m.text("designation", "") or "",
                m.el.get("configid", ""),
                aft - L,
                aft,
                d,
                mount.node.path,
                mount.stage,
                int(mount.geom.get("cluster", 1)),
            )
        )
    default_cfg = ""
    if rocket_node is not None:
        for mc in rocket_node.children("motorconfiguration"):
            if mc.el.get("default") == "true" or not default_cfg:
                default_cfg = mc.el.get("configid", "")
    flights, empty = _simulations(root, ctx)
    point_masses = []
    for oc, _ in comps:
        if oc.mass > 0 and oc.length < POINT_FRACTION * length:
            point_masses.append((oc.x_cg, oc.mass, oc.path))
    for p in mass_pieces:
        if p[0] < -1e-9 or p[1] > length + 1e-9:
            raise ctx.err(
                "rocket",
                f"mass at {p[0]:.4g} to {p[1]:.4g} m lies outside the body "
                f"(0 to {length:.4g} m)",
            )
    rocket = OrkRocket(
        name=(rocket_node.text("name", "") if rocket_node is not None else "")
        or path.stem,
        source=str(path),
        components=tuple(c for c, _ in comps),
        length=float(length),
        reference_diameter=dref,
        x=np.zeros(0),
        mass_per_length=np.zeros(0),
        ei=np.zeros(0),
        dcna_s_dx=np.zeros(0),
        diameter=np.zeros(0),
        mach=float(mach),
        point_masses=tuple(point_masses),
        joints=tuple(joints),
        motors=tuple(motors),
        flights=tuple(flights),
        unsimulated=tuple(empty),
        default_config=default_cfg,
        notes=tuple(rd.notes + notes),
        _pieces=MappingProxyType(
            {
                "mass": mass_pieces,
                "ei": ei_pieces,
                "diameter": dia_pieces,
                "lift": lift,
                "fin_root": fin_root,
                "fin_interference": fin_int,
            }
        ),
    )
    return _tabulate(rocket)


#: A custom reference diameter more than this factor from the body's largest
#: diameter is refused as a slip (margins in calibers would be meaningless).
REFERENCE_FACTOR = 1000.0


def _reference(rocket: _Node | None, body: list, ctx: _Ctx) -> float:
    """The reference diameter [m], checked > 0 and finite (one line if not)."""
    kind = (rocket.text("referencetype", "maximum") if rocket else "maximum").lower()
    d_max = 2 * max(max(c.r_fore, c.r_aft) for c in body)
    where = f"{rocket.path}/referencetype" if rocket else "openrocket"
    if kind not in ("maximum", "nosecone", "custom"):
        # OpenRocket's three reference types; anything else used to be read
        # silently as "maximum"
        raise ctx.err(
            where,
            f"{_clip(rocket.text('referencetype'))} is not a reference type "
            "(maximum, nosecone or custom)",
        )
    if kind == "custom":
        d = rocket.number("customreference", minimum=None)
        where = f"{rocket.path}/customreference"
        if not d > 0:
            raise ctx.err(where, f"must be > 0 (got {d:g})")
        if d_max > 0 and not d_max / REFERENCE_FACTOR <= d <= d_max * REFERENCE_FACTOR:
            raise ctx.err(
                where,
                f"{d:g} m is more than {REFERENCE_FACTOR:g} times away from the "
                f"body's largest diameter ({d_max:g} m): a slip of units?",
            )
        return d
    d = d_max
    if kind == "nosecone":
        for c in body:
            if c.kind == "nosecone":
                d = 2 * max(c.r_fore, c.r_aft)
                break
    if not d > 0:
        raise ctx.err(
            where,
            f"the reference diameter ({kind}) is 0: the "
            f"{'nose cone' if kind == 'nosecone' else 'body'} has no radius",
        )
    return d


def _body_lift(c: _Raw) -> list:
    """d(C_N_alpha S)/dx = 2 dA/dx per slice (integral and moment exact)."""
    xs = c.x_top + c.length * np.linspace(0.0, 1.0, SHELL_SLICES + 1)
    out = []
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        ra, rb = c.shell.radius(np.array([a - c.x_top, b - c.x_top]))
        i0 = 2 * math.pi * (rb * rb - ra * ra)
        t = a + (b - a) * _GL_T
        area_int = float(
            ((b - a) * _GL_W) @ (math.pi * c.shell.radius(t - c.x_top) ** 2)
        )
        # int x 2 A' dx = 2 [x A] - 2 int A dx
        i1 = 2 * (b * math.pi * rb * rb - a * math.pi * ra * ra) - 2 * area_int
        h = b - a
        mid = 0.5 * (a + b)
        g = 12.0 * (i1 - mid * i0) / h**3
        out.append((a, b, i0 / h - 0.5 * g * h, i0 / h + 0.5 * g * h))
    return out


def _check_mass(comps: list, rd: _Reader, ctx: _Ctx) -> None:
    """The design must have mass; if not, say which densities are 0."""
    for oc, _ in comps:
        if not math.isfinite(oc.mass):
            raise ctx.err(
                oc.path,
                f"its mass is not a finite number ({oc.mass:g} kg: a dimension or "
                "density beyond double precision?)",
            )
    total = sum(oc.mass for oc, _ in comps)
    if not math.isfinite(total):
        raise ctx.err(
            "openrocket/rocket",
            f"the total mass is not a finite number ({total:g} kg: a component's "
            "mass or density beyond double precision?)",
        )
    if total > 0:
        return
    light = [
        f"{oc.path} ({oc.material.name or 'unnamed'})"
        for oc, _ in comps
        if oc.material is not None and oc.material.density == 0
    ]
    why = (
        f"the material density is 0 in {len(light)} of its components: "
        + ", ".join(light[:3])
        + (", ..." if len(light) > 3 else "")
        if light
        else "every component has mass 0"
    )
    raise ctx.err("openrocket/rocket", f"the design has no mass ({why})")


def _finish(rd: _Reader) -> tuple[list, list]:
    """Apply the overrides depth first.

    Returns the (OrkComponent, own pieces) pairs and the rocket's mass
    pieces, in which a subtree override has replaced its children (whose
    entries then show mass 0, or their CG moved, as OpenRocket reports them).
    """
    out: list = []
    L_all = max(c.x_top + c.length for c in rd.comps if c.kind in _BODY)

    def visit(raw: _Raw) -> tuple[list, list]:
        n = raw.node
        kid_pieces, desc = [], []
        for ch in raw.children:
            p, d = visit(ch)
            kid_pieces += p
            desc += d
        own = list(raw.pieces)
        massive = raw.kind != "stage"
        m_ovr = n.number("overridemass", None, required=False)
        c_ovr = n.number("overridecg", None, required=False, minimum=None)
        old = n.flag("overridesubcomponents")
        sub_m = n.flag("overridesubcomponentsmass", old)
        sub_c = n.flag("overridesubcomponentscg", old)
        lo, hi = raw.x_top, raw.x_top + max(raw.length, 0.0)
        width = max(raw.length, 1e-4, 1e-3 * L_all)
        if m_ovr is not None:
            if massive:
                m0, _ = _total(own)
                if m0 > 0:
                    own = _scale(own, m_ovr)
                else:
                    own = _place([], m_ovr, 0.5 * (lo + hi), lo, hi, width)
            else:
                km, _ = _total(kid_pieces)
                own = _scale(kid_pieces, m_ovr) if km > 0 else []
            if sub_m:
                kid_pieces = []
                for i in desc:
                    oc, _ = out[i]
                    out[i] = (replace(oc, mass=0.0, x_cg=math.nan), [])
        if c_ovr is not None:
            c = raw.x_top + c_ovr
            m0, _ = _total(own)
            own = _place(own, m0, c, lo, hi, width)
            if sub_c and kid_pieces:
                km, _ = _total(kid_pieces)
                klo = min(p[0] for p in kid_pieces)
                khi = max(p[1] for p in kid_pieces)
                kid_pieces = _place(kid_pieces, km, c, klo, khi, width)
                for i in desc:
                    oc, p = out[i]
                    out[i] = (replace(oc, x_cg=c), p)
        m, cg = _total(own)
        out.append(
            (
                OrkComponent(
                    raw.kind,
                    raw.name,
                    n.path,
                    raw.stage,
                    float(raw.x_top),
                    float(raw.length),
                    float(m),
                    float(cg),
                    raw.material,
                    MappingProxyType(dict(raw.geom)),
                ),
                own,
            )
        )
        return own + kid_pieces, desc + [len(out) - 1]

    pieces = []
    for st in [c for c in rd.comps if c.kind == "stage"]:
        pieces += visit(st)[0]
    for oc, _ in out:
        if oc.kind in _NEEDS_MODULI and oc.material is not None:
            if oc.material.youngs_modulus is None:
                raise VehicleDataError(
                    f"{rd.ctx.src}: {oc.path}: material {oc.material.name!r} of "
                    f"{oc.kind} {oc.name!r} is not in lvlib's material table; "
                    "give its moduli with read_ork(..., materials={name: "
                    "{'E_Pa': E, 'G_Pa': G}})"
                )
    return out, pieces


def _stiffness(rd: _Reader, body: list, bonded: bool, joint_kappa) -> tuple:
    E = {id(c): (c.material.youngs_modulus if c.material else None) for c in rd.comps}
    ei, dia, joints, notes = [], [], [], []
    for c in body:
        xs = c.x_top + c.length * np.linspace(
            0.0, 1.0, (1 if c.kind == "bodytube" else SHELL_SLICES) + 1
        )
        for a, b in zip(xs[:-1], xs[1:], strict=True):
            mid = 0.5 * (a + b) - c.x_top
            r = float(c.shell.radius(np.array(mid)))
            if c.filled:
                ri = 0.0
            else:
                ri = max(
                    r
                    - c.thickness
                    * math.sqrt(1 + float(c.shell.slope(np.array(mid))) ** 2),
                    0.0,
                )
            val = E[id(c)] * math.pi / 4 * (r**4 - ri**4)
            ei.append((a, b, val, val))
            ra, rb = c.shell.radius(np.array([a - c.x_top, b - c.x_top]))
            dia.append((a, b, 2 * float(ra), 2 * float(rb)))
        for side in ("fore", "aft"):
            sh = c.geom.get(f"{side}_shoulder")
            if sh:
                a, b, Ro, Ri = sh
                val = E[id(c)] * math.pi / 4 * (Ro**4 - Ri**4)
                ei.append((a, b, val, val))
    for c in rd.comps:
        if c.kind == "tubecoupler" or (
            c.kind == "innertube" and bonded and c.geom.get("coaxial")
        ):
            g = c.geom
            val = (
                E[id(c)]
                * math.pi
                / 4
                * (g["outer_radius"] ** 4 - g["inner_radius"] ** 4)
            )
            ei.append((c.x_top, c.x_top + c.length, val, val))
    # joints at the interfaces of consecutive body components
    seq = sorted(body, key=lambda c: c.x_top)
    spans = []
    for c in rd.comps:
        if c.kind == "tubecoupler":
            spans.append((c.x_top, c.x_top + c.length, f"coupler {c.name!r}"))
    idx = 0
    for fore, aft in zip(seq[:-1], seq[1:], strict=True):
        x = aft.x_top
        tol = 1e-6
        by = [s for lo, hi, s in spans if lo < x - tol and hi > x + tol]
        # a shoulder starts (or ends) at its own component's end: it is the
        # joint of that interface
        if fore.geom.get("aft_shoulder"):
            by.append(f"aft shoulder of {fore.name!r}")
        if aft.geom.get("fore_shoulder"):
            by.append(f"fore shoulder of {aft.name!r}")
        label = f"{fore.name} / {aft.name}"
        if not by:
            notes.append(
                f"no coupler or shoulder spans the interface {label} at x = "
                f"{x:.4g} m: taken as continuous"
            )
            continue

        def tube_ei(c, s):
            r = float(c.shell.radius(np.array(s)))
            ri = 0.0 if c.filled else max(r - c.thickness, 0.0)
            return E[id(c)] * math.pi / 4 * (r**4 - ri**4), 2 * r

        e1, d1 = tube_ei(fore, fore.length)
        e2, d2 = tube_ei(aft, 0.0)
        kappa = min(d1, d2) / min(e1, e2) if min(e1, e2) > 0 else 0.0
        default = True
        if isinstance(joint_kappa, (int, float)):
            kappa, default = float(joint_kappa), False
        elif isinstance(joint_kappa, Mapping):
            for key in (label, idx):
                if key in joint_kappa:
                    kappa, default = float(joint_kappa[key]), False
        if not (math.isfinite(kappa) and kappa >= 0):
            raise ValueError(f"joint_kappa for {label!r} must be >= 0 (got {kappa!r})")
        joints.append(Joint(float(x), kappa, label, ", ".join(by), default))
        idx += 1
    if isinstance(joint_kappa, Mapping):
        known = {j.label for j in joints} | set(range(len(joints)))
        unknown = [k for k in joint_kappa if k not in known]
        if unknown:
            raise ValueError(
                f"joint_kappa names no joint {unknown[0]!r} (joints: "
                f"{', '.join(j.label for j in joints) or 'none'})"
            )
    return ei, dia, joints, notes


# -- conversion --------------------------------------------------------------------


def to_distributed(
    rocket: OrkRocket,
    *,
    time: float | None = None,
    flight: FlightHistory | int | str | None = None,
    motor_mass: float | None = None,
    mach: float | None = None,
):
    """lvlib's distributed vehicle for the rocket at one moment of a flight.

    Parameters
    ----------
    rocket : OrkRocket
        The design.
    time : float, optional
        Time of the flight [s]: the motor mass, Mach number, dynamic pressure
        and thrust are read from the flight history there.  Without it the
        vehicle is the design with ``motor_mass`` (default 0) at ``mach``
        (default the rocket's).
    flight : FlightHistory, int or str, optional
        Which stored flight (default the first).
    motor_mass : float, optional
        Motor mass [kg] (overrides the history's).
    mach : float, optional
        Mach number of the lift (overrides the history's).

    Returns
    -------
    DistributedVehicle
        Rows from the tail (x_tail = L - x_nose, rows reversed), the mass per
        length with the motor spread over its extent, EI, d(C_N_alpha S)/dx,
        the diameter, the joints, and (with ``time``) q, Mach and thrust.

    Raises
    ------
    VehicleDataError
        If the flight data needed are missing or the motor does not fit.
    """
    q = thrust = speed = None
    if time is not None:
        fl = flight if isinstance(flight, FlightHistory) else rocket.flight(flight)
        if motor_mass is None:
            motor_mass = fl.at("motor_mass", time)
        if mach is None:
            mach = fl.at("mach", time)
        if fl.air_density is not None and fl.velocity is not None:
            q = 0.5 * fl.at("air_density", time) * fl.at("velocity", time) ** 2
            speed = fl.at("velocity", time)
        if fl.thrust is not None:
            thrust = fl.at("thrust", time)
        cfg = fl.config_id or None
    else:
        cfg = None
    motor_mass = 0.0 if motor_mass is None else float(motor_mass)
    if not (math.isfinite(motor_mass) and motor_mass >= 0):
        raise ValueError(f"motor_mass must be >= 0 (got {motor_mass!r})")
    r = rocket if mach is None or mach == rocket.mach else replace(rocket, mach=mach)
    r = _tabulate(r, rocket.motor_pieces(motor_mass, cfg) if motor_mass else ())
    L = r.length
    xt = (L - r.x)[::-1]
    xt[np.abs(xt) < 1e-12] = 0.0
    # the joints as the rows hold them (snapped), so that a joint on a row is
    # exactly on it after the change of origin
    jx = np.array([L - _snap(j.x) for j in r.joints])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return DistributedVehicle(
            name=r.name,
            x=xt,
            mass_per_length=r.mass_per_length[::-1],
            ei=r.ei[::-1],
            dcna_s_dx=r.dcna_s_dx[::-1],
            diameter=r.diameter[::-1],
            joint_x=jx,
            joint_kappa=np.array([j.kappa for j in r.joints]),
            joint_labels=tuple(j.label for j in r.joints),
            description=f"read from {r.source} by lvlib.io.ork",
            source={"kind": "representative", "reference": r.source},
            dynamic_pressure=q if q and q > 0 else None,
            mach=float(r.mach) if r.mach > 0 else None,
            max_diameter=r.reference_diameter,
            thrust=thrust if thrust and thrust > 0 else None,
            speed=speed if speed and speed > 0 else None,
        )
