"""Seeded random tracks: smooth line+arc chains and sharp-cornered polylines.

Both generators grow a track piece by piece from ``start`` (default the origin heading +x),
drawing every choice from the Generator handed in (same seed, same track), and reject a piece
that would

- leave ``bounds`` shrunk by ``corridor + margin`` (so walls put at the corridor edge stay
  inside the bounds); checked exactly on each piece's bounding box;
- come closer than ``self_clearance`` [m] (default ``4 * corridor``) to an earlier, non-local
  part of the track (so corridor walls of different parts do not cross). For chains, "non-local"
  means more than ``pi / 2 * self_clearance`` back along the track, checked on samples with a
  safety margin of one sample spacing; for polylines, any segment but the previous one, checked
  exactly.

After many rejections in a row the last pieces are removed (backtracking, deeper the longer it
stays stuck); after ``max_tries`` draws (default: 200 per minimum piece length that fits in
``length``) it gives up with a ``ValueError``. The last piece is cut so the track has exactly
``length`` [m].

A track longer than the bounds can hold raises ``ValueError`` at once (the bounds are never
grown): points of the track far enough apart along it (farther than the longest piece, and
than the local stretch the clearance test skips) must be ``self_clearance`` apart, and a box
of area ``A`` and perimeter ``P`` holds at most ``2 A / (sqrt(3) c^2) + P / (2 c) + 1`` points
pairwise ``c`` apart (Oler's inequality), which bounds the length. That is an upper bound:
tracks somewhat shorter may still fail after ``max_tries``. (The env's default 8 m square
holds at most about 70 m of smooth track.)

``random_track``: lines and arcs, C1 (heading continuous), every arc radius at least
``min_turn_radius``, so ``|curvature| <= 1 / min_turn_radius`` everywhere.
``random_polyline_track``: straight legs with sharp turns of ``turn_deg`` degrees (for
stop-turn-go).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mobrob_gym.config import check_finite, check_nonneg, check_positive
from mobrob_gym.jit import kernel
from mobrob_gym.paths.builders import polyline_path
from mobrob_gym.paths.path import Path, Segment
from mobrob_gym.paths.segments import MIN_SEGMENT_LENGTH, ArcSegment, LineSegment

__all__ = ["random_polyline_track", "random_track"]

_BACKTRACK_AFTER = 25  # rejections in a row before the last piece is removed


def _check_rng(rng: Any) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise ValueError(
            f"rng must be a numpy Generator (np.random.default_rng(seed)), got {type(rng).__name__}"
        )
    return rng


def _range(name: str, value: Sequence[float], unit: str, low: float = 0.0) -> tuple[float, float]:
    if len(value) != 2:
        raise ValueError(f"{name} must be a (min, max) pair [{unit}], got {value!r}")
    a = check_finite(f"{name}[0]", value[0], unit)
    b = check_finite(f"{name}[1]", value[1], unit)
    if not low <= a <= b:
        raise ValueError(f"{name} must satisfy {low} <= min <= max [{unit}], got {value!r}")
    return a, b


def _box(
    bounds: Sequence[float], inset: float, start: Sequence[float]
) -> tuple[tuple[float, float, float, float], tuple[float, ...]]:
    if len(bounds) != 4:
        raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax) [m], got {bounds!r}")
    x0, y0, x1, y1 = (check_finite(f"bounds[{i}]", v, "m") for i, v in enumerate(bounds))
    box = (x0 + inset, y0 + inset, x1 - inset, y1 - inset)
    if not (box[0] < box[2] and box[1] < box[3]):
        raise ValueError(
            f"bounds {tuple(bounds)} leave no room for a track with corridor + "
            f"margin {inset} [m]; enlarge the bounds or narrow the corridor"
        )
    if len(start) != 3:
        raise ValueError(f"start must be (x, y, heading) [m, m, rad], got {start!r}")
    st = tuple(check_finite(f"start[{i}]", v, "m" if i < 2 else "rad") for i, v in enumerate(start))
    if not (box[0] <= st[0] <= box[2] and box[1] <= st[1] <= box[3]):
        raise ValueError(
            f"start {st[:2]} must lie inside bounds {tuple(bounds)} shrunk by "
            f"corridor + margin = {inset} m"
        )
    return box, st


def _frame(
    length: float,
    bounds: Sequence[float],
    corridor: float,
    margin: float,
    self_clearance: float | None,
    start: Sequence[float],
) -> tuple[float, float, float, tuple[float, float, float, float], tuple[float, ...], float]:
    """The generators' shared checked arguments: ``(length [m], corridor [m], inset [m], box,
    start (x, y, heading), self-clearance [m])``; ``inset = corridor + margin``, ``box`` the
    bounds shrunk by it (see :func:`_box`), the clearance by default ``4 * corridor``."""
    length = check_positive("length", length, "m")
    corridor = check_nonneg("corridor", corridor, "m")
    inset = corridor + check_nonneg("margin", margin, "m")
    box, st = _box(bounds, inset, start)
    clear = (
        4.0 * corridor
        if self_clearance is None
        else check_nonneg("self_clearance", self_clearance, "m")
    )
    return length, corridor, inset, box, st, clear


class _ArcCandidate:
    """A drawn arc before the bounds and clearance tests: the fields those tests read
    (``length``, ``bbox()``, ``point_at(u)``), computed as :meth:`ArcSegment.trusted_from_start`
    and :class:`ArcSegment` compute them, bit for bit, without the segment's arrays. Most
    drawn arcs are rejected; :func:`random_track` builds the :class:`ArcSegment` of an
    accepted one (``tests/paths/test_random_tracks.py`` compares the two)."""

    __slots__ = ("_a0", "_a1", "_cx", "_cy", "_ends", "_radius", "_sig", "length")

    def __init__(self, x: float, y: float, heading: float, radius: float, sweep: float) -> None:
        sig = 1.0 if sweep > 0 else -1.0
        cx = x - sig * radius * math.sin(heading)
        cy = y + sig * radius * math.cos(heading)
        a0 = heading - sig * 0.5 * math.pi
        a1 = a0 + sweep
        self._cx, self._cy, self._radius, self._sig = cx, cy, radius, sig
        self._a0, self._a1 = a0, a1
        self.length = radius * abs(sweep)
        self._ends = (
            cx + radius * math.cos(a0),
            cy + radius * math.sin(a0),
            cx + radius * math.cos(a1),
            cy + radius * math.sin(a1),
        )

    def bbox(self) -> tuple[float, float, float, float]:
        """:meth:`ArcSegment.bbox`."""
        cx, cy, radius = self._cx, self._cy, self._radius
        a0, a1 = sorted((self._a0, self._a1))
        sx, sy, ex, ey = self._ends
        xs, ys = [sx, ex], [sy, ey]
        k = math.ceil(a0 / (0.5 * math.pi))
        while k * 0.5 * math.pi <= a1:
            a = k * 0.5 * math.pi
            xs.append(cx + radius * math.cos(a))
            ys.append(cy + radius * math.sin(a))
            k += 1
        return min(xs), min(ys), max(xs), max(ys)

    def point_at(self, u: np.ndarray) -> np.ndarray:
        """:meth:`ArcSegment.point_at` at arc lengths ``u >= 0`` (M,) [m]: the same float
        operations (IEEE addition and multiplication commute), in place."""
        a = np.minimum(u, self.length)  # the clip into [0, length] of u >= 0
        a *= self._sig
        a /= self._radius
        a += self._a0
        return _columns(np.cos(a), np.sin(a), self._radius, self._cx, self._cy)


class _LineCandidate:
    """A drawn line before the bounds and clearance tests: the fields those tests read
    (``length``, ``tx``, ``ty``, ``bbox()``, and the start for :func:`_line_points`), as
    :class:`LineSegment` computes them, bit for bit, without its checks and arrays; a line
    that :class:`LineSegment` would refuse is refused with its error.
    :meth:`segment` builds the :class:`LineSegment` of an accepted one."""

    __slots__ = ("_x0", "_x1", "_y0", "_y1", "length", "tx", "ty")

    def __init__(self, x0: float, y0: float, x1: float, y1: float) -> None:
        length = math.hypot(x1 - x0, y1 - y0)
        if not (length >= MIN_SEGMENT_LENGTH and math.isfinite(length)):
            LineSegment((x0, y0), (x1, y1))  # raises LineSegment's ValueError
        self._x0, self._y0, self._x1, self._y1 = x0, y0, x1, y1
        self.length = length
        self.tx, self.ty = (x1 - x0) / length, (y1 - y0) / length

    def bbox(self) -> tuple[float, float, float, float]:
        """:meth:`LineSegment.bbox`."""
        x0, y0, x1, y1 = self._x0, self._y0, self._x1, self._y1
        return min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)

    def segment(self) -> LineSegment:
        return LineSegment((self._x0, self._y0), (self._x1, self._y1))


def _columns(c: np.ndarray, s: np.ndarray, scale: float, x0: float, y0: float) -> np.ndarray:
    """``(M, 2)``: the rows ``(x0 + scale * c, y0 + scale * s)`` [m] (``c``, ``s`` are
    overwritten)."""
    out = np.empty((c.shape[0], 2))
    c *= scale
    c += x0
    s *= scale
    s += y0
    out[:, 0] = c
    out[:, 1] = s
    return out


def _line_points(seg: LineSegment | _LineCandidate, u: np.ndarray) -> np.ndarray:
    """``seg.point_at(u)`` at arc lengths ``u >= 0`` (M,) [m], bit for bit."""
    v = np.minimum(u, seg.length)  # the clip into [0, length] of u >= 0
    out = np.empty((v.shape[0], 2))
    out[:, 0] = seg._x0 + v * seg.tx
    out[:, 1] = seg._y0 + v * seg.ty
    return out


def _inside(
    seg: Segment | _ArcCandidate | _LineCandidate, box: tuple[float, float, float, float]
) -> bool:
    x0, y0, x1, y1 = seg.bbox()
    return x0 >= box[0] and y0 >= box[1] and x1 <= box[2] and y1 <= box[3]


def _check_fits(
    what: str,
    length: float,
    bounds: Sequence[float],
    box: tuple[float, float, float, float],
    clear: float,
    apart: float,
) -> None:
    """Raise if a track of ``length`` [m] cannot fit in ``box`` when its points more than
    ``apart`` [m] apart along it must be ``clear`` [m] apart (module docstring)."""
    if clear <= 0.0:
        return
    w, h = box[2] - box[0], box[3] - box[1]
    most = 2.0 * w * h / (math.sqrt(3.0) * clear**2) + (w + h) / clear + 1.0
    if math.floor(length / apart) + 1 > most:
        raise ValueError(
            f"could not fit a {what} of length {length} m inside bounds {tuple(bounds)} with "
            f"self_clearance {clear} m: at most about {apart * math.floor(most):.4g} m fits "
            f"there (a packing bound); enlarge the bounds (the env's track.random_extent [m]), "
            f"shorten the track (track.random_length [m]) or lower self_clearance / corridor"
        )


def _give_up(what: str, length: float, bounds: Sequence[float]) -> ValueError:
    return ValueError(
        f"could not fit a {what} of length {length} m inside bounds "
        f"{tuple(bounds)}; enlarge the bounds, shorten the track or lower "
        f"self_clearance / corridor"
    )


def random_track(
    rng: np.random.Generator,
    *,
    min_turn_radius: float = 1.0,
    length: float = 20.0,
    bounds: Sequence[float] = (-10.0, -10.0, 10.0, 10.0),
    corridor: float = 0.5,
    margin: float = 0.0,
    self_clearance: float | None = None,
    start: Sequence[float] = (0.0, 0.0, 0.0),
    lead_in: float = 1.0,
    line_length: Sequence[float] = (0.5, 3.0),
    radius_factor: Sequence[float] = (1.0, 3.0),
    turn_deg: Sequence[float] = (30.0, 150.0),
    p_line: float = 0.35,
    max_tries: int | None = None,
) -> Path:
    """A smooth open track of ``length`` [m]: a straight ``lead_in`` [m] from ``start``, then
    random lines (``line_length`` [m]) and arcs (radius ``min_turn_radius * radius_factor``,
    turning ``turn_deg`` degrees either way). ``|curvature| <= 1 / min_turn_radius``."""
    rng = _check_rng(rng)
    r_min = check_positive("min_turn_radius", min_turn_radius, "m")
    length, corridor, inset, box, (x, y, h), clear = _frame(
        length, bounds, corridor, margin, self_clearance, start
    )
    lines = _range("line_length", line_length, "m")
    factors = _range("radius_factor", radius_factor, "-", low=1.0)
    turns = np.radians(_range("turn_deg", turn_deg, "deg"))
    if not 0.0 < turns[0] <= turns[1] <= 2.0 * math.pi:  # the arcs are built unchecked
        raise ValueError(f"turn_deg must satisfy 0 < min <= max <= 360 [deg], got {turn_deg!r}")
    gap = 0.5 * math.pi * clear  # arc length within which nearness is just local shape
    if max_tries is None:
        max_tries = max(5000, math.ceil(200 * length / max(lines[0], r_min * turns[0])))
    spacing = min(0.1, max(clear / 5.0, 0.02))
    longest = max(lead_in, lines[1], r_min * factors[1] * turns[1])  # of one piece [m]
    _check_fits("smooth track", length, bounds, box, clear, max(gap, longest) + 2.0 * spacing)

    segs: list[Segment] = []
    states: list[tuple[float, float, float, float, int]] = []
    samples = [np.empty((0, 2))]
    sample_s = [np.empty(0)]
    joined: list[Any] = [None, None]  # samples and sample_s concatenated (None: stale)
    total, fails, tries, backtracks, best_total = 0.0, 0, 0, 0, 0.0
    centre = (0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]))
    half = (0.5 * (box[2] - box[0]), 0.5 * (box[3] - box[1]))

    def seg_samples(
        seg: Segment | _ArcCandidate | _LineCandidate,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The points every ``spacing`` along ``seg`` (its start excluded) and their local
        arc lengths: tested against the track so far, kept when ``seg`` is accepted."""
        m = max(1, math.ceil(seg.length / spacing))
        u = seg.length * np.arange(1, m + 1) / m
        if isinstance(seg, _LineCandidate):
            return _line_points(seg, u), u
        return seg.point_at(u), u

    def far_enough(pts: np.ndarray, s_new: np.ndarray) -> bool:
        if clear <= 0.0:
            return True
        if joined[0] is None:  # the samples changed since the last test: join them again
            joined[:] = np.concatenate(samples), np.concatenate(sample_s)
        old, s_old = joined
        return _nearest_far_sample(pts, s_new, old, s_old, gap) >= clear + spacing

    while total < length - 1e-9:
        tries += 1
        if tries > max_tries:
            raise _give_up("smooth track", length, bounds)
        remaining = length - total
        seg: Segment | _ArcCandidate | _LineCandidate
        if not segs:
            seg = _LineCandidate(
                x,
                y,
                x + min(lead_in, remaining) * math.cos(h),
                y + min(lead_in, remaining) * math.sin(h),
            )
        elif segs[-1].kind == "arc" and rng.random() < p_line:
            ell = min(rng.uniform(*lines), remaining)
            seg = _LineCandidate(x, y, x + ell * math.cos(h), y + ell * math.sin(h))
        else:
            radius = r_min * rng.uniform(*factors)
            # Near the edge of the box prefer turning towards its centre.
            to_c = math.atan2(centre[1] - y, centre[0] - x) - h
            p_left = 0.5
            if max(abs(x - centre[0]) / half[0], abs(y - centre[1]) / half[1]) > 0.6:
                p_left = 0.8 if math.sin(to_c) > 0 else 0.2
            turn = rng.uniform(*turns) * (1.0 if rng.random() < p_left else -1.0)
            turn = math.copysign(min(abs(turn), remaining / radius), turn)
            seg = _ArcCandidate(x, y, h, radius, turn)
        inside = _inside(seg, box)
        if inside:
            pts, u = seg_samples(seg)
        if inside and far_enough(pts, total + u):
            if isinstance(seg, _ArcCandidate):  # the segment itself only once accepted
                seg = ArcSegment.trusted_from_start(x, y, h, radius, turn)
            elif isinstance(seg, _LineCandidate):
                seg = seg.segment()
            states.append((x, y, h, total, len(samples)))
            segs.append(seg)
            x, y = (float(v) for v in seg.end)
            h = seg.end_heading
            samples.append(pts)
            sample_s.append(total + u)
            joined[0] = None
            total += seg.length
            fails = 0
            if total > best_total:
                best_total, backtracks = total, 0
            continue
        if not segs:
            raise ValueError(
                f"the lead-in line from start {tuple(start)} leaves the bounds "
                f"{tuple(bounds)} (corridor + margin {inset} m); move the start"
            )
        fails += 1
        if fails >= _BACKTRACK_AFTER and len(segs) > 1:
            # Unwind further the longer we stay stuck below the best length reached.
            backtracks += 1
            for _ in range(min(len(segs) - 1, 1 + backtracks // 4)):
                segs.pop()
                x, y, h, total, n_samples = states.pop()
            del samples[n_samples:], sample_s[n_samples:]
            joined[0] = None
            fails = 0
    return Path(segs, corridor=corridor, name="random")


def _segment_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distances [m] between segment ``a``-``b`` (2,) and segments ``p``-``q`` (K, 2)."""

    def point_seg(x: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
        d = s1 - s0
        t = np.clip(np.sum((x - s0) * d, axis=-1) / np.sum(d * d, axis=-1), 0.0, 1.0)
        return np.hypot(*(s0 + t[..., None] * d - x).T)

    dist = np.minimum.reduce(
        [point_seg(p, a, b), point_seg(q, a, b), point_seg(a[None], p, q), point_seg(b[None], p, q)]
    )

    def cross(o: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (
            v[..., 0] - o[..., 0]
        )

    hit = (np.sign(cross(a, b, p)) * np.sign(cross(a, b, q)) < 0) & (
        np.sign(cross(p, q, a[None])) * np.sign(cross(p, q, b[None])) < 0
    )
    return np.where(hit, 0.0, dist)


def random_polyline_track(
    rng: np.random.Generator,
    *,
    length: float = 20.0,
    bounds: Sequence[float] = (-10.0, -10.0, 10.0, 10.0),
    corridor: float = 0.5,
    margin: float = 0.0,
    self_clearance: float | None = None,
    start: Sequence[float] = (0.0, 0.0, 0.0),
    segment_length: Sequence[float] = (1.5, 4.0),
    turn_deg: Sequence[float] = (30.0, 120.0),
    max_tries: int | None = None,
) -> Path:
    """An open polyline of ``length`` [m] from ``start``: legs of ``segment_length`` [m]
    joined by sharp turns of ``turn_deg`` degrees either way (the first leg along the start
    heading; the last leg is lengthened rather than left shorter than the minimum)."""
    rng = _check_rng(rng)
    length, corridor, inset, box, (x, y, h), clear = _frame(
        length, bounds, corridor, margin, self_clearance, start
    )
    legs = _range("segment_length", segment_length, "m")
    if legs[0] <= 0.0:
        raise ValueError(f"segment_length must be > 0 [m], got {segment_length!r}")
    turns = np.radians(_range("turn_deg", turn_deg, "deg"))
    if not 0.0 < turns[0] <= turns[1] <= 2.0 * math.pi:  # the arcs are built unchecked
        raise ValueError(f"turn_deg must satisfy 0 < min <= max <= 360 [deg], got {turn_deg!r}")
    if max_tries is None:
        max_tries = max(5000, math.ceil(200 * length / legs[0]))
    # two points more than two of the longest legs apart along the track are on legs that are
    # not neighbours (the last leg may be up to legs[0] longer), which are checked exactly
    _check_fits("polyline track", length, bounds, box, clear, 2.0 * (legs[1] + legs[0]) + 1e-9)
    pts = [np.array([x, y])]
    headings = [h]
    leg_lengths: list[float] = []
    total, fails, tries, backtracks, best_total = 0.0, 0, 0, 0, 0.0
    while total < length - 1e-9:
        tries += 1
        if tries > max_tries:
            raise _give_up("polyline track", length, bounds)
        remaining = length - total
        ell = rng.uniform(*legs)
        if remaining - ell < legs[0]:
            ell = remaining
        head = headings[-1]
        if len(pts) > 1:
            head += rng.uniform(*turns) * (1.0 if rng.random() < 0.5 else -1.0)
        a = pts[-1]
        b = a + ell * np.array([math.cos(head), math.sin(head)])
        ok = box[0] <= b[0] <= box[2] and box[1] <= b[1] <= box[3]
        if ok and clear > 0.0 and len(pts) > 2:
            old = np.array(pts[:-1])  # legs 0 .. k-2 (not the previous one)
            ok = bool(_segment_distance(a, b, old[:-1], old[1:]).min() >= clear)
        if ok:
            pts.append(b)
            headings.append(head)
            leg_lengths.append(ell)
            total += ell
            fails = 0
            if total > best_total:
                best_total, backtracks = total, 0
            continue
        fails += 1
        if len(pts) == 1 and fails >= _BACKTRACK_AFTER:
            raise ValueError(
                f"the first leg from start {tuple(start)} cannot stay inside "
                f"bounds {tuple(bounds)} (corridor + margin {inset} m)"
            )
        if fails >= _BACKTRACK_AFTER and len(pts) > 2:
            backtracks += 1
            for _ in range(min(len(pts) - 2, 1 + backtracks // 4)):
                pts.pop()
                headings.pop()
                total -= leg_lengths.pop()
            fails = 0
    return polyline_path(np.array(pts), corridor=corridor, name="random_polyline")


@kernel
def _nearest_far_sample(pts, s_new, old, s_old, gap):  # pragma: no cover - compiled
    """Smallest distance [m] from the new points ``pts`` (m, 2) at arc lengths ``s_new`` to the
    earlier samples ``old`` (M, 2) at ``s_old`` that lie at least ``gap`` [m] of arc length
    behind both the point and the new segment's end (``inf`` when there are none): the
    self-clearance test of :func:`random_track`."""
    best = math.inf
    last = s_new[s_new.shape[0] - 1] - gap
    for j in range(old.shape[0]):
        if not s_old[j] < last:
            continue
        for i in range(pts.shape[0]):
            if s_new[i] - s_old[j] < gap:
                continue
            d = math.hypot(pts[i, 0] - old[j, 0], pts[i, 1] - old[j, 1])
            if d < best:
                best = d
    return best
