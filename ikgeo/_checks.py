"""Input validation shared by the package: one clear ValueError per bad input."""

from __future__ import annotations

from collections.abc import Collection

import numpy as np
from numpy.typing import ArrayLike


def as_batch(x: ArrayLike, width: int, name: str) -> tuple[np.ndarray, bool]:
    """Float array (B,width) from (width,) or (B,width); returns (array, was_single)."""
    a = np.asarray(x, dtype=float)
    single = a.ndim == 1
    if single:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name} must have shape (B, {width}) or ({width},), got {np.shape(x)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    return a, single


def check_rotations(R: ArrayLike, name: str = "R", tol: float = 1e-6) -> tuple[np.ndarray, bool]:
    """Float array (B,3,3) of proper rotations from (3,3) or (B,3,3); returns (array, was_single)."""
    a = np.asarray(R, dtype=float)
    single = a.ndim == 2
    if single:
        a = a[None]
    if a.ndim != 3 or a.shape[1:] != (3, 3):
        raise ValueError(f"{name} must have shape (B, 3, 3) or (3, 3), got {np.shape(R)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    err = np.abs(np.swapaxes(a, 1, 2) @ a - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(a)
    if np.any(err > tol) or np.any(det < 0):
        worst = int(np.argmax(err))
        raise ValueError(
            f"{name} is not a rotation matrix (|RᵀR - I| = {err[worst]:.2e}, det = {det[worst]:.3f} at index {worst})"
        )
    return a, single


def check_choice(value: object, choices: Collection, name: str):
    """Return value if it is one of choices, else raise naming the valid values."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value


def check_int(value: object, name: str, low: int, high: int | None = None, none: bool = False):
    """Return value if it is an integer in low…high (None too, with ``none``), else raise naming the range."""
    if none and value is None:
        return value
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or value < low
        or (high is not None and value > high)
    ):
        span = f"an integer ≥ {low}" if high is None else f"an integer in {low}…{high}"
        raise ValueError(f"{name} must be {span}{' or None' if none else ''}, got {value!r}")
    return value
