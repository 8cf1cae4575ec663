"""Geometry checks that collision filtering would hide: drawers never overlap the cabinet, closed or open."""

import mujoco
import numpy as np
import pytest

from genrob.embodiment.hand import FreeHand
from genrob.scenes.procedural.named_cabinets import cabinet_ids, get_cabinet
from genrob.sim.cabinet_scene import build_cabinet_scene


def _all_colliding(scene):
    m = scene.model
    m.geom_contype[:] = 1
    m.geom_conaffinity[:] = 1
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    return m


@pytest.mark.parametrize("cid", cabinet_ids("all"))
def test_drawers_do_not_interpenetrate_the_cabinet_at_any_opening(cid):
    scene = build_cabinet_scene(get_cabinet(cid), agent=FreeHand())
    m, d = _all_colliding(scene), scene.data
    hand = set(scene.hand.geoms.tolist())
    floor = m.geom("floor").id
    for frac in (0.0, 0.5, 1.0):
        for dr in scene.drawers:
            d.qpos[dr.qpos] = dr.range[0] + frac * (dr.range[1] - dr.range[0])
        d.qpos[scene.hand.qpos[0]] = 1.5  # the hand far away
        mujoco.mj_forward(m, d)
        for c in d.contact[: d.ncon]:
            pair = {int(c.geom1), int(c.geom2)}
            if pair & hand or floor in pair:
                continue
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if b1 == b2:
                continue
            names = (m.geom(c.geom1).name, m.geom(c.geom2).name)
            assert c.dist > -1e-6, f"{cid} at {frac:.0%} open: {names} overlap by {-c.dist:.4f} m"


def test_drawer_slides_freely_under_a_small_pull():
    scene = build_cabinet_scene(get_cabinet("cab-00"), agent=FreeHand())
    m, d = scene.model, scene.data
    dr = scene.drawers[0]
    d.qpos[scene.hand.qpos[0]] = 1.5
    assert 1.0 < m.body_mass[dr.body] < 6.0  # a drawer of a few kilograms
    for _ in range(1000):  # 2 s
        d.qfrc_applied[dr.dof] = 5.0  # 5 N outward
        mujoco.mj_step(m, d)
    assert d.qpos[dr.qpos] == pytest.approx(dr.range[1], abs=0.01)
    assert np.isfinite(d.qpos).all()
