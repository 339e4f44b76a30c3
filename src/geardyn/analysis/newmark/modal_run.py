"""The modal-basis drivers (placeholder until the modal path lands)."""

from __future__ import annotations


def integrate_modal(system, **kwargs):  # noqa: ANN001, ANN003, ANN201
    raise NotImplementedError("path='modal' is not implemented yet")


def integrate_modal_batch(systems, **kwargs):  # noqa: ANN001, ANN003, ANN201
    raise NotImplementedError("path='modal' is not implemented yet")
