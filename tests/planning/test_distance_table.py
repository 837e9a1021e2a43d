"""The Hybrid-A* distance table: Reeds-Shepp lengths against rsplan, Dubins lengths against
an independent tangent-circle construction, symmetry, weights, the disk cache, bad input."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from ackernav.planning.distance_table import cache_dir, distance_table

R_M, RES, BINS, SIZE = 0.825, 0.25, 8, 3.0      # 3.3 cells radius, h = 6: (13, 7, 8)
H = 6


@pytest.fixture(autouse=True)
def _own_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("ACKERNAV_CACHE_DIR", str(tmp_path))
    return tmp_path / "planning"


def _poses(bins: int = BINS) -> Iterator[tuple[int, int, int, tuple[float, float, float]]]:
    """(i, j, k, start pose in cells) for every table entry."""
    for i in range(2 * H + 1):
        for j in range(H + 1):
            for k in range(bins):
                yield i, j, k, (float(i - H), float(j), k * 2.0 * math.pi / bins)


def _dubins_reference(start: tuple[float, float, float], r: float) -> float:
    """Shortest forward path from ``start`` to the origin: CSC over tangent lines between
    the turning circles, CCC over a third circle touching both (plain geometry)."""
    goal = (0.0, 0.0, 0.0)

    def wrap(a: float) -> float:
        return a % (2.0 * math.pi)

    def centre(p: tuple[float, float, float], side: int) -> np.ndarray:
        return np.array([p[0] - side * r * math.sin(p[2]), p[1] + side * r * math.cos(p[2])])

    best = math.inf
    for a in (1, -1):
        for b in (1, -1):
            d = centre(goal, b) - centre(start, a)
            dist = math.hypot(d[0], d[1])
            if a == b:
                if dist < 1e-12:
                    best = min(best, r * wrap(a * (goal[2] - start[2])))
                    continue
                psi, line = math.atan2(d[1], d[0]), dist
            else:
                if dist < 2.0 * r:
                    continue
                line = math.sqrt(dist * dist - 4.0 * r * r)
                psi = math.atan2(d[1], d[0]) + a * math.atan2(2.0 * r, line)
            best = min(best, r * (wrap(a * (psi - start[2])) + wrap(b * (goal[2] - psi))) + line)
    for a in (1, -1):
        c1, c2 = centre(start, a), centre(goal, a)
        d = c2 - c1
        dist = math.hypot(d[0], d[1])
        if dist > 4.0 * r or dist < 1e-12:
            continue
        up = math.sqrt(4.0 * r * r - dist * dist / 4.0) * np.array([-d[1], d[0]]) / dist
        for c3 in ((c1 + c2) / 2.0 + up, (c1 + c2) / 2.0 - up):
            u1, u2 = (c3 - c1) / (2.0 * r), (c3 - c2) / (2.0 * r)
            p1 = math.atan2(a * u1[0], -a * u1[1])
            p2 = math.atan2(a * u2[0], -a * u2[1])
            best = min(best, r * (wrap(a * (p1 - start[2])) + wrap(-a * (p2 - p1))
                                  + wrap(a * (goal[2] - p2))))
    return best


def test_shape_dtype_and_half_width() -> None:
    t = distance_table(True, R_M, RES, BINS, SIZE)
    assert t.shape == (2 * H + 1, H + 1, BINS)
    assert t.dtype == np.float32
    # h = ceil(size / 2 / res): 1.0 / 2 / 0.1 is 5.000000000000001 in floats, still h = 5
    assert distance_table(False, 1.0, 0.1, 4, 1.0).shape == (11, 6, 4)
    assert distance_table(False, 1.0, 0.1, 4, 1.05).shape == (13, 7, 4)
    assert distance_table(False, 1.0, 0.1, 4, 0.01).shape == (3, 2, 4)      # at least 1


def test_known_values() -> None:
    for rs in (True, False):
        t = distance_table(rs, R_M, RES, BINS, SIZE)
        assert t[H, 0, 0] == 0.0                                   # at the origin already
        assert t[H - 4, 0, 0] == pytest.approx(4.0, abs=1e-5)      # 4 cells behind, aligned
    rs_t = distance_table(True, R_M, RES, BINS, SIZE)
    assert rs_t[H + 4, 0, 0] == pytest.approx(4.0, abs=1e-5)       # reverse straight back
    dub = distance_table(False, R_M, RES, BINS, SIZE)
    assert dub[H + 4, 0, 0] > 4.0 + 2.0 * 3.3                      # forward only: loop round


def test_reeds_shepp_matches_rsplan() -> None:
    planner = pytest.importorskip("rsplan.planner")
    t = distance_table(True, R_M, RES, BINS, SIZE)
    worst = 0.0
    for i, j, k, start in _poses():
        if (i, j, k) == (H, 0, 0):
            continue
        ref = planner.path(start, (0.0, 0.0, 0.0), R_M / RES, 0.0, 10.0, length_tolerance=0.0)
        worst = max(worst, abs(ref.total_length - float(t[i, j, k])))
    assert worst < 1e-4


def test_weighted_reeds_shepp_matches_rsplan_words() -> None:
    planner = pytest.importorskip("rsplan.planner")
    w_turn, w_rev = 1.5, 2.0
    t = distance_table(True, R_M, RES, BINS, SIZE, w_turn=w_turn, w_reverse=w_rev)
    worst = 0.0
    for i, j, k, start in _poses():
        if (i, j, k) == (H, 0, 0):
            continue
        words = planner._solve_path(start, (0.0, 0.0, 0.0), R_M / RES, 10.0)
        ref = min(sum(abs(s.length) * (1.0 if s.is_straight else w_turn)
                      * (w_rev if s.direction == -1 else 1.0) for s in p.segments)
                  for p in words)
        worst = max(worst, abs(ref - float(t[i, j, k])))
    assert worst < 1e-4
    assert t[H + 4, 0, 0] == pytest.approx(8.0, abs=1e-5)      # 4 cells reversing, x 2
    assert t[H - 4, 0, 0] == pytest.approx(4.0, abs=1e-5)      # straight forward: unweighted


def test_dubins_matches_tangent_construction() -> None:
    t = distance_table(False, R_M, RES, 16, SIZE)
    ref = np.array([_dubins_reference(start, R_M / RES) for *_, start in _poses(16)])
    assert np.allclose(t.reshape(-1), ref, atol=1e-4)


def test_orderings_and_mirror_symmetry() -> None:
    rs = distance_table(True, R_M, RES, BINS, SIZE)
    dub = distance_table(False, R_M, RES, BINS, SIZE)
    i, j = np.meshgrid(np.arange(2 * H + 1) - H, np.arange(H + 1), indexing="ij")
    euclid = np.hypot(i, j)[:, :, None]
    assert np.all(rs >= euclid - 1e-4)
    assert np.all(dub >= rs - 1e-4)
    assert np.any(dub > rs + 1.0)
    # (x, 0, th) and its mirror (x, 0, -th) are equally far from the origin
    mirror = np.roll(rs[:, 0, ::-1], 1, axis=1)                # k -> (bins - k) % bins
    assert np.allclose(rs[:, 0], mirror, atol=1e-4)
    assert np.allclose(dub[:, 0], np.roll(dub[:, 0, ::-1], 1, axis=1), atol=1e-4)


def test_weights_bound_the_table() -> None:
    plain = distance_table(True, R_M, RES, BINS, SIZE)
    assert np.array_equal(distance_table(True, R_M, RES, BINS, SIZE, 1.0, 1.0), plain)
    heavy = distance_table(True, R_M, RES, BINS, SIZE, w_turn=1.3, w_reverse=1.7)
    assert np.all(heavy >= plain - 1e-4)
    assert np.all(heavy <= 1.3 * 1.7 * plain + 1e-4)
    assert np.any(heavy > plain + 1e-2)


def test_dubins_ignores_weights() -> None:
    plain = distance_table(False, R_M, RES, BINS, SIZE)
    assert np.array_equal(distance_table(False, R_M, RES, BINS, SIZE, 3.0, 5.0), plain)


def test_cache_dir_from_environment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("ACKERNAV_CACHE_DIR", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c" / "planning"
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    for unset in (True, False):
        if unset:
            monkeypatch.delenv("ACKERNAV_CACHE_DIR")
        else:
            monkeypatch.setenv("ACKERNAV_CACHE_DIR", "")
        assert cache_dir() == tmp_path / "home" / ".cache" / "ackernav" / "planning"


def test_written_to_and_read_from_cache(_own_cache: Path) -> None:
    t = distance_table(True, R_M, RES, BINS, SIZE)
    names = sorted(p.name for p in _own_cache.iterdir())
    assert names == ["rs_r0.82500_res0.25000_b8_h6.npy"]
    assert np.array_equal(np.load(_own_cache / names[0]), t)
    distance_table(False, R_M, RES, BINS, SIZE)
    distance_table(True, R_M, RES, BINS, SIZE, 1.25, 2.0)
    assert sorted(p.name for p in _own_cache.iterdir()) == [
        "dubins_r0.82500_res0.25000_b8_h6.npy", "rs_r0.82500_res0.25000_b8_h6.npy",
        "rs_r0.82500_res0.25000_b8_h6_w1.2500_2.0000.npy"]
    # a cached table of the right shape and dtype is returned as stored, not recomputed
    np.save(_own_cache / names[0], np.full(t.shape, 7.0, np.float32))
    assert np.all(distance_table(True, R_M, RES, BINS, SIZE) == 7.0)


@pytest.mark.parametrize("bad", ["shape", "dtype", "garbage"])
def test_unusable_cache_file_is_rebuilt(_own_cache: Path, bad: str) -> None:
    t = distance_table(True, R_M, RES, BINS, SIZE)
    f = _own_cache / "rs_r0.82500_res0.25000_b8_h6.npy"
    if bad == "shape":
        np.save(f, np.zeros((3, 2, BINS), np.float32))
    elif bad == "dtype":
        np.save(f, t.astype(np.float64))
    else:
        f.write_bytes(b"not a numpy file")
    again = distance_table(True, R_M, RES, BINS, SIZE)
    assert again.dtype == np.float32
    assert np.array_equal(again, t)
    assert np.array_equal(np.load(f), t)


def test_unwritable_cache_still_returns_the_table(monkeypatch: pytest.MonkeyPatch,
                                                  tmp_path: Path) -> None:
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("x")
    monkeypatch.setenv("ACKERNAV_CACHE_DIR", str(blocker))
    t = distance_table(True, R_M, RES, BINS, SIZE)
    assert t.shape == (2 * H + 1, H + 1, BINS)
    assert t[H - 4, 0, 0] == pytest.approx(4.0, abs=1e-5)


@pytest.mark.parametrize(("radius_m", "resolution_m", "bins"),
                         [(-1.0, RES, BINS), (0.0, RES, BINS), (R_M, 0.0, BINS), (R_M, RES, 0),
                          (math.nan, RES, BINS)])
def test_rejects_bad_input(radius_m: float, resolution_m: float, bins: int) -> None:
    with pytest.raises(ValueError):
        distance_table(True, radius_m, resolution_m, bins, SIZE)
