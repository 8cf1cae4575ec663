"""Procedural cabinets as plain data.

A :class:`CabinetSpec` is a pure function of its seed (:func:`sample_cabinet`): the same seed gives the same
cabinet on every machine. Specs are frozen dataclasses so they can be hashed, compared and round-tripped through
JSON (:meth:`CabinetSpec.to_json` / :meth:`CabinetSpec.from_json`). Geometry is derived from the spec by the
methods below, so the MJCF builder, the task (reward needs handle boxes) and the scripted expert all read one
source of truth.

Frames: the cabinet frame has its origin on the floor under the centre of the front face, x pointing out of the
front (drawers open along +x), y to the cabinet's left when facing it, z up. Drawers are numbered row by row from
the top-left compartment.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from genrob.scenes.procedural.spec_base import JsonSpec

HandleKind = Literal["bar", "knob", "edge"]
Layout = Literal["rows", "columns", "grid"]
HANDLE_KINDS: tuple[str, ...] = ("bar", "knob", "edge")
LAYOUTS: tuple[str, ...] = ("rows", "columns", "grid")

#: Panel thickness of the cabinet frame and drawer walls (m).
PANEL = 0.018
#: Gap between a drawer and its compartment on every side (m): no contact at rest, no jamming.
CLEARANCE = 0.006


@dataclass(frozen=True)
class HandleSpec:
    """One handle kind shared by all drawers of a cabinet.

    ``bar``: a horizontal bar held off the front by two posts; ``knob``: a mushroom knob (stem + head);
    ``edge``: a thin lip along the top edge of the drawer front, pinched between the fingers.
    """

    kind: HandleKind
    #: Bar length, knob head diameter or lip width along y (m).
    length: float
    #: Bar diameter, knob head thickness along x, lip thickness along z (m).
    thickness: float
    #: Distance from the drawer front to the grasp centre along +x (m).
    standoff: float
    #: Height of the grasp centre above the centre of the drawer front, as a fraction of its half height.
    z_frac: float
    #: Lateral offset of the grasp centre from the centre of the front, as a fraction of its half width.
    y_frac: float = 0.0

    def centre(self, front: tuple[float, float, float], front_w: float, front_h: float) -> tuple[float, float, float]:
        """Grasp centre of this handle on a closed drawer whose front face is centred at ``front`` and measures
        ``front_w`` x ``front_h`` (y, z), in the frame ``front`` is given in."""
        x, y, z = front
        if self.kind == "edge":
            # The lip sits on top of the front, protruding by ``standoff`` (its centre half way out).
            return (x + self.standoff / 2, y, z + front_h / 2 - self.thickness / 2)
        return (x + self.standoff, y + self.y_frac * front_w / 2, z + self.z_frac * front_h / 2)

    def half_extents(self) -> tuple[float, float, float]:
        """Half extents (x, y, z) of the box the reward measures finger distances to, in the drawer's frame
        (``vbar``, a vertical bar, is a kind of the mix generator only)."""
        if self.kind == "bar":
            return (self.thickness / 2, self.length / 2, self.thickness / 2)
        if self.kind == "vbar":
            return (self.thickness / 2, self.thickness / 2, self.length / 2)
        if self.kind == "knob":
            return (self.thickness / 2, self.length / 2, self.length / 2)
        return (self.standoff / 2, self.length / 2, self.thickness / 2)


class OneHandleCabinet(JsonSpec):
    """The handle geometry of a cabinet spec whose drawers all carry one ``handle`` (a :class:`HandleSpec`), read
    by the drawer task and the scene builder; a subclass gives ``drawer_size(drawer)`` and
    ``drawer_front_centres()``."""

    handle: HandleSpec

    def handle_centre(self, drawer: int) -> tuple[float, float, float]:
        """Grasp centre of a closed drawer's handle in the cabinet frame."""
        _, dw, dh = self.drawer_size(drawer)
        return self.handle.centre(self.drawer_front_centres()[drawer], dw, dh)

    def handle_kind(self, drawer: int = 0) -> str:
        """The handle kind of ``drawer`` (one kind per procedural cabinet; imported cabinets vary per drawer)."""
        return self.handle.kind

    def handle_half_extents(self, drawer: int | None = None) -> tuple[float, float, float]:
        """Half extents (x, y, z) of the box the reward measures finger distances to (the same for every drawer)."""
        return self.handle.half_extents()

    @classmethod
    def _nested(cls, data: dict) -> dict:
        return dict(data, handle=HandleSpec(**data["handle"]))


@dataclass(frozen=True)
class CabinetSpec(OneHandleCabinet, spec_name="cabinet"):
    """A cabinet with 1-4 drawers in rows, columns or a 2x2 grid. All lengths in metres."""

    seed: int
    #: Outer size of the body: width (y), height (z) and depth (x).
    width: float
    height: float
    depth: float
    #: Height of the plinth the body stands on.
    plinth: float
    layout: Layout
    n_drawers: int
    #: Travel of every drawer as a fraction of its depth (the slide joint's range is [0, travel]).
    travel_frac: float
    handle: HandleSpec
    #: Colour of the body (RGB, 0..1); drawers are a little lighter.
    rgb: tuple[float, float, float] = field(default=(0.55, 0.42, 0.3))

    def __post_init__(self) -> None:
        validate(self)

    # ---- derived geometry -------------------------------------------------------------------------------
    @property
    def grid_shape(self) -> tuple[int, int]:
        """(rows, columns) of compartments."""
        if self.layout == "rows":
            return self.n_drawers, 1
        if self.layout == "columns":
            return 1, self.n_drawers
        return 2, 2

    def compartment_size(self) -> tuple[float, float]:
        """Inner (width, height) of one compartment."""
        rows, cols = self.grid_shape
        inner_w = self.width - 2 * PANEL - (cols - 1) * PANEL
        inner_h = self.height - 2 * PANEL - (rows - 1) * PANEL
        return inner_w / cols, inner_h / rows

    def drawer_size(self, drawer: int = 0) -> tuple[float, float, float]:
        """Outer (depth x, width y, height z) of a drawer box (front panel included; the same for every drawer)."""
        cw, ch = self.compartment_size()
        return self.depth - PANEL - CLEARANCE, cw - 2 * CLEARANCE, ch - 2 * CLEARANCE

    def travel(self) -> float:
        return self.travel_frac * self.drawer_size()[0]

    def drawer_front_centres(self) -> list[tuple[float, float, float]]:
        """Centre of each closed drawer's front face in the cabinet frame (x = 0 is flush with the body)."""
        rows, cols = self.grid_shape
        cw, ch = self.compartment_size()
        out = []
        top = self.plinth + self.height - PANEL
        left = self.width / 2 - PANEL
        for r in range(rows):
            for c in range(cols):
                y = left - c * (cw + PANEL) - cw / 2
                z = top - r * (ch + PANEL) - ch / 2
                out.append((0.0, y, z))
        return out[: self.n_drawers]


def validate(spec: CabinetSpec) -> None:
    """Raise ``ValueError`` naming the offending value if the spec cannot be built as a working cabinet."""

    def bad(msg: str) -> None:
        raise ValueError(f"impossible cabinet spec (seed {spec.seed}): {msg}")

    for name in ("width", "height", "depth"):
        v = getattr(spec, name)
        if not (np.isfinite(v) and 0.15 <= v <= 2.5):
            bad(f"{name}={v!r} must be within [0.15, 2.5] m")
    if not (0 <= spec.plinth <= 0.5):
        bad(f"plinth={spec.plinth!r} must be within [0, 0.5] m")
    if spec.layout not in LAYOUTS:
        bad(f"layout={spec.layout!r} is not one of {LAYOUTS}")
    if not (1 <= spec.n_drawers <= 4):
        bad(f"n_drawers={spec.n_drawers!r} must be 1..4")
    if spec.layout == "grid" and spec.n_drawers != 4:
        bad(f"layout 'grid' needs 4 drawers, got n_drawers={spec.n_drawers}")
    if not (0.2 <= spec.travel_frac <= 0.95):
        bad(f"travel_frac={spec.travel_frac!r} must be within [0.2, 0.95]")
    cw, ch = spec.compartment_size()
    if cw < 0.1 or ch < 0.06:
        bad(f"drawers of {cw:.3f} x {ch:.3f} m do not fit: the body is too small for {spec.n_drawers} drawers "
            f"in {spec.layout} (need at least 0.1 m wide and 0.06 m high each)")
    h = spec.handle
    if h.kind not in HANDLE_KINDS:
        bad(f"handle kind {h.kind!r} is not one of {HANDLE_KINDS}")
    _, dw, dh = spec.drawer_size()
    if not (0.01 <= h.length <= dw):
        bad(f"handle length={h.length!r} must be within [0.01, drawer width {dw:.3f}]")
    if not (0.004 <= h.thickness <= 0.06):
        bad(f"handle thickness={h.thickness!r} must be within [0.004, 0.06] (the fingers open 0.08 m)")
    if not (0.01 <= h.standoff <= 0.1):
        bad(f"handle standoff={h.standoff!r} must be within [0.01, 0.1]")
    if abs(h.z_frac) > 0.8 or abs(h.y_frac) > 0.8:
        bad(f"handle place (y_frac={h.y_frac}, z_frac={h.z_frac}) must stay within 0.8 of the front's half size")
    if h.kind == "knob" and h.length > dh - 0.01:
        bad(f"knob head {h.length:.3f} m is taller than the drawer front {dh:.3f} m")


def sample_cabinet(seed: int) -> CabinetSpec:
    """Draw a cabinet from genrob's distribution. Pure: depends on ``seed`` only."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"cabinet seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), 0xCAB])
    n = int(rng.integers(1, 5))
    layout = "rows" if n == 1 else str(rng.choice(["rows", "columns", "grid"] if n == 4 else ["rows", "columns"],
                                                   p=[0.45, 0.3, 0.25] if n == 4 else [0.65, 0.35]))
    rows, cols = {"rows": (n, 1), "columns": (1, n), "grid": (2, 2)}[layout]
    width = float(rng.uniform(0.32, 0.55) * cols + (0.1 if cols == 1 else 0.0))
    width = min(width, 1.2)
    height = float(min(rng.uniform(0.16, 0.26) * rows + 0.05, 1.1))
    depth = float(rng.uniform(0.35, 0.55))
    plinth = float(rng.choice([0.0, rng.uniform(0.03, 0.12)]))
    # Keep the highest drawer within the hand's comfortable range (top of body <= 1.2 m).
    plinth = min(plinth, max(0.0, 1.2 - height))
    kind = str(rng.choice(HANDLE_KINDS, p=[0.5, 0.25, 0.25]))
    cw = (width - 2 * PANEL - (cols - 1) * PANEL) / cols - 2 * CLEARANCE
    chh = (height - 2 * PANEL - (rows - 1) * PANEL) / rows - 2 * CLEARANCE
    if kind == "bar":
        handle = HandleSpec("bar", length=float(rng.uniform(0.08, min(0.3, 0.7 * cw))),
                            thickness=float(rng.uniform(0.012, 0.022)), standoff=float(rng.uniform(0.035, 0.055)),
                            z_frac=float(rng.choice([0.0, rng.uniform(0.2, 0.5)])),
                            y_frac=float(rng.choice([0.0, 0.0, rng.uniform(-0.3, 0.3)])))
    elif kind == "knob":
        head = float(rng.uniform(0.024, min(0.04, chh - 0.02)))
        handle = HandleSpec("knob", length=head, thickness=float(rng.uniform(0.012, 0.018)),
                            standoff=float(rng.uniform(0.035, 0.05)), z_frac=float(rng.uniform(-0.1, 0.3)),
                            y_frac=float(rng.choice([0.0, rng.uniform(-0.4, 0.4)])))
    else:
        # An edge handle sits on the top edge of the front, so its z_frac and y_frac are unused (kept at 0).
        handle = HandleSpec("edge", length=float(rng.uniform(0.6, 0.9) * cw), thickness=float(rng.uniform(0.012, 0.02)),
                            standoff=float(rng.uniform(0.035, 0.05)), z_frac=0.0, y_frac=0.0)
    rgb = tuple(float(c) for c in rng.uniform([0.35, 0.25, 0.15], [0.85, 0.75, 0.7]))
    return CabinetSpec(seed=int(seed), width=width, height=height, depth=depth, plinth=plinth, layout=layout,
                       n_drawers=n, travel_frac=float(rng.uniform(0.55, 0.8)), handle=handle, rgb=rgb)
