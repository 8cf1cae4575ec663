"""Procedural chairs as plain data, and the named chair set (``chair-00`` .. ``chair-24``).

A :class:`ChairSpec` is a pure function of its seed (:func:`sample_chair`): one rigid free body with a seat, a
backrest (leaning back a little), optional armrests, and either four legs or a wheeled swivel base (a column, five
spokes and five wheels). Wheels are spheres fixed to the body with low friction: they slide like castors without
simulating their joints. Feet and wheels carry the spec's friction against the floor (``foot_friction``); every
other chair geom has MuJoCo's default. Specs are frozen, round-trip through JSON and are validated on construction.

Frame: the chair frame has its origin at the centre of the seat's top face, x pointing from the seat towards the
backrest (so a person sitting faces -x), y to the sitter's right (y = z cross x), z up. Standing on the
floor, the chair body sits at height ``seat_height``. The hand pushes the back of the backrest (its +x face) at the
**push point** :meth:`ChairSpec.push_point`, a third of the way up the backrest: low enough that a chair on glides
slides instead of tipping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

import numpy as np

from genrob.scenes.procedural.spec_base import JsonSpec, named_spec, split_ids

ChairBase = Literal["legs", "swivel"]
CHAIR_BASES: tuple[str, ...] = ("legs", "swivel")
#: Height of the push point on the backrest, as a fraction of the backrest's height above the seat.
PUSH_FRAC = 0.3
#: Width (y) and height (z) of an armrest bar, and its supports' size (m).
ARM_W, ARM_T = 0.05, 0.03
#: Height of the swivel base's hub above the floor above the wheels' tops (m), and spoke thickness.
HUB_CLEAR, SPOKE_T = 0.03, 0.025
N_SPOKES = 5


@dataclass(frozen=True)
class ChairSpec(JsonSpec, spec_name="chair"):
    """A chair: seat, backrest, optional armrests, legs or a swivel base. Lengths in metres, mass in kg."""

    seed: int
    base: ChairBase
    #: Seat size: width (y), depth (x), thickness (z) and the height of its top face above the floor.
    seat_width: float
    seat_depth: float
    seat_thickness: float
    seat_height: float
    #: Backrest height above the seat top, thickness (x), and backward lean (rad, top towards +x).
    back_height: float
    back_thickness: float
    back_tilt: float
    armrests: bool
    #: Armrest height above the seat top (unused without armrests).
    arm_height: float
    #: Leg radius (legs) or wheel radius (swivel).
    foot_radius: float
    #: Swivel base: spoke length from the column to a wheel centre (unused for legs).
    base_radius: float
    #: Sliding friction of feet / wheels on the floor (glides 0.1-0.2, castors a few hundredths).
    foot_friction: float
    mass: float
    rgb: tuple[float, float, float] = field(default=(0.3, 0.3, 0.34))

    def __post_init__(self) -> None:
        validate_chair(self)

    # ---- derived geometry (chair frame) ---------------------------------------------------------------------
    def back_rotation(self) -> np.ndarray:
        """Rotation of the backrest board in the chair frame (about y by ``back_tilt``: the top leans to +x)."""
        c, s = math.cos(self.back_tilt), math.sin(self.back_tilt)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def back_box(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(centre, rotation, half extents) of the backrest board. Its bottom rear edge sits on the seat's rear edge."""
        r = self.back_rotation()
        half = np.array([self.back_thickness / 2, self.seat_width / 2 - 0.01, self.back_height / 2])
        hinge = np.array([self.seat_depth / 2, 0.0, 0.0])  # bottom rear edge of the board
        centre = hinge + r @ np.array([-half[0], 0.0, half[2]])
        return centre, r, half

    def seat_box(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        half = np.array([self.seat_depth / 2, self.seat_width / 2, self.seat_thickness / 2])
        return np.array([0.0, 0.0, -half[2]]), np.eye(3), half

    def arm_boxes(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(centre, rotation, half extents) of each armrest bar (empty without armrests)."""
        if not self.armrests:
            return []
        half = np.array([self.seat_depth / 2 - 0.03, ARM_W / 2, ARM_T / 2])
        y = self.seat_width / 2 - ARM_W / 2
        return [(np.array([-0.02, s * y, self.arm_height]), np.eye(3), half) for s in (-1.0, 1.0)]

    def push_point(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) of the push point on the back face of the backrest; rotation's x = the face's
        outward normal (away from the seat), z = along the board upwards."""
        c, r, half = self.back_box()
        local = np.array([half[0], 0.0, (PUSH_FRAC - 0.5) * 2 * half[2]])
        return c + r @ local, r

    def operated_boxes(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The parts a hand operates (backrest, armrests): ``handle_distance`` is measured to these."""
        return [self.back_box(), *self.arm_boxes()]

    def surface_boxes(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Boxes whose surface the reward's hand-to-chair distance uses (seat, backrest, armrests)."""
        return [self.seat_box(), *self.operated_boxes()]

    def foot_points(self) -> list[tuple[float, float]]:
        """xy of each foot (legs) or wheel centre (swivel) in the chair frame, in order around the support polygon."""
        if self.base == "legs":
            ix, iy = self.seat_depth / 2 - self.foot_radius - 0.02, self.seat_width / 2 - self.foot_radius - 0.02
            return [(-ix, -iy), (-ix, iy), (ix, iy), (ix, -iy)]  # around the rectangle
        a0 = math.pi / N_SPOKES  # a spoke points backwards between two others, none straight at the hand
        return [(self.base_radius * math.cos(a0 + 2 * math.pi * k / N_SPOKES),
                 self.base_radius * math.sin(a0 + 2 * math.pi * k / N_SPOKES)) for k in range(N_SPOKES)]

    def support_radius(self) -> float:
        """Shortest horizontal distance from the seat centre to the edge of the support polygon (tipping margin)."""
        pts = self.foot_points()
        n = len(pts)
        best = math.inf
        for k in range(n):
            (x1, y1), (x2, y2) = pts[k], pts[(k + 1) % n]
            best = min(best, abs(x1 * y2 - x2 * y1) / math.hypot(x2 - x1, y2 - y1))
        return best


def validate_chair(spec: ChairSpec) -> None:
    """Raise ``ValueError`` naming the offending value if the spec cannot be built as a working chair."""

    def bad(msg: str) -> None:
        raise ValueError(f"impossible chair spec (seed {spec.seed}): {msg}")

    if spec.base not in CHAIR_BASES:
        bad(f"base={spec.base!r} is not one of {CHAIR_BASES}")
    if not isinstance(spec.armrests, bool):
        bad(f"armrests={spec.armrests!r} must be true or false")
    limits = {
        "seat_width": (0.3, 0.8), "seat_depth": (0.3, 0.7), "seat_thickness": (0.02, 0.12),
        "seat_height": (0.3, 0.7), "back_height": (0.15, 0.8), "back_thickness": (0.015, 0.1),
        "back_tilt": (0.0, 0.35), "arm_height": (0.1, 0.35), "foot_radius": (0.01, 0.05),
        "base_radius": (0.15, 0.4), "foot_friction": (0.005, 1.0), "mass": (1.0, 30.0),
    }
    for name, (lo, hi) in limits.items():
        v = getattr(spec, name)
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi):
            bad(f"{name}={v!r} must be within [{lo}, {hi}]")
    if spec.base == "swivel" and spec.seat_height - spec.seat_thickness < 2 * spec.foot_radius + HUB_CLEAR + 0.1:
        bad(f"seat_height={spec.seat_height} leaves no room for a column above wheels of radius {spec.foot_radius}")
    if spec.base == "legs" and min(spec.seat_depth, spec.seat_width) / 2 - spec.foot_radius - 0.02 < 0.1:
        bad("legs would stand closer than 0.1 m to the seat centre: the chair would tip at a touch")


def sample_chair(seed: int) -> ChairSpec:
    """Draw a chair from genrob's distribution. Pure: depends on ``seed`` only."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"chair seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), 0xC4A1])
    base = str(rng.choice(CHAIR_BASES))
    swivel = base == "swivel"
    rgb = tuple(float(c) for c in rng.uniform([0.15, 0.15, 0.15], [0.75, 0.6, 0.6]))
    return ChairSpec(
        seed=int(seed), base=base,
        seat_width=float(rng.uniform(0.4, 0.55)), seat_depth=float(rng.uniform(0.4, 0.5)),
        seat_thickness=float(rng.uniform(0.04, 0.08)), seat_height=float(rng.uniform(0.42, 0.52)),
        back_height=float(rng.uniform(0.3, 0.55)), back_thickness=float(rng.uniform(0.03, 0.06)),
        back_tilt=float(rng.uniform(0.0, 0.2)), armrests=bool(rng.random() < 0.5),
        arm_height=float(rng.uniform(0.18, 0.26)),
        foot_radius=float(rng.uniform(0.025, 0.035) if swivel else rng.uniform(0.015, 0.025)),
        base_radius=float(rng.uniform(0.27, 0.33)),
        foot_friction=float(rng.uniform(0.02, 0.05) if swivel else rng.uniform(0.1, 0.2)),
        mass=float(rng.uniform(5.0, 11.0)), rgb=rgb,
    )


# ---- the named set ---------------------------------------------------------------------------------------
N_TRAIN_CHAIRS, N_TEST_CHAIRS = 15, 10
#: Seeds of the named chair set. Chosen once (3000 + i); never change them.
CHAIR_SEEDS: tuple[int, ...] = tuple(3000 + i for i in range(N_TRAIN_CHAIRS + N_TEST_CHAIRS))


def chair_ids(split: str = "all") -> list[str]:
    """Ids of the chairs in ``split``: ``chair-00`` .. ``chair-14`` train, ``chair-15`` .. ``chair-24`` test."""
    return split_ids("chair", len(CHAIR_SEEDS), N_TRAIN_CHAIRS, split)


@lru_cache(maxsize=None)
def get_chair(chair_id: str) -> ChairSpec:
    """The spec of a named chair; a clear error for an unknown id."""
    return named_spec("chair", chair_ids("all"), CHAIR_SEEDS, chair_id, sample_chair)
