"""``genrob/OpenDrawer-v0``: the disembodied hand opens the target drawer of a procedural cabinet.

The task of the paper's §III-B / §IV-A, with ManiSkill's structure: load the scene, initialise an episode,
``evaluate()`` the state once per step into an info dict, and compute observation and reward from it.

Observation (53 floats, world frame, quaternions (w, x, y, z)); slices in :data:`OBS_LAYOUT`:

====== ================ ===============================================================================
index  name             meaning
====== ================ ===============================================================================
0-6    ``cab``          cabinet base pose: position (3) + quaternion (4)                        (s_cab)
7-13   ``link``         target drawer link pose now (origin: centre of its front face)           (s_link)
14-20  ``link_full``    the same link's pose when fully open                                     (s_link)
21-27  ``handle``       handle grasp-centre pose now (orientation = the drawer's)                (s_hdl)
28-34  ``handle_full``  handle pose when fully open                                              (s_hdl)
35     ``full_length``  the drawer's travel (m)                                                  (s_size)
36     ``open_length``  how far it is open now (m)                                               (s_size)
37-44  ``ee_qpos``      hand joints: x, y, z slides (m), x, y, z hinges (rad), left, right finger (m)   (s_ee)
45-52  ``ee_qvel``      their velocities                                                         (s_ee)
====== ================ ===============================================================================

Action (8 floats in [-1, 1]): 6 virtual-joint velocity commands scaled by :data:`MAX_VEL` and 2 finger position
targets mapped to [0, 0.04] m. Velocity commands move the targets of stiff position servos (an anti-windup band
keeps a blocked hand from building up force), which is how velocity control of a simulated arm is usually done.

Success: the target joint at >= 90 % of its range and the link static (<= 0.1 m/s); the episode then ends
(``terminated``) unless ``terminate_on_success=False``. Truncation at 200 steps (10 s at 20 Hz).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from genrob.scenes.procedural.cabinet import CabinetSpec, sample_cabinet
from genrob.scenes.procedural.cabinet_mix import sample_mix_cabinet
from genrob.scenes.procedural.cabinet_jitter import perturb_cabinet
from genrob.scenes.objects import drawer_objects
from genrob.sim.cabinet_scene import CabinetScene, build_cabinet_scene
from genrob.tasks.cabinet_reward import dense_reward, normalized_reward
from genrob.tasks.hand_task import (  # noqa: F401  (re-exported: the drawer's names predate the base class)
    ACT_DIM,
    HAND_MOUNT,
    MAX_VEL,
    REWARD_MODES,
    TARGET_BAND,
    AgentStart,
    HandTaskEnv,
    hand_rotation,
)
from genrob.tasks.cabinet_task import CabinetTaskEnv

OBS_LAYOUT: dict[str, slice] = {
    "cab": slice(0, 7),
    "link": slice(7, 14),
    "link_full": slice(14, 21),
    "handle": slice(21, 28),
    "handle_full": slice(28, 35),
    "full_length": slice(35, 36),
    "open_length": slice(36, 37),
    "ee_qpos": slice(37, 45),
    "ee_qvel": slice(45, 53),
}
OBS_DIM = 53
OPEN_FRACTION = 0.9


class OpenDrawerEnv(CabinetTaskEnv):
    """Open the target drawer with the floating hand. See the module docstring for spaces and rules.

    Action checking, the servo step, TCP pose, mocap bodies and rendering come from
    :class:`genrob.tasks.hand_task.HandTaskEnv`, the cabinet's randomisation, probe sites and grasps from
    :class:`genrob.tasks.cabinet_task.CabinetTaskEnv`; this class builds cabinets, starts episodes and measures
    them.
    """

    OBS_DIM = OBS_DIM
    dense_reward_fn = staticmethod(dense_reward)
    normalized_reward_fn = staticmethod(normalized_reward)

    OBJECT_KEY = "cabinet_id"
    OBJECT_KIND = "cabinets"

    def __init__(
        self,
        split: str = "train",
        cabinets: list[str] | None = None,
        specs: list[CabinetSpec] | None = None,
        objects: str | None = None,
        geometry_jitter: float = 0.0,
        cabinet_seeds: list[int] | None = None,
        cabinet_generator: str = "base",
        mix_seeds: list[int] | None = None,
        **hand_options,
    ):
        """
        Args:
            split: 'train' (15 cabinets), 'test' (10 held-out cabinets) or 'all'.
            cabinets: explicit cabinet ids (overrides ``split``).
            specs: explicit cabinet specs (e.g. freshly sampled ones) instead of named ids.
            objects: a furniture catalog (``genrob scenes import``) in place of the procedural set; ``split`` and
                ``cabinets`` then select within it.
            geometry_jitter: 0 (default) = each episode uses its cabinet as specified. > 0 = each episode builds a
                fresh cabinet near the chosen one, ``perturb_cabinet(spec, seed from the episode RNG, scale)``
                (``genrob.scenes.procedural.cabinet_jitter``): per-episode geometry randomisation for training envs.
            cabinet_seeds: cabinets freshly drawn from genrob's distribution, ``sample_cabinet(seed)`` for each seed
                (ids ``seed-<seed>``), in place of ``split``; JSON-friendly, so ``genrob evaluate --env-kwargs
                '{"cabinet_seeds": [5000, 5001]}'`` tests a policy on cabinets no split contains.
            cabinet_generator: which generator ``cabinet_seeds`` draw from: ``"base"`` (``sample_cabinet``) or
                ``"mix"`` (``genrob.scenes.procedural.cabinet_mix.sample_mix_cabinet``: off-centre and side-by-side drawers,
                chests, dressers, tall cabinets; ids ``mix-<seed>``).
            mix_seeds: mix cabinets (``sample_mix_cabinet(seed)``, ids ``mix-<seed>``) *added* to the cabinets the
                other arguments chose (not with ``objects``): ``{"cabinet_seeds": [...], "mix_seeds": [...]}``
                trains on both generators at once.
            hand_options: the options every task shares (physics_hz, control_hz, reward_mode, randomize,
                render_mode, embodiment, ...; see :class:`genrob.tasks.hand_task.HandTaskEnv`).
        """
        super().__init__(**hand_options)
        if cabinet_seeds is not None:
            if specs is not None or cabinets is not None or objects is not None:
                raise ValueError("cabinet_seeds replaces cabinets / specs / objects: give only one of them")
            if cabinet_generator not in ("base", "mix"):
                raise ValueError(f"cabinet_generator must be 'base' or 'mix', got {cabinet_generator!r}")
            draw = sample_cabinet if cabinet_generator == "base" else sample_mix_cabinet
            specs = [draw(s) for s in cabinet_seeds]
        self._specs = drawer_objects(split, cabinets, specs, objects)
        if mix_seeds is not None:
            self._specs = with_mix_cabinets(self._specs, mix_seeds, imported=objects is not None)
        self.split = split
        self.geometry_jitter = float(geometry_jitter)
        if not (np.isfinite(self.geometry_jitter) and self.geometry_jitter >= 0):
            raise ValueError(f"geometry_jitter must be a finite number >= 0, got {geometry_jitter!r}")
        self._handle_half_t = (0.0, 0.0, 0.0)
        self.scene: CabinetScene | None = None
        self.drawer = 0

    # ---- episode ----------------------------------------------------------------------------------------
    @property
    def cabinet_ids(self) -> list[str]:
        return self.object_ids

    @property
    def cabinet_id(self) -> str | None:
        return self.object_id

    def _build_scene(self, spec: CabinetSpec) -> CabinetScene:
        return build_cabinet_scene(spec, self.physics_hz, self._extra_xml, agent=self.embodiment,
                                   extra_top_xml=self._extra_assets)

    def _episode_scene(self, oid: str, rng: np.random.Generator) -> CabinetScene:
        """The cached scene, or with ``geometry_jitter`` > 0 a scene of a cabinet near ``oid``'s spec, new every
        episode (built each time, not cached)."""
        if self.geometry_jitter == 0:
            return self._scene(oid)
        return self._build_scene(perturb_cabinet(self._specs[oid], int(rng.integers(2**31)), self.geometry_jitter))

    def _pop_task_options(self, options: dict) -> dict:
        return {"drawer": options.pop("drawer", None)}

    def _initialize_episode(self, rng, task_options: dict) -> AgentStart:
        sc = self.scene
        drawer = task_options["drawer"]
        if drawer is None:
            drawer = int(rng.integers(len(sc.drawers)))
        elif not (0 <= int(drawer) < len(sc.drawers)):
            raise ValueError(f"drawer {drawer!r} out of range: cabinet {self.object_id} has {len(sc.drawers)} "
                             "drawers")
        self.drawer = int(drawer)
        self._handle_half_t = tuple(sc.spec.handle_half_extents(self.drawer))
        self._bind_probe_sites()
        # Cabinet pose, joint friction and damping (ManiSkill's ranges: CabinetTaskEnv.DAMPING, FRICTION); the
        # agent starts in front of the target handle, pointing at the cabinet, a little perturbed.
        return self._randomize_cabinet(rng, [dr.dof for dr in sc.drawers], sc.spec.handle_centre(self.drawer))

    def _on_episode_start(self) -> None:
        sc = self.scene
        hrot = sc.site_xmat[sc.drawers[self.drawer].handle_site].reshape(3, 3)
        self._grasps_world9 = np.stack([hrot @ g for g in self._grasps_local()]).reshape(-1, 9)

    # ---- state ------------------------------------------------------------------------------------------
    def handle_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation matrix) of the target handle's grasp centre; x = the drawer's opening axis."""
        sc = self.scene
        dr = sc.drawers[self.drawer]
        return sc.data.site_xpos[dr.handle_site].copy(), sc.data.site_xmat[dr.handle_site].reshape(3, 3).copy()

    def _handle_kind(self) -> str:
        return self.scene.spec.handle_kind(self.drawer)

    def evaluate(self) -> dict[str, Any]:
        """Measure the state once: the info dict that reward, success and observation all read."""
        sc = self.scene
        dr = sc.drawers[self.drawer]
        lo, hi = dr.range
        q = float(sc.qpos[dr.qpos]) - lo
        qdot = float(sc.qvel[dr.qvel])
        q_target = OPEN_FRACTION * (hi - lo)
        hpos = sc.site_xpos[dr.handle_site]
        hrot = sc.site_xmat[dr.handle_site].reshape(3, 3)
        tcp_rot = sc.site_xmat[sc.agent.tcp_site].reshape(3, 3)
        # cos of the angle to each grasp frame G_k: (trace(R_tcp^T G_k) - 1) / 2, all k in one product. A drawer
        # keeps its orientation, so the grasps' world frames are fixed for the episode (computed at reset).
        cos = (float((self._grasps_world9 @ tcp_rot.reshape(9)).max()) - 1.0) / 2.0
        # A drawer is prismatic on a fixed cabinet: its link turns at 0 rad/s.
        return self._cabinet_info(hpos, hrot, cos, q, qdot, q_target, hi - lo, abs(qdot), 0.0, drawer=self.drawer)

    def _get_obs_extra(self) -> tuple:
        sc = self.scene
        dr = sc.drawers[self.drawer]
        lo, hi = dr.range
        qd = float(sc.qpos[dr.qpos])
        link_pos, link_quat = sc.xpos[dr.body], sc.xquat[dr.body]
        hpos = sc.site_xpos[dr.handle_site]
        remaining = (hi - qd) * sc.xmat[dr.body][0::3]  # the drawer's x axis (first column of its rotation)
        cab = sc.cabinet_body
        return (sc.xpos[cab], sc.xquat[cab], link_pos, link_quat, link_pos + remaining, link_quat,
                hpos, link_quat, hpos + remaining, link_quat, (hi - lo, qd - lo))


def with_mix_cabinets(specs: dict, mix_seeds, *, imported: bool = False) -> dict:
    """``specs`` (id -> cabinet) with the mix cabinets of ``mix_seeds`` added (ids ``mix-<seed>``); a ValueError
    for an imported catalog, an empty or repeated seed list, or a mix id already present."""
    if imported:
        raise ValueError("mix_seeds adds procedural mix cabinets to procedural ones; it does not combine with objects")
    seeds = [int(s) for s in mix_seeds]
    if not seeds:
        raise ValueError("mix_seeds is empty: give at least one seed, or leave it out")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"mix_seeds repeats a seed: {sorted(s for s in set(seeds) if seeds.count(s) > 1)}")
    out = dict(specs)
    for seed in seeds:
        spec = sample_mix_cabinet(seed)
        if spec.object_id in out:
            raise ValueError(f"mix cabinet {spec.object_id} is already among the cabinets")
        out[spec.object_id] = spec
    return out
