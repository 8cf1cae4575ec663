"""Per-episode geometry randomisation: a cabinet spec and a seed -> a nearby cabinet spec.

Why: the shipped base opens fewer held-out cabinets than training ones (docs/results.md §1). Showing it a slightly different cabinet every episode, around each training spec, is the usual cure for such a
gap (domain randomisation). The held-out split is untouched: only training envs opt in
(``OpenDrawerEnv(geometry_jitter=...)``, default off).

What moves (``scale`` = 1): body width, height and depth by up to +-15 %, plinth by +-4 cm, drawer travel by
+-0.1 of its depth, handle length by +-25 %, thickness and standoff by +-20 %, and the handle's place on the front
by +-0.3 (lateral) and +-0.2 (vertical) of the front's half size. Kept: layout, number of drawers, handle kind
and colour, so a perturbed cabinet is the same kind of object. Every value is clipped into what
:func:`genrob.scenes.procedural.cabinet.validate` accepts; should a combination still fail (drawers too small, a knob
taller than its front), the draw is repeated with the spread halved, and after that the spec comes back as it
was. Pure: the result depends on (spec, seed, scale) only.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from genrob.scenes.procedural.cabinet import CabinetSpec, HandleSpec

#: Relative (``rel``) or absolute (``abs``) half-width of each perturbation at ``scale`` = 1.
SPREAD = {
    "width": ("rel", 0.15), "height": ("rel", 0.15), "depth": ("rel", 0.15), "plinth": ("abs", 0.04),
    "travel_frac": ("abs", 0.1),
    "length": ("rel", 0.25), "thickness": ("rel", 0.2), "standoff": ("rel", 0.2),
    "y_frac": ("abs", 0.3), "z_frac": ("abs", 0.2),
}
#: The ranges validate() accepts (lengths also stay inside the drawer: checked by validate itself).
BOUNDS = {
    "width": (0.15, 1.2), "height": (0.15, 1.1), "depth": (0.3, 0.6), "plinth": (0.0, 0.15),
    "travel_frac": (0.5, 0.85),
    "length": (0.01, 0.35), "thickness": (0.006, 0.025), "standoff": (0.02, 0.07),
    "y_frac": (-0.6, 0.6), "z_frac": (-0.6, 0.6),
}
#: Draws before giving up and returning the spec unchanged (each retry halves the spread).
TRIES = 4


def perturb_cabinet(spec: CabinetSpec, seed: int, scale: float = 1.0) -> CabinetSpec:
    """A valid cabinet near ``spec``: its geometry moved by at most ``scale`` x :data:`SPREAD` (see module doc)."""
    if not np.isfinite(scale) or scale < 0:
        raise ValueError(f"geometry jitter scale must be a finite number >= 0, got {scale!r}")
    if scale == 0:
        return spec
    rng = np.random.default_rng([int(seed), 0x717])
    for attempt in range(TRIES):
        s = scale * 0.5**attempt
        body = {k: _move(k, getattr(spec, k), rng, s) for k in ("width", "height", "depth", "plinth", "travel_frac")}
        handle_moves = {k: _move(k, getattr(spec.handle, k), rng, s) for k in ("length", "thickness", "standoff",
                                                                                "y_frac", "z_frac")}
        if spec.handle.kind == "edge":  # an edge lip sits on the top edge: its place is not a free parameter
            handle_moves["y_frac"], handle_moves["z_frac"] = 0.0, 0.0
        try:
            if spec.handle.kind in ("bar", "edge"):
                handle_moves["length"] = min(handle_moves["length"], _max_handle_length(spec, body))
            handle = dataclasses.replace(spec.handle, **handle_moves)
            return dataclasses.replace(spec, handle=handle, **body)
        except ValueError:
            continue
    return spec


def _move(name: str, value: float, rng: np.random.Generator, scale: float) -> float:
    kind, spread = SPREAD[name]
    step = rng.uniform(-1.0, 1.0) * spread * scale
    moved = value * (1.0 + step) if kind == "rel" else value + step
    lo, hi = BOUNDS[name]
    return float(np.clip(moved, min(lo, value), max(hi, value)))  # never pushes a spec out of its own range


def _max_handle_length(spec: CabinetSpec, body: dict) -> float:
    """Longest bar/lip that fits 0.7 of the perturbed drawer's width (as sample_cabinet keeps it)."""
    probe = dataclasses.replace(spec, handle=HandleSpec(spec.handle.kind, 0.01, spec.handle.thickness,
                                                        spec.handle.standoff, spec.handle.z_frac,
                                                        spec.handle.y_frac), **body)
    _, dw, _ = probe.drawer_size()
    return max(0.01, 0.9 * dw if spec.handle.kind == "edge" else 0.7 * dw)
