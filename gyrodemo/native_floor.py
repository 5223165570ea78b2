"""``gyrodemo bench``'s C++ floor: the batched step's Pinocchio calls timed in C++.

What a physics step cannot go below on this machine: the three calls the unlogged batched
step needs of a rigid-body library (``crba`` in the world convention, the nonlinear effects
of the arm without gravity, the end effector's placement), made from C++ against the very
Pinocchio library the Python bindings call (``libpinocchio_default`` of the pip wheel, its
headers; Eigen's from ``cmeel-eigen``, the ``bench`` extra, or the system's), on the states
a run visits, with no Python between calls. ``gyrodemo/native_floor.cpp`` is compiled once
with the C++ compiler found on the PATH and cached under
``$XDG_CACHE_HOME/gyrodemo/native`` (default ``~/.cache``); without a compiler or the
headers the floor is simply not measured (:func:`unavailable_reason` says why).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import statistics
import subprocess
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

SOURCE = Path(__file__).with_name("native_floor.cpp")

_KINDS = {
    "JointModelRX": 0,
    "JointModelRY": 1,
    "JointModelRZ": 2,
    "JointModelRevoluteUnaligned": 3,
    "JointModelPX": 4,
    "JointModelPY": 5,
    "JointModelPZ": 6,
    "JointModelPrismaticUnaligned": 7,
}
"""The joint kinds floor.cpp builds, by Pinocchio's short name, as it numbers them."""

_DEFINES = (
    "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
)
"""What Pinocchio's CMake target gives its users to compile with."""


def _prefix() -> Path:
    """The pip wheel's install prefix (include/, lib/): pinocchio/ sits in its lib/pythonX."""
    return Path(pin.__file__).resolve().parents[4]


def _eigen_dir() -> Path | None:
    for candidate in (_prefix() / "include" / "eigen3", Path("/usr/include/eigen3")):
        if (candidate / "Eigen" / "Core").is_file():
            return candidate
    return None


def _compiler() -> str | None:
    return os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")


def unavailable_reason() -> str | None:
    """Why the floor cannot be measured here (no compiler, headers or library), else None."""
    prefix = _prefix()
    if _compiler() is None:
        return "no C++ compiler on the PATH (c++ or g++; or set CXX)"
    if not (prefix / "include" / "pinocchio" / "multibody.hpp").is_file():
        return f"Pinocchio's headers are not under {prefix / 'include'}"
    if not (prefix / "lib" / "libpinocchio_default.so").is_file():
        return f"libpinocchio_default.so is not under {prefix / 'lib'}"
    if _eigen_dir() is None:
        return "Eigen's headers are missing: pip install cmeel-eigen (the bench extra)"
    return None


def _binary() -> Path:
    """The compiled floor program, built on first use (about a minute) and cached."""
    compiler = _compiler()
    eigen = _eigen_dir()
    assert compiler is not None and eigen is not None
    prefix = _prefix()
    command = [
        compiler,
        "-O3",
        "-DNDEBUG",
        "-std=c++17",
        *_DEFINES,
        f"-I{prefix / 'include'}",
        f"-I{eigen}",
        str(SOURCE),
        f"-L{prefix / 'lib'}",
        "-lpinocchio_default",
        f"-Wl,-rpath,{prefix / 'lib'}",
    ]
    digest = hashlib.sha256(SOURCE.read_bytes())
    digest.update(" ".join(command).encode())
    digest.update(pin.__version__.encode())
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gyrodemo"
    binary = cache / "native" / f"floor-{digest.hexdigest()[:16]}"
    if not binary.is_file():
        binary.parent.mkdir(parents=True, exist_ok=True)
        partial = binary.with_name(f"{binary.name}.{os.getpid()}.tmp")
        subprocess.run([*command, "-o", str(partial)], check=True, capture_output=True, timeout=900)
        os.replace(partial, binary)
    return binary


def _model_text(model: pin.Model, frame_id: int) -> list[str]:
    """The arm as floor.cpp reads it (see its header), one line per part."""
    lines = [str(model.nv)]
    for i in range(1, model.njoints):
        joint = model.joints[i]
        kind = _KINDS[joint.shortname()]
        axis = np.asarray(joint.extract().axis) if kind in (3, 7) else np.zeros(3)
        placement, inertia = model.jointPlacements[i], model.inertias[i]
        numbers = [
            *axis,
            *placement.rotation.ravel(),
            *placement.translation,
            inertia.mass,
            *inertia.lever,
            *np.asarray(inertia.inertia).ravel(),
            model.armature[i - 1],
        ]
        lines.append(f"{kind} " + " ".join(repr(float(x)) for x in numbers))
    frame = model.frames[frame_id]
    numbers = [*frame.placement.rotation.ravel(), *frame.placement.translation]
    lines.append(f"{frame.parentJoint} " + " ".join(repr(float(x)) for x in numbers))
    lines.append(" ".join(repr(float(x)) for x in model.gravity.linear))
    return lines


def floor_us(
    model: pin.Model,
    frame_id: int,
    states: Sequence[tuple[np.ndarray, np.ndarray]],
    repeats: int = 5,
) -> float:
    """The median over ``repeats`` of the C++ floor's microseconds per step on ``states``.

    Args:
        model: A serial arm of one-axis joints (as :func:`gyrodemo.law.chain.chain_of` takes).
        frame_id: Its end-effector frame.
        states: The (q, q̇) a run visits, replayed in order.
        repeats: Timed passes over the states.

    Raises:
        RuntimeError: :func:`unavailable_reason` names what is missing, or the program
            failed.

    """
    reason = unavailable_reason()
    if reason is not None:
        raise RuntimeError(reason)
    lines = _model_text(model, frame_id)
    lines.append(f"{repeats} {len(states)}")
    lines += [" ".join(repr(float(x)) for x in (*q, *v)) for q, v in states]
    done = subprocess.run(
        [str(_binary())],
        input="\n".join(lines) + "\n",
        capture_output=True,
        text=True,
        timeout=600,
    )
    if done.returncode != 0:
        raise RuntimeError(f"the C++ floor failed: {done.stderr.strip()}")
    lines = done.stdout.splitlines()
    _check_same_arm(model, frame_id, states[0], lines[-1].split()[1:])
    return statistics.median(float(x) for x in lines[:-1])


def _check_same_arm(
    model: pin.Model, frame_id: int, state: tuple[np.ndarray, np.ndarray], found: list[str]
) -> None:
    """Raise RuntimeError unless the C++ program's M, b and x at ``state`` are this arm's."""
    q, v = state
    data = model.createData()
    free = model.copy()
    free.gravity.setZero()
    pin.crba(model, data, q, pin.Convention.WORLD)
    pin.updateFramePlacement(model, data, frame_id)
    b = pin.nonLinearEffects(free, free.createData(), q, v)
    upper = data.M[np.triu_indices(model.nv)]
    expected = np.concatenate([upper, b, data.oMf[frame_id].translation])
    values = np.array([float(x) for x in found])
    if values.shape != expected.shape or not np.allclose(values, expected, rtol=0, atol=1e-9):
        raise RuntimeError("the C++ floor built another arm than the one timed")
