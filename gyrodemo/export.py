"""Write a simulated trajectory to CSV or NPZ."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gyrodemo.messages import quote
from gyrodemo.simulation import Result

TRAJECTORY_FORMATS = (".csv", ".npz")
"""File suffixes :func:`save_trajectory` writes."""


def trajectory_columns(res: Result) -> dict[str, np.ndarray]:
    """Flat named columns of a result: t, q_i, v_i, tau_i, x, y, z, R_ij, energies, power."""
    cols: dict[str, np.ndarray] = {"t_s": res.t}
    for i in range(res.q.shape[1]):
        cols[f"q{i + 1}_rad"] = res.q[:, i]
    for i in range(res.v.shape[1]):
        cols[f"v{i + 1}_rad_s"] = res.v[:, i]
    for i in range(res.tau.shape[1]):
        cols[f"tau{i + 1}_nm"] = res.tau[:, i]
    for i, axis in enumerate("xyz"):
        cols[f"{axis}_m"] = res.x[:, i]
    for i in range(3):
        for j in range(3):
            cols[f"R{i + 1}{j + 1}"] = res.R[:, i, j]
    cols["kinetic_j"] = res.kinetic_j
    cols["potential_j"] = res.potential_j
    cols["energy_j"] = res.energy_j
    cols["gyro_power_w"] = res.gyro_power_w
    return cols


def save_trajectory(res: Result, path: Path) -> None:
    """Save to ``.csv`` (one column per signal, a header row) or ``.npz`` (arrays + metrics).

    Raises:
        ValueError: Any other file extension.

    """
    path = Path(path)
    cols = trajectory_columns(res)
    if path.suffix == ".csv":
        table = np.column_stack(list(cols.values()))
        np.savetxt(path, table, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
    elif path.suffix == ".npz":
        np.savez_compressed(
            path,
            t=res.t,
            q=res.q,
            v=res.v,
            tau=res.tau,
            x=res.x,
            R=res.R,
            p=res.p,
            energy_j=res.energy_j,
            gyro_power_w=res.gyro_power_w,
            metrics=json.dumps(res.metrics),
            scenario=res.scenario.name,
        )
    else:
        raise ValueError(
            f"unknown output format {quote(path.suffix)}; use {' or '.join(TRAJECTORY_FORMATS)}"
        )
