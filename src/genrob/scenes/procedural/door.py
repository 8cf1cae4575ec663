"""Procedural cabinet doors as plain data, and the named door set (``door-00`` .. ``door-24``).

A :class:`DoorSpec` is a pure function of its seed (:func:`sample_door`): a box cabinet whose whole front is one
revolute door hinged on its left or right edge, with a vertical bar, a horizontal bar or a knob near the free
edge. Specs are frozen dataclasses (hashable, comparable) that round-trip through JSON and are validated on
construction, so an impossible door fails with a message naming the value instead of a broken simulation.

Frames: the cabinet frame is the drawer cabinets' (:mod:`genrob.scenes.procedural.cabinet`): origin on the floor under the
centre of the front face, x out of the front, y to the cabinet's left (the right of someone facing it), z up.
``hinge="left"`` / ``"right"`` is as seen by someone standing in front of the cabinet: ``left`` puts the hinge at
y = -width/2. The door swings outward (towards +x); its joint angle is 0 closed and grows while opening.

The door link's frame has its origin at the centre of the door's front face (like a drawer link's) and its x axis
along the door's outward normal; the hinge axis sits at the back edge of the door on the hinge side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import lru_cache
from typing import Literal

import numpy as np

from genrob.scenes.procedural.cabinet import PANEL
from genrob.scenes.procedural.spec_base import JsonSpec, named_spec, split_ids

DoorHandleKind = Literal["vbar", "hbar", "knob"]
DOOR_HANDLE_KINDS: tuple[str, ...] = ("vbar", "hbar", "knob")
HINGE_SIDES: tuple[str, ...] = ("left", "right")
#: The task's success angle (paper §IV-A): every door must open further than this.
SUCCESS_ANGLE = math.pi / 4
#: Gap between the door and the cabinet outline on every side (m).
DOOR_GAP = 0.003


@dataclass(frozen=True)
class DoorHandleSpec:
    """The door's handle.

    ``vbar``: a vertical bar on two posts; ``hbar``: a horizontal bar on two posts; ``knob``: a mushroom knob.
    """

    kind: DoorHandleKind
    #: Bar length (m), or the knob head's diameter.
    length: float
    #: Bar diameter, or the knob head's thickness along x (m).
    thickness: float
    #: Distance from the door's front face to the grasp centre along the door normal (m).
    standoff: float
    #: Distance from the door's free edge to the grasp centre (m).
    edge_margin: float
    #: Height of the grasp centre above the door's centre, as a fraction of the door's half height.
    z_frac: float = 0.0


@dataclass(frozen=True)
class DoorSpec(JsonSpec, spec_name="door"):
    """A cabinet closed by one revolute door. All lengths in metres, angles in radians."""

    seed: int
    #: Outer size of the cabinet body: width (y), height (z) and depth (x). The door covers the whole front.
    width: float
    height: float
    depth: float
    #: Height of the plinth the body stands on.
    plinth: float
    hinge: Literal["left", "right"]
    #: The hinge joint's range is [0, range].
    range: float
    handle: DoorHandleSpec
    #: Inner shelves (visual only: the door is the task).
    shelves: int = 1
    rgb: tuple[float, float, float] = field(default=(0.6, 0.5, 0.38))

    def __post_init__(self) -> None:
        validate_door(self)

    # ---- derived geometry (cabinet frame) -----------------------------------------------------------------
    @property
    def hinge_sign(self) -> int:
        """+1 if the hinge is at y = +width/2 (``right``), -1 at y = -width/2 (``left``); the joint axis is
        ``(0, 0, hinge_sign)`` so a positive angle swings the free edge outwards."""
        return 1 if self.hinge == "right" else -1

    @property
    def thickness(self) -> float:
        return PANEL

    def door_size(self) -> tuple[float, float, float]:
        """(thickness x, width y, height z) of the door panel."""
        return PANEL, self.width - 2 * DOOR_GAP, self.height - 2 * DOOR_GAP

    def door_front_centre(self) -> tuple[float, float, float]:
        """Centre of the closed door's front face: the door link's origin at angle 0."""
        return (PANEL, 0.0, self.plinth + self.height / 2)

    def hinge_point(self) -> tuple[float, float, float]:
        """A point on the hinge axis (at the door's mid height): back face of the door, hinge-side edge."""
        return (0.0, self.hinge_sign * self.width / 2, self.plinth + self.height / 2)

    def handle_centre(self) -> tuple[float, float, float]:
        """Grasp centre of the closed door's handle."""
        h = self.handle
        _, dw, dh = self.door_size()
        y = -self.hinge_sign * (dw / 2 - h.edge_margin)
        return (PANEL + h.standoff, y, self.plinth + self.height / 2 + h.z_frac * dh / 2)

    def handle_radius(self) -> float:
        """Horizontal distance from the hinge axis to the handle's grasp centre: the arc's radius."""
        hx, hy, _ = self.handle_centre()
        px, py, _ = self.hinge_point()
        return math.hypot(hx - px, hy - py)

    def link_radius(self) -> float:
        """Horizontal distance from the hinge axis to the door link's origin (front-face centre)."""
        cx, cy, _ = self.door_front_centre()
        px, py, _ = self.hinge_point()
        return math.hypot(cx - px, cy - py)

    def handle_half_extents(self) -> tuple[float, float, float]:
        """Half extents (x, y, z) of the box (in the door frame) the reward measures finger distances to."""
        h = self.handle
        if h.kind == "vbar":
            return (h.thickness / 2, h.thickness / 2, h.length / 2)
        if h.kind == "hbar":
            return (h.thickness / 2, h.length / 2, h.thickness / 2)
        return (h.thickness / 2, h.length / 2, h.length / 2)

    @classmethod
    def _nested(cls, data: dict) -> dict:
        if not isinstance(data.get("handle"), dict):
            raise ValueError("door spec needs a 'handle' object")
        hunknown = set(data["handle"]) - {f.name for f in fields(DoorHandleSpec)}
        if hunknown:
            raise ValueError(f"unknown door handle keys: {sorted(hunknown)}")
        return dict(data, handle=DoorHandleSpec(**data["handle"]))


def validate_door(spec: DoorSpec) -> None:
    """Raise ``ValueError`` naming the offending value if the spec cannot be built as a working door."""

    def bad(msg: str) -> None:
        raise ValueError(f"impossible door spec (seed {spec.seed}): {msg}")

    for name, lo, hi in (("width", 0.2, 1.0), ("height", 0.25, 1.6), ("depth", 0.15, 1.0)):
        v = getattr(spec, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            bad(f"{name}={v!r} must be within [{lo}, {hi}] m")
    if not (isinstance(spec.plinth, (int, float)) and 0 <= spec.plinth <= 0.4):
        bad(f"plinth={spec.plinth!r} must be within [0, 0.4] m")
    if spec.hinge not in HINGE_SIDES:
        bad(f"hinge={spec.hinge!r} is not one of {HINGE_SIDES}")
    if not (isinstance(spec.range, (int, float)) and SUCCESS_ANGLE + 0.2 <= spec.range <= 0.95 * math.pi):
        bad(f"range={spec.range!r} rad must be within [{SUCCESS_ANGLE + 0.2:.3f}, {0.95 * math.pi:.3f}] "
            f"(the door must open past the success angle pi/4 with room to spare)")
    if not (isinstance(spec.shelves, int) and 0 <= spec.shelves <= 3):
        bad(f"shelves={spec.shelves!r} must be an integer 0..3")
    h = spec.handle
    if h.kind not in DOOR_HANDLE_KINDS:
        bad(f"handle kind {h.kind!r} is not one of {DOOR_HANDLE_KINDS}")
    for name in ("length", "thickness", "standoff", "edge_margin", "z_frac"):
        v = getattr(h, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            bad(f"handle {name}={v!r} must be a finite number")
    if not (0.004 <= h.thickness <= 0.05):
        bad(f"handle thickness={h.thickness!r} must be within [0.004, 0.05] (the fingers open 0.08 m)")
    if not (0.015 <= h.standoff <= 0.1):
        bad(f"handle standoff={h.standoff!r} must be within [0.015, 0.1]")
    if h.kind == "knob" and not (0.015 <= h.length <= 0.07):
        bad(f"knob head diameter length={h.length!r} must be within [0.015, 0.07]")
    if h.kind != "knob" and h.length < 0.04:
        bad(f"bar length={h.length!r} must be at least 0.04 m")
    _, dw, dh = spec.door_size()
    hx, hy, hz = spec.handle_half_extents()
    if not (hy + 0.01 <= h.edge_margin <= 0.45 * dw):
        bad(f"handle edge_margin={h.edge_margin!r} must be within [{hy + 0.01:.3f}, {0.45 * dw:.3f}]: the handle "
            f"must stay on the door and on the free half of it")
    if abs(h.z_frac) * dh / 2 + hz > dh / 2 - 0.01:
        bad(f"handle (z_frac={h.z_frac!r}, half height {hz:.3f}) sticks out of the door's {dh:.3f} m height")
    if spec.handle_radius() < 0.15:
        bad(f"handle radius {spec.handle_radius():.3f} m from the hinge is below 0.15 m: too narrow a door to swing")


def sample_door(seed: int) -> DoorSpec:
    """Draw a door cabinet from genrob's distribution. Pure: depends on ``seed`` only."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"door seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), 0xD00])
    width = float(rng.uniform(0.32, 0.58))
    height = float(rng.uniform(0.4, 0.9))
    depth = float(rng.uniform(0.3, 0.5))
    plinth = float(rng.choice([0.0, rng.uniform(0.03, 0.15)]))
    plinth = min(plinth, max(0.0, 1.2 - height))  # keep the top within the hand's comfortable range
    hinge = str(rng.choice(HINGE_SIDES))
    rng_range = float(rng.uniform(1.5, 2.2))
    kind = str(rng.choice(DOOR_HANDLE_KINDS, p=[0.45, 0.3, 0.25]))
    dh = height - 2 * DOOR_GAP
    if kind == "vbar":
        length = float(rng.uniform(0.1, min(0.3, 0.5 * dh)))
        thk = float(rng.uniform(0.012, 0.02))
        handle = DoorHandleSpec("vbar", length=length, thickness=thk, standoff=float(rng.uniform(0.035, 0.055)),
                                edge_margin=float(rng.uniform(0.04, 0.08)),
                                z_frac=float(rng.uniform(-0.3, 0.3) * (1 - length / dh)))
    elif kind == "hbar":
        length = float(rng.uniform(0.08, min(0.2, 0.4 * width)))
        thk = float(rng.uniform(0.012, 0.02))
        handle = DoorHandleSpec("hbar", length=length, thickness=thk, standoff=float(rng.uniform(0.035, 0.055)),
                                edge_margin=length / 2 + float(rng.uniform(0.03, 0.06)),
                                z_frac=float(rng.uniform(0.0, 0.6)))
    else:
        head = float(rng.uniform(0.026, 0.04))
        handle = DoorHandleSpec("knob", length=head, thickness=float(rng.uniform(0.012, 0.018)),
                                standoff=float(rng.uniform(0.035, 0.05)), edge_margin=float(rng.uniform(0.045, 0.07)),
                                z_frac=float(rng.uniform(-0.2, 0.5)))
    rgb = tuple(float(c) for c in rng.uniform([0.35, 0.25, 0.15], [0.85, 0.75, 0.7]))
    return DoorSpec(seed=int(seed), width=width, height=height, depth=depth, plinth=plinth, hinge=hinge,
                    range=rng_range, handle=handle, shelves=int(rng.integers(0, 3)), rgb=rgb)


# ---- the named set ---------------------------------------------------------------------------------------
N_TRAIN_DOORS, N_TEST_DOORS = 15, 10
#: How many training doors each (handle kind, hinge side) gets. Every cell the test set can hold is covered, with
#: bars twice as common as knobs. Why: the first named set took its training doors from seeds 2000-2014 as they
#: came, and chance gave 12 vertical bars, 2 horizontal bars (both hinged left) and 1 knob, while the held-out
#: doors have 5 horizontal bars, 2 of them hinged right; a policy fine-tuned on it learned vertical bars and lost
#: horizontal ones (docs/results.md § 5), which measured the split rather than the method.
TRAIN_DOOR_QUOTAS: dict[tuple[str, str], int] = {
    ("vbar", "left"): 3, ("vbar", "right"): 3, ("hbar", "left"): 3, ("hbar", "right"): 3,
    ("knob", "left"): 2, ("knob", "right"): 1,
}
#: The first seed :func:`stratified_door_seeds` scans for the training doors.
TRAIN_SEED_START = 3000


def stratified_door_seeds(start: int, quotas: dict[tuple[str, str], int]) -> tuple[int, ...]:
    """The first seeds from ``start`` upwards whose door fills a (kind, hinge) cell still short of its quota.

    Pure, so the training set is a rule, not a list someone typed; seeds come out in the order they were found.
    """
    unknown = [cell for cell in quotas if cell[0] not in DOOR_HANDLE_KINDS or cell[1] not in HINGE_SIDES]
    if unknown:
        raise ValueError(f"unknown (kind, hinge) cells {unknown}; kinds {DOOR_HANDLE_KINDS}, hinges {HINGE_SIDES}")
    left, seeds, seed = dict(quotas), [], start
    while any(n > 0 for n in left.values()):
        spec = sample_door(seed)
        cell = (spec.handle.kind, spec.hinge)
        if left.get(cell, 0) > 0:
            left[cell] -= 1
            seeds.append(seed)
        seed += 1
    return tuple(seeds)


#: Seeds of the held-out doors (2015-2024), kept from the first named set so held-out numbers stay comparable.
TEST_DOOR_SEEDS: tuple[int, ...] = tuple(range(2015, 2015 + N_TEST_DOORS))
#: Seeds of the training doors: ``stratified_door_seeds(TRAIN_SEED_START, TRAIN_DOOR_QUOTAS)``, written out so a
#: change to the sampler that moved them fails a test instead of silently changing the set. Never change them.
TRAIN_DOOR_SEEDS: tuple[int, ...] = (3000, 3001, 3002, 3003, 3004, 3005, 3006, 3007, 3009, 3012, 3015, 3016, 3017, 3019, 3020)
#: Seeds of the named door set: ``door-00`` .. ``door-14`` train, then the held-out ones.
DOOR_SEEDS: tuple[int, ...] = TRAIN_DOOR_SEEDS + TEST_DOOR_SEEDS


def door_ids(split: str = "all") -> list[str]:
    """Ids of the doors in ``split``: ``door-00`` .. ``door-14`` train, ``door-15`` .. ``door-24`` test."""
    return split_ids("door", len(DOOR_SEEDS), N_TRAIN_DOORS, split)


@lru_cache(maxsize=None)
def get_door(door_id: str) -> DoorSpec:
    """The spec of a named door; a clear error for an unknown id."""
    return named_spec("door", door_ids("all"), DOOR_SEEDS, door_id, sample_door)
