"""The master's half of the split exchange (``arcdrive.protocol.can.horizon``), sans-IO.

Each cycle n the master sends the horizon of SYNC n … n + H − 1. What an element needs of the
reference alone (y_d, ẏ_d, φ_d, h) is computed once, when its SYNC first enters the horizon
(``Dcarc.desired``), and kept in a ring indexed by SYNC; only u_a = −φ_dᵀθ̂ (eq. 20) is formed
again every cycle, for the whole horizon at once, with the newest θ̂, and with it g = φ_dᵀΓφ_d
over the θ̂ free of their bounds, with which the drive moves u_a on for the samples that θ̂
lacks (``HorizonLaw._unseen``). A new trajectory (a Move, a Stop) computes the horizon afresh
from the current SYNC.

The drive's samples come back in order and once each (``Reassembly``); each one is adapted
on (eq. 31 with the φ_d its element was made from, then eq. 29) and becomes a telemetry row of
measured values. A SYNC whose sample never came back is counted ``lost`` and has no row.
"""
from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from arcdrive.protocol.can.backfill import Reassembly
from arcdrive.protocol.can.horizon import HORIZON_MIN

KEPT = 4096         # SYNCs of reference kept: the horizon and the drive's ring (1 s), with room
NEAR = 8            # elements of a short command beyond the SYNCs to the next exchange,
                    # with the newest θ̂
FULL_EVERY = 16     # SYNCs: a full horizon at least this often (the drive holds >= 234 ahead)
FRESH_FULL = 4      # full horizons in a row after a new reference


class SplitMaster:
    def __init__(self, law, horizon: int = HORIZON_MIN, every: int = 1) -> None:
        """``every``: periods between two exchanges (the drive runs the SYNCs between)."""
        self.law, self.horizon, self.every = law, horizon, every
        self.near = every + NEAR
        self.adapt_from = 0                   # SYNCs before this were made by another law
        cfg = law.config
        width = len(cfg.all_theta0)
        self._gamma = np.array(getattr(cfg, "all_gamma", (0.0,) * width), dtype=float)
        self._lo, self._hi = np.array(cfg.all_min, dtype=float), np.array(cfg.all_max, dtype=float)
        self._phi = np.zeros((KEPT, width))
        self._y = np.zeros(KEPT)
        self._v = np.zeros(KEPT)
        self._h = np.zeros(KEPT)
        self._active = np.zeros(KEPT, dtype=bool)
        self._block = np.zeros((horizon, 5))
        self._start = self._next = 0          # SYNCs [max(start, next - KEPT), next) are held
        self._segment = None
        self._full_at: int | None = None      # the cycle of the last full horizon sent
        self._fresh_until = 0                 # full horizons until this cycle (new reference)
        self._sent_at: int | None = None      # the cycle of the last command
        self.keep_from = 0                    # of the last horizon made (``HorizonFrame``)
        self._renew = True                    # the next horizon's elements are all new
        self.reassembly: Reassembly = Reassembly()

    def start(self, n: int) -> None:
        """The loop closes at SYNC n: nothing held, nothing received yet."""
        self._start = self._next = n
        self._segment = None
        self.reassembly = Reassembly()

    def succeed(self, old: "SplitMaster", n: int) -> "SplitMaster":
        """This master in place of ``old`` (the law changed at SYNC n): the samples in flight
        keep their references and their order; only those from n on are adapted on."""
        self._y, self._v, self._h, self._active = old._y, old._v, old._h, old._active
        self._start, self._next, self.reassembly, self.adapt_from = old._start, n, old.reassembly, n
        return self

    @property
    def start_n(self) -> int:
        """The SYNC this exchange began at."""
        return self._start

    @property
    def ack(self) -> int:
        """What the next command acknowledges: every sample before this SYNC is in (0: none)."""
        last = self.reassembly.last
        return 0 if last is None else last + 1

    @property
    def sent_at(self) -> int | None:
        """The SYNC of the last command made."""
        return self._sent_at

    def holds(self, sync: int) -> bool:
        return max(self._start, self._next - KEPT) <= sync < self._next

    def reference(self, sync: int) -> tuple[float, float, list[float], bool]:
        """y_d, ẏ_d, φ_d and TRAJECTORY_ACTIVE of a SYNC the master sent."""
        i = sync % KEPT
        return float(self._y[i]), float(self._v[i]), self._phi[i].tolist(), bool(self._active[i])

    def _references(self, first: int, end: int, segment, period_s: float) -> None:
        """What the SYNCs [first, end) need of ``segment`` alone, into the ring, in one write
        per column (the segment sampled in SYNC order: its first sample may begin it)."""
        if end <= first:
            return
        sample, desired, active = segment.sample, self.law.desired, segment.active
        ys, vs, hs, phis, actives = [], [], [], [], []
        for sync in range(first, end):
            ref = sample(sync)
            phi, h = desired(ref._replace(t_s=sync * period_s))
            ys.append(ref.y_m)
            vs.append(ref.v_mps)
            hs.append(h)
            phis.append(phi)
            actives.append(active(sync))
        a = first % KEPT
        rows = slice(a, a + end - first) if a + end - first <= KEPT \
            else np.arange(first, end) % KEPT
        self._y[rows], self._v[rows], self._h[rows] = ys, vs, hs
        self._phi[rows], self._active[rows] = phis, actives

    def replan(self, segment, from_sync: int, n: int, period_s: float) -> None:
        """``segment``'s start moved: its references from ``from_sync`` on are made again (the
        rows of the SYNCs the drive ran meanwhile are judged against them), and the next
        horizons are full."""
        self._references(max(from_sync, n - KEPT + self.horizon), n, segment, period_s)
        self._segment, self._next, self._fresh_until = segment, n, n + FRESH_FULL * self.every
        self._renew = True

    def elements(self, n: int, segment, theta: Iterable[float],
                 period_s: float) -> tuple[list[float], float]:
        """The horizon of SYNC n on, with u_a and g from ``theta``, as the wire's flat rows
        (y_d, ẏ_d, u_a, h, g per SYNC), and the largest |u_a| (not finite when one is not).

        A full horizon (``horizon`` SYNCs) at the start, after a new reference, after a pause
        of the master, and so that one is at most ``FULL_EVERY`` SYNCs old; between them the
        SYNCs up to the next exchange and ``NEAR`` more, which the drive writes over its own
        (``HorizonLaw.load``), keeping what lies beyond: a fraction of the cost, and u_a of
        the SYNCs the drive is about to run always has the newest θ̂."""
        if segment is not self._segment or self._next < n:
            self._segment, self._next = segment, n     # a new reference: afresh from n,
            self._fresh_until = n + FRESH_FULL * self.every   # full for a few cycles
            self._renew = True
        fresh = n < self._fresh_until
        if self._next < n + self.horizon:
            self._references(self._next, n + self.horizon, segment, period_s)
            self._next = n + self.horizon
        full = (self._renew or fresh or self._full_at is None or self._sent_at is None
                or n - self._full_at > FULL_EVERY - self.every
                or not 0 < n - self._sent_at <= self.every)
        # a pause of the master changes no element it sent: only a new reference renews them
        self.keep_from, self._renew = (0 if self._renew else self.near), False
        if full:
            self._full_at = n
        self._sent_at = n
        count = self.horizon if full else self.near
        a = n % KEPT                          # the ring's rows, as a view unless they wrap
        rows = slice(a, a + count) if a + count <= KEPT else np.arange(n, n + count) % KEPT
        th = np.fromiter(theta, float, self._phi.shape[1])
        phi = self._phi[rows]
        u_a = -(phi @ th)
        free = self._gamma * ((th > self._lo) & (th < self._hi))   # eq. (29) holds the rest
        block = self._block[:count]
        block[:, 0], block[:, 1], block[:, 2], block[:, 3] = \
            self._y[rows], self._v[rows], u_a, self._h[rows]
        block[:, 4] = (phi * phi) @ free
        return block.ravel().tolist(), float(np.max(np.abs(u_a)))   # NaN propagates
