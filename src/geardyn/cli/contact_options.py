"""The ``--contact [MESH=]LAW`` option shared by the commands that integrate (run, bench, sweep):
parsing it into model changes at the meshes' ``contact`` key paths."""

from __future__ import annotations

import math

from ..errors import ModelError

__all__ = ["add_contact_argument", "contact_changes", "with_contact_flags"]

_CONTACT_HELP = (
    "tooth contact law overriding the model file: linear, separation or backlash:UM (total "
    "clearance in um), for every mesh, or MESH=LAW for one mesh (repeatable; later ones win)"
)


def add_contact_argument(sp) -> None:
    """The ``--contact [MESH=]LAW`` option (run, bench, and any command that integrates)."""
    sp.add_argument("--contact", action="append", metavar="[MESH=]LAW", help=_CONTACT_HELP)


def _contact_value(law: str, spec: str):
    if law in ("linear", "separation"):
        return law
    word, _, um = law.partition(":")
    if word == "backlash":
        try:
            value = float(um)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value >= 0):
            raise ModelError(
                "--contact",
                spec,
                "backlash:UM needs the total clearance in um (>= 0), e.g. backlash:60",
            )
        return {"backlash_um": value}
    raise ModelError(
        "--contact",
        spec,
        "allowed: linear, separation or backlash:UM (total clearance in um), as LAW for every "
        "mesh or MESH=LAW for one",
    )


def contact_changes(model, specs: list[str] | None) -> dict:
    """The model changes (key path -> value) of ``--contact`` options, in order."""
    changes: dict = {}
    names = [m.name for m in model.meshes]
    for spec in specs or []:
        mesh, sep, law = spec.rpartition("=")
        if sep and mesh not in names:
            raise ModelError("--contact", spec, f"no mesh named {mesh!r}; known: {names}")
        value = _contact_value(law.strip(), spec)
        for name in [mesh] if sep else names:
            changes[f"meshes.{name}.contact"] = value
    return changes


def with_contact_flags(model, specs: list[str] | None):
    """The model with the ``--contact`` options applied (unchanged without any)."""
    changes = contact_changes(model, specs)
    return model.with_changes(changes) if changes else model
