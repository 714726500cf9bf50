"""Team and aligned (difference) EI rewards for the simulators' EI learner.

Selfish EI learning (thesis Algorithm 1) rewards robot ``i`` with ``−EI_i`` of its
conflict cycle.  The team measure of a conflict is the pair's total (docs/pipeline.md
§6, :mod:`lctgames.team`).  This module turns the cycles an
:class:`~lctgames.sim.ei_learner.EILearner` closes into the rewards

* **team** (selectors ``ei-team``, ``msl1-team``, ...): ``r_i = −(EI_i + EI_j)``;
* **aligned** (``aei``, ``msl1-aei``, ...): ``r_i = −(EI_i + EI_j) + b_i``, with a
  counterfactual baseline ``b_i`` that does not depend on ``i``'s own choice,

where ``j`` is the opponent of ``i``'s conflict (the agent the simulator names: the
robot ahead in foraging, the blocking agent in the maze) and the cycles are paired as
follows.

The pair of a conflict
----------------------
Agent ``i``'s conflict at time ``t`` begins its cycle ``n_i`` (its ``n``-th conflict).
The **partner cycle** is the opponent's cycle that is open at ``t``: the one begun at
``j``'s latest conflict at or before ``t`` (conflicts beginning in the same call count,
so in a mutual conflict, where both agents start at once against each other, it is the
cycle ``j`` begins in that very conflict; when ``j`` is on task it is the cycle whose
passive part ``j`` is living).  The opponent's **announced method** ``b`` is the method
of ``j``'s conflict if ``j`` is coordinating at ``t`` (between its ``conflict`` and
``resolved`` calls; the event log's ``opponent_method``), else "none" (index ``M``).
With no opponent (``-1``) the pair is ``i`` alone: its partner term is 0.

Oracle and estimated partner terms
----------------------------------
``partner="oracle"``: ``EI_j`` is the opponent's actual EI of the partner cycle.  The
simulator knows both robots' intervals, so this is exact, but the partner cycle closes
only at ``j``'s next conflict: ``i``'s update waits until it has, for at most
``patience`` further cycles of ``i`` tracked in the same bookkeeping cell (default 4; a
cell is the agent for SSL and MSL2, the agent and state for MSL1, whose cycles are
long), so at most about ``patience`` updates per cell wait.  A partner EI still unknown
then, or a partner without a cycle (``j`` had no conflict yet), is replaced by the
estimate below; such updates are counted as ``imputed`` in :meth:`PairRewards.stats`
(measured on the maze, 10 agents: 0.3% of the SSL updates, 7% of the MSL1 ones; with
``patience=1`` 0.7% and 19%).  Updates left waiting when the run ends are
never applied (as the last cycle of Algorithm 1, which ends with no next conflict).

``partner="estimated"``: only what ``i`` observes — its own EI and the announced method.
For identical robots the opponent playing ``b`` against ``i``'s ``a`` is in the cell
``(b, a)`` that ``i`` itself experiences when it plays ``b`` against ``a`` (the symmetric
game ``B = Aᵀ`` of docs/pipeline.md §3), so the estimate is ``i``'s running mean of its own EI
in cell ``(own b, opponent a)``; against a non-coordinating opponent, or for a cell ``i``
has not yet seen, ``i``'s mean EI over all its cycles; with no history, ``EI_i`` itself.
No waiting.  The estimate is biased where the symmetry fails (heterogeneous robots,
cells whose EI depends on more than the two methods, learning opponents whose mix
changes the world) and smooth where the oracle is noisy; :meth:`PairRewards.stats`
compares the two on every oracle update whose partner EI was known.

Counterfactual baseline
-----------------------
As :class:`lctgames.team.Baseline` (Wolpert & Tumer's difference reward
``D_i = G(z) − G(z with i's action replaced)``): the pair total expected with ``i``'s
method replaced by a fixed mix ``w`` (``"mix"``: uniform, aristocrat utility), a default
method (``"default:M"``: wonderful life utility), or the mix of methods ``i``'s opponents
announced so far (``"population"``), given the opponent's announced method ``b``:
``b_i = Σ_k w_k T̂_i[k, b]``, ``T̂_i[k, b]`` the running mean of the pair totals
``EI_i + EI_j`` that ``i`` received in cell ``(k, b)`` (a cell with no data: ``i``'s mean
pair total over all cells; with no history, 0).  It depends on the opponent's method and
on ``i``'s history, never on ``i``'s current choice, so in expectation it shifts every
column of the team game by a constant and the aligned reward has the team reward's best
responses (:func:`lctgames.team.aligned_game`).  No simulator observes the
counterfactual (that would need a re-run with another method), so the baseline is always
estimated, in the oracle version too: "oracle" refers to the partner term.

All estimates are those at the start of the call that applies the updates (updates
applied together do not see each other), and every table is pooled over the observed
states (MSL1/MSL2 learn ``Q[s, a]``; the cell ``(a, b)`` tables have no state).

References
----------
Wolpert, D. H. & Tumer, K. (2002), "Optimal payoff functions for members of
collectives", Advances in Complex Systems 4:265-279.  Kaminka, G. A. & Douchan, Y.
(2025), "Heterogeneous foraging swarms can be better", Frontiers in Robotics and AI
11:1426282 (aligned EI; their exact formula is not public, see :mod:`lctgames.team`).
Thesis Algorithm 1 (the cycles and their EI).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.team import Baseline

__all__ = ["PARTNERS", "TEAM_REWARDS", "TeamReward", "PairRewards"]

#: How the opponent's EI enters the reward.
PARTNERS = ("oracle", "estimated")
#: Reward kinds of :class:`TeamReward` (``lctgames.team.REWARD_KINDS`` minus ``local``).
TEAM_REWARDS = ("team", "aligned")

_REC = ("agent", "cell", "cyc", "row", "act", "ei", "partner", "pcyc", "b", "deadline", "late")


@dataclass(frozen=True)
class TeamReward:
    """Which team reward an EI learner uses (a frozen spec; see the module notes).

    Parameters
    ----------
    kind : {"team", "aligned"}
    partner : {"oracle", "estimated"}
    baseline : Baseline or str, optional
        For "aligned" (default: the uniform mix), as :meth:`lctgames.team.Baseline.parse`.
    patience : int >= 0
        Oracle only: for how many more of its own cycles (of the same bookkeeping cell:
        the same state for MSL1) an update waits for the partner's EI before the
        estimate replaces it (0: no waiting).
    """

    kind: str = "aligned"
    partner: str = "oracle"
    baseline: Baseline | str | None = None
    patience: int = 4

    def __post_init__(self):
        if self.kind not in TEAM_REWARDS:
            raise LctInputError(
                f"team reward must be one of {', '.join(TEAM_REWARDS)}, got {self.kind!r}"
            )
        if self.partner not in PARTNERS:
            raise LctInputError(
                f"partner term must be one of {', '.join(PARTNERS)}, got {self.partner!r}"
            )
        if self.kind == "team" and self.baseline is not None:
            raise LctInputError("a baseline only applies to the aligned reward, not team")
        if self.kind == "aligned":
            object.__setattr__(self, "baseline", Baseline.parse(self.baseline))
        p = self.patience
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 0:
            raise LctInputError(f"patience must be an integer >= 0, got {p!r}")

    def _aligned_baseline(self) -> Baseline | None:
        """The parsed baseline: a Baseline for the aligned kind (``__post_init__`` parses
        it), None for the team kind."""
        return self.baseline if isinstance(self.baseline, Baseline) else None

    def weights(
        self, labels: Sequence[str], key: Callable[[str], Hashable] | None = None
    ) -> np.ndarray | None:
        """The baseline's weights over ``labels`` (None: the population baseline, or no
        baseline).  A default method is matched with ``key`` (the domain's method key)."""
        b = self._aligned_baseline()
        if b is None or not b.static:
            return None
        if b.kind == "default" and b.method is not None and key is not None:
            want = key(b.method)
            for i, lab in enumerate(labels):
                if key(lab) == want:
                    return np.eye(len(labels))[i]
        return b.weights(tuple(labels))

    def suffix(self) -> str:
        """Label suffix for a baseline other than the uniform mix (``[default:wait]``)."""
        b = self._aligned_baseline()
        if b is None or (b.kind == "mix" and b.mix is None):
            return ""
        return f"[{b}]"


class PairRewards:
    """Mutable team-reward bookkeeping of one batch of agents (see the module notes).

    Parameters
    ----------
    spec : TeamReward
    n_agents, n_cells, n_methods : int
        Flat agents, bookkeeping cells of the learner (``agents * slots``), methods.
    weights : ndarray or None
        Fixed baseline weights over the methods (:meth:`TeamReward.weights`); None for
        the population baseline or the team reward.
    """

    def __init__(
        self,
        spec: TeamReward,
        n_agents: int,
        n_cells: int,
        n_methods: int,
        weights: ArrayLike | None,
    ) -> None:
        self.spec = spec
        self.aligned = spec.kind == "aligned"
        self.oracle = spec.partner == "oracle"
        self.M = M = int(n_methods)
        self.n = n = int(n_agents)
        self.w = None if weights is None else np.asarray(weights, dtype=float)
        self.n_conf = np.zeros(n, dtype=np.int64)
        self.n_closed = np.zeros(n_cells, dtype=np.int64)  # closed cycles per cell
        self.in_conf = np.zeros(n, dtype=bool)
        self.cur = np.zeros(n, dtype=np.int64)
        self.cyc = np.zeros(n_cells, dtype=np.int64)
        self.partner = np.full(n_cells, -1, dtype=np.int64)
        self.pcyc = np.full(n_cells, -1, dtype=np.int64)
        self.pm = np.full(n_cells, M, dtype=np.int64)
        # EI of each agent's cycles by cycle number: the oracle's record (None otherwise)
        self.hist = np.full((n, 16), np.nan) if self.oracle else None
        # per agent, cell (own method, announced opponent method or M = none)
        self.own_n = np.zeros((n, M, M + 1))
        self.own_sum = np.zeros((n, M, M + 1))
        self.pair_n = np.zeros((n, M, M + 1))
        self.pair_sum = np.zeros((n, M, M + 1))
        # per agent totals over all its cells (the fallbacks of the estimate and baseline)
        self.own_tot = np.zeros((n, 2))  # count, sum of own EI
        self.pair_tot = np.zeros((n, 2))  # count, sum of pair totals
        self.pending = {k: np.zeros(0, dtype=float if k == "ei" else np.int64) for k in _REC}
        self._stats = dict.fromkeys(
            ("rewards", "solo", "waited", "imputed", "n", "abs", "o", "e", "oo", "ee", "oe"), 0.0
        )

    # -- conflicts begin and end ----------------------------------------------------

    def begin(
        self,
        agents: np.ndarray,
        cells: np.ndarray,
        choice: np.ndarray,
        opponents: ArrayLike | None,
    ) -> None:
        """Conflicts of ``agents`` (tracked in ``cells``) begin with methods ``choice``
        against ``opponents`` (flat indices, -1 none; None: no opponents known)."""
        self.cyc[cells] = self.n_conf[agents]
        self.n_conf[agents] += 1
        self.in_conf[agents] = True
        self.cur[agents] = choice
        if self.hist is not None and self.n_conf[agents].max() > self.hist.shape[1]:
            grow = np.full((self.n, self.hist.shape[1]), np.nan)
            self.hist = np.concatenate([self.hist, grow], axis=1)
        if opponents is None:
            self.partner[cells], self.pcyc[cells], self.pm[cells] = -1, -1, self.M
            return
        opp = np.asarray(opponents, dtype=np.int64)
        has = opp >= 0
        j = np.where(has, opp, 0)
        self.partner[cells] = opp
        self.pcyc[cells] = np.where(has & (self.n_conf[j] > 0), self.n_conf[j] - 1, -1)
        self.pm[cells] = np.where(has & self.in_conf[j], self.cur[j], self.M)

    def check(self, agents: np.ndarray, opponents: ArrayLike | None) -> None:
        """Refuse opponents that are not flat agent indices (-1: none) or the agent itself
        (a simulator error: raised before any bookkeeping changes).

        Raises
        ------
        ValueError
        """
        if opponents is None:
            return
        opp = np.asarray(opponents)
        if opp.shape != np.shape(agents) or not np.issubdtype(opp.dtype, np.integer):
            raise ValueError("opponents must be integers, one per agent")
        if np.any((opp < -1) | (opp >= self.n)):
            raise ValueError(f"opponents must be -1 or flat agent indices 0..{self.n - 1}")
        if np.any(opp == agents):
            raise ValueError("an agent cannot be its own opponent")

    def end(self, agents: np.ndarray) -> None:
        """The conflicts of ``agents`` were resolved."""
        self.in_conf[agents] = False

    def opponent_methods(self, cells: np.ndarray) -> np.ndarray:
        """The announced opponent method of the cycles tracked in ``cells`` (``M``: none)."""
        return self.pm[cells]

    # -- cycles close ---------------------------------------------------------------

    def closed(
        self,
        cells: np.ndarray,
        agents: np.ndarray,
        rows: np.ndarray,
        acts: np.ndarray,
        ei: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cycles tracked in ``cells`` closed with EI ``ei``; their Q ``rows`` and
        actions ``acts``.  Returns ``(rows, acts, rewards)`` of the updates to apply now,
        in order (per agent, oldest cycle first); updates waiting for a partner's EI are
        kept for a later call."""
        self.n_closed[cells] += 1
        new = {
            "agent": agents,
            "cell": cells,
            "cyc": self.cyc[cells],
            "row": rows,
            "act": acts,
            "ei": ei,
            "partner": self.partner[cells],
            "pcyc": self.pcyc[cells],
            "b": self.pm[cells],
            "deadline": self.n_closed[cells] + self.spec.patience,
            "late": np.zeros(cells.shape, dtype=np.int64),
        }
        if self.hist is not None:
            self.hist[agents, new["cyc"]] = ei
        rec = {k: np.concatenate([self.pending[k], new[k]]) for k in _REC}
        return self._settle(rec, final=False)

    def flush(self, agents: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Apply the waiting updates of ``agents`` now (end of task), with the estimate
        where the partner's EI is still unknown."""
        mine = np.isin(self.pending["agent"], agents)
        rec = {k: v[mine] for k, v in self.pending.items()}
        self.pending = {k: v[~mine] for k, v in self.pending.items()}
        if not mine.any():
            return rec["row"], rec["act"], np.zeros(0)
        rows, acts, r = self._settle(rec, final=True, keep_rest=False)
        return rows, acts, r

    def _settle(self, rec, *, final: bool, keep_rest: bool = True):
        ag, b, j, pc = rec["agent"], rec["b"], rec["partner"], rec["pcyc"]
        solo = j < 0
        known = np.zeros(ag.shape, dtype=bool)
        oracle_v = np.zeros(ag.shape)
        if self.hist is not None:
            ok = ~solo & (pc >= 0)
            v = np.full(ag.shape, np.nan)
            v[ok] = self.hist[j[ok], pc[ok]]
            known = ok & ~np.isnan(v)
            oracle_v = np.where(known, v, 0.0)
            expired = (pc < 0) | (self.n_closed[rec["cell"]] >= rec["deadline"]) | final
            ready = solo | known | (~solo & expired)
        else:
            ready = np.ones(ag.shape, dtype=bool)
        if keep_rest:
            self.pending = {k: v[~ready] for k, v in rec.items()}
            self.pending["late"][:] = 1
        sel = np.flatnonzero(ready)
        if sel.size == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
        sel = sel[np.lexsort((rec["cyc"][sel], ag[sel]))]
        ag, b, a, e = ag[sel], b[sel], rec["act"][sel], rec["ei"][sel]
        solo, known, oracle_v = solo[sel], known[sel], oracle_v[sel]
        est = self._estimate(ag, a, b, e)
        partner_term = np.where(solo, 0.0, np.where(known, oracle_v, est) if self.oracle else est)
        total = e + partner_term
        r = -total
        if self.aligned:
            r = r + self._baseline(ag, b)
        self._record(ag, a, b, e, total)
        st = self._stats
        st["rewards"] += sel.size
        st["solo"] += int(solo.sum())
        if self.oracle:
            st["waited"] += int((known & (rec["late"][sel] > 0)).sum())
            st["imputed"] += int((~solo & ~known).sum())
            o, x = oracle_v[known], est[known]
            st["n"] += o.size
            st["abs"] += float(np.abs(o - x).sum())
            st["o"] += float(o.sum())
            st["e"] += float(x.sum())
            st["oo"] += float(o @ o)
            st["ee"] += float(x @ x)
            st["oe"] += float(o @ x)
        return rec["row"][sel], a, r

    def _estimate(self, ag, a, b, e) -> np.ndarray:
        """The opponent's EI as ``i`` can estimate it: its own mean EI in cell (b, a)."""
        n_all, s_all = self.own_tot[ag].T
        mean_all = np.where(n_all > 0, s_all / np.maximum(n_all, 1), e)
        coord = b < self.M
        bb = np.where(coord, b, 0)
        n_c = np.where(coord, self.own_n[ag, bb, a], 0.0)
        s_c = np.where(coord, self.own_sum[ag, bb, a], 0.0)
        return np.where(n_c > 0, s_c / np.maximum(n_c, 1), mean_all)

    def _baseline(self, ag, b) -> np.ndarray:
        """``b_i = Σ_k w_k T̂_i[k, b]`` (see the module notes)."""
        n_col = self.pair_n[ag, :, b]  # (k, M)
        s_col = self.pair_sum[ag, :, b]
        n_all, s_all = self.pair_tot[ag].T
        fill = np.where(n_all > 0, s_all / np.maximum(n_all, 1), 0.0)
        T = np.where(n_col > 0, s_col / np.maximum(n_col, 1), fill[:, None])
        if self.w is not None:
            w = np.broadcast_to(self.w, T.shape)
        else:  # population: the opponents' announced methods i has seen
            seen = self.own_n[ag, :, : self.M].sum(axis=1)
            tot = seen.sum(axis=1, keepdims=True)
            w = np.where(tot > 0, seen / np.maximum(tot, 1), 1.0 / self.M)
        return np.einsum("km,km->k", w, T)

    def _record(self, ag, a, b, e, total) -> None:
        idx = (ag, a, b)
        np.add.at(self.own_n, idx, 1.0)
        np.add.at(self.own_sum, idx, e)
        np.add.at(self.pair_n, idx, 1.0)
        np.add.at(self.pair_sum, idx, total)
        np.add.at(self.own_tot, ag, np.stack([np.ones_like(e), e], axis=1))
        np.add.at(self.pair_tot, ag, np.stack([np.ones_like(e), total], axis=1))

    # -- what happened --------------------------------------------------------------

    def stats(self) -> dict:
        """Counts of the updates and how the estimate compares with the oracle.

        Returns
        -------
        dict
            ``rewards`` (updates applied), ``solo`` (no opponent), ``waited`` (applied
            after waiting for the partner's EI), ``imputed`` (partner EI unknown: the
            estimate used), ``pending`` (still waiting); and over the oracle updates with
            a known partner EI: ``compared``, ``mean_abs_diff`` (mean |oracle − estimate|
            of the partner term), ``oracle_mean``, ``estimate_mean`` and ``correlation``
            (None when undefined).
        """
        st = self._stats
        n = st["n"]
        out: dict[str, int | float | str | None] = {
            k: int(st[k]) for k in ("rewards", "solo", "waited", "imputed")
        }
        out["pending"] = int(self.pending["agent"].size)
        out["partner"] = self.spec.partner
        out["compared"] = int(n)
        if n == 0:
            out.update(mean_abs_diff=None, oracle_mean=None, estimate_mean=None, correlation=None)
            return out
        mo, me = st["o"] / n, st["e"] / n
        vo, ve = st["oo"] / n - mo * mo, st["ee"] / n - me * me
        cov = st["oe"] / n - mo * me
        corr = float(cov / np.sqrt(vo * ve)) if vo > 1e-15 and ve > 1e-15 else None
        out.update(mean_abs_diff=st["abs"] / n, oracle_mean=mo, estimate_mean=me, correlation=corr)
        return out
