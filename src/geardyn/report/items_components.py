"""Report items on the components the spec describes only by their form: the time-varying bearing
stiffness (§3.3.3) and the allowed range of the stage angle (§5.1)."""

from __future__ import annotations

import numpy as np

from ..model.layout import beta_allowed_deg
from .context import Context
from .item import DIFFERS, REPRODUCED, Item


def item_bearings(ctx: Context) -> Item:
    lo, hi = ctx.static("spec", 10.0), ctx.static("spec", 100.0)
    rows = []
    for b in ctx.spec.bearings:
        s_lo, s_hi = lo.system.bearing_states[b.name], hi.system.bearing_states[b.name]
        rows.append(
            [
                f"{b.name} ({b.node})",
                f"{np.hypot(*lo.bearing_load_n[b.name]):.1f}",
                f"{s_lo.k_direction_n_per_m / 1e6:.1f}",
                f"{100 * s_lo.k_a_n_per_m / s_lo.k_direction_n_per_m:.1f}",
                f"{np.hypot(*hi.bearing_load_n[b.name]):.0f}",
                f"{s_hi.k_direction_n_per_m / 1e6:.1f}",
                f"{100 * s_hi.k_a_n_per_m / s_hi.k_direction_n_per_m:.1f}",
                f"{s_hi.f_b_hz(500.0):.2f}",
            ]
        )
    k = [float(r[2]) for r in rows] + [float(r[5]) for r in rows]
    return Item(
        id="sec-3.3.3",
        title="Time-varying bearing stiffness (§3.3.3)",
        spec="k_b(t) = k_bs + k_a sin(2π f_b t + β_b), from the load distribution over the balls",
        ours=f"6205 ball bearings (Hertz, CN clearance): k_bs {min(k):.0f}-{max(k):.0f} MN/m, k_a/k_bs "
        f"{min(float(r[6]) for r in rows):.1f}-{max(float(r[3]) for r in rows):.1f} %, f_b the outer-race ball-pass frequency",
        # the spec's form: a positive mean and a fluctuation at f_b at both loads
        verdict=REPRODUCED
        if all(float(r[3]) > 0 and float(r[6]) > 0 and float(r[7]) > 0 for r in rows)
        else DIFFERS,
        explanation="The spec gives the form, not the values: geardyn derives all four from Hertzian ball "
        "contacts and the load distribution at the static load (iterated with the statics) over one ball "
        "passage; the radial clearance drives the fluctuation (0.2 % without it).",
        tables=[
            (
                [
                    "bearing (node)",
                    "load 10 N·m (N)",
                    "k_bs (MN/m)",
                    "k_a/k_bs (%)",
                    "load 100 N·m (N)",
                    "k_bs (MN/m)",
                    "k_a/k_bs (%)",
                    "f_b at 500 rpm (Hz)",
                ],
                rows,
            )
        ],
        command="geardyn bearings examples/dds_two_stage.toml --torque 10|100",
    )


def item_beta_range(ctx: Context) -> Item:
    ((tip_lo, tip_hi),) = beta_allowed_deg(ctx.spec)
    ((p_lo, p_hi),) = beta_allowed_deg(ctx.spec.with_changes({"layout.interference": "pitch"}))
    ok = round(p_lo) == 54 and round(p_hi) == 306
    return Item(
        id="sec-5.1-range",
        title="Allowed range of the stage angle β (§5.1)",
        spec="54° to 306°",
        ours=f'{p_lo:.1f}°-{p_hi:.1f}° with the pitch circle of the output gear (interference = "pitch"); '
        f"{tip_lo:.1f}°-{tip_hi:.1f}° with its tip circle (the default)",
        verdict=REPRODUCED if ok else DIFFERS,
        explanation="The output gear must clear the input shaft where the two overlap axially: with its "
        "pitch circle (75 mm) the rule gives the spec's range; the default uses the tip circle (76.5 mm), "
        "the gear's physical outline, which narrows it by 1.1° at each end.",
        command="geardyn info examples/dds_two_stage.toml --set layout.interference=pitch",
    )
