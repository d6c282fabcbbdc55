"""Gust and buffeting series on the integrator's half-step grid, a pure function of the seed.

The series lives on the grid j * h/2 (h the RK4 step): the RK4 stages of step n sit at
half-steps 2n, 2n + 1 (both midpoint stages) and 2n + 2, so every stage sees the series
at its own time and no value is interpolated or held. Half-step j of an experiment's
turbulence draws its normal variate from a counter-based generator (splitmix64 of the
seed and j - j_origin; Box-Muller, one pair per two half-steps), and the filters below
run forward from the origin, started a warm-up before it so they are stationary there.
The value at a half-step is thus fixed by the seed, the origin and the schedule; the
block size, the machine load and the real-time factor cannot change it. One function,
:func:`gust_value`, draws every value: the simulator's RK4 kernel calls it inside its
loop (:meth:`GustGenerator.prepare`), :meth:`GustGenerator.block` for everything else.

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
from typing import Any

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
#: numba option for kernels that allocate no arrays: no reference counting of the arrays
#: they pass to the functions they call. In the RK4 kernel it cost 30 % of a smooth run
#: (40 000 tau: 91 ms of CPU with it, 65 ms without).
NO_REFCOUNT: dict[str, Any] = {"_nrt": False}
#: A design as :func:`gust_value` takes it (its first eleven arguments).
Kernel = tuple[Any, ...]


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
def _normal(key, c, fresh, pending):  # pragma: no cover - compiled
    """(unit normal of index ``c``, the sine to keep for ``c + 1``): index c is half c % 2
    of the pair c // 2; ``pending`` is that sine when ``c - 1`` was drawn (not ``fresh``)."""
    if c % 2 == 0:
        return _pair(key, np.uint64(c // 2))
    if fresh:
        return _pair(key, np.uint64(c // 2))[1], pending
    return pending, pending


@njit(cache=True, inline="always")
def gust_value(kind, a, b, m, gain, iu, cb, sb, ib, key_u, key_b, state, c, fresh, pu, pb
               ):  # pragma: no cover - compiled
    """(I_u xi, I_b b, pu, pb) at counter index ``c``, advancing the filters in ``state``.

    The first eleven arguments are a design's :attr:`_Design.kernel`; ``state`` holds the
    section outputs [0, MAXK), their inputs [MAXK, 2 MAXK) and the buffeting value
    [2 MAXK]. Indices come in order: ``fresh`` for the first of a run, and ``pu``, ``pb``
    are the sines the previous call returned (the second halves of its Box-Muller pairs).
    Inlined where it is called: a call passing arrays costs more than the draw.
    """
    vu = 0.0
    if kind != NONE:
        x, pu = _normal(key_u, c, fresh, pu)
        if kind == VON_KARMAN:
            for s in range(m):
                y = a[s] * state[s] + x - b[s] * state[MAXK + s]
                state[MAXK + s] = x
                state[s] = y
                x = y
            vu = iu * gain * x
        else:
            vu = iu * x
    vb = 0.0
    if ib != 0.0:
        x, pb = _normal(key_b, c, fresh, pb)
        v = cb * state[2 * MAXK] + sb * x
        state[2 * MAXK] = v
        vb = ib * v
    return vu, vb, pu, pb


@njit(cache=True, **NO_REFCOUNT)
def fill(fu, fb, i0, g, state):  # pragma: no cover - compiled
    """Fill ``fu`` (I_u xi) and ``fb`` (I_b b) for the indices i0, i0 + 1, ... in order."""
    kind, a, b, m, gain, iu, cb, sb, ib, key_u, key_b = g
    pu = pb = 0.0
    for j in range(fu.shape[0]):
        fu[j], fb[j], pu, pb = gust_value(kind, a, b, m, gain, iu, cb, sb, ib, key_u, key_b,
                                          state, i0 + j, j == 0, pu, pb)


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

    @property
    def kernel(self) -> Kernel:
        """The design as :func:`gust_value` takes it (its first eleven arguments)."""
        return (self.kind, self.a, self.b, self.m, self.gain, self.iu, self.cb, self.sb,
                self.ib, self.key_u, self.key_b)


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
    return _Design(kind, a, b, m, float(gain), float(cb), float(sb), math.ceil(warm), key_u,
                   key_b, float(spec.intensity), float(ib))


#: The kernel of no gusts and no buffeting (smooth wind).
NO_GUST = _Design(NONE, np.zeros(MAXK), np.zeros(MAXK), 0, 0.0, 0.0, 0.0, 0,
                  np.uint64(0), np.uint64(0), 0.0, 0.0).kernel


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
        fill(fu, fb, i0, d.kernel, self._state)

    def _produce(self, ja: int, jb: int, fu: np.ndarray, fb: np.ndarray, *,
                 defer: bool = False) -> tuple[int, _Design, int] | None:
        """Values at ja .. jb - 1 into fu, fb (length jb - ja), advancing the filters.

        With ``defer`` the last piece, if gusty, is only made ready: its values are left to
        the caller, and (local start, design, counter index) is returned.
        """
        pieces = self._pieces(ja, jb)
        tail = None
        for start, end, seg in pieces:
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
            if defer and end == jb:
                tail = (lo, d, _OFFSET + start - origin)
            else:
                self._run(d, fu[lo:hi], fb[lo:hi], _OFFSET + start - origin)
            self._next = end
        return tail

    def _first(self, seg: GustSegment) -> GustSegment:
        """The segment ``seg``'s experiment starts with (at its origin)."""
        for s in self._segments:
            if s.spec == seg.spec and s.origin == seg.origin:
                return s
        return seg

    def _active(self, j: int) -> GustSegment | None:
        return self._pieces(j, j + 1)[0][2]

    @property
    def state(self) -> np.ndarray:
        """The filter state :func:`gust_value` advances (in place) for :meth:`prepare`."""
        return self._state

    def prepare(self, segments: tuple[GustSegment, ...], j0: int, n: int
                ) -> tuple[np.ndarray, np.ndarray, int, Kernel, int]:
        """Half-steps j0 .. j0 + n, made ready for the caller to finish: ``(fu, fb, lead,
        kernel, counter)``.

        ``fu[:lead]``, ``fb[:lead]`` hold their values; the rest are :func:`gust_value` of
        ``kernel`` on :attr:`state` at counters ``counter``, ``counter + 1``, ... (written
        into fu, fb by :func:`fill`, or by the integrator as it goes, so the values are
        drawn while the integration runs). Then call :meth:`complete`.
        """
        self._segments = segments
        fu = np.empty(n + 1)
        fb = np.empty(n + 1)
        last, self._last = self._last, None
        if (last is not None and self._next == j0 + 1 and last[0] == j0
                and last[1] == self._active(j0)):
            fu[0], fb[0] = last[2], last[3]
            off, tail = 1, self._produce(j0 + 1, j0 + n + 1, fu[1:], fb[1:], defer=True)
        else:
            off, tail = 0, self._produce(j0, j0 + n + 1, fu, fb, defer=True)
        if tail is None:
            return fu, fb, n + 1, NO_GUST, 0
        lo, design, counter = tail
        return fu, fb, off + lo, design.kernel, counter

    def complete(self, j0: int, fu: np.ndarray, fb: np.ndarray, *, done: bool = True) -> None:
        """After :meth:`prepare` (j0, n): every value is in fu, fb (``done``), or not (an
        integration that stopped early): then the next block recomputes from the origin."""
        if not done:
            self._ident = None
            return
        end = j0 + fu.shape[0] - 1
        self._last = (end, self._active(end), float(fu[-1]), float(fb[-1]))

    def block(self, segments: tuple[GustSegment, ...], j0: int, n: int
              ) -> tuple[np.ndarray, np.ndarray]:
        """(I_u xi, I_b b) at half-steps j0 .. j0 + n (n + 1 values each)."""
        fu, fb, lead, kernel, counter = self.prepare(segments, j0, n)
        fill(fu[lead:], fb[lead:], counter, kernel, self._state)
        self.complete(j0, fu, fb)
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
