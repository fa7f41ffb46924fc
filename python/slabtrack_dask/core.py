"""Scopes, brackets and the k-section search: a line-by-line mirror of the Rust
`fmu-build/studies/src/search.rs`, `scope.rs` and `axes.rs`, so that both compute the very same
depths."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

CONTACT, PARTIAL, GAPPED = "contact", "partial", "gapped"
CONTACT_PARTIAL, PARTIAL_GAPPED = "contact|partial", "partial|gapped"
BOUNDARIES = (CONTACT_PARTIAL, PARTIAL_GAPPED)


def classify(contact_ratio_min: float, centre_touched: float) -> str:
    """Scope from the smallest zone contact ratio (static start included) and the share of
    the zone's central half touched at some step (docs/model.md, "Scopes")."""
    if contact_ratio_min >= 1.0:
        return CONTACT
    if centre_touched <= 0.0:
        return GAPPED
    return PARTIAL


def beyond(boundary: str, scope: str) -> bool:
    """Whether a case of `scope` lies on the deep side of `boundary`."""
    if boundary == CONTACT_PARTIAL:
        return scope != CONTACT
    if boundary == PARTIAL_GAPPED:
        return scope == GAPPED
    raise ValueError(f"unknown boundary {boundary!r}")


def parse_list(option: str, text: str) -> list[float]:
    """A comma-separated list of numbers, sorted, duplicates removed."""
    out = []
    for item in text.split(","):
        if not item.strip():
            continue
        try:
            v = float(item)
        except ValueError:
            raise ValueError(f"{option}: '{item.strip()}' is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{option}: '{item.strip()}' is not a finite number")
        out.append(v)
    if not out:
        raise ValueError(f"{option}: no value given")
    return sorted(set(out))


def depth_grid(text: str, points: int = 8, linear: bool = False) -> list[float]:
    """`LO..HI` with `points` depths (ends included, log-spaced unless `linear`) or a list."""
    if ".." not in text:
        return parse_list("--depth", text)
    a, b = text.split("..", 1)
    lo, hi = float(a), float(b)
    if not 0.0 <= lo < hi <= 0.3:
        raise ValueError(f"--depth {text}: need 0 <= LO < HI <= 0.3 m (settlement.depth)")
    if points < 2:
        raise ValueError(f"--points {points}: a depth range needs at least 2 points")
    if not linear and lo <= 0.0:
        raise ValueError(f"--depth {text}: log-spaced depths need LO > 0")
    n = points - 1
    out = []
    for i in range(points):
        if i == 0:
            out.append(lo)
        elif i == n:
            out.append(hi)
        elif linear:
            out.append(lo + (hi - lo) * i / n)
        else:
            out.append(lo * (hi / lo) ** (i / n))
    return out


@dataclass(frozen=True)
class Bracket:
    """Where a boundary lies on the grid: `kind` is between, below_grid, above_grid or
    unknown; `lo`/`hi` the bracketing depths (m) where known."""

    kind: str
    lo: Optional[float] = None
    hi: Optional[float] = None


def bracket(
    depths: Sequence[float], scopes: Sequence[Optional[str]], boundary: str
) -> tuple[Bracket, bool]:
    """Bracket of `boundary` on a grid (ascending depths, `None` for failed runs) and whether
    the grid was monotone for it."""
    ok = [(d, beyond(boundary, s)) for d, s in zip(depths, scopes) if s is not None]
    if not ok:
        return Bracket("unknown"), True
    monotone = all(b or not a for (_, a), (_, b) in zip(ok, ok[1:]))
    if boundary == CONTACT_PARTIAL:
        at = next((i for i, (_, x) in enumerate(ok) if x), None)
    else:
        short = [i for i, (_, x) in enumerate(ok) if not x]
        if not short:
            at = 0
        elif short[-1] + 1 < len(ok):
            at = short[-1] + 1
        else:
            at = None
    if at is None:
        return Bracket("above_grid", lo=ok[-1][0]), monotone
    if at == 0:
        return Bracket("below_grid", hi=ok[0][0]), monotone
    return Bracket("between", lo=ok[at - 1][0], hi=ok[at][0]), monotone


def section_points(lo: float, hi: float, k: int) -> list[float]:
    """The k interior points cutting [lo, hi] into k + 1 equal parts in ln H."""
    if k == 1:
        return [math.sqrt(lo * hi)]
    ratio = hi / lo
    return [lo * ratio ** (i / (k + 1)) for i in range(1, k + 1)]


def rounds_needed(lo: float, hi: float, resolution: float, k: int) -> int:
    """Rounds of k-section that bring hi/lo down to at most 1 + resolution."""
    target = math.log1p(resolution)
    width = math.log(hi / lo)
    n = 0
    while width > target and n < 200:
        width /= k + 1
        n += 1
    return n


@dataclass
class Located:
    """The final bracket of a search."""

    lo: float
    hi: float
    rounds: int = 0
    evaluations: int = 0
    retries: int = 0
    monotone: bool = True
    status: str = "found"

    @property
    def depth(self) -> float:
        return math.sqrt(self.lo * self.hi)

    @property
    def resolution(self) -> float:
        return self.hi / self.lo - 1.0


RETRY_SHIFTS = (0.25, -0.25)


class Search:
    """A k-section search driven from outside (one batch of depths at a time), so that a
    scheduler can run the rounds of many searches at once. A failed depth is retried a quarter
    of a section deeper, then shallower, as in the Rust `locate`."""

    def __init__(self, lo: float, hi: float, resolution: float, k: int):
        self.out = Located(lo, hi)
        self.resolution = resolution
        self.k = k
        self._round = None  # [points, flags, step, next retry index, failed indices]

    def done(self) -> bool:
        return self._round is None and (
            self.out.status != "found" or not (self.out.hi / self.out.lo > 1.0 + self.resolution)
        )

    def points(self) -> list[float]:
        """The next depths to run: a round's k depths or the retries of its failed ones."""
        if self._round is None:
            return section_points(self.out.lo, self.out.hi, self.k)
        pts, _, step, r, failed = self._round
        return [pts[i] * step ** RETRY_SHIFTS[r] for i in failed]

    def feed(self, points: Sequence[float], flags: Sequence[Optional[bool]]) -> None:
        out = self.out
        if self._round is None:
            out.rounds += 1
            step = (out.hi / out.lo) ** (1 / (self.k + 1))
            self._round = [list(points), list(flags), step, 0, []]
        else:
            pts, fl, _, r, failed = self._round
            for i, p, f in zip(failed, points, flags):
                if f is not None:
                    pts[i], fl[i] = p, f
            out.retries += len(points)
            self._round[3] = r + 1
        out.evaluations += len(points)
        pts, fl, _, r, _ = self._round
        failed = [i for i in range(self.k) if fl[i] is None]
        if failed and r < len(RETRY_SHIFTS):
            self._round[4] = failed
            return
        self._round = None
        points, flags = pts, fl
        if failed:
            out.status = "failed"
            return
        if any(a and not b for a, b in zip(flags, flags[1:])):
            out.monotone = False
        first = next((i for i, f in enumerate(flags) if f), None)
        if first is None:
            out.lo = points[-1]
        elif first == 0:
            out.hi = points[0]
        else:
            out.lo, out.hi = points[first - 1], points[first]


def locate(
    lo: float,
    hi: float,
    resolution: float,
    k: int,
    is_beyond: Callable[[Sequence[float]], Sequence[Optional[bool]]],
) -> Located:
    """Narrows [lo, hi] by rounds of k-section until hi/lo <= 1 + resolution."""
    s = Search(lo, hi, resolution, k)
    while not s.done():
        p = s.points()
        s.feed(p, list(is_beyond(p)))
    return s.out
