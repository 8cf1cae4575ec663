"""The paper's numbers and how the report names things: Tables I–III as published, which methods each table
compares, the claims it makes, labels and orders of robots, tasks and methods, which rollout a figure prefers.

Everything the report knows about *the paper* is here; everything it knows about *our runs* comes from the run
folders (``genrob.experiments.runs``). Method labels come from the adapter registry (``genrob.nn.adapters``).
"""

from __future__ import annotations

from genrob.experiments.grid import PRETRAIN_METHOD
from genrob.experiments.runs import PHYSICAL_SUFFIX as PHYSICAL

DRAWER = "OpenDrawer-v0"
ROBOT_ORDER = ("hand", "a2single", "aliengo_z1", "hsr")
ROBOT_LABEL = {"hand": "Hand", "a2single": "A2Single", "aliengo_z1": "AliengoZ1", "hsr": "HSR"}
#: The order methods take in tables and figures: the paper's, then the other PEFT methods, then any other.
METHOD_ORDER = ("sac", "direct", "full", "lora", "resadapter", "gated_resadapter", "direct_align", "dora", "ia3",
                "loha", "lokr")
TASK_LABEL = {"OpenDrawer-v0": "Opening Drawer", "OpenDoor-v0": "Opening Door", "PushChair-v0": "Push Chair"}
TABLE1_METHODS = ("direct", "full", "lora")
TABLE2_METHODS = ("resadapter", "lora")
TABLE3_METHODS = ("direct_align", "full", "gated_resadapter", "lora")

#: The paper's Tables I–III: (task, robot, method) -> (success %, episode length, episode reward).
PAPER = {
    (DRAWER, "hand", "sac"): (68, 115.85, -1084.91),
    (DRAWER, "a2single", "direct"): (32, 155.64, -1500.25), (DRAWER, "a2single", "full"): (25, 168.19, -1563.99),
    (DRAWER, "a2single", "lora"): (36, 150.61, -1452.61), (DRAWER, "a2single", "resadapter"): (28, 160.18, -1476.89),
    (DRAWER, "aliengo_z1", "direct"): (27, 164.98, -1652.33), (DRAWER, "aliengo_z1", "full"): (22, 169.26, -1702.40),
    (DRAWER, "aliengo_z1", "lora"): (37, 150.85, -1503.93),
    (DRAWER, "aliengo_z1", "resadapter"): (27, 162.07, -1558.45),
    (DRAWER, "hsr", "direct"): (26, 163.20, -1508.26), (DRAWER, "hsr", "full"): (23, 170.51, -1619.22),
    (DRAWER, "hsr", "lora"): (37, 148.29, -1410.24), (DRAWER, "hsr", "resadapter"): (32, 156.35, -1481.21),
    ("OpenDoor-v0", "hand", "direct_align"): (0, 200.00, -2026.08),
    ("OpenDoor-v0", "hand", "full"): (23, 174.76, -1807.69),
    ("OpenDoor-v0", "hand", "gated_resadapter"): (31, 172.09, -1735.80),
    ("PushChair-v0", "hand", "direct_align"): (3, 196.61, -3794.65),
    ("PushChair-v0", "hand", "full"): (39, 166.17, -2267.71),
    ("PushChair-v0", "hand", "gated_resadapter"): (54, 152.77, -1954.63),
}
MIN_EPISODES = 100  # the bar for a test-set evaluation
#: Each method's colour in every figure (a method not listed gets one of plots' spare colours).
METHOD_COLORS = {"sac": "black", "direct": "#7f7f7f", "direct_align": "#7f7f7f", "full": "#d62728", "lora": "#1f77b4",
                 "resadapter": "#2ca02c", "gated_resadapter": "#9467bd", "dora": "#17becf", "ia3": "#bcbd22",
                 "loha": "#e377c2", "lokr": "#8c564b"}
#: (method, baseline) whose success difference Tables I and III print, as the paper's arrows do.
TABLE1_DELTA = ("lora", "full")
TABLE3_DELTA = ("gated_resadapter", "full")
#: The paper's qualitative claims (§IV-B/C): (a, b) reads "a beats b in test success".
CLAIMS = (("lora", "direct"), ("lora", "full"), ("direct", "full"), ("lora", "resadapter"))

#: Which run's rollout a figure shows, most preferred first: Fig 8 (robots) and Fig 13 (tasks).
ROBOT_MEDIA_PREFERENCE = ("lora", "resadapter", "gated_resadapter", "full", "direct", "sac")
TASK_MEDIA_PREFERENCE = ("gated_resadapter", "lora", "full", "direct_align", "resadapter", "direct", "sac")


def robot_key(robot: str) -> tuple:
    """Sort key: :data:`ROBOT_ORDER`, each robot's physical rows (``<robot>-physical``) right after its own."""
    base = robot.removesuffix(PHYSICAL)
    return (ROBOT_ORDER.index(base) if base in ROBOT_ORDER else len(ROBOT_ORDER), base, robot != base)


def label_robot(robot: str) -> str:
    if robot.endswith(PHYSICAL):
        return f"{label_robot(robot.removesuffix(PHYSICAL))} (physical)"
    return ROBOT_LABEL.get(robot, robot)


def label_method(method: str) -> str:
    """A method's name in the report: the adapter registry's label (``genrob.nn.adapters.methods``)."""
    if method == PRETRAIN_METHOD:
        return "SAC"
    from genrob.nn import adapters

    spec = adapters.methods().get(method)
    return spec.label if spec is not None else method


def method_key(method: str) -> tuple:
    """Sort key: :data:`METHOD_ORDER`, then by name."""
    return (METHOD_ORDER.index(method) if method in METHOD_ORDER else 99, method)


def label_task(task: str) -> str:
    return TASK_LABEL.get(task, task)
