"""The drive's half of DCARC, sans-IO: the master↔drive contract of the horizon split.

Theory of operation. DCARC's model compensation u_a = −φ_dᵀθ̂ (eq. 20) depends only on θ̂ and
the desired trajectory, so the master computes it ahead. Each command carries a horizon of
``Element``s, one per SYNC: y_d, ẏ_d, u_a, h, the bound of eq. (38) from ‖φ_d‖, and g (below).
The drive closes the feedback itself, on its own position at SYNC n (``HorizonLaw.step``):

    e = y − y_d,  p = ė + k₁e                                (12), ė by the position difference
    u[n] = sat(u_a[n] + u_s(p[n])),  u_s = −k_s′(p, h)·p      (20), (38)

The arithmetic of p and u_s is these functions (``error_terms``, ``robust_u``), and the
master's own law calls the same ones, so a lockstep run gives the same u to the digit
whichever side adds u_a and u_s.

The θ̂ of an element's u_a was adapted on the samples before the command's ``ack``: the
samples since reach the master a round trip later, two exchanges or more. Eq. (31) is
velocity-free, so θ̂ follows e itself (θ̂ ∋ Γφ_d·e) and a late θ̂ is a late feedback of e, worth
2 % of L2[e] with an exchange every 2nd SYNC and 20 % every 10th, on a sans-IO rig. So each
element also carries g = φ_dᵀΓφ_d over the θ̂ free of their bounds (eq. 29 holds the others),
and the drive adds what eq. (31) gives for the samples the θ̂ lacks, to first order in the
change of φ_d over them, up to ``UNSEEN_MAX`` samples (``HorizonLaw._unseen``):

    u_a[n] = u_a − g·(e_n − e_{a−1} + k₁T Σ_{j=a..n} (e_{j−1} + e_j)/2),  a = max(ack, n − 15)

The drive holds no θ̂ and adapts nothing: the master's θ̂ replaces the sum at the next command.
g = 0 (a law that does not adapt) adds nothing.

A late or lost command costs nothing while the horizon lasts: the drive goes on with the
elements it holds. When SYNC n has no element, the horizon is exhausted: the drive tracks a
deceleration of its own from the last (y_d, ẏ_d) to rest (``stop_decel_m_s2``, harder where the
stroke's end is near, never beyond ``a_max_m_s2``), with u_a = 0, holds the rest position for
``SETTLE_SAMPLES``, then latches ``exhausted`` and applies u = 0 until ``reset``: the fault
COMMAND_HORIZON_EXHAUSTED. Elements that arrive once the stop has begun are refused: only the
master's fault reset (``reset``) takes the drive back to its horizon.

H: ``HORIZON_MIN`` = 250 samples, 100 ms at 2.5 kHz. It must cover the longest silence of the
master that should not stop the axis: the 2–9 ms scheduling stalls of ordinary hosts, the
host stalls of up to 43 ms seen on a 2-core machine with a recorder and a monitor beside the
daemon and twin, and the 71 ms silence of a daemon on a 2-core machine running two real-time
axes, two twins and a command flood (a 20 ms horizon lost the axis there, and so did 50 ms).
It stays below the drive's ring (1 s), so a master back from a silence the horizon covered
gets every sample of it. A master gone for good is stopped by the drive at the end of the
horizon. A full horizon is 10 kB; the master sends one so that the drive's is never more than
16 SYNCs old (and after a new trajectory) and otherwise the SYNCs up to its next command and 8
more (``HorizonLaw.load`` keeps what lies beyond them), so the drive holds at least 234 SYNCs
(94 ms) ahead.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple

from arcdrive.protocol.messages.horizon import DriveHorizon, HorizonElement, HorizonGains
from arcdrive.protocol.settings import setting

HORIZON_MIN = 250              # elements per command: 100 ms at T_s = 0.4 ms (see above)
SETTLE_SAMPLES = 50            # samples held at rest after an exhausted horizon's stop
UNSEEN_MAX = 16                # samples: the most the drive adapts ahead of the master's θ̂


@dataclass(frozen=True, slots=True)
class RobustGains:
    """Gains of eq. (38) with the paper's values (Sec. 5.3)."""

    k_p1: float = setting(20.0, "k_p1 of eq. (38), V/(m/s)")
    k_p2: float = setting(30.0, "k_p2 of eq. (38), V/(m/s)")
    epsilon: float = setting(10.0, "eps', V*(m/s): the attenuation level of eq. (25)")
    p0_m_s: float = setting(0.02, "p_0 of eq. (38): the nonlinear gain c acts beyond it")
    c: float = setting(2e5, "V/(m/s)^3, applied only while |p| > p_0")
    delta_d_v: float = setting(0.1, "delta_d of eq. (9): the bound on |d - d_n|")
    ks_max: float = setting(40.0, "V/(m/s): the cap on k_s' (ks_prime)")


def h_bound(theta_range_norm: float, phi_norm: float, delta_d_v: float) -> float:
    """h = ||theta_M|| ||phi_d|| + delta_d, the smallest h allowed after eq. (25)."""
    return theta_range_norm * phi_norm + delta_d_v


def ks_prime(p_mps: float, h: float, g: RobustGains) -> float:
    """k_s' = max{k_p1 + h^2/(4 eps'), k_p2 + c (|p| - p0)^2}, c = 0 while |p| <= p0 (eq. 38),
    capped at ``ks_max``.

    The cap is ours: a drive computes u from the position of an earlier SYNC, one cycle
    before in the synchronous semantics and two when an answer came late
    (``protocol.can.cyclic``, ``loop.axis.MAX_DELAY_CYCLES``). For the sampled loop of the
    paper's stage (M = 0.06, k1 = 400, T_s = 0.4 ms) the spectral radius at k_s' = 40 is 0.84
    with one cycle of delay and 0.96 with two; at 60 it is 0.88 and 1.02 (unstable), and the
    loop is stable only up to 96 and 54 respectively (255 without delay). The quadratic branch
    passes 40 at |p| = 0.027 m/s, after a loop pause for instance, and without the cap would
    make its own error grow (seen on this machine: 3.5 mm excursions, u at its limit).
    ``tests/core/test_robust_margin.py`` computes these radii. The split drive computes u on
    the SYNC's own position, without that delay, and needs no cap below 255: after an impact
    of 0.1 m/s mid-sinusoid, a cap of 100-400 gives max |e| 64 µm against 105 µm at 40, both
    back under 1 µm, where the plain loop at 100 still rings at 69-88 µm a second later
    (``tests/service/test_split_loop.py``). The default stays 40, one set of gains for every
    exchange."""
    excess = abs(p_mps) - g.p0_m_s
    nonlinear = g.k_p2 + (g.c * excess * excess if excess > 0.0 else 0.0)
    return min(max(g.k_p1 + h * h / (4.0 * g.epsilon), nonlinear), g.ks_max)


def error_terms(y_m: float, y_prev_m: float, dt_s: float, y_d_m: float, v_d_mps: float,
                k1_per_s: float) -> tuple[float, float]:
    """(e, p) of eq. (12), ė as the position difference over ``dt_s`` (service/law/PAPER.md item 9)."""
    e = y_m - y_d_m
    e_dot = (y_m - y_prev_m) / dt_s - v_d_mps
    return e, e_dot + k1_per_s * e


def robust_u(p_mps: float, h: float, g: RobustGains) -> float:
    """u_s = −k_s′ p (eq. 38)."""
    return -ks_prime(p_mps, h, g) * p_mps


def saturate(u_v: float, limit_v: float) -> float:
    return math.copysign(limit_v, u_v) if abs(u_v) > limit_v else u_v


def stop_decel_m_s2(y_d_m: float, v_mps: float, stroke_min_m: float, stroke_max_m: float,
                    decel_m_s2: float, a_max_m_s2: float) -> float:
    """The deceleration that stops (y_d, v): ``decel_m_s2``, or harder where that would carry
    y_d past the stroke, v²/(2·room), up to ``a_max_m_s2``."""
    if v_mps == 0.0:
        return decel_m_s2
    room_m = stroke_max_m - y_d_m if v_mps > 0.0 else y_d_m - stroke_min_m
    needed = v_mps * v_mps / (2.0 * room_m) if room_m > 0.0 else math.inf
    return min(max(decel_m_s2, needed), max(decel_m_s2, a_max_m_s2))


class HorizonFrame(NamedTuple):
    """A DriveHorizon as the master's hot path makes it: the message without its elements
    (``head``) and the elements as the wire's flat rows, y_d, ẏ_d, u_a, h, g per SYNC
    (``codec.encode_frame`` writes the bytes ``codec.encode`` writes for the whole message).
    ``keep_from``: the elements from this one on differ from what the master sent before for
    their SYNCs only by an older θ̂, so a link short of bandwidth may leave out those it sent
    before (``can.fd``); 0: none may be left out (a new reference: a trajectory, a restart of one)."""

    head: DriveHorizon
    flat: list[float]
    keep_from: int = 0

    @property
    def seq(self) -> int:
        return self.head.seq

    def elements(self) -> list["Element"]:
        f = self.flat
        w = len(Element._fields)
        return list(map(Element, *(f[k::w] for k in range(w))))

    def message(self) -> DriveHorizon:
        """The whole message, elements and all."""
        return dataclasses.replace(self.head, elements=tuple(
            HorizonElement(*e) for e in self.elements()))


class Element(NamedTuple):
    """What the drive needs for one SYNC."""

    y_d_m: float
    v_d_mps: float
    u_a_v: float               # −φ_dᵀθ̂, eq. (20)
    h_v: float                 # the bound of eq. (38)
    g_v_per_m: float = 0.0     # φ_dᵀΓφ_d: u_a's first-order move with e through eq. (31)


@dataclass(frozen=True, slots=True)
class FeedbackParams:
    """The feedback law's parameters, sent when they change."""

    k1_per_s: float = 400.0
    robust: RobustGains = field(default_factory=RobustGains)
    u_limit_v: float = 10.0
    period_s: float = 0.4e-3
    stroke_min_m: float = -0.19
    stroke_max_m: float = 0.19
    stop_decel_m_s2: float = 5.0
    a_max_m_s2: float = 50.0


def gains_of(p: FeedbackParams) -> HorizonGains:
    """The wire form of ``p`` (every DriveHorizon carries it)."""
    g = p.robust
    return HorizonGains(float(p.k1_per_s), float(g.k_p1), float(g.k_p2), float(g.epsilon),
                        float(g.p0_m_s), float(g.c), float(g.ks_max), float(p.u_limit_v),
                        float(p.period_s), float(p.stroke_min_m), float(p.stroke_max_m),
                        float(p.stop_decel_m_s2), float(p.a_max_m_s2))


@functools.lru_cache(maxsize=16)
def params_of(g: HorizonGains) -> FeedbackParams:
    """``gains_of``'s inverse; δ_d stays the paper's (it reaches the drive inside h)."""
    return FeedbackParams(g.k1_per_s, RobustGains(g.k_p1, g.k_p2, g.epsilon, g.p0_m_s, g.c,
                                                  ks_max=g.ks_max),
                          g.u_limit_v, g.period_s, g.stroke_min_m, g.stroke_max_m,
                          g.stop_decel_m_s2, g.a_max_m_s2)


class LawStep(NamedTuple):
    """One SYNC as the drive saw it: what the master's adaptation and recording need."""

    sync: int
    y_m: float
    y_d_m: float
    e_m: float
    p_mps: float
    u_v: float
    stopping: bool             # the horizon ran out: a stop of the drive's own


class _Stop(NamedTuple):
    sync: int
    y0_m: float
    v0_mps: float
    a_m_s2: float              # signed: against v0


class HorizonLaw:
    """The drive side: ``load`` a command's elements, ``step`` once per SYNC."""

    def __init__(self, params: FeedbackParams) -> None:
        self.params = params
        self.discontinuous = 0                 # commands refused: a trajectory's jump
        self.overtaken = 0                     # commands refused: not newer than one loaded
        self._clear()

    def _clear(self) -> None:
        self._first = 0                        # SYNC of _elements[0]
        self._loaded: int | None = None        # first SYNC of the newest command loaded
        self._start = 0                        # its trajectory's first SYNC (0: the master's hold)
        self._elements: list[Element] = []
        self._y_prev: float | None = None
        self._sync_prev: int | None = None
        self._last: Element | None = None      # the element of the previous step
        self._stop: _Stop | None = None
        self._rest_samples = 0
        self.exhausted = False                 # latched: COMMAND_HORIZON_EXHAUSTED
        self._ack = 0                          # the newest command's: u_a's θ̂ holds samples < it
        self._errors: deque[tuple[int, float]] = deque(maxlen=UNSEEN_MAX)  # (SYNC, e) of the last steps

    @property
    def stopping(self) -> bool:
        return self._stop is not None

    @property
    def start(self) -> int:
        """The start (``DriveHorizon.start``) of the trajectory in the elements held: what
        the drive's answer says it runs (0: the master's own hold, or nothing loaded)."""
        return self._start

    def load(self, first_sync: int, elements: tuple[Element, ...] | list[Element],
             params: FeedbackParams | None = None, start: int = 0, ack: int = 0) -> bool:
        """A command's horizon from ``first_sync`` on; it replaces what the drive held for
        the SYNCs it carries (newer θ̂) and keeps what the drive held beyond them (a short
        command refreshes the near SYNCs only); elements for SYNCs already stepped are
        skipped. False, and nothing changed, for a command not newer than the newest loaded (a
        duplicate, or one overtaken by its successor), once the drive's own stop has begun, or
        for a trajectory (``start``, its first SYNC) other than the one held that began at a
        SYNC the drive has run already: its y_d would jump there (``discontinuous``).
        ``ack``: the command's; the θ̂ of its u_a was adapted on every sample before it."""
        if self._stop is not None:
            return False
        if self._loaded is not None and first_sync <= self._loaded:
            self.overtaken += 1
            return False
        now = self._first if self._elements else first_sync
        skip = max(now - first_sync, 0)            # arrived late: its first SYNCs are past
        if start and start != self._start and self._sync_prev is not None \
                and start <= self._sync_prev:  # a trajectory that began at a SYNC the drive
            self.discontinuous += 1            # ran with other elements: y_d would jump; its
            return False                       # master hears it and starts it again, later
        self._start = start
        self._loaded = first_sync
        self._ack = max(self._ack, ack)
        if params is not None:
            self.params = params
        elements = list(elements)[skip:]
        keep = first_sync + skip - self._first
        if self._elements and 0 <= keep <= len(self._elements):
            self._elements[keep:keep + len(elements)] = elements
        else:
            self._first, self._elements = first_sync + skip, elements
        return True

    def remaining(self, sync: int) -> int:
        """Elements held for ``sync`` and after."""
        return max(self._first + len(self._elements) - max(sync, self._first), 0)

    def reset(self) -> None:
        """The master's fault reset: the stop and its fault end; the next command loads."""
        self._clear()

    def idle(self, sync: int) -> None:
        """SYNC ``sync`` of a drive without force (disabled, faulted): the feedback history,
        the own stop and its fault end, as with ``reset``, but the horizon the master streams
        meanwhile is kept (the elements of past SYNCs dropped), so the SYNCs right after an
        enable are covered as far ahead as any others, not by one short command only."""
        elements, first, loaded, start = self._elements, self._first, self._loaded, self._start
        ack = self._ack
        self._clear()
        if loaded is not None:
            drop = min(max(sync - first, 0), len(elements))
            self._elements, self._first, self._loaded = elements[drop:], first + drop, loaded
            self._start, self._ack = start, ack

    def step(self, sync: int, y_m: float) -> LawStep:
        prm = self.params
        if self._sync_prev is not None and sync <= self._sync_prev:
            raise ValueError(f"SYNC {sync} is not after SYNC {self._sync_prev}")
        dt_s = prm.period_s if self._sync_prev is None else (sync - self._sync_prev) * prm.period_s
        y_prev = y_m if self._y_prev is None else self._y_prev
        self._y_prev, self._sync_prev = y_m, sync
        if sync > self._first:                 # the elements of past SYNCs are done with
            drop = min(sync - self._first, len(self._elements))
            del self._elements[:drop]
            self._first += drop
        i = sync - self._first
        el = self._elements[i] if self._stop is None and 0 <= i < len(self._elements) else None
        if el is None:
            el = self._stopping_element(sync)
        self._last = el
        e, p = error_terms(y_m, y_prev, dt_s, el.y_d_m, el.v_d_mps, prm.k1_per_s)
        u_a = el.u_a_v - el.g_v_per_m * self._unseen(sync, e) if el.g_v_per_m else el.u_a_v
        self._errors.append((sync, e))
        u = 0.0 if self.exhausted else saturate(u_a + robust_u(p, el.h_v, prm.robust),
                                                 prm.u_limit_v)
        return LawStep(sync, y_m, el.y_d_m, e, p, u, self._stop is not None)

    def _unseen(self, sync: int, e: float) -> float:
        """What eq. (31) adds to θ̂ along Γφ_d over the samples the master's θ̂ lacks (SYNC
        ``ack`` to this one, at most ``UNSEEN_MAX``), per unit of Γφ_d: with φ_d taken as
        this SYNC's over those few samples, the update of each, k₁T(e_{j−1} + e_j)/2 +
        e_j − e_{j−1}, sums to e − e_{first−1} + k₁T Σ (e_{j−1} + e_j)/2. So u_a goes on
        with the newest θ̂ the master would have, to first order, a round trip before it has
        it (its projection, eq. 29, is in g: the θ̂ at a bound are left out of it)."""
        first = max(self._ack, sync - UNSEEN_MAX + 1)
        seen = [x for j, x in self._errors if j >= first - 1]
        if not seen:
            return 0.0
        seen.append(e)
        pairs = sum(seen) - 0.5 * (seen[0] + e)
        return e - seen[0] + self.params.k1_per_s * self.params.period_s * pairs

    def _stopping_element(self, sync: int) -> Element:
        """The drive's own deceleration to rest from the last element it tracked."""
        prm = self.params
        if self._stop is None:
            last = self._last or Element(self._y_prev or 0.0, 0.0, 0.0, prm.robust.delta_d_v)
            a = stop_decel_m_s2(last.y_d_m, last.v_d_mps, prm.stroke_min_m, prm.stroke_max_m,
                                prm.stop_decel_m_s2, prm.a_max_m_s2)
            # from the last element's SYNC: the first SYNC without one is a sample into the
            # deceleration, not a repeat of the last y_d (a step of v·T in e)
            self._stop = _Stop(sync - 1, last.y_d_m, last.v_d_mps,
                               -math.copysign(a, last.v_d_mps))
        s = self._stop
        h = self._last.h_v if self._last is not None else prm.robust.delta_d_v
        t = (sync - s.sync) * prm.period_s
        t_rest = -s.v0_mps / s.a_m_s2 if s.v0_mps != 0.0 else 0.0
        if t < t_rest:
            return Element(s.y0_m + s.v0_mps * t + 0.5 * s.a_m_s2 * t * t,
                           s.v0_mps + s.a_m_s2 * t, 0.0, h)
        self._rest_samples += 1
        if self._rest_samples > SETTLE_SAMPLES:
            self.exhausted = True
        return Element(s.y0_m + 0.5 * s.v0_mps * t_rest, 0.0, 0.0, h)
