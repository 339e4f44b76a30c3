"""The choice between the two paths of the fast integrator: ``"block"`` (:mod:`.factor`, the block
split of :math:`A_0`) and ``"modal"`` (:mod:`.modal_basis`, the constant part diagonalised once).

The rule of ``path="auto"`` is a cost model in floating-point operations (:func:`choose_path`)."""

from __future__ import annotations

import math

from .system import LowRankSystem

#: The values of the ``path`` keyword of :func:`~.integrate.integrate`.
PATHS = ("auto", "block", "modal")


def check_path(path: object, modal_cutoff_hz: object) -> None:
    """ValueError for a ``path`` outside :data:`PATHS`, or a cut-off that is not a positive frequency
    (or that asks for truncation on the block path)."""
    if not isinstance(path, str) or path not in PATHS:
        raise ValueError(f"path must be one of {', '.join(map(repr, PATHS))}, got {path!r}")
    if modal_cutoff_hz is None:
        return
    if isinstance(modal_cutoff_hz, bool) or not isinstance(modal_cutoff_hz, int | float):
        raise ValueError(
            f"modal_cutoff_hz must be a frequency in Hz or None, got {modal_cutoff_hz!r}"
        )
    if not (math.isfinite(modal_cutoff_hz) and modal_cutoff_hz > 0.0):
        raise ValueError(
            f"modal_cutoff_hz must be a finite positive frequency [Hz], got {modal_cutoff_hz!r}"
        )
    if path == "block":
        raise ValueError(
            f"modal_cutoff_hz={modal_cutoff_hz!r} truncates the modal basis: it needs path='modal' or "
            "'auto', not path='block'"
        )


def choose_path(
    system: LowRankSystem,
    n_steps: int,
    *,
    record_every: int = 1,
    n_record_dofs: int | None = None,
    modal_cutoff_hz: float | None = None,
) -> tuple[str, str]:
    """The path ``"auto"`` takes for this run, and why (one line, for the CLI to print)."""
    return "block", "block: the modal path is not available yet"
