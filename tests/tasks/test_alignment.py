import math

import numpy as np
import pytest

from genrob.geometry import quat_from_yaw
from genrob.tasks.alignment import (
    CHAIR_EXTRA_DIM,
    CHAIR_EXTRA_LAYOUT,
    DOOR_EXTRA_DIM,
    DOOR_EXTRA_LAYOUT,
    align_chair_obs,
    align_door_obs,
    hand_tcp_position,
)
from genrob.scenes.procedural.door import SUCCESS_ANGLE
from genrob.tasks.chair import CHAIR_OBS_DIM, CHAIR_OBS_LAYOUT, PushChairEnv
from genrob.tasks.door import DOOR_OBS_DIM, DOOR_OBS_LAYOUT, OpenDoorEnv
from genrob.tasks.drawer import OBS_DIM, OPEN_FRACTION, OBS_LAYOUT as D


def _covers(layout, dim):
    idx = np.concatenate([np.arange(dim)[s] for s in layout.values()])
    return sorted(idx.tolist()) == list(range(dim))


def test_extra_layouts_cover_every_index_once():
    assert _covers(DOOR_EXTRA_LAYOUT, DOOR_EXTRA_DIM) and _covers(CHAIR_EXTRA_LAYOUT, CHAIR_EXTRA_DIM)


def _door_obs():
    L = DOOR_OBS_LAYOUT
    o = np.zeros(DOOR_OBS_DIM)
    cab_q = quat_from_yaw(0.1)
    door_q = quat_from_yaw(0.6)
    o[L["cab"]] = [0.1, 0.2, 0.0, *cab_q]
    o[L["link"]] = [0.3, 0.1, 0.5, *door_q]
    o[L["link_full"]] = [0.5, -0.2, 0.5, *quat_from_yaw(2.1)]
    o[L["handle"]] = [0.4, 0.3, 0.6, *door_q]
    o[L["handle_full"]] = [0.7, -0.1, 0.6, *quat_from_yaw(2.1)]
    o[L["hinge_pos"]] = [0.1, -0.15, 0.5]
    o[L["hinge_axis"]] = [0.0, 0.0, 1.0]
    o[L["radius"]], o[L["full_angle"]], o[L["open_angle"]] = 0.4, 2.0, 0.5
    o[L["ee_qpos"]] = [0.9, 0.3, 0.6, 0.0, 0.0, 0.0, 0.02, 0.02]
    o[L["ee_qvel"]] = np.arange(8) * 0.1
    return o


def test_door_alignment_keeps_positions_unrolls_the_swing_moves_rotation_and_radius_to_extra():
    o = _door_obs()
    aligned, extra = align_door_obs(o)
    assert aligned.shape == (OBS_DIM,) and extra.shape == (DOOR_EXTRA_DIM,)
    assert aligned.dtype == np.float32
    cab_q = quat_from_yaw(0.1)
    expect = np.zeros(OBS_DIM)
    expect[D["cab"]] = [0.1, 0.2, 0.0, *cab_q]
    full = 0.4 * SUCCESS_ANGLE / OPEN_FRACTION  # arc length to the success angle, read as OPEN_FRACTION of a drawer
    ahead = (full - 0.4 * 0.5) * np.array([math.cos(0.1), math.sin(0.1), 0.0])  # what is left, along the cabinet's x
    expect[D["link"]] = [0.3, 0.1, 0.5, *cab_q]
    expect[D["link_full"]] = [*(np.array([0.3, 0.1, 0.5]) + ahead), *cab_q]
    expect[D["handle"]] = [0.4, 0.3, 0.6, *cab_q]
    expect[D["handle_full"]] = [*(np.array([0.4, 0.3, 0.6]) + ahead), *cab_q]
    expect[D["full_length"]] = full
    expect[D["open_length"]] = 0.4 * 0.5  # arc length opened so far
    expect[D["ee_qpos"]] = o[DOOR_OBS_LAYOUT["ee_qpos"]]
    expect[D["ee_qvel"]] = o[DOOR_OBS_LAYOUT["ee_qvel"]]
    np.testing.assert_allclose(aligned, expect, atol=1e-6)
    X = DOOR_EXTRA_LAYOUT
    np.testing.assert_allclose(extra[X["link_quat"]], quat_from_yaw(0.6), atol=1e-6)
    np.testing.assert_allclose(extra[X["link_full_quat"]], quat_from_yaw(2.1), atol=1e-6)
    np.testing.assert_allclose(extra[[X["radius"].start, X["open_angle"].start, X["full_angle"].start]],
                               [0.4, 0.5, 2.0], atol=1e-6)
    np.testing.assert_allclose(extra[X["hinge_pos"]], [0.1, -0.15, 0.5], atol=1e-6)
    # hand at zero hinge angles: TCP 0.1034 m in front of the base along -x -> (0.7966, 0.3, 0.6); handle (0.4, 0.3, 0.6)
    assert extra[X["tcp_to_part"]][0] == pytest.approx(0.9 - 0.1034 - 0.4, abs=1e-6)


def _chair_obs():
    L = CHAIR_OBS_LAYOUT
    o = np.zeros(CHAIR_OBS_DIM)
    o[L["chair"]] = [0.3, -0.2, 0.45, *quat_from_yaw(0.2)]
    o[L["chair_linvel"]] = [-0.1, 0.02, 0.0]
    o[L["chair_angvel"]] = [0.0, 0.0, 0.05]
    o[L["start"]] = [0.0, 0.0, 0.45, 1.0, 0.0, 0.0, 0.0]
    o[L["target"]] = [-0.5, 0.1, 0.45]
    o[L["part"]] = [0.55, -0.2, 0.6, *quat_from_yaw(0.2)]
    o[L["tilt"]], o[L["target_dist"]] = 0.01, math.hypot(0.8, 0.3)
    o[L["ee_qpos"]] = [1.0, -0.2, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0]
    return o


def test_chair_alignment_maps_the_body_pose_to_link_and_handle_with_xy_reversed():
    o = _chair_obs()
    aligned, extra = align_chair_obs(o)
    assert aligned.shape == (OBS_DIM,) and extra.shape == (CHAIR_EXTRA_DIM,)
    chair_r = [-0.3, 0.2, 0.45]
    start_q_r = [1.0, 0.0, 0.0, 0.0]  # orientations are kept: the chair's x faces the hand, as a cabinet's does
    for slot in ("link", "handle"):
        np.testing.assert_allclose(aligned[D[slot]], [*chair_r, *quat_from_yaw(0.2)], atol=1e-6)
    np.testing.assert_allclose(aligned[D["cab"]], [0.0, 0.0, 0.45, *start_q_r], atol=1e-6)
    for slot in ("link_full", "handle_full"):
        np.testing.assert_allclose(aligned[D[slot]], [0.5, -0.1, 0.45, *start_q_r], atol=1e-6)
    full = math.hypot(0.5, 0.1)
    assert aligned[D["full_length"]][0] == pytest.approx(full, abs=1e-6)
    assert aligned[D["open_length"]][0] == pytest.approx(full - math.hypot(0.8, 0.3), abs=1e-6)
    X = CHAIR_EXTRA_LAYOUT
    np.testing.assert_allclose(extra[X["chair_linvel"]], [-0.1, 0.02, 0.0], atol=1e-6)
    np.testing.assert_allclose(extra[X["part_pos"]], [0.55, -0.2, 0.6], atol=1e-6)
    assert extra[X["tilt"]][0] == pytest.approx(0.01)
    assert extra[X["tcp_to_part"]][0] == pytest.approx(1.0 - 0.1034 - 0.55, abs=1e-6)


def test_batches_and_bad_input():
    batch = np.stack([_door_obs(), _door_obs()])
    a, e = align_door_obs(batch)
    assert a.shape == (2, OBS_DIM) and e.shape == (2, DOOR_EXTRA_DIM)
    np.testing.assert_array_equal(a[0], align_door_obs(_door_obs())[0])
    a, e = align_chair_obs(np.stack([_chair_obs()] * 3)[None])
    assert a.shape == (1, 3, OBS_DIM) and e.shape == (1, 3, CHAIR_EXTRA_DIM)
    with pytest.raises(ValueError, match="60"):
        align_door_obs(np.zeros(53))
    with pytest.raises(ValueError, match="48"):
        align_chair_obs(np.zeros(60))
    bad = _chair_obs()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        align_chair_obs(bad)


def test_tcp_from_joints_matches_the_simulated_tcp():
    env = OpenDoorEnv(split="all")
    rng = np.random.default_rng(0)
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        for _ in range(3):
            env.step(rng.uniform(-1, 1, 8))
        # after mj_step the site poses trail qpos by one physics substep; recompute them from qpos
        env.scene.forward()
        np.testing.assert_allclose(hand_tcp_position(env._observation()[DOOR_OBS_LAYOUT["ee_qpos"]]),
                                   env.tcp_pose()[:3], atol=1e-5)


def test_aligned_real_episodes_read_like_a_drawer():
    """On the real tasks the aligned vector behaves as the drawer's does: the handle at its recorded place, the
    opened length growing from 0 as the task proceeds."""
    from genrob.policies import ScriptedPolicy

    for env, align in ((OpenDoorEnv(doors=["door-02"]), align_door_obs),
                       (PushChairEnv(chairs=["chair-01"]), align_chair_obs)):
        pol = ScriptedPolicy()
        obs, info = env.reset(seed=0)
        pol.reset()
        first, _ = align(obs)
        assert first[D["open_length"]][0] == pytest.approx(0.0, abs=1e-5)
        done = False
        while not done:
            obs, _, te, tr, info = env.step(pol(env, obs))
            done = te or tr
        last, extra = align(obs)
        assert info["success"]
        assert last[D["open_length"]][0] > 0.5 * last[D["full_length"]][0] - 0.15
        if isinstance(env, PushChairEnv):
            # pushed towards -x in the world, the aligned chair moved towards +x, like a drawer being opened
            assert last[D["link"]][0] > first[D["link"]][0] + 0.2


def test_alignment_mode_rules():
    from genrob.tasks.alignment import alignment_mode

    assert alignment_mode("drawer", OBS_DIM, False) == "none"  # the drawer already speaks its own layout
    assert alignment_mode("genrob/OpenDoor-v0", OBS_DIM, False) == "obs"
    assert alignment_mode("door", OBS_DIM, False) == "obs"
    assert alignment_mode("chair", OBS_DIM, True) == "obs+extra"
    assert alignment_mode("door", DOOR_OBS_DIM, False) == "none"  # a policy trained on doors reads doors
    assert alignment_mode("Pendulum-v1", 3, False) == "none"  # any other Gymnasium task


@pytest.mark.parametrize("env_cls, align, task, n_extra", [
    (OpenDoorEnv, align_door_obs, "door", DOOR_EXTRA_DIM), (PushChairEnv, align_chair_obs, "chair", CHAIR_EXTRA_DIM)])
def test_aligned_observation_wrapper(env_cls, align, task, n_extra):
    """The wrapper's observations are exactly the aligner's output of the task's own observation, on reset and step,
    and its space says so; the extra block follows in 'obs+extra'."""
    from genrob.tasks.alignment import AlignedObservation

    for mode, dim in (("obs", OBS_DIM), ("obs+extra", OBS_DIM + n_extra)):
        inner, wrapped = env_cls(), AlignedObservation(env_cls(), task, mode)
        assert wrapped.observation_space.shape == (dim,)
        raw, _ = inner.reset(seed=3)
        obs, _ = wrapped.reset(seed=3)
        a, e = align(raw)
        np.testing.assert_array_equal(obs, np.concatenate([a, e]) if mode == "obs+extra" else a)
        act = np.full(inner.action_space.shape, 0.3, dtype=np.float32)
        raw = inner.step(act)[0]
        obs = wrapped.step(act)[0]
        assert obs.shape == (dim,) and wrapped.observation_space.contains(obs)
        np.testing.assert_array_equal(obs[:OBS_DIM], align(raw)[0])


def test_aligned_observation_refuses_unknown_task_and_mode():
    from genrob.tasks.alignment import AlignedObservation

    with pytest.raises(ValueError, match="no input alignment"):
        AlignedObservation(OpenDoorEnv(), "drawer")
    with pytest.raises(ValueError, match="alignment mode"):
        AlignedObservation(OpenDoorEnv(), "door", "both")
