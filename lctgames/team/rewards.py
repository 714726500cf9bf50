"""Aligned (difference) rewards and the reward rules of population learning (see
:mod:`lctgames.team`).

:class:`Baseline` is the counterfactual of a difference reward and :func:`aligned_game`
its matrix game; :class:`RewardRule` (``local``, ``team``, ``aligned``) is what
:func:`lctgames.learning.matching.simulate` gives its learners, bound to a game as a
:class:`BoundRewardRule`.

References
----------
Wolpert, D. H. & Tumer, K. (2002), "Optimal payoff functions for members of
collectives", Advances in Complex Systems 4:265-279 (difference rewards, wonderful
life and aristocrat utilities).
Weibull, J. W. (1995), *Evolutionary Game Theory* (local shifts of payoffs).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lctgames.core.validation import mix_shares
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.team.optimum import team_game, team_matrix

REWARD_KINDS = ("local", "team", "aligned")
TEAM_SCOPES = ("pair", "population")


# ---------------------------------------------------------------------------------------
# Aligned (difference) rewards


@dataclass(frozen=True)
class Baseline:
    """The counterfactual of a difference reward: what replaces robot ``i``'s method.

    Parameters
    ----------
    kind : {"mix", "default", "population"}
        "default": a fixed default method (wonderful life utility); "mix": a fixed
        mixed strategy (aristocrat utility); "population": the current mix of the other
        robots in conflict (population simulations only).
    method : str, optional
        The default method's label ("default").
    mix : tuple of float, optional
        The mixed strategy ("mix"; None means uniform).
    """

    kind: str = "mix"
    method: str | None = None
    mix: tuple | None = None

    def __post_init__(self):
        if self.kind not in ("mix", "default", "population"):
            raise LctInputError(
                f"baseline must be 'mix', 'mix:P1,P2,...', 'default:METHOD' or 'population', "
                f"got {self.kind!r}"
            )
        if self.kind == "default" and not self.method:
            raise LctInputError("the default baseline needs a method: 'default:METHOD'")
        if self.mix is not None:
            x = mix_shares("a baseline mix", self.mix)
            object.__setattr__(self, "mix", tuple(float(v) for v in x))

    @classmethod
    def parse(cls, text: str | Baseline | None) -> Baseline:
        """From ``"mix"``, ``"mix:0.2,0.8"``, ``"default:METHOD"`` or ``"population"``."""
        if isinstance(text, Baseline):
            return text
        if text is None:
            return cls()
        kind, _, rest = str(text).partition(":")
        kind = kind.strip()
        if kind == "default":
            return cls("default", method=rest.strip())
        if kind == "mix" and rest.strip():
            return cls("mix", mix=tuple(mix_shares("a baseline mix", rest.strip())))
        if rest.strip():
            raise LctInputError(f"baseline {kind!r} takes no argument, got {text!r}")
        return cls(kind)

    def __str__(self) -> str:
        if self.kind == "default":
            return f"default:{self.method}"
        if self.kind == "mix" and self.mix is not None:
            return "mix:" + ",".join(f"{v:g}" for v in self.mix)
        return self.kind

    @property
    def static(self) -> bool:
        """True when the baseline is a fixed vector (not the moving population mix)."""
        return self.kind != "population"

    def weights(self, labels: Sequence[str]) -> np.ndarray:
        """The counterfactual as weights over ``labels`` (a unit vector for a default)."""
        n = len(labels)
        if self.kind == "population":
            raise LctInputError(
                "the population baseline moves with the population mix and has no fixed "
                "matrix; use Baseline('mix', mix=...) for a given mix"
            )
        if self.kind == "default":
            if self.method is None or self.method not in labels:
                raise LctInputError(
                    f"default baseline method {self.method!r} is not one of {', '.join(labels)}"
                )
            return np.eye(n)[list(labels).index(self.method)]
        if self.mix is None:
            return np.full(n, 1.0 / n)
        if len(self.mix) != n:
            raise LctInputError(
                f"baseline mix has {len(self.mix)} shares but the game has {n} methods"
            )
        return np.array(self.mix)


def aligned_game(game: MatrixGame, baseline: str | Baseline = "mix") -> MatrixGame:
    """The aligned (difference-reward) game of ``game`` for a baseline.

    Row player: ``D_A[a, b] = S[a, b] − c[b]`` with ``c = w·S`` (``w`` the baseline's
    weights over the row strategies: ``S[d, b]`` for a default ``d``); column player:
    ``D_B[a, b] = S[a, b] − (S·w')[a]``.  For a symmetric game ``D_B = D_A.T``.

    The baseline depends only on the other player's action, so the aligned game has
    the team game's best responses (to every mixed strategy), Nash equilibria and ESS.

    Parameters
    ----------
    game : MatrixGame
    baseline : str or Baseline
        ``"mix"`` (uniform), ``"mix:P1,..."``, ``"default:METHOD"``.

    Raises
    ------
    LctInputError
        For the population baseline (no fixed matrix) or a bad method or mix.

    Examples
    --------
    >>> from lctgames.games.examples import prisoners_dilemma
    >>> aligned_game(prisoners_dilemma(), "default:defect").A.tolist()
    [[1.0, 3.0], [0.0, 0.0]]
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    b = Baseline.parse(baseline)
    S = team_matrix(game)
    c_row = b.weights(game.methods) @ S  # per column strategy of the opponent
    c_col = S @ b.weights(game.col_methods)  # per row strategy of the opponent
    DA = S - c_row[None, :]
    DB = S - c_col[:, None]
    if game.is_symmetric:
        DB = DA.T  # exactly, not just up to rounding
    return MatrixGame(
        DA,
        DB,
        game.methods,
        game.col_methods,
        f"aligned game ({b}) of {game.name or 'the game'}",
        {"aligned_of": game.name, "baseline": str(b)},
    )


# ---------------------------------------------------------------------------------------
# Reward rules for population learning


@dataclass(frozen=True)
class RewardRule:
    """Which reward a learner gets in a conflict (for :func:`lctgames.learning.matching.simulate`).

    Parameters
    ----------
    kind : {"local", "team", "aligned"}
        "local": its own reward ``r_i`` (−EI_i, the game's ``A``); "team": the pair's
        total ``r_i + r_j``; "aligned": ``r_i + r_j − c_i`` with the baseline ``c_i``.
    baseline : Baseline or str, optional
        For "aligned" (default: the uniform mix).
    scope : {"pair", "population"}
        For "team": the pair's total, or the mean pair total over all conflicts of the
        round in the replicate population (one team signal for everyone, as a swarm's
        mean EI; each robot's own effect on it is one pair's worth).

    Notes
    -----
    ``r_i`` and ``r_j`` are whatever the reward model produced (matrix entry, with
    noise, or −EI resampled from the cell's events): the transformation applies to
    every reward source.  The aligned baseline is computed from the expected game,
    so it adds no noise; it never depends on ``i``'s own action.
    """

    kind: str = "local"
    baseline: Baseline | str | None = None
    scope: str = "pair"

    def __post_init__(self):
        if self.kind not in REWARD_KINDS:
            raise LctInputError(
                f"reward must be one of {', '.join(REWARD_KINDS)}, got {self.kind!r}"
            )
        if self.scope not in TEAM_SCOPES:
            raise LctInputError(
                f"team scope must be one of {', '.join(TEAM_SCOPES)}, got {self.scope!r}"
            )
        if self.kind != "aligned" and self.baseline is not None:
            raise LctInputError(f"a baseline only applies to the aligned reward, not {self.kind}")
        if self.kind != "team" and self.scope != "pair":
            raise LctInputError("the population scope only applies to the team reward")
        if self.kind == "aligned":
            object.__setattr__(self, "baseline", Baseline.parse(self.baseline))

    @classmethod
    def coerce(cls, rule: RewardRule | str | None) -> RewardRule:
        """A rule from a rule, a kind name or None (local)."""
        if rule is None:
            return cls()
        if isinstance(rule, RewardRule):
            return rule
        if isinstance(rule, str):
            return cls(rule)
        raise TypeError(f"reward rule must be a RewardRule or a kind name, got {rule!r}")

    def _aligned_baseline(self) -> Baseline | None:
        """The parsed baseline: a Baseline for the aligned kind (``__post_init__`` parses
        it), None for the others."""
        return self.baseline if isinstance(self.baseline, Baseline) else None

    @property
    def static(self) -> bool:
        """True when the learners' game is a fixed matrix (see :meth:`learned_game`)."""
        b = self._aligned_baseline()
        return not (b is not None and not b.static) and not (
            self.kind == "team" and self.scope == "population"
        )

    def learned_game(self, game: MatrixGame) -> MatrixGame:
        """The game whose best responses the learners follow: the game itself (local),
        the team game (team; also for the population scope, whose expected reward is
        the team game scaled by the number of pairs plus terms the robot cannot
        change), or the aligned game (aligned; the team game for the population
        baseline, which has the same best responses)."""
        if self.kind == "local":
            return game
        b = self._aligned_baseline()
        if b is not None and b.static:
            return aligned_game(game, b)
        return team_game(game)

    def bind(self, game: MatrixGame) -> BoundRewardRule:
        """The rule with the matrices it needs for ``game`` (the local game)."""
        A = np.asarray(game.A, dtype=float)
        S = team_matrix(game)
        c = None
        b = self._aligned_baseline()
        if b is not None and b.static:
            c = b.weights(game.methods) @ S
            c.setflags(write=False)
        learned = self.learned_game(game)
        S.setflags(write=False)
        return BoundRewardRule(self, A, S, c, np.asarray(learned.A))

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "baseline": None if self.baseline is None else str(self.baseline),
            "scope": self.scope,
        }

    def __str__(self) -> str:
        if self.kind == "aligned":
            return f"aligned ({self.baseline})"
        if self.kind == "team" and self.scope == "population":
            return "team (population mean)"
        return self.kind


@dataclass(frozen=True, eq=False)
class BoundRewardRule:
    """A :class:`RewardRule` with the matrices of one game (see :meth:`RewardRule.bind`).

    Attributes
    ----------
    rule : RewardRule
    A : ndarray
        The local game (expected own rewards).
    S : ndarray
        Its team matrix ``A + A.T``.
    c : ndarray or None
        The static baseline per opponent action (aligned with a fixed baseline).
    matrix : ndarray
        The learned game's matrix (what model-based learners such as fictitious play
        best-respond in).
    """

    rule: RewardRule
    A: np.ndarray
    S: np.ndarray
    c: np.ndarray | None
    matrix: np.ndarray

    @property
    def kind(self) -> str:
        return self.rule.kind

    def low(self, raw_low: float) -> float:
        """A lower bound of the transformed rewards given one of the local rewards."""
        if self.kind == "local":
            return float(raw_low)
        if self.kind == "team":
            return 2.0 * float(raw_low)
        top = float(self.c.max()) if self.c is not None else float(self.S.max())
        return 2.0 * float(raw_low) - top

    def apply(
        self, r: np.ndarray, r_partner: np.ndarray, own: np.ndarray, opp: np.ndarray
    ) -> np.ndarray:
        """The learning rewards from the local ones, shape (K, n): row ``k`` holds the
        agents in conflict in replicate ``k`` (``r_partner`` aligned with ``r``).

        Sums are taken in a fixed order (the reference loop of
        :func:`lctgames.testing.simulate_reference` follows it, so both agree bit for
        bit): the mean pair total along each row, the population counts method by method.
        """
        if self.kind == "local":
            return r
        total = r + r_partner
        if self.kind == "team":
            if self.rule.scope == "pair":
                return total
            mean = total.mean(axis=1, keepdims=True)
            return np.broadcast_to(mean, total.shape).copy()
        if self.c is not None:
            return total - self.c[opp]
        # population baseline: the mix of the other agents in conflict (leave-one-out)
        n = r.shape[1]
        m = self.S.shape[0]
        counts = [np.count_nonzero(own == a, axis=1)[:, None] for a in range(m)]
        cs = counts[0] * self.S[0][None, :]
        for a in range(1, m):
            cs = cs + counts[a] * self.S[a][None, :]
        rows = np.arange(r.shape[0])[:, None]
        c = (cs[rows, opp] - self.S[own, opp]) / (n - 1)
        return total - c
