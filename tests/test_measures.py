"""gyrodemo.measures against independent computations, and the library's import graph."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import gyrodemo
from gyrodemo import measures
from gyrodemo.law import kernels
from gyrodemo.rotations import rotation_angle_deg

# ------------------------------------------------------------------------- import graph


def _package_modules(package_dir: Path, package: str) -> dict[str, Path]:
    """``{dotted name: source file}`` of every module under ``package_dir``."""
    out = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = [package, *path.relative_to(package_dir).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imported(name: str, path: Path, known: set[str]) -> set[str]:
    """Internal modules that ``name`` imports anywhere in its file (in functions too)."""
    found = set()
    base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            prefix = base[: len(base) - node.level + 1] if node.level else []
            module = ".".join([*prefix, *([node.module] if node.module else [])])
            for alias in node.names:  # `from pkg import sub` imports the submodule
                sub = f"{module}.{alias.name}"
                found.add(sub if sub in known else module)
    return {m for m in found if m in known and m != name}


def import_graph(package_dir: Path, package: str) -> dict[str, set[str]]:
    """Which internal modules each module of a package imports (module-level or lazy)."""
    modules = _package_modules(package_dir, package)
    return {name: _imported(name, path, set(modules)) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as ``[a, b, ..., a]``, or None when the graph is acyclic."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_the_cycle_finder_finds_a_lazy_cycle_and_accepts_a_chain(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from pkg.b import f\n")
    (pkg / "b.py").write_text("def f():\n    from . import c\n")
    (pkg / "c.py").write_text("import math\n")
    graph = import_graph(pkg, "pkg")
    assert graph == {"pkg": set(), "pkg.a": {"pkg.b"}, "pkg.b": {"pkg.c"}, "pkg.c": set()}
    assert find_cycle(graph) is None
    (pkg / "c.py").write_text("def g():\n    import pkg.a\n")
    assert find_cycle(import_graph(pkg, "pkg")) == ["pkg.a", "pkg.b", "pkg.c", "pkg.a"]


def test_the_library_has_no_import_cycle():
    """Function-level (lazy) imports count: a cycle is a layering fault wherever it sits."""
    package_dir = Path(gyrodemo.__file__).parent
    graph = import_graph(package_dir, "gyrodemo")
    assert {
        "gyrodemo.studies.metrics",
        "gyrodemo.studies.report.wam",
        "gyrodemo.simulation",
    } <= set(graph)
    assert find_cycle(graph) is None


def test_the_app_has_no_import_cycle():
    import gyrodemo.app

    graph = import_graph(Path(gyrodemo.app.__file__).parent, "gyrodemo.app")
    assert {"gyrodemo.app.wire.inbound", "gyrodemo.app.wire.viser_compat"} <= set(graph)
    assert find_cycle(graph) is None


# ------------------------------------------------------------------------- measures

RNG_SEED = 11


def _rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    """R = I + sin φ [u]× + (1 − cos φ) [u]×², written out (no trace, no library)."""
    u = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    return _rodrigues(rng.normal(size=3), rng.uniform(0.0, math.pi))


def test_rotation_error_is_the_axis_angle_of_the_relative_rotation():
    rng = np.random.default_rng(RNG_SEED)
    R_goal = _random_rotation(rng)
    angles = rng.uniform(0.0, math.pi, 500)
    R = np.array([R_goal @ _rodrigues(rng.normal(size=3), phi) for phi in angles])
    got = measures.rotation_error_deg(R, R_goal)
    assert got.shape == (500,)
    assert np.allclose(got, np.degrees(angles), atol=1e-5)
    one = measures.rotation_error_deg(R[7], R_goal)
    assert one.shape == () and float(one) == got[7]
    assert measures.rotation_error_deg(R_goal, R[7]) == pytest.approx(got[7], abs=1e-9)
    # 1 − cos φ, the orientation APE per unit γ
    assert np.allclose(measures.orientation_ape(R, R_goal), 1.0 - np.cos(angles), atol=1e-12)
    # rotations.rotation_angle_deg delegates
    assert rotation_angle_deg(R[3], R_goal) == pytest.approx(float(got[3]), abs=1e-12)


def test_rotation_error_at_zero_and_at_a_half_turn():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(50):
        R_goal = _random_rotation(rng)
        assert float(measures.rotation_error_deg(R_goal, R_goal)) == pytest.approx(0.0, abs=1e-5)
        assert float(measures.orientation_ape(R_goal, R_goal)) == pytest.approx(0.0, abs=1e-12)
        flipped = R_goal @ _rodrigues(rng.normal(size=3), math.pi)
        assert float(measures.rotation_error_deg(flipped, R_goal)) == pytest.approx(180.0, abs=1e-5)
        assert float(measures.orientation_ape(flipped, R_goal)) == pytest.approx(2.0, abs=1e-12)
    # a trace rounded past 3 or -1 is clipped, not nan
    assert float(measures.rotation_error_deg(np.eye(3) * (1 + 1e-15), np.eye(3))) == 0.0
    half = np.diag([1.0, -1.0, -1.0]) * (1 + 1e-15)
    assert float(measures.rotation_error_deg(half, np.eye(3))) == 180.0


def test_tilt_is_the_angle_between_the_axes():
    rng = np.random.default_rng(RNG_SEED + 2)
    goal = rng.normal(size=3)
    goal /= np.linalg.norm(goal)
    axes = rng.normal(size=(400, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    expected = np.degrees(np.arctan2(np.linalg.norm(np.cross(axes, goal), axis=1), axes @ goal))
    got = measures.tilt_deg(axes, goal)
    assert got.shape == (400,)
    assert np.allclose(got, expected, atol=1e-5)
    assert float(measures.tilt_deg(axes[5], goal)) == pytest.approx(got[5], rel=1e-12)
    # the EEF z axis of R_goal @ Rx(φ) is tilted by |φ| from R_goal's
    R_goal = _random_rotation(rng)
    phi = 0.7
    R = R_goal @ _rodrigues(np.array([1.0, 0.0, 0.0]), phi)
    assert float(measures.tilt_deg(R[:, 2], R_goal[:, 2])) == pytest.approx(math.degrees(phi))


def test_tilt_at_zero_and_opposite_axes_is_clipped():
    a = np.array([0.6, 0.0, 0.8])
    assert float(measures.tilt_deg(a * (1 + 1e-15), a)) == 0.0
    assert float(measures.tilt_deg(-a * (1 + 1e-15), a)) == 180.0


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.slow
def test_segment_deviation_matches_brute_force_sampling(dim):
    rng = np.random.default_rng(RNG_SEED + dim)
    s = np.linspace(0.0, 1.0, 100_001)
    for _ in range(20):
        a, b = rng.uniform(-1.0, 1.0, (2, dim))
        points = rng.uniform(-2.0, 2.0, (30, dim))
        samples = a + s[:, None] * (b - a)  # (S, dim)
        brute = np.min(np.linalg.norm(points[:, None, :] - samples[None], axis=2), axis=1)
        got = measures.segment_deviation(points, a, b)
        step = np.linalg.norm(b - a) / (len(s) - 1)
        assert got.shape == (30,)
        assert np.all(got <= brute + 1e-12)  # the exact nearest point is never farther
        assert np.all(brute - got <= step / 2 + 1e-12)  # sampling misses it by half a step
        assert float(measures.segment_deviation(points[0], a, b)) == pytest.approx(
            got[0], rel=1e-12
        )


def test_segment_deviation_beyond_the_ends_on_it_and_degenerate():
    a, b = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    pts = np.array([[-3.0, 4.0, 0.0], [4.0, 0.0, 4.0], [0.5, 0.0, 0.0], [0.5, 0.3, -0.4]])
    assert np.allclose(measures.segment_deviation(pts, a, b), [5.0, 5.0, 0.0, 0.5])
    point = np.array([0.3, -0.4])
    assert float(measures.segment_deviation(point, point + 1.0, point + 1.0)) == pytest.approx(
        math.sqrt(2.0)
    )
    many = np.array([[3.0, 4.0], [0.0, 0.0]])
    assert np.array_equal(measures.segment_deviation(many, [0.0, 0.0], [0.0, 0.0]), [5.0, 0.0])


def test_wrap_angle_moves_by_whole_turns_to_within_pi_of_the_reference():
    rng = np.random.default_rng(RNG_SEED + 4)
    theta = rng.uniform(-40.0, 40.0, 1000)
    ref = rng.uniform(-10.0, 10.0, 1000)
    got = measures.wrap_angle(theta, ref)
    assert np.all(got >= ref - math.pi) and np.all(got < ref + math.pi)
    turns = (got - theta) / (2.0 * math.pi)
    assert np.allclose(turns, np.round(turns), atol=1e-9)
    zero = measures.wrap_angle(theta)
    assert np.all(zero >= -math.pi) and np.all(zero < math.pi)
    # the same formula as the compiled law's
    for t, r in zip(theta[:50], ref[:50]):
        assert float(measures.wrap_angle(t, r)) == kernels.wrap_angle(float(t), float(r))


def test_heading_error_is_the_short_way_round():
    rng = np.random.default_rng(RNG_SEED + 5)
    goal = rng.uniform(-math.pi, math.pi, 300)
    delta = rng.uniform(-math.pi + 1e-6, math.pi - 1e-6, 300)
    turns = rng.integers(-3, 4, 300)
    theta = goal + delta + 2.0 * math.pi * turns
    got = measures.heading_error_deg(theta, goal)
    assert np.allclose(got, np.degrees(np.abs(delta)), atol=1e-9)
    assert float(measures.heading_error_deg(1.0, 1.0)) == 0.0
    assert float(measures.heading_error_deg(0.1, 2 * math.pi - 0.1)) == pytest.approx(
        math.degrees(0.2)
    )


def test_signed_angle_is_signed_in_the_plane_and_unsigned_in_space():
    rng = np.random.default_rng(RNG_SEED + 6)
    ref = rng.normal(size=2)
    phi = rng.uniform(-math.pi + 1e-6, math.pi - 1e-6, 200)
    c, s = np.cos(phi), np.sin(phi)
    rotated = np.column_stack([c * ref[0] - s * ref[1], s * ref[0] + c * ref[1]])
    v = rotated * rng.uniform(0.1, 5.0, 200)[:, None]  # the length does not matter
    assert np.allclose(measures.signed_angle_deg(v, ref), np.degrees(phi), atol=1e-9)
    ref3 = rng.normal(size=3)
    v3 = rng.normal(size=(200, 3))
    expected = np.degrees(np.arctan2(np.linalg.norm(np.cross(v3, ref3), axis=1), v3 @ ref3))
    assert np.allclose(measures.signed_angle_deg(v3, ref3), expected, atol=1e-5)
    # no direction, no angle
    assert np.array_equal(measures.signed_angle_deg(np.zeros((2, 3)), ref3), [0.0, 0.0])
    assert np.array_equal(measures.signed_angle_deg(v3[:2], np.zeros(3)), [0.0, 0.0])
    tiny = 1e-13 * v3[:2] / np.linalg.norm(v3[:2], axis=1)[:, None]  # ‖v‖ ‖r‖ < 1e-12
    assert np.array_equal(measures.signed_angle_deg(tiny, ref3 / np.linalg.norm(ref3)), [0.0, 0.0])
