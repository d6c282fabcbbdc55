"""Gust and buffeting series on the integrator's half-step grid, a pure function of the seed.

The series lives on the grid j * h/2 (h the RK4 step): the RK4 stages of step n sit at
half-steps 2n, 2n + 1 (both midpoint stages) and 2n + 2, so every stage sees the series
at its own time and no value is interpolated or held. Half-step j of an experiment's
turbulence draws its normal variate from a counter-based generator (splitmix64 of the
seed and j - j_origin; Box-Muller, one pair per two half-steps), and the filters below
run forward from the origin, started a warm-up before it so they are stationary there.
The value at a half-step is thus fixed by the seed, the origin and the schedule; the
block size, the machine load and the real-time factor cannot change it.

von Karman: the rational fit of :mod:`seesaw_ros.wind.turbulence` (9 poles, 8 zeros in
omega*T_L) discretized pole by pole and zero by zero (matched z-transform), cut above
the poles faster than CUTOFF rad per half-step, and scaled to unit variance of the
discrete process (its spectrum integrated numerically). White: independent unit normals
per half-step. Buffeting: a first-order low-pass of white noise, exactly discretized.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from seesaw_ros.wind.schedule import GustSegment
from seesaw_ros.wind.turbulence import VK_POLES, VK_ZEROS, Turbulence

NONE, VON_KARMAN, WHITE = 0, 1, 2
#: Most filter sections (the fit's poles).
MAXK = len(VK_POLES)
#: Fastest pole kept, rad per half-step: above it the discrete sections no longer follow
#: the continuous ones, so the spectrum is followed up to about CUTOFF / (pi) of Nyquist.
CUTOFF = 1.0
#: Warm-up before the origin in units of the slowest time constant (e^-15 = 3e-7 left).
WARMUP = 15.0
#: Index offset so warm-up indices are non-negative (far beyond any warm-up).
_OFFSET = 1 << 40
_MASK = (1 << 64) - 1
_CHUNK = 1 << 16


def _mix_py(z: int) -> int:
    z &= _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


@njit(cache=True)
def _mix(z):  # pragma: no cover - compiled
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=True)
def _pair(key, k):  # pragma: no cover - compiled
    """Two unit normals fixed by (key, k): Box-Muller of two splitmix64 hashes."""
    two_k = np.uint64(2) * k
    h1 = _mix(key + two_k)
    h2 = _mix(key + two_k + np.uint64(1))
    u1 = (float(h1 >> np.uint64(11)) + 0.5) * 1.1102230246251565e-16
    u2 = float(h2 >> np.uint64(11)) * 1.1102230246251565e-16
    r = math.sqrt(-2.0 * math.log(u1))
    return r * math.cos(2.0 * math.pi * u2), r * math.sin(2.0 * math.pi * u2)


@njit(cache=True)
def _normals(key, i0, out):  # pragma: no cover - compiled
    """Unit normals of indices i0, i0 + 1, ...: index i is half of the pair i // 2."""
    n = out.shape[0]
    j = 0
    if i0 % 2 == 1 and n > 0:
        out[0] = _pair(key, np.uint64(i0 // 2))[1]
        j = 1
    while j + 1 < n:
        c, s = _pair(key, np.uint64((i0 + j) // 2))
        out[j] = c
        out[j + 1] = s
        j += 2
    if j < n:
        out[j] = _pair(key, np.uint64((i0 + j) // 2))[0]


@njit(cache=True)
def fill(fu, fb, i0, kind, a, b, m, gain, iu, cb, sb, ib, key_u, key_b, state
         ):  # pragma: no cover - compiled
    """Fill ``fu`` (I_u xi) and ``fb`` (I_b b) for the indices i0, i0 + 1, ... in order.

    ``state`` holds the section outputs [0, MAXK), their inputs [MAXK, 2 MAXK) and the
    buffeting value [2 MAXK], and is advanced in place.
    """
    n = fu.shape[0]
    nb = 2 * a.shape[0]
    if kind == NONE:
        fu[:] = 0.0
    else:
        _normals(key_u, i0, fu)
        if kind == VON_KARMAN:
            for j in range(n):
                x = fu[j]
                for s in range(m):
                    y = a[s] * state[s] + x - b[s] * state[MAXK + s]
                    state[MAXK + s] = x
                    state[s] = y
                    x = y
                fu[j] = iu * gain * x
        else:
            for j in range(n):
                fu[j] = iu * fu[j]
    if ib == 0.0:
        fb[:] = 0.0
    else:
        _normals(key_b, i0, fb)
        for j in range(n):
            v = cb * state[nb] + sb * fb[j]
            state[nb] = v
            fb[j] = ib * v


@dataclass(frozen=True)
class _Design:
    kind: int
    a: np.ndarray
    b: np.ndarray
    m: int
    gain: float
    cb: float
    sb: float
    warmup: int
    key_u: np.uint64
    key_b: np.uint64
    iu: float
    ib: float


def vk_sections(time_scale: float, half_step: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(a, b, gain) of the discrete von Karman filter: poles a, zeros b, unit-variance gain."""
    ds = half_step / time_scale
    poles = [p * ds for p in VK_POLES]
    m = max(1, sum(1 for p in poles if p <= CUTOFF))
    pa = np.array(poles[:m])
    zb = np.array([z * ds for z in VK_ZEROS[:m - 1]] + [math.inf])
    a = np.zeros(MAXK)
    b = np.zeros(MAXK)
    a[:m] = np.exp(-pa)
    b[:m] = np.exp(-zb)
    # Unit variance: (1/pi) * integral over (0, pi) of |H(e^{i theta})|^2, on a log grid
    # fine enough for the narrowest pole (1 - a ~ p*ds); below it |H|^2 is flat.
    one_a = -np.expm1(-pa)
    one_b = np.concatenate([-np.expm1(-zb[:-1]), [1.0]])
    lo = 1e-3 * float(one_a.min())
    theta = np.geomspace(lo, math.pi, 40001)
    s2 = 4.0 * np.sin(0.5 * theta) ** 2
    h2 = np.ones_like(theta)
    for k in range(m):
        h2 /= one_a[k] ** 2 + a[k] * s2
        if k < m - 1:
            h2 *= one_b[k] ** 2 + b[k] * s2
    h0 = float(np.prod(one_b[:m - 1] ** 2) / np.prod(one_a ** 2))
    lt = np.log(theta)
    y = h2 * theta
    var = (h0 * lo + float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(lt)))) / math.pi
    return a, b, 1.0 / math.sqrt(var)


@lru_cache(maxsize=256)
def _design(spec: Turbulence, time_scale: float, half_step: float) -> _Design:
    key_u = np.uint64(_mix_py(spec.seed << 1))
    key_b = np.uint64(_mix_py((spec.seed << 1) | 1))
    warm = 0.0
    a = b = np.zeros(MAXK)
    m, gain, kind = 0, 0.0, NONE
    if spec.intensity > 0.0:
        if spec.model == "white":
            kind, gain = WHITE, 1.0
        else:
            kind = VON_KARMAN
            a, b, gain = vk_sections(time_scale, half_step)
            m = int(np.count_nonzero(a))
            warm = WARMUP * time_scale / VK_POLES[0] / half_step
    cb = sb = ib = 0.0
    if spec.buffeting is not None and spec.buffeting.intensity > 0.0:
        wb = spec.buffeting.bandwidth * half_step
        cb, sb, ib = math.exp(-wb), math.sqrt(-math.expm1(-2.0 * wb)), spec.buffeting.intensity
        warm = max(warm, WARMUP / wb)
    return _Design(kind, a, b, m, gain, cb, sb, math.ceil(warm), key_u, key_b,
                   spec.intensity, ib)


def _index(t: float, half_step: float) -> int:
    """First half-step index at or after ``t``."""
    return math.ceil(t / half_step - 1e-9)


class GustGenerator:
    """The gust and buffeting series of a schedule's gust segments, block by block.

    :meth:`block` returns the values at half-steps j0 .. j0 + n; consecutive blocks
    continue the filters, any other request (a reset, a new schedule that changes the
    past) recomputes from the experiment's origin, so the values never depend on how
    the run was cut into blocks.
    """

    def __init__(self, half_step: float) -> None:
        self.half_step = half_step
        self._ident: tuple[Turbulence, int] | None = None
        self._state = np.zeros(2 * MAXK + 1)
        self._next = 0  # the index the state is ready to produce
        self._segments: tuple[GustSegment, ...] = ()

    def _pieces(self, ja: int, jb: int) -> list[tuple[int, int, GustSegment | None]]:
        """[start, end) index pieces of ``ja .. jb - 1`` with the segment active in each."""
        segs = self._segments
        out: list[tuple[int, int, GustSegment | None]] = []
        starts = [_index(s.t, self.half_step) for s in segs]
        j = ja
        while j < jb:
            i = max((k for k, s in enumerate(starts) if s <= j), default=-1)
            end = starts[i + 1] if i + 1 < len(starts) else jb
            end = min(jb, max(end, j + 1))
            out.append((j, end, segs[i] if i >= 0 else None))
            j = end
        return out

    def _start(self, seg: GustSegment, design: _Design) -> int:
        """Reset the filters for ``seg``'s experiment, warmed up; returns the origin index."""
        origin = _index(seg.origin, self.half_step)
        self._state[:] = 0.0
        self._ident = (seg.spec, origin) if seg.spec is not None else None
        n = design.warmup
        fu = np.empty(min(n, _CHUNK))
        fb = np.empty_like(fu)
        i = _OFFSET - n
        while n > 0:
            c = min(n, _CHUNK)
            self._run(design, fu[:c], fb[:c], i)
            i += c
            n -= c
        self._next = origin
        return origin

    def _run(self, d: _Design, fu: np.ndarray, fb: np.ndarray, i0: int) -> None:
        fill(fu, fb, i0, d.kind, d.a, d.b, d.m, d.gain, d.iu, d.cb, d.sb, d.ib, d.key_u,
             d.key_b, self._state)

    def _produce(self, ja: int, jb: int, fu: np.ndarray, fb: np.ndarray) -> None:
        """Values at ja .. jb - 1 into fu, fb (length jb - ja), advancing the filters."""
        for start, end, seg in self._pieces(ja, jb):
            lo, hi = start - ja, end - ja
            if seg is None or seg.spec is None:
                fu[lo:hi] = 0.0
                fb[lo:hi] = 0.0
                self._ident, self._next = None, end
                continue
            d = _design(seg.spec, seg.time_scale, self.half_step)
            origin = _index(seg.origin, self.half_step)
            if self._ident != (seg.spec, origin) or self._next > start:
                self._start(self._first(seg), _design(seg.spec, self._first(seg).time_scale,
                                                      self.half_step))
                if start > origin:
                    skip_u = np.empty(start - origin)
                    self._produce(origin, start, skip_u, np.empty_like(skip_u))
            elif self._next < start:
                skip_u = np.empty(start - self._next)
                self._produce(self._next, start, skip_u, np.empty_like(skip_u))
            self._run(d, fu[lo:hi], fb[lo:hi], _OFFSET + start - origin)
            self._next = end

    def _first(self, seg: GustSegment) -> GustSegment:
        """The segment ``seg``'s experiment starts with (at its origin)."""
        for s in self._segments:
            if s.spec == seg.spec and s.origin == seg.origin:
                return s
        return seg

    def _active(self, j: int) -> GustSegment | None:
        return self._pieces(j, j + 1)[0][2]

    def block(self, segments: tuple[GustSegment, ...], j0: int, n: int
              ) -> tuple[np.ndarray, np.ndarray]:
        """(I_u xi, I_b b) at half-steps j0 .. j0 + n (n + 1 values each)."""
        self._segments = segments
        fu = np.empty(n + 1)
        fb = np.empty(n + 1)
        last = self._last
        if (last is not None and self._next == j0 + 1 and last[0] == j0
                and last[1] == self._active(j0)):
            fu[0], fb[0] = last[2], last[3]
            self._produce(j0 + 1, j0 + n + 1, fu[1:], fb[1:])
        else:
            self._produce(j0, j0 + n + 1, fu, fb)
        self._last = (j0 + n, self._active(j0 + n), float(fu[-1]), float(fb[-1]))
        return fu, fb

    _last: tuple[int, GustSegment | None, float, float] | None = None


def unit_series(spec: Turbulence, n: int, *, half_step: float, time_scale: float | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """(xi, b) at half-steps 0 .. n - 1 of an experiment starting at 0, unit variance.

    For validation and offline use: the same numbers the simulator applies (divided by the
    intensities; zero where an intensity is 0).
    """
    ts = spec.scale_at(1.0) if time_scale is None else time_scale
    gen = GustGenerator(half_step)
    fu, fb = gen.block((GustSegment(0.0, spec, 0.0, ts),), 0, n - 1)
    xi = fu / spec.intensity if spec.intensity > 0 else fu
    ib = spec.buffeting.intensity if spec.buffeting is not None else 0.0
    return xi, (fb / ib if ib > 0 else fb)
