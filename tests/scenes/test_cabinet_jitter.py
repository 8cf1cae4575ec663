import dataclasses

import pytest

from genrob.scenes.procedural.cabinet import CabinetSpec
from genrob.scenes.procedural.cabinet_jitter import BOUNDS, SPREAD, perturb_cabinet
from genrob.scenes.procedural.named_cabinets import cabinet_ids, get_cabinet

BODY = ("width", "height", "depth", "plinth", "travel_frac")
HANDLE = ("length", "thickness", "standoff", "y_frac", "z_frac")


def test_pure_function_of_spec_seed_and_scale():
    spec = get_cabinet("cab-00")
    assert perturb_cabinet(spec, 3) == perturb_cabinet(spec, 3)
    assert perturb_cabinet(spec, 3) != perturb_cabinet(spec, 4)
    assert perturb_cabinet(spec, 3, 0.5) != perturb_cabinet(spec, 3, 1.0)


def test_scale_zero_is_the_spec_itself():
    spec = get_cabinet("cab-07")
    assert perturb_cabinet(spec, 11, 0.0) is spec


@pytest.mark.parametrize("cid", cabinet_ids("train"))
def test_perturbed_cabinets_are_valid_same_kind_and_within_the_spread(cid):
    spec = get_cabinet(cid)
    moved = 0
    for seed in range(40):
        p = perturb_cabinet(spec, seed)
        CabinetSpec.from_json(p.to_json())  # re-validates
        assert (p.seed, p.layout, p.n_drawers, p.handle.kind, p.rgb) == (spec.seed, spec.layout, spec.n_drawers,
                                                                         spec.handle.kind, spec.rgb)
        for obj, new, names in ((spec, p, BODY), (spec.handle, p.handle, HANDLE)):
            for name in names:
                kind, spread = SPREAD[name]
                old, value = getattr(obj, name), getattr(new, name)
                limit = abs(old) * spread if kind == "rel" else spread
                assert abs(value - old) <= limit + 1e-12, (cid, seed, name, old, value)
                lo, hi = BOUNDS[name]
                assert min(lo, old) <= value <= max(hi, old)
        moved += p != spec
    assert moved >= 36  # nearly every draw moves the cabinet (a fallback to the spec is rare)


def test_edge_handles_keep_their_place_on_the_top_edge():
    spec = next(get_cabinet(c) for c in cabinet_ids("all") if get_cabinet(c).handle.kind == "edge")
    for seed in range(20):
        h = perturb_cabinet(spec, seed).handle
        assert (h.y_frac, h.z_frac) == (0.0, 0.0)


def test_an_impossible_neighbourhood_falls_back_to_the_spec():
    # A single drawer at the minimum height: every shrinking draw is refused by validate, growing ones pass.
    spec = get_cabinet("cab-00")
    tight = dataclasses.replace(spec, height=0.15, n_drawers=1, layout="rows")
    for seed in range(20):
        p = perturb_cabinet(tight, seed)
        CabinetSpec.from_json(p.to_json())
        assert p.height >= 0.15


@pytest.mark.parametrize("scale", [-0.1, float("nan"), float("inf")])
def test_bad_scale_is_refused(scale):
    with pytest.raises(ValueError, match="geometry jitter scale"):
        perturb_cabinet(get_cabinet("cab-00"), 0, scale)
