"""Conflicts of the multi-foraging robots: when they begin and end, the EI cycles they
close, and the rows of the event log.

A robot is in conflict while another robot ahead of it (within 90 degrees of its heading)
is closer than the conflict distance, as in the foraging simulator
(:mod:`lctgames.sim.foraging`).  The rows (:class:`Events`) become an
:class:`lctgames.events.EventLog` in :meth:`lctgames.sim.multiforage.MultiForageResult.event_log`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.sim.multiforage.world import Setup

__all__ = ["Events", "Conflicts"]


class Events:
    """Conflict rows collected as array chunks (concatenated once, at the end)."""

    KEYS = (
        "team",
        "trial",
        "phase",
        "robot",
        "start",
        "resolved",
        "behaviour",
        "opponent",
        "opponent_behaviour",
        "state",
    )

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {k: [] for k in self.KEYS}

    def add(self, **cols: ArrayLike) -> None:
        for k in self.KEYS:
            self.parts[k].append(np.asarray(cols[k]))

    def columns(self) -> dict:
        """The rows as columns, sorted by team, phase, trial, robot and start."""
        out = {}
        for k, parts in self.parts.items():
            a = np.concatenate(parts) if parts else np.zeros(0)
            out[k] = a.astype(float) if k in ("start", "resolved") else a.astype(np.int64)
        order = np.lexsort((out["start"], out["robot"], out["trial"], out["phase"], out["team"]))
        return {k: v[order] for k, v in out.items()}


class Conflicts:
    """Conflicts in progress and the EI cycle of every robot (cycles do not span trials).

    A robot is in conflict while another robot ahead of it (within 90 degrees of its
    heading) is closer than the conflict distance (:mod:`lctgames.sim.foraging`'s rule).
    When its next conflict begins, its previous cycle closes with
    ``EI = (I^a + w C) / (I^a + I^p)`` (docs/pipeline.md; this world has no costs, C = 0).
    """

    def __init__(self, shape, events: Events | None, trial: int, phase: int):
        self.events, self.trial, self.phase = events, trial, phase
        self.on = np.zeros(shape, dtype=bool)
        self.start = np.zeros(shape)
        self.opp = np.zeros(shape, dtype=np.int64)
        self.opp_beh = np.zeros(shape, dtype=np.int64)
        self.beh = np.zeros(shape, dtype=np.int64)
        self.state = np.zeros(shape, dtype=np.int64)
        self.has_prev = np.zeros(shape, dtype=bool)
        self.prev_start = np.zeros(shape)
        self.prev_end = np.zeros(shape)

    def close(self, mask, t_end: float) -> None:
        ti, ri = np.nonzero(mask)
        if not len(ti):
            return
        if self.events is not None:
            self.events.add(
                team=ti,
                trial=np.full(len(ti), self.trial),
                phase=np.full(len(ti), self.phase),
                robot=ri,
                start=self.start[ti, ri],
                resolved=np.full(len(ti), t_end),
                behaviour=self.beh[ti, ri],
                opponent=self.opp[ti, ri],
                opponent_behaviour=self.opp_beh[ti, ri],
                state=self.state[ti, ri],
            )
        self.on[ti, ri] = False
        self.has_prev[ti, ri] = True
        self.prev_start[ti, ri] = self.start[ti, ri]
        self.prev_end[ti, ri] = t_end

    def step(self, su: Setup, now, d2, dx, dy, ux, uy, act, s) -> np.ndarray:
        """End and begin conflicts at time ``now``; returns the EI of each closed cycle
        (NaN where none closed)."""
        ahead = dx * ux[:, :, None] + dy * uy[:, :, None] < 0
        dcf = np.where(ahead, d2, np.inf)
        jmin = np.argmin(dcf, axis=2)
        dmin = np.sqrt(np.take_along_axis(dcf, jmin[:, :, None], axis=2)[:, :, 0])
        thr = su.conflict_thr
        self.close(self.on & (dmin >= thr) & (self.start < now), now)
        new = su.active & ~self.on & (dmin < thr)
        closed_ei = np.full(su.shape, np.nan)
        if new.any():
            ti, ri = np.nonzero(new)
            hp = self.has_prev[ti, ri]
            ta = self.prev_end[ti, ri] - self.prev_start[ti, ri]
            cycle = now - self.prev_start[ti, ri]
            closed_ei[ti[hp], ri[hp]] = ta[hp] / np.maximum(cycle[hp], 1e-12)
            opp = jmin[ti, ri]
            self.on[ti, ri] = True
            self.start[ti, ri] = now
            self.opp[ti, ri] = opp
            self.opp_beh[ti, ri] = act[ti, opp]
            self.beh[ti, ri] = act[ti, ri]
            self.state[ti, ri] = s[ti, ri]
        return closed_ei
