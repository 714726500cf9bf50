"""The Assumption-1 reduction of an LCT game and the check that it holds.

Under Assumption 1 (stationarity: the intervals and costs of a joint choice are the same at
every conflict) a path repeating ``(α, β)`` has ``K(α, β) = T / L(α, β)`` cycles, and the
extensive-form game collapses to the matrix game ``K · u_r`` (:func:`assumption1_game`,
thesis eq. 5.2, through :func:`lctgames.games.lct.reduced_payoff`).  :func:`reduction_check`
compares it with what the tree really pays for stationary play: cell by cell (a stationary
model differs by at most one truncated cycle), by their equilibria, and by the regret of
each equilibrium played stationarily in the extensive game, where the robots could also
play non-stationary strategies.

Examples
--------
>>> from lctgames.extensive.cycle_model import CycleModel
>>> model = CycleModel.symmetric(
...     ["a", "b"], [[1.0, 2.0], [2.0, 1.0]], [[3.0, 2.0], [2.0, 3.0]], [[0.0, 0.5], [0.5, 1.0]]
... )
>>> rep = reduction_check(model, 8.0)     # T is two whole cycles in every cell
>>> rep.max_abs_difference, rep.equilibria_changed
(0.0, False)

References
----------
thesis §5.2, Assumption 1, Tables 5.1–5.2.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from lctgames.core.numeric import clean_zero, tv_distance
from lctgames.core.validation import check_positive
from lctgames.equilibria.nash import nash_equilibria, pure_equilibrium_cells, unmatched
from lctgames.extensive.cycle_model import CycleModel
from lctgames.extensive.gametree import stationary_behaviour, tree_regret
from lctgames.extensive.lct_tree import LctTree, induced_matrix, path_payoffs
from lctgames.games.lct import reduced_payoff
from lctgames.games.matrix import MatrixGame

if TYPE_CHECKING:
    from lctgames.equilibria.nash import Equilibrium, EquilibriumSet

__all__ = ["assumption1_game", "reduction_check", "ReductionReport", "equilibrium_shift"]


def assumption1_game(
    model: CycleModel, horizon: float, basis: str | CycleModel = "mean"
) -> MatrixGame:
    """The Assumption-1 matrix game ``K(α,β)·u_r(α,β)`` with ``K = T / (I^a + I^p)``.

    Uses :meth:`CycleModel.basis` (``"mean"``, ``"first"`` or a stationary model) for a
    non-stationary model.

    References
    ----------
    thesis §5.2, Table 5.2, eq. 5.2.
    """
    T = check_positive("horizon", horizon)
    base = model.basis(basis)
    L = base.cycle_length[0]
    Ku = reduced_payoff(
        T,
        L,
        base.passive[0],
        base.cost[0],
        gain=base.gain,
        weight=base.weight,
        gain_scale=base.gain_scale[0],
    )
    return MatrixGame(
        Ku[0],
        Ku[1],
        model.methods,
        name=f"Assumption-1 game K·u, T={T:g}",
        meta={"K": (T / L).tolist()},
    )


def equilibrium_shift(first: EquilibriumSet, second: EquilibriumSet) -> tuple[bool, float]:
    """Do two equilibrium sets have the same structure, and how far apart are they?

    The structure is the multiset of supports (both players'): the same when every
    support occurs equally often in both.  Equilibria are then paired within each
    support (the pairing with the smallest largest distance) and the shift is the
    largest TV distance of a paired strategy (either player's); with another structure
    the shift is the largest distance of an equilibrium of either set to the nearest of
    the other's.

    Returns
    -------
    (same_structure, shift)
        ``shift`` is infinite when one set is empty and the other is not.
    """
    a, b = list(first.equilibria), list(second.equilibria)
    if not a and not b:
        return True, 0.0
    if not a or not b:
        return False, float("inf")

    def dist(x: Equilibrium, y: Equilibrium) -> float:
        return max(float(tv_distance(x.p, y.p)), float(tv_distance(x.q, y.q)))

    supports_a = sorted(e.support for e in a)
    if supports_a != sorted(e.support for e in b):
        near = [min(dist(x, y) for y in b) for x in a] + [min(dist(y, x) for x in a) for y in b]
        return False, max(near)
    # scipy's assignment solver, only here (the rest of the module needs no scipy)
    from scipy.optimize import linear_sum_assignment

    shift = 0.0
    for sup in set(supports_a):
        xs = [e for e in a if e.support == sup]
        ys = [e for e in b if e.support == sup]
        cost = np.array([[dist(x, y) for y in ys] for x in xs])
        rows, cols = linear_sum_assignment(cost)
        shift = max(shift, float(cost[rows, cols].max()))
    return True, shift


@dataclass(frozen=True, eq=False)
class ReductionReport:
    """Tree payoffs of stationary pure profiles against the Assumption-1 matrix ``K·u``.

    Attributes
    ----------
    tree_game, reduced_game : MatrixGame
        Stationary-profile payoffs of the tree; the Assumption-1 game.
    difference : ndarray, shape (2, n, n)
        ``tree − reduced`` per robot and joint choice.
    truncation_bound : ndarray, shape (2, n, n)
        For a stationary model, ``|difference| <= gain(I^p) + w·C`` per cell (one cycle's
        worth: the reduced game counts a fractional last cycle, the tree a truncated one).
    stationary : bool
    exact_cycles : ndarray of bool, shape (n, n)
        Cells where ``T`` is a whole number of cycles (difference 0 when stationary).
    pure_tree, pure_reduced : list of (int, int)
        Pure Nash equilibria of both games.
    equilibria_tree, equilibria_reduced : EquilibriumSet or None
        From :func:`lctgames.equilibria.nash.nash_equilibria` (None if unavailable).
    equilibria_changed : bool
        The reduction changed the equilibria: their structure differs
        (``structure_changed``), or they moved by more than ``shift_tolerance``.
    structure_changed : bool
        The pure equilibria or the supports of the equilibria differ
        (:func:`equilibrium_shift`).
    equilibria_shift : float or None
        Largest TV distance between paired equilibria (None without ``equilibria``).
    shift_tolerance : float
        TV distance below which a shift within the same supports is no change.
    shift_basis : str
        Where ``shift_tolerance`` comes from (for the report).
    extensive_regrets : list of (str, Equilibrium, ndarray)
        When a tree was given: for each equilibrium of the K·u game ("K*u") and of the
        tree's stationary game ("tree"), the per-robot regret of playing it stationarily
        in the extensive game (:func:`tree_regret`; 0 means it is a Nash equilibrium of
        the tree, where robots could also play non-stationary strategies).
    """

    model: CycleModel
    horizon: float
    basis: str
    tree_game: MatrixGame
    reduced_game: MatrixGame
    difference: np.ndarray
    truncation_bound: np.ndarray
    stationary: bool
    exact_cycles: np.ndarray
    pure_tree: list[tuple[int, int]]
    pure_reduced: list[tuple[int, int]]
    equilibria_tree: EquilibriumSet | None
    equilibria_reduced: EquilibriumSet | None
    equilibria_changed: bool
    unmatched_tree: list[Equilibrium]
    unmatched_reduced: list[Equilibrium]
    source: str
    structure_changed: bool = False
    equilibria_shift: float | None = None
    shift_tolerance: float = 1e-6
    shift_basis: str = "the matching tolerance"
    extensive_regrets: list[tuple[str, Equilibrium, np.ndarray]] = field(default_factory=list)

    @property
    def max_abs_difference(self) -> float:
        """Largest ``|tree − K·u|`` over robots and joint choices."""
        return float(np.abs(self.difference).max())

    @property
    def relative_difference(self) -> float:
        """Max ``|difference|`` over the largest ``|K·u|`` entry."""
        scale = max(
            float(np.abs(self.reduced_game.A).max()), float(np.abs(self.reduced_game.B).max())
        )
        return self.max_abs_difference / scale if scale > 0 else self.max_abs_difference

    @property
    def within_truncation(self) -> bool:
        """True when every cell's difference is within the one-cycle truncation bound."""
        return bool(np.all(np.abs(self.difference) <= self.truncation_bound * (1 + 1e-9) + 1e-12))

    def summary(self) -> str:
        """A plain-text report of the reduction check (rounding noise prints as 0)."""
        m = self.model.methods
        scale = float(np.abs(self.tree_game.A).max())
        lines = [
            f"Reduction check (Assumption 1), horizon T = {self.horizon:g}, "
            f"{'stationary' if self.stationary else 'NON-stationary'} model"
            + ("" if self.stationary else f" (Assumption-1 basis: {self.basis})")
            + f"; tree payoffs from {self.source}",
            f"  max |tree - K*u| = {clean_zero(self.max_abs_difference, scale, 1e-9):.6g} "
            f"(relative {clean_zero(self.relative_difference, 1.0, 1e-9):.3g}); "
            + (
                "within the one-cycle truncation bound"
                if self.within_truncation
                else "EXCEEDS the one-cycle truncation bound"
            ),
        ]
        if self.stationary and np.all(self.exact_cycles):
            lines.append(
                "  T is a whole number of cycles in every cell: the reduction should be exact"
            )
        width = max(len(s) for s in m) + 2
        lines.append(
            "  robot-1 payoffs   tree | K*u   (rows: robot 1's method, columns: robot 2's)"
        )
        for i, a in enumerate(m):
            tree_row = clean_zero(self.tree_game.A[i], scale, 1e-9)
            red_row = clean_zero(self.reduced_game.A[i], scale, 1e-9)
            cells = "  ".join(f"{tree_row[j]:10.4g} | {red_row[j]:<10.4g}" for j in range(len(m)))
            lines.append(f"    {a:<{width}}{cells}")

        def fmt(pairs: list[tuple[int, int]]) -> str:
            return ", ".join(f"({m[i]}, {m[j]})" for i, j in pairs) or "none"

        lines.append(f"  pure equilibria: tree {fmt(self.pure_tree)}; K*u {fmt(self.pure_reduced)}")
        if self.equilibria_tree is not None and self.equilibria_reduced is not None:
            lines.append(
                f"  all equilibria: tree {len(self.equilibria_tree.equilibria)}, "
                f"K*u {len(self.equilibria_reduced.equilibria)}"
            )
            for label, eqs in (
                ("only in tree", self.unmatched_tree),
                ("only in K*u", self.unmatched_reduced),
            ):
                for eq in eqs:
                    p, q = np.round(eq.p, 4).tolist(), np.round(eq.q, 4).tolist()
                    lines.append(f"    {label}: p = {p}, q = {q}")
        if self.extensive_regrets:
            lines.append("  stationary play in the extensive game (regret of a best response):")
            scale = max(1.0, scale)
            for label, eq, reg in self.extensive_regrets:
                p, q = np.round(eq.p, 4).tolist(), np.round(eq.q, 4).tolist()
                verdict = (
                    "an equilibrium of the tree"
                    if reg.max() <= 1e-9 * scale
                    else "NOT an equilibrium of the tree"
                )
                r0, r1 = (clean_zero(float(r), scale, 1e-9) for r in reg)
                lines.append(f"    {label} p = {p}, q = {q}: regret {r0:.4g}, {r1:.4g} ({verdict})")
        lines.append("  " + self.verdict_text())
        return "\n".join(lines)

    def with_shift_tolerance(self, tolerance: float, basis: str) -> ReductionReport:
        """The same report with the equilibria judged against ``tolerance`` (TV): a shift
        of equilibria with the same supports beyond it is a change."""
        shift = self.equilibria_shift
        changed = self.structure_changed or (shift is not None and shift > tolerance)
        return replace(
            self, shift_tolerance=float(tolerance), shift_basis=basis, equilibria_changed=changed
        )

    def verdict_text(self) -> str:
        """The line judging the equilibria: unchanged, shifted within the tolerance, or
        changed (another structure, or a shift beyond the tolerance)."""
        shift = self.equilibria_shift
        tol = f"{self.shift_tolerance:.3g} (TV), {self.shift_basis}"
        if self.structure_changed:
            return (
                "EQUILIBRIA CHANGE: the reduction does not preserve the equilibria "
                "(other pure equilibria or supports)"
            )
        if self.equilibria_changed:
            assert shift is not None  # measured whenever the supports agree
            return (
                f"EQUILIBRIA CHANGE: the same supports, but the equilibria move by {shift:.3g} "
                f"(TV), more than {tol}"
            )
        if shift is None or shift <= 1e-9:
            return "equilibria unchanged by the reduction"
        return (
            f"equilibria preserved: the same supports, moved by at most {shift:.3g} (TV), "
            f"within {tol}"
        )


def reduction_check(
    model: CycleModel,
    horizon: float,
    *,
    tree: LctTree | None = None,
    basis: str | CycleModel = "mean",
    equilibria: bool = True,
    tol: float = 1e-6,
    shift_tolerance: float | None = None,
    shift_basis: str | None = None,
) -> ReductionReport:
    """Compare the tree's stationary payoffs with the Assumption-1 matrix ``K·u``.

    Parameters
    ----------
    model : CycleModel
    horizon : float
    tree : LctTree, optional
        When given, stationary payoffs are read from the tree (:func:`induced_matrix`);
        otherwise each stationary path is simulated (:func:`path_payoffs`; same numbers).
    basis : {"mean", "first"} or CycleModel
        Which fixed values Assumption 1 assumes for a non-stationary model (see
        :meth:`CycleModel.basis`).
    equilibria : bool
        Also compare the full equilibrium sets (:func:`lctgames.equilibria.nash.nash_equilibria`);
        pure equilibria are always compared.
    tol : float
        Tolerance for matching equilibrium strategies (the lists of equilibria only in
        one game).
    shift_tolerance : float, optional
        TV distance within which equilibria of the same supports that moved still count
        as preserved (default ``tol``): e.g. the sampling uncertainty of the K·u
        equilibria of a measured log
        (:func:`lctgames.extensive.measured.equilibrium_uncertainty`).
    shift_basis : str, optional
        What ``shift_tolerance`` is, for the report.

    Returns
    -------
    ReductionReport

    References
    ----------
    thesis §5.2, Assumption 1, Tables 5.1–5.2.
    """
    T = check_positive("horizon", horizon)
    if tree is not None:
        tree_game = induced_matrix(tree)
        source = "the tree"
    else:
        pay, _ = path_payoffs(model, T)
        tree_game = MatrixGame(
            pay[0], pay[1], model.methods, name=f"stationary pure profiles of the LCT game, T={T:g}"
        )
        source = "stationary paths"
    reduced = assumption1_game(model, T, basis)
    diff = np.stack([tree_game.A - reduced.A, tree_game.B - reduced.B])
    base = model.basis(basis)
    bound = (
        np.abs(base.gain_scale[0] * np.asarray(base.gain(base.passive[0])))
        + abs(base.weight) * base.cost[0]
    )
    cycles = T / base.cycle_length[0]
    exact = np.abs(cycles - np.round(cycles)) <= 1e-9 * np.maximum(1.0, cycles)
    pure_t, pure_r = pure_equilibrium_cells(tree_game), pure_equilibrium_cells(reduced)
    eq_t = eq_r = None
    un_t: list = []
    un_r: list = []
    structure = sorted(pure_t) != sorted(pure_r)
    shift = None
    if equilibria:
        eq_t = nash_equilibria(tree_game)
        eq_r = nash_equilibria(reduced)
        un_t = unmatched(eq_t.equilibria, eq_r.equilibria, atol=tol)
        un_r = unmatched(eq_r.equilibria, eq_t.equilibria, atol=tol)
        same, shift = equilibrium_shift(eq_t, eq_r)
        structure = structure or not same
        if not (un_t or un_r):
            shift = 0.0  # every equilibrium matched within tol
    regrets = []
    if tree is not None and eq_t is not None and eq_r is not None:
        for label, eqs in (("K*u", eq_r), ("tree", eq_t)):
            for eq in eqs.equilibria:
                regrets.append(
                    (label, eq, tree_regret(tree, stationary_behaviour(tree, eq.p, eq.q)))
                )
    return ReductionReport(
        model=model,
        horizon=T,
        basis=basis if isinstance(basis, str) else (basis.name or "given stationary model"),
        tree_game=tree_game,
        reduced_game=reduced,
        difference=diff,
        truncation_bound=bound,
        stationary=model.is_stationary,
        exact_cycles=exact,
        pure_tree=pure_t,
        pure_reduced=pure_r,
        equilibria_tree=eq_t,
        equilibria_reduced=eq_r,
        equilibria_changed=structure,
        unmatched_tree=un_t,
        unmatched_reduced=un_r,
        source=source,
        structure_changed=structure,
        equilibria_shift=shift,
        extensive_regrets=regrets,
    ).with_shift_tolerance(
        tol if shift_tolerance is None else shift_tolerance,
        shift_basis
        or ("the matching tolerance" if shift_tolerance is None else "the given tolerance"),
    )
