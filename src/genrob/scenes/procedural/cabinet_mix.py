"""The ``mix`` cabinet generator: the layouts real cabinets have and the base generator (:mod:`genrob.scenes.procedural.cabinet`)
lacks, as an opt-in variant.

Why: a base trained on the base generator alone opens far fewer imported PartNet-Mobility drawers than procedural
ones, and fails on drawers off the cabinet's centre line and side by side (docs/results.md §5b): the base generator
centres single drawers and fills the whole front with equal drawers. A mix cabinet has drawer openings anywhere on
its front, the rest of the front closed by fixed panels:

* ``offcentre``: one column of 1-3 drawers on the left or right, a fixed panel (a shut door) beside it;
* ``side_by_side``: one row of 2-3 drawers at the top, a fixed panel below;
* ``chest``: two columns of 2-4 drawers each, the columns of unequal width;
* ``dresser``: a top row of 2 small drawers side by side over 1-3 wide drawers;
* ``tall``: one column of 3-5 drawers in a tall, narrow body.

Overall height (plinth included) 0.4-1.2 m; handle kinds ``bar``, ``vbar`` (a vertical bar on two posts), ``knob``
and ``edge``, one kind per cabinet, placed off the front's centre by up to half its half-size; fronts 10-40 mm thick,
flush or standing proud of the body by up to 20 mm.

Contract: :class:`MixCabinetSpec` is a frozen, JSON-round-tripping pure function of its seed
(:func:`sample_mix_cabinet`), validated on construction (a ``ValueError`` naming the value), with the geometry calls
the drawer task and the scene builder read (``n_drawers``, ``drawer_front_centres()``, ``drawer_size(i)``,
``travel(i)``, ``handle_centre(i)``, ``handle_half_extents(i)``, ``handle_kind(i)``). Nothing here changes
:func:`genrob.scenes.procedural.cabinet.sample_cabinet` or the named set ``cab-00`` .. ``cab-24``. MJCF:
:mod:`genrob.scenes.procedural.cabinet_mix_mjcf`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from genrob.scenes.procedural.cabinet import CLEARANCE, PANEL, HandleSpec, OneHandleCabinet

MIX_LAYOUTS: tuple[str, ...] = ("offcentre", "side_by_side", "chest", "dresser", "tall")
MIX_HANDLE_KINDS: tuple[str, ...] = ("bar", "vbar", "knob", "edge")
HEIGHT_RANGE = (0.4, 1.2)  # overall, plinth included (m)
FRONT_THICKNESS = (0.01, 0.04)
MAX_PROUD = 0.02
#: Lowest grasp centre (m): the palm spans 0.1 m either side of it when the fingers close vertically.
MIN_HANDLE_Z = 0.12
#: Draws before :func:`sample_mix_cabinet` gives up (one rng stream, so the result stays a function of the seed).
TRIES = 50


@dataclass(frozen=True)
class DrawerSlot:
    """A drawer opening in the body's front plane: centre (y, z) and size (m), cabinet frame."""

    y: float
    z: float
    width: float
    height: float


@dataclass(frozen=True)
class MixCabinetSpec(OneHandleCabinet, spec_name="mix cabinet"):
    """A cabinet body with drawer openings anywhere on its front (``slots``); see the module docstring."""

    seed: int
    layout: str
    width: float
    height: float  # the body's height; the plinth adds to it
    depth: float
    plinth: float
    slots: tuple[DrawerSlot, ...]
    handle: HandleSpec
    front_thickness: float = PANEL
    proud: float = 0.0  # how far a closed front's face stands in front of the body (m)
    travel_frac: float = 0.7
    rgb: tuple[float, float, float] = field(default=(0.55, 0.42, 0.3))

    def __post_init__(self) -> None:
        validate_mix(self)

    @property
    def object_id(self) -> str:
        return f"mix-{self.seed}"

    @property
    def n_drawers(self) -> int:
        return len(self.slots)

    # ---- geometry ---------------------------------------------------------------------------------------
    def drawer_front_centres(self) -> list[tuple[float, float, float]]:
        """Centre of each closed drawer's front face (its body origin) in the cabinet frame."""
        return [(self.proud, s.y, s.z) for s in self.slots]

    def drawer_size(self, drawer: int = 0) -> tuple[float, float, float]:
        """Outer (depth x, width y, height z) of drawer ``drawer`` (front included)."""
        s = self.slots[drawer]
        return (self.depth - PANEL - CLEARANCE + self.proud, s.width - 2 * CLEARANCE, s.height - 2 * CLEARANCE)

    def travel(self, drawer: int = 0) -> float:
        return self.travel_frac * (self.depth - PANEL - CLEARANCE)

    @classmethod
    def _nested(cls, data: dict) -> dict:
        return dict(super()._nested(data), slots=tuple(DrawerSlot(**s) for s in data["slots"]))


def validate_mix(spec: MixCabinetSpec) -> None:
    """Raise ``ValueError`` naming the offending value if the spec cannot be built as a working cabinet."""

    def bad(msg: str) -> None:
        raise ValueError(f"impossible mix cabinet spec (seed {spec.seed}): {msg}")

    if spec.layout not in MIX_LAYOUTS:
        bad(f"layout={spec.layout!r} is not one of {MIX_LAYOUTS}")
    for name, lo, hi in (("width", 0.2, 2.0), ("height", 0.15, 1.5), ("depth", 0.3, 0.8), ("plinth", 0.0, 0.3)):
        v = getattr(spec, name)
        if not (np.isfinite(v) and lo <= v <= hi):
            bad(f"{name}={v!r} must be within [{lo}, {hi}] m")
    if not (FRONT_THICKNESS[0] <= spec.front_thickness <= FRONT_THICKNESS[1]):
        bad(f"front_thickness={spec.front_thickness!r} must be within {FRONT_THICKNESS} m")
    if not (0.0 <= spec.proud <= MAX_PROUD):
        bad(f"proud={spec.proud!r} must be within [0, {MAX_PROUD}] m")
    if not (0.3 <= spec.travel_frac <= 0.9):
        bad(f"travel_frac={spec.travel_frac!r} must be within [0.3, 0.9]")
    if not 1 <= len(spec.slots) <= 10:
        bad(f"{len(spec.slots)} drawers: must be 1..10")
    y_in, z_lo, z_hi = spec.width / 2 - PANEL, spec.plinth + PANEL, spec.plinth + spec.height - PANEL
    for k, s in enumerate(spec.slots):
        if s.width < 0.12 or s.height < 0.08:
            bad(f"drawer {k} opening {s.width:.3f} x {s.height:.3f} m is below 0.12 x 0.08 m")
        if abs(s.y) + s.width / 2 > y_in + 1e-9 or s.z - s.height / 2 < z_lo - 1e-9 or s.z + s.height / 2 > z_hi + 1e-9:
            bad(f"drawer {k} opening (y {s.y:.3f}, z {s.z:.3f}) leaves the body's front")
        for j, o in enumerate(spec.slots[:k]):
            if abs(s.y - o.y) < (s.width + o.width) / 2 - 1e-9 and abs(s.z - o.z) < (s.height + o.height) / 2 - 1e-9:
                bad(f"drawer {k} overlaps drawer {j}")
    h = spec.handle
    low = min(spec.handle_centre(k)[2] for k in range(len(spec.slots)))
    if low < MIN_HANDLE_Z:
        bad(f"a handle at {low:.3f} m is below {MIN_HANDLE_Z} m (a hand grasping it would hit the floor)")
    if h.kind not in MIX_HANDLE_KINDS:
        bad(f"handle kind {h.kind!r} is not one of {MIX_HANDLE_KINDS}")
    if not (0.004 <= h.thickness <= 0.06) or not (0.01 <= h.standoff <= 0.1):
        bad(f"handle thickness={h.thickness!r} / standoff={h.standoff!r} out of [0.004, 0.06] / [0.01, 0.1]")
    for k in range(len(spec.slots)):
        _, dw, dh = spec.drawer_size(k)
        hx, hy, hz = spec.handle_half_extents(k)
        cx, cy, cz = np.subtract(spec.handle_centre(k), spec.drawer_front_centres()[k])
        if abs(cy) + hy > dw / 2 + 1e-9 or abs(cz) + hz > dh / 2 + 1e-9:
            bad(f"the {h.kind} handle ({2 * hy:.3f} x {2 * hz:.3f} m at y {cy:+.3f}, z {cz:+.3f}) does not fit "
                f"drawer {k}'s front ({dw:.3f} x {dh:.3f} m)")


# ---- sampling ------------------------------------------------------------------------------------------------
def _stack(rng, z_lo: float, z_hi: float, n: int) -> list[tuple[float, float]]:
    """n openings stacked from the top of [z_lo, z_hi], PANEL apart, heights drawn unequal: (centre, height)."""
    n = max(1, min(n, int((z_hi - z_lo + PANEL) // (0.1 + PANEL))))  # every opening at least 0.1 m high
    w = rng.uniform(0.8, 1.2, n)
    hs = (z_hi - z_lo - (n - 1) * PANEL) * w / w.sum()
    out, top = [], z_hi
    for h in hs:
        out.append((float(top - h / 2), float(h)))
        top -= float(h) + PANEL
    return out


def _layout(rng, layout: str, width: float, z_lo: float, z_hi: float) -> list[DrawerSlot]:
    y_in = width / 2 - PANEL
    inner_w = 2 * y_in
    if layout in ("offcentre", "tall"):
        if layout == "tall":
            n, col_w, side = int(rng.integers(3, 6)), inner_w, 0.0
        else:
            n = int(rng.integers(1, 4))
            col_w = float(np.clip(rng.uniform(0.35, 0.6) * inner_w, 0.14, inner_w - 0.12))
            side = float(rng.choice([-1.0, 1.0]))
            z_lo = max(z_lo, z_hi - n * rng.uniform(0.12, 0.25))  # the column may stop above the floor
        y = side * (y_in - col_w / 2)
        return [DrawerSlot(y, z, col_w, h) for z, h in _stack(rng, z_lo, z_hi, n)]
    if layout == "side_by_side":
        n = int(rng.integers(2, 4))
        row_h = float(min(rng.uniform(0.1, 0.22), z_hi - z_lo))
        cw = (inner_w - (n - 1) * PANEL) / n
        return [DrawerSlot(y_in - cw / 2 - k * (cw + PANEL), z_hi - row_h / 2, cw, row_h) for k in range(n)]
    if layout == "chest":
        split = float(rng.uniform(0.35, 0.65))
        widths = (split * (inner_w - PANEL), (1 - split) * (inner_w - PANEL))
        slots, y_left = [], y_in
        for cw in widths:
            for z, h in _stack(rng, z_lo, z_hi, int(rng.integers(2, 5))):
                slots.append(DrawerSlot(y_left - cw / 2, z, cw, h))
            y_left -= cw + PANEL
        return slots
    # dresser: two small drawers over 1-3 wide ones
    top_h = float(rng.uniform(0.1, 0.16))
    cw = (inner_w - PANEL) / 2
    slots = [DrawerSlot(y_in - cw / 2 - k * (cw + PANEL), z_hi - top_h / 2, cw, top_h) for k in range(2)]
    return slots + [DrawerSlot(0.0, z, inner_w, h) for z, h in
                    _stack(rng, z_lo, z_hi - top_h - PANEL, int(rng.integers(1, 4)))]


def _handle(rng, kind: str, slots: list[DrawerSlot]) -> HandleSpec:
    dw = min(s.width for s in slots) - 2 * CLEARANCE
    dh = min(s.height for s in slots) - 2 * CLEARANCE
    if kind == "edge":
        return HandleSpec("edge", length=float(rng.uniform(0.5, 0.9) * dw), thickness=float(rng.uniform(0.012, 0.02)),
                          standoff=float(rng.uniform(0.035, 0.05)), z_frac=0.0, y_frac=0.0)
    t = float(rng.uniform(0.012, 0.022))
    if kind == "knob":
        length, t = float(rng.uniform(0.024, min(0.045, dh - 0.02))), float(rng.uniform(0.012, 0.018))
        ext_y, ext_z = length / 2, length / 2
    elif kind == "vbar":
        length = float(rng.uniform(0.06, max(0.061, min(0.25, 0.8 * dh))))
        ext_y, ext_z = t / 2, length / 2
    else:
        length = float(rng.uniform(0.08, max(0.081, min(0.3, 0.7 * dw))))
        ext_y, ext_z = length / 2, t / 2
    # Offsets off the front's centre, up to half its half-size, kept inside every front.
    y_max = max(0.0, min(0.5, (dw / 2 - ext_y) / (dw / 2)))
    z_max = max(0.0, min(0.5, (dh / 2 - ext_z) / (dh / 2)))
    return HandleSpec(kind, length=length, thickness=t, standoff=float(rng.uniform(0.03, 0.055)),
                      z_frac=float(rng.choice([0.0, rng.uniform(-z_max, z_max)])),
                      y_frac=float(rng.choice([0.0, rng.uniform(-y_max, y_max)])))


def sample_mix_cabinet(seed: int, layout: str | None = None) -> MixCabinetSpec:
    """Draw a mix cabinet. Pure: depends on ``seed`` (and ``layout``, default drawn from :data:`MIX_LAYOUTS`)."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"cabinet seed must be a non-negative integer, got {seed!r}")
    if layout is not None and layout not in MIX_LAYOUTS:
        raise ValueError(f"layout {layout!r} is not one of {MIX_LAYOUTS}")
    rng = np.random.default_rng([int(seed), 0x313])
    layout = layout or str(rng.choice(MIX_LAYOUTS))
    for _ in range(TRIES):  # a draw that validate_mix refuses (drawers too small, a handle too low) is redrawn
        try:
            return _draw(rng, int(seed), layout)
        except ValueError:
            continue
    raise RuntimeError(f"mix cabinet seed {seed} ({layout}): no valid cabinet in {TRIES} draws")


def _draw(rng: np.random.Generator, seed: int, layout: str) -> MixCabinetSpec:
    lo, hi = (0.9, HEIGHT_RANGE[1]) if layout == "tall" else HEIGHT_RANGE
    total = float(rng.uniform(lo, hi))
    plinth = float(rng.choice([0.0, rng.uniform(0.03, 0.12)]))
    height = total - plinth
    width = float(rng.uniform(0.4, 0.6) if layout == "tall" else rng.uniform(0.5, 1.2))
    depth = float(rng.uniform(0.35, 0.6))
    slots = _layout(rng, layout, width, plinth + PANEL, plinth + height - PANEL)
    kind = str(rng.choice(MIX_HANDLE_KINDS, p=[0.4, 0.2, 0.25, 0.15]))
    handle = _handle(rng, kind, slots)
    front_t = float(rng.uniform(*FRONT_THICKNESS))
    proud = float(rng.choice([0.0, rng.uniform(0.005, MAX_PROUD)]))
    rgb = tuple(float(c) for c in rng.uniform([0.35, 0.25, 0.15], [0.85, 0.75, 0.7]))
    return MixCabinetSpec(seed=seed, layout=layout, width=width, height=height, depth=depth, plinth=plinth,
                          slots=tuple(slots), handle=handle, front_thickness=front_t, proud=proud,
                          travel_frac=float(rng.uniform(0.55, 0.8)), rgb=rgb)


__all__ = ["MIX_HANDLE_KINDS", "MIX_LAYOUTS", "DrawerSlot", "MixCabinetSpec", "sample_mix_cabinet", "validate_mix"]
