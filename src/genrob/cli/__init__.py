"""The ``genrob`` command line.

Each top-level command lives in its own module under ``genrob.cli`` and is imported only when it is run, so
``genrob scenes list`` does not pay for importing torch. A command module exposes either ``main()`` (a leaf
command parsed with tyro inside it) or ``COMMANDS``: a dict of sub-command name -> callable for tyro.
"""

from __future__ import annotations

import importlib
import sys

# name -> (module, one-line help). Adding a command is one line here plus its module.
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("genrob.cli.demo", "the main job: shipped hand policy -> LoRA on a robot vs Direct-Transfer, with a report"),
    "expert-demo": ("genrob.cli.expert_demo", "the scripted expert on the test cabinets: a success table and a video"),
    "scenes": ("genrob.cli.scenes", "list and show cabinets and furniture catalogs; import and export furniture"),
    "render": ("genrob.cli.render", "write an MP4 (and PNG frames) of an episode"),
    "experiment": ("genrob.cli.experiment", "run an experiment grid (local pool or Ray), resuming, then its report"),
    "report": ("genrob.cli.report", "Tables I-III and Figs 8-12 from run folders: report.md + report.html"),
    "pretrain": ("genrob.cli.pretrain", "pre-train the hand skill with SAC (writes the base policy)"),
    "finetune": ("genrob.cli.finetune", "adapt a base policy to a robot with an adapter method (lora, resadapter, ...)"),
    "evaluate": ("genrob.cli.evaluate", "evaluate a base policy, optionally with an adapter, on held-out objects"),
    "adapters": ("genrob.cli.adapters", "list adapter methods and saved adapters"),
    "robots": ("genrob.cli.robots", "list, show and check robot models (built-in or your own URDF)"),
    "export": ("genrob.cli.export", "export base + adapter as policy.onnx + policy.json for the torch-free runtime"),
    "deploy": ("genrob.cli.deploy", "run an export with the torch-free runtime on a simulated robot"),
    "doctor": ("genrob.cli.doctor", "this machine's CPU, versions, rendering and compute path, for a bug report"),
}


def _usage() -> str:
    width = max(len(n) for n in COMMANDS)
    lines = ["usage: genrob COMMAND [ARGS...]", "", "commands:"]
    lines += [f"  {name:<{width}}  {help_}" for name, (_, help_) in COMMANDS.items()]
    lines += ["", "Run `genrob COMMAND --help` for the options of one command."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"genrob: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    prog = f"genrob {name}"
    try:
        if hasattr(module, "COMMANDS"):
            import tyro

            result = tyro.extras.subcommand_cli_from_dict(module.COMMANDS, prog=prog, args=rest)
        else:
            result = module.main(rest, prog=prog)
    except (ValueError, KeyError, FileNotFoundError, PermissionError) as err:
        # Expected user errors: one clear line, no traceback.
        print(f"genrob {name}: error: {err}", file=sys.stderr)
        return 2
    return int(result) if isinstance(result, int) else 0
