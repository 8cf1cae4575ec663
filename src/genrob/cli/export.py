"""``genrob export``: a base policy and its adapter as ``policy.onnx`` + ``policy.json`` for the torch-free runtime
(docs/deploy.md)."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import tyro


@dataclass
class ExportArgs:
    """Export the deterministic action of base + adapter, adapter folded in, with what a robot needs beside it."""

    out: tyro.conf.Positional[Path]
    """Output folder (created): policy.onnx and policy.json."""
    base: str = "shipped"
    """Base policy folder (``runs/.../policy`` of a pre-training run), or ``shipped``."""
    adapter: str | None = None
    """Adapter folder (``runs/.../policy`` of a fine-tuning run); none = the base alone (Direct-Transfer)."""
    robot: str = "hsr"
    """Robot the policy will drive (must be the adapter's robot); see ``genrob robots list``."""
    follower_kwargs: str = "{}"
    """JSON FollowerConfig fields for the IK settings (tol, max_iters, max_dev, backend), as in fine-tuning."""
    tolerance: float = 1e-5
    """Largest torch-vs-ONNX action difference accepted on the check's observations."""


def main(argv: list[str], prog: str = "genrob export") -> int:
    args = tyro.cli(ExportArgs, args=argv, prog=prog)
    from genrob.deploy.export import export_policy
    from genrob.io import json_object

    spec = export_policy(args.base, args.adapter, args.robot, args.out, json_object(args.follower_kwargs,
                         "follower_kwargs"), tolerance=args.tolerance, command=["genrob", "export", *argv])
    ver = spec["provenance"]["verification"]
    print(json.dumps({"out": str(args.out), "method": spec["policy"]["method"], "robot": spec["robot"]["name"],
                      "task": spec["policy"]["task"], "obs_dim": spec["observation"]["dim"],
                      "max_abs_diff_fp32": ver["max_abs_diff_fp32"], "observations": ver["observations"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
