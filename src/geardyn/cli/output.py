"""Shared pieces of the commands: loading the model with the command-line overrides, output as
text or JSON, tables, and progress on the terminal."""

from __future__ import annotations

import json
import sys

from ..config.paths import parse_assignment
from ..model import load_model


def set_changes(args) -> dict:
    """The ``--set PATH=VALUE`` options as model changes (key path -> value), in order."""
    return dict(parse_assignment(s) for s in getattr(args, "set", None) or [])


def load(args):
    """The model of ``args.model`` with ``--set`` changes, ``--dof-model``, ``--speed``/``--torque``."""
    model = load_model(args.model)
    changes = set_changes(args)
    if changes:
        model = model.with_changes(changes)
    if getattr(args, "dof_model", None):
        model = model.with_dof_model(args.dof_model)
    if getattr(args, "speed", None) is not None or getattr(args, "torque", None) is not None:
        model = model.with_operating(speed_rpm=args.speed, torque_nm=args.torque)
    return model


#: version of the JSON objects of every command (docs/json-output.md, docs/schemas/)
JSON_SCHEMA_VERSION = 1


def emit(args, obj: dict, text: str) -> None:
    """Write the command's result: one JSON object (``--json``, tagged with its schema) or text."""
    if args.json:
        obj = {"schema": f"geardyn.{args.command}/{JSON_SCHEMA_VERSION}", **obj}
        json.dump(obj, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text.rstrip() + "\n")


def table(rows: list[list], header: list[str]) -> str:
    cells = [header] + [[_fmt(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


class Progress:
    """Progress of a computation on stderr, when stderr is a terminal: a tqdm bar with the rate and
    the time left."""

    def __init__(self, enabled: bool, label: str = "simulating", unit: str = "step"):
        self.enabled = enabled and sys.stderr.isatty()
        self.label, self.unit = label, unit
        self._bar = None

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total, desc=self.label, unit=self.unit, unit_scale=True, file=sys.stderr
            )
        self._bar.update(done - self._bar.n)
        if done >= total:
            self._bar.close()
