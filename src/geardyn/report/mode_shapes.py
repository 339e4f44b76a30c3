"""Mode shapes of the modes the spec's Table 3.3 names (modes 1, 6 and 9), drawn along each shaft:
the lateral amplitude :math:`\\sqrt{y^2 + z^2}` [m] and the torsional rotation times the local outer
radius [m] (so both are surface displacements), each mode scaled to its largest value."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import figure, save

#: the modes Table 3.3 describes in words: mode 1 torsion of stage 1, modes 6 and 9 first shaft bending
NAMED_MODES = (1, 6, 9)


def _shaft_curves(
    model, shape: np.ndarray, dofs
) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
    """(shaft name, x [m], lateral [m], torsional surface displacement [m]) per shaft."""
    out = []
    for shaft in model.shafts:
        x = np.asarray(shaft.node_x_m)
        lat, tor = np.zeros(len(x)), np.zeros(len(x))
        for i, node in enumerate(shaft.nodes):
            y, z = (shape[dofs.index(node, d)] if dofs.has(node, d) else 0.0 for d in ("y", "z"))
            lat[i] = np.hypot(y, z)
            if dofs.has(node, "theta"):
                lo, hi = x[max(i - 1, 0)], x[min(i + 1, len(x) - 1)]
                tor[i] = abs(shape[dofs.index(node, "theta")]) * shaft.outer_radius_between(lo, hi)
        out.append((shaft.name, x, lat, tor))
    return out


def mode_shape_figure(model, modal, path: Path, modes=NAMED_MODES) -> Path:
    """One row per mode (1-based orders), lateral and torsional amplitude along every shaft."""
    fig, axes = figure(9.0, 2.3 * len(modes), len(modes), 1)
    dofs = modal.system.dofs
    for ax, order in zip(axes[:, 0], modes, strict=True):
        curves = _shaft_curves(model, modal.shapes[:, order - 1], dofs)
        scale = max(max(c[2].max(), c[3].max()) for c in curves) or 1.0
        offset = 0.0
        for k, (name, x, lat, tor) in enumerate(curves):
            ax.plot(offset + x, lat / scale, "-o", ms=2.5, color=f"C{k}", label=f"{name}: lateral")
            ax.plot(offset + x, tor / scale, ":", color=f"C{k}", label=f"{name}: torsion x radius")
            offset += x[-1] + 0.05
        m = modal.modes[order - 1]
        ax.set_title(f"mode {order}: {m.frequency_hz:.0f} Hz, {m.type} ({m.component})", fontsize=9)
        ax.set_ylabel("relative amplitude")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6, ncol=3)
    axes[-1, 0].set_xlabel("position along the shafts, placed end to end (m)")
    return save(fig, path)
