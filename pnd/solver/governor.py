"""Threads that adapt: while a simulation runs, use numba's threads only while they pay.

A parallel region ends when its slowest thread ends.  With another busy process on the machine the
OS parks one of pnd's threads for a whole time slice, and every region of every tick waits for it:
on the 2-core machine the 15k SPH box ran 2.3x slower at two threads than at one with one busy
process beside it, 26x with two.  No static rule (core count, load average) sees that reliably,
so :class:`ThreadGovernor` measures it: :meth:`Simulation.run <pnd.solver.simulation.Simulation.run>`
runs its ticks in chunks of about :attr:`ThreadGovernor.chunk_s` of wall time, timing each, and now
and then runs one short chunk at the other thread count (all of numba's threads, or one).  If that
is clearly faster (by :attr:`ThreadGovernor.margin`) in :attr:`ThreadGovernor.confirm` probes in a
row, it switches.  A probe that loses doubles the
wait before the next one (from :attr:`ThreadGovernor.first_wait_s` to :attr:`ThreadGovernor.max_wait_s`),
and stretches it further, so that the time it lost is at most :attr:`ThreadGovernor.overhead` of the
wait; so a loaded machine costs at most one short probe every few seconds.  On all threads, a chunk
much slower than the recent ones (load just arrived) probes at once.

The risks are not symmetric: one thread where two would pay costs at most the threads' speed-up
(1.5-1.8x on two cores), two threads beside busy processes cost up to 10x (the paper tube beside two,
2026-12-22).  So a run starts on one thread and probes all of them at once, and a probe's first tick
runs alone: if it took :attr:`ThreadGovernor.abort` times the current count's tick, the probe has lost
and stops there, instead of running its other ticks at the slow count.

Switching changes the speed, never a bit of the result: while the governor runs, the one-thread
chunks run the *threaded* loops on one thread (numba runs a parallel loop's iterations on the
threads it has), so the blocks of a Newton loop and the order of its sums are the ones the threaded
run has.  (A fixed ``threads=1``, like ``NUMBA_NUM_THREADS=1``, takes the serial loops instead:
slightly faster, equal up to the order of additions.)

``Simulation(threads=n)`` (or setting ``sim.threads``) fixes the count instead; ``"auto"`` is the
default.  The largest count tried is numba's current count, capped by the cores this process may
run on (``os.sched_getaffinity``).
"""
from __future__ import annotations

import os
import statistics
import time
from collections import deque
from typing import Callable


def usable_cores() -> int:
    """Cores this process may run on (affinity mask; ``os.cpu_count()`` where there is none)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - platforms without affinity
        return max(1, os.cpu_count() or 1)


class ThreadGovernor:
    """Chooses between ``n_max`` threads and one while ticks run (see the module docstring).

    Attributes
    ----------
    chunk_s : float
        Wall time of one timed chunk of ticks (s).
    first_wait_s, max_wait_s : float
        Wall time between probes of the other thread count (s): the first wait, and the most a
        run of lost probes stretches it to.
    margin : float
        The other count must take at most this fraction of the current one's time per tick.
    jump : float
        A chunk this many times slower per tick than the current count's recent median probes at once.
    confirm : int
        Probes in a row that must win before the count changes.
    abort : float
        A probe whose first tick takes this many times the current count's tick stops there (lost).
    overhead : float
        After a lost probe the wait is at least the time it lost over this fraction.
    min_ticks, min_probe_ticks : int
        The fewest ticks in a timed chunk and in a probe, for scenes whose ticks last longer than a chunk.
    """

    chunk_s = 0.02
    first_wait_s = 0.5
    max_wait_s = 8.0
    margin = 0.9
    jump = 1.5
    confirm = 2
    abort = 3.0
    overhead = 0.03
    min_ticks = 4
    min_probe_ticks = 3

    def __init__(self, n_max: int, clock: Callable[[], float] = time.perf_counter) -> None:
        self.clock = clock
        self.n_max = max(1, int(n_max))
        self.current = 1  # the safe count first (see the module docstring); the first chunk probes the others
        self.recent: dict[int, deque] = {self.n_max: deque(maxlen=5), 1: deque(maxlen=5)}
        self.wait_s = self.first_wait_s
        self.next_probe = 0.0  # probe on the first chunk after the first measurement
        self.switches = 0
        self.probes = 0
        self.wins = 0

    def _other(self) -> int:
        return 1 if self.current != 1 else self.n_max

    def _median(self, n: int) -> float | None:
        r = self.recent[n]
        return statistics.median(r) if r else None

    def run(self, ticks: Callable[[int], int], n: int, set_threads: Callable[[int], None],
            stopped: Callable[[], bool] = lambda: False) -> int:
        """Run ``n`` ticks through ``ticks(m) -> done``, choosing the thread count before each chunk
        with ``set_threads``, until ``n`` are done or ``stopped()``; returns the ticks done."""
        done = 0
        while done < n:
            now = self.clock()
            cur = self._median(self.current)
            probing = self.n_max > 1 and cur is not None and now >= self.next_probe
            mode = self._other() if probing else self.current
            est = self._median(mode) or cur
            budget = self.chunk_s / 2 if probing else self.chunk_s
            least = self.min_probe_ticks if probing else self.min_ticks  # one tick alone says little:
            # neighbour rebuilds and neuron ticks make single ticks of heavy scenes differ by 2-3x
            m = 1 if est is None else min(n - done, max(least, int(budget / max(est, 1e-9))))
            set_threads(mode)
            t0 = self.clock()
            if probing and m > 1:  # its first tick alone: a probe that has clearly lost stops there
                k = ticks(1)
                if k == 1 and not stopped() and self.clock() - t0 < self.abort * cur:
                    k += ticks(m - 1)
                else:
                    m = k
            else:
                k = ticks(m)
            spent = self.clock() - t0
            per = spent / max(k, 1)
            done += k
            if k < m or stopped():
                break
            if probing:
                self.probes += 1
                self.recent[mode].append(per)
                if per < self.margin * cur:
                    self.wins += 1
                    if self.wins >= self.confirm:  # a parked thread makes single chunks lucky: confirm
                        self.current = mode
                        self.switches += 1
                        self.wins = 0
                        self.wait_s = self.first_wait_s
                        self.next_probe = self.clock() + self.wait_s
                    # else: probe again at once
                else:
                    self.wins = 0
                    lost = max(0.0, spent - k * cur)
                    self.wait_s = min(max(2 * self.wait_s, lost / self.overhead), self.max_wait_s)
                    self.next_probe = self.clock() + self.wait_s
            else:
                # a slower chunk on all threads: load may have arrived, look at one thread now.  On one
                # thread a slower chunk says nothing useful (more threads would only be slower still),
                # and a scene whose ticks differ (neighbour rebuilds, neuron ticks) would probe in vain
                if self.current == self.n_max > 1 and cur is not None and per > self.jump * cur:
                    self.next_probe = 0.0
                    self.wait_s = self.first_wait_s
                    self.recent[mode].clear()
                self.recent[mode].append(per)
        return done

    def __repr__(self) -> str:
        med = {n: (f"{m * 1e6:.0f} us" if (m := self._median(n)) is not None else "-") for n in self.recent}
        return (f"ThreadGovernor(threads {self.current} of {self.n_max}, per tick {med}, "
                f"{self.probes} probes, {self.switches} switches)")


__all__ = ["ThreadGovernor", "usable_cores"]
