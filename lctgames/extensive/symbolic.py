"""Symbolic derivation of the reduced LCT payoff and its relation to −EI (sympy).

Under Assumption 1 a play that repeats the joint choice ``(α, β)`` has
``K = T / (I^a + I^p)`` identical cycles, each worth ``u = gain(I^p) − w·C`` to the robot,
so the reduced game's individual payoff is ``K·u`` (thesis eq. 5.2).  :func:`derive_payoff`
derives it from these definitions for a gain function and rewrites it against
``EI_w = (I^a + w·C) / (I^a + I^p)``.  For every gain ``g`` the exact identity is

    K·u = T·(1 − EI_w) − T·ρ,        ρ = (I^p − g(I^p)) / (I^a + I^p),

where ``ρ`` is the *gain-deficit rate* (how much task time fails to turn into gain, per
unit of cycle).  So:

- ``g(x) = x``: ``ρ = 0`` and ``K·u = T·(1 − EI)`` (thesis eqs. 5.3–5.7): the payoff game
  is a positive affine transform of the −EI game; same best replies, same equilibria.
- ``g(x) = k·x``: ``K·u = k·T·(1 − EI_{w/k})``: the payoff game is the −EI game of the
  cost weight ``w/k``, not ``w``.
- ``g(x) = k·x + c``: ``K·u = k·T·(1 − EI_{w/k}) + c·K``: a bonus per cycle that rewards
  methods that cause *more* conflicts.
- concave ``g`` (power ``x^γ``, ``γ < 1``; ``log``; saturating): ``ρ`` depends on ``I^p``
  non-linearly.

**Ordering condition.**  For two cells ``i, j`` (e.g. two own methods against the same
opponent method), ordering by −EI agrees with ordering by payoff exactly when
``ΔEI·(ΔEI + Δρ) > 0`` (or both differences are 0), with ``Δ`` the difference ``i − j``.
A sufficient condition is ``|Δρ| < |ΔEI|``; for ``g = k·x`` it reads
``(Δe + w·Δκ)(Δe + (w/k)·Δκ) > 0`` with ``e = I^a/I`` (time share) and ``κ = C/I`` (cost
rate): it holds for every ``k`` when ``Δe`` and ``Δκ`` have the same sign or there are no
costs, and can fail otherwise — so the thesis's remark that the step holds for linear
gains "with a coefficient greater than 1" needs ``C = 0`` (or ``k = 1``).

:func:`ordering_agreement` checks the condition numerically on a model's cells.

**Aligned EI.**  :func:`derive_aligned` builds the team game ``S = A + Aᵀ`` and the
aligned (difference-reward) game ``D = S − 1·cᵀ`` of a symbolic ``n``-method −EI game and
shows that every own method's advantage over another, against every opponent mix ``q``,
is the same in both (``D q − S q = −(c·q)·1``): same best responses, so the same
equilibria, and the team optimum is among them (:mod:`lctgames.team`).  The local game's
advantages differ from the team's by the externality ``Aᵀq`` — the effect of one's
choice on the other robot's EI, which selfish EI leaves out.

References
----------
thesis §5.2, eqs. 5.1–5.8, Tables 5.2–5.3; Wolpert & Tumer (2002) for difference rewards.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from lctgames.core.numeric import clean_zero
from lctgames.errors import LctInputError
from lctgames.extensive.reduction import assumption1_game
from lctgames.games.gains import Gain
from lctgames.games.lct import reduced_payoff

__all__ = [
    "SYMBOLS",
    "gain_expression",
    "Derivation",
    "derive_payoff",
    "ordering_condition",
    "OrderingCondition",
    "ordering_agreement",
    "OrderingReport",
    "ThesisTables",
    "thesis_tables",
    "symbolic_tables",
    "AlignedDerivation",
    "derive_aligned",
]

Ia, Ip, C, T, w = sp.symbols("I^a I^p C T w", positive=True)
x = sp.Symbol("x", nonnegative=True)
k, c, gamma, s = sp.symbols("k c gamma s", positive=True)

#: The symbols used in every derivation.
SYMBOLS = {
    "Ia": Ia,
    "Ip": Ip,
    "C": C,
    "T": T,
    "w": w,
    "x": x,
    "k": k,
    "c": c,
    "gamma": gamma,
    "s": s,
}

_FAMILIES = {
    "linear": lambda p: p["k"] * x,
    "affine": lambda p: p["k"] * x + p["c"],
    "power": lambda p: p["k"] * x ** p["gamma"],
    "log": lambda p: p["k"] * sp.log(1 + x / p["s"]),
    "saturating": lambda p: p["k"] * (1 - sp.exp(-x / p["s"])),
}


def gain_expression(gain: Any = "identity", numeric: bool = False) -> sp.Expr:
    """The gain as a sympy expression in ``x``.

    Parameters
    ----------
    gain : str or Gain or dict
        ``"identity"`` (``x``), a family name (``"linear"``, ``"affine"``, ``"power"``,
        ``"log"``, ``"saturating"``) with symbolic parameters ``k, c, gamma, s``, or a
        :class:`~lctgames.games.gains.Gain` / gain dict whose parameters are used.
    numeric : bool
        With a family name, use the default numeric parameters instead of symbols.
    """
    if isinstance(gain, str) and gain in ("identity", "x"):
        return x
    if isinstance(gain, str) and gain in _FAMILIES and not numeric:
        return _FAMILIES[gain]({"k": k, "c": c, "gamma": gamma, "s": s})
    g = Gain.from_spec(gain if not isinstance(gain, str) or ":" in gain else {"type": gain})
    params = {key: _exact(v) for key, v in g.params.items()}
    return _FAMILIES[g.kind]({"k": 1, "c": 0, "gamma": 1, "s": 1, **params})


def _exact(v: float) -> sp.Expr:
    """Short decimals (0.5, 2.25) become rationals; other floats stay floats (a rational
    with a huge denominator as an exponent makes simplification crawl)."""
    text = repr(float(v))
    return sp.Rational(text) if len(text) <= 8 else sp.Float(v)


@dataclass(frozen=True)
class Derivation:
    """The reduced payoff ``K·u`` for one gain function, and its relation to −EI.

    Attributes
    ----------
    gain : sympy expression in ``x``
    K, u, payoff, ei : sympy expressions
        ``T/(I^a+I^p)``, ``g(I^p) − w·C``, ``K·u``, ``(I^a + w·C)/(I^a + I^p)``.
    deficit_rate : sympy expression
        ``ρ = (I^p − g(I^p)) / (I^a + I^p)``; ``payoff = T·(1 − EI) − T·ρ`` exactly.
    residual : sympy expression
        ``simplify(payoff − T·(1 − EI))``: 0 exactly when the payoff is ``T·(1 − EI)``.
    closed_form : sympy expression
        The payoff written with ``EI``-like terms (see the module docstring).
    steps : tuple of (str, sympy expression)
        The derivation, step by step (thesis eqs. 5.2–5.7 for the identity gain).
    """

    gain: sp.Expr
    K: sp.Expr
    u: sp.Expr
    payoff: sp.Expr
    ei: sp.Expr
    deficit_rate: sp.Expr
    residual: sp.Expr
    closed_form: sp.Expr
    steps: tuple

    @property
    def equals_T_one_minus_ei(self) -> bool:
        """True when ``payoff = T·(1 − EI)`` identically."""
        return self.residual == 0

    def latex(self, environment: str = "align*") -> str:
        """The derivation as a LaTeX ``align*`` block (one line per step)."""
        lines = []
        for i, (label, expr) in enumerate(self.steps):
            lhs = r"K\,u" if i == 0 else ""
            lines.append(f"{lhs} &= {sp.latex(expr)} && {label}")
        body = " \\\\\n".join(lines)
        return f"\\begin{{{environment}}}\n{body}\n\\end{{{environment}}}"


def derive_payoff(gain: Any = "identity") -> Derivation:
    """Derive the reduced game's individual payoff from the definitions.

    ``K`` identical cycles (``Σ_{j=1}^{K} u = K·u``) with ``K = T/(I^a + I^p)`` and
    ``u = gain(I^p) − w·C``; then compared with ``T·(1 − EI_w)``.

    Parameters
    ----------
    gain : str, Gain or dict
        See :func:`gain_expression`.

    Returns
    -------
    Derivation

    Examples
    --------
    >>> d = derive_payoff("identity")
    >>> d.residual
    0
    >>> derive_payoff("linear").equals_T_one_minus_ei
    False

    References
    ----------
    thesis §5.2, eqs. 5.2–5.7.
    """
    g = gain_expression(gain)
    gI = g.subs(x, Ip)
    cycle = Ia + Ip
    K = T / cycle
    u = gI - w * C
    j, n = sp.symbols("j n", integer=True, positive=True)
    total = sp.summation(u, (j, 1, n)).subs(n, K)  # K identical cycles
    payoff = sp.simplify(total)
    ei = (Ia + w * C) / cycle
    rho = (Ip - gI) / cycle
    residual = sp.simplify(payoff - T * (1 - ei))
    EI = sp.Symbol("EI")
    kk = sp.Wild("kk", exclude=[x])
    cc = sp.Wild("cc", exclude=[x])
    match = sp.expand(g).match(kk * x + cc)
    if match is not None and match[kk] != 0:
        ei_scaled = (Ia + w / match[kk] * C) / cycle
        closed = match[kk] * T * (1 - sp.Symbol(r"EI_{w/k}")) + match[cc] * sp.Symbol("K")
        check = sp.simplify(match[kk] * T * (1 - ei_scaled) + match[cc] * K - payoff)
        if check != 0:  # pragma: no cover - a failed identity would be a bug in sympy use
            raise AssertionError(f"affine-gain identity failed: {check}")
        if match[kk] == 1:
            closed = T * (1 - EI) + match[cc] * sp.Symbol("K")
        closed = sp.simplify(closed)
    else:
        closed = T * (1 - EI) - T * sp.Symbol(r"\rho")
    deficit = sp.simplify(Ip - gI)
    num = [cycle, sp.Mul(-1, Ia + w * C, evaluate=False)]
    if deficit != 0:
        num.append(sp.Mul(-1, deficit, evaluate=False))
    U = sp.UnevaluatedExpr
    steps = [
        (r"\text{$K$ identical cycles (eq. 5.2)}", U(K) * U(u)),
        (r"\text{(eq. 5.3)}", T * U((gI - w * C) / cycle)),
        (r"\text{add and subtract $I^a$ (eq. 5.4)}", T * U(sp.Add(*num, evaluate=False) / cycle)),
        (r"\text{(eqs. 5.5--5.6)}", T * U(1 - ei - rho) if deficit != 0 else T * U(1 - ei)),
    ]
    if residual == 0:
        steps.append((r"\text{$\rho = 0$ (eq. 5.7)}", T * (1 - EI)))
    else:
        steps.append((r"\text{with } \rho = \frac{I^p - g(I^p)}{I^a + I^p}", closed))
    # every step must equal the payoff
    for label, expr in steps[:-1]:
        diff = sp.simplify(expr.doit() - payoff)
        if diff != 0:  # pragma: no cover
            raise AssertionError(f"derivation step {label!r} is not an identity: {diff}")
    return Derivation(g, K, u, payoff, ei, sp.simplify(rho), residual, closed, tuple(steps))


@dataclass(frozen=True)
class OrderingCondition:
    """When −EI and the payoff ``K·u`` order two cells ``i, j`` the same way.

    The condition is ``condition > 0`` (or both differences zero), with ``condition =
    ΔEI·(ΔEI + Δρ)`` in the cell symbols ``I^a_i, I^p_i, C_i, I^a_j, I^p_j, C_j``, and ``rho``
    the gain-deficit rate in ``I^a, I^p``.  It prints and renders (in Jupyter, via
    ``_repr_latex_``) as an inequality, not as a tuple; it still unpacks as
    ``condition, rho = ordering_condition(gain)``.
    """

    condition: sp.Expr
    rho: sp.Expr
    gain: sp.Expr

    def __iter__(self):
        return iter((self.condition, self.rho))

    def inequality(self) -> sp.Rel:
        """``condition > 0`` as a sympy relation (left unevaluated)."""
        return sp.StrictGreaterThan(self.condition, 0, evaluate=False)

    def latex(self) -> str:
        """The condition and ``ρ`` as one line of LaTeX math."""
        return (
            f"{sp.latex(self.inequality())}, \\quad \\text{{where }} \\rho = "
            f"{sp.latex(self.rho)},\\ g(x) = {sp.latex(self.gain)}"
        )

    def _repr_latex_(self) -> str:
        return f"${self.latex()}$"

    def __str__(self) -> str:
        return (
            "-EI and payoff order cells i and j alike exactly when\n"
            f"  {sp.sstr(self.inequality())}\n"
            f"  where rho = {sp.sstr(self.rho)} and the gain is g(x) = {sp.sstr(self.gain)}"
        )


def ordering_condition(gain: Any = "identity") -> OrderingCondition:
    """The exact condition for −EI and payoff to order two cells the same way.

    Returns an :class:`OrderingCondition`: ``condition`` is ``ΔEI·(ΔEI + Δρ)`` in the cell
    symbols ``I^a_i, I^p_i, C_i, I^a_j, I^p_j, C_j`` (ordering agrees when it is > 0, or
    when both differences vanish), ``rho`` the gain-deficit rate in ``I^a, I^p``.

    Examples
    --------
    >>> cond, rho = ordering_condition("identity")
    >>> rho
    0
    """
    d = derive_payoff(gain)
    cells = {}
    for tag in ("i", "j"):
        cells[tag] = sp.symbols(f"I^a_{tag} I^p_{tag} C_{tag}", positive=True)

    def at(expr, tag):
        a, p, cc_ = cells[tag]
        return expr.subs({Ia: a, Ip: p, C: cc_}, simultaneous=True)

    dei = at(d.ei, "i") - at(d.ei, "j")
    drho = at(d.deficit_rate, "i") - at(d.deficit_rate, "j")
    return OrderingCondition(sp.simplify(dei * (dei + drho)), d.deficit_rate, d.gain)


@dataclass(frozen=True)
class OrderingReport:
    """Where ordering own methods by −EI disagrees with ordering them by payoff.

    ``disagreements``: ``(i, j, opponent)`` triples — own methods ``i`` and ``j`` against
    opponent method ``opponent`` are ranked differently by −EI and by ``K·u``.
    """

    methods: tuple[str, ...]
    disagreements: list
    best_reply_changes: list

    @property
    def agree(self) -> bool:
        return not self.disagreements

    def summary(self) -> str:
        m = self.methods
        if self.agree:
            return "ordering by -EI agrees with ordering by payoff in every column"
        lines = [f"{len(self.disagreements)} pair(s) ordered differently by -EI and by payoff:"]
        for i, j, o in self.disagreements:
            lines.append(f"  vs {m[o]}: {m[i]} / {m[j]}")
        for o, a, b in self.best_reply_changes:
            lines.append(f"  best reply to {m[o]}: -EI says {m[a]}, payoff says {m[b]}")
        return "\n".join(lines)


def ordering_agreement(
    active: Any,
    passive: Any,
    cost: Any,
    gain: Any = None,
    weight: float = 1.0,
    methods: Any = None,
    tol: float = 1e-12,
) -> OrderingReport:
    """Compare −EI and the reduced payoff ``K·u`` cell by cell (one robot's tables).

    Parameters
    ----------
    active, passive, cost : array_like, shape (n, n)
        ``[own method, opponent method]`` means (as in :class:`lctgames.events.ei.CellStats`).
    gain : Gain, dict or str, optional
        Default ``gain(x) = x``.
    weight : float
    methods : sequence of str, optional
    tol : float
        Differences smaller than this (relative) count as ties.

    Returns
    -------
    OrderingReport
    """
    a, p, cst = (np.asarray(v, dtype=float) for v in (active, passive, cost))
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape != p.shape or a.shape != cst.shape:
        raise LctInputError("active, passive and cost must be (n, n) tables of the same shape")
    cycle = a + p
    neg_ei = -(a + weight * cst) / cycle
    pay = reduced_payoff(1.0, cycle, p, cst, gain=gain, weight=weight)  # K*u / T
    n = a.shape[0]
    methods = tuple(methods) if methods is not None else tuple(f"s{i}" for i in range(n))
    bad = []
    for o in range(n):
        for i in range(n):
            for j in range(i + 1, n):
                d1 = neg_ei[i, o] - neg_ei[j, o]
                d2 = pay[i, o] - pay[j, o]
                s1 = 0 if abs(d1) <= tol * max(1.0, abs(neg_ei).max()) else np.sign(d1)
                s2 = 0 if abs(d2) <= tol * max(1.0, abs(pay).max()) else np.sign(d2)
                if s1 != s2:
                    bad.append((i, j, o))
    changes = [
        (o, int(np.argmax(neg_ei[:, o])), int(np.argmax(pay[:, o])))
        for o in range(n)
        if np.argmax(neg_ei[:, o]) != np.argmax(pay[:, o])
    ]
    return OrderingReport(methods, bad, changes)


# --------------------------------------------------------------------------- Tables 5.1-5.3


@dataclass(frozen=True, eq=False)
class ThesisTables:
    """The three matrix games of thesis §5.2 for one model.

    Attributes
    ----------
    methods : tuple of str
    team : ndarray, shape (n, n)
        Table 5.1: team payoff ``K(α, β)·(u_1 + u_2)``.
    individual : ndarray, shape (2, n, n)
        Table 5.2: ``K·u_r`` per robot.
    neg_ei : ndarray, shape (2, n, n)
        Table 5.3: ``−EI_r`` per robot.
    horizon : float
    """

    methods: tuple[str, ...]
    team: np.ndarray
    individual: np.ndarray
    neg_ei: np.ndarray
    horizon: float

    def latex(self, digits: int = 3) -> str:
        """Three ``tabular`` blocks (Tables 5.1, 5.2 and 5.3 of the thesis, with numbers)."""
        m = [str(x).replace("_", r"\_") for x in self.methods]
        n = len(m)
        scale = float(max(np.abs(self.team).max(), np.abs(self.individual).max(), 1.0))

        def fmt(v: float) -> str:
            # rounding noise of an exact zero (1.3e-15) prints as 0
            return f"{clean_zero(v, scale, 1e-9):.{digits}g}"

        def table(caption: str, cell: Callable[[int, int], str]) -> str:
            head = " & ".join(["robot 1 \\textbackslash{} robot 2", *m])
            rows = [" & ".join([m[i], *(cell(i, j) for j in range(n))]) + r" \\" for i in range(n)]
            body = "\n".join(rows)
            cols = "l" + "c" * n
            return (
                f"% {caption}\n\\begin{{tabular}}{{{cols}}}\n\\hline\n{head} \\\\\n\\hline\n"
                f"{body}\n\\hline\n\\end{{tabular}}"
            )

        return "\n\n".join(
            [
                table(
                    f"Table 5.1: team payoffs K(a,b)(u_1 + u_2), T = {self.horizon:g}",
                    lambda i, j: fmt(self.team[i, j]),
                ),
                table(
                    f"Table 5.2: individual payoffs K(a,b) u_r, T = {self.horizon:g}",
                    lambda i, j: (
                        f"{fmt(self.individual[0, i, j])}, {fmt(self.individual[1, i, j])}"
                    ),
                ),
                table(
                    "Table 5.3: -EI game",
                    lambda i, j: f"{fmt(self.neg_ei[0, i, j])}, {fmt(self.neg_ei[1, i, j])}",
                ),
            ]
        )


def thesis_tables(model: Any, horizon: float, basis: Any = "mean") -> ThesisTables:
    """Tables 5.1–5.3 (team payoffs, individual payoffs, −EI game) of a cycle model.

    Parameters
    ----------
    model : lctgames.extensive.cycle_model.CycleModel
        A non-stationary model is first reduced with :meth:`CycleModel.basis`.
    horizon : float
    basis : {"mean", "first"} or CycleModel

    References
    ----------
    thesis §5.2, Tables 5.1–5.3.
    """
    game = assumption1_game(model, horizon, basis)
    base = model.basis(basis)
    L = base.cycle_length[0]
    neg_ei = -(base.active[0] + base.weight * base.cost[0]) / L[None]
    individual = np.stack([game.A, game.B])
    return ThesisTables(model.methods, individual.sum(axis=0), individual, neg_ei, float(horizon))


def symbolic_tables(n: int = 2, gain: Any = "identity") -> dict:
    """Tables 5.1–5.3 with symbolic cells, and the check that ``K·u_r = T(1 − EI_r)``
    entry by entry for the identity gain.

    Returns a dict with sympy matrices ``team``, ``individual`` (a pair), ``neg_ei`` (a
    pair) and ``residual`` (``individual_r − T(1 − EI_r)``, simplified; zero matrices for
    ``gain(x) = x``).
    """
    g = gain_expression(gain)
    mats: dict[str, list] = {"K": [], "u1": [], "u2": [], "e1": [], "e2": []}
    for i in range(1, n + 1):
        rowK, rowu1, rowu2, rowe1, rowe2 = [], [], [], [], []
        for j in range(1, n + 1):
            a1, a2, L_, c1, c2 = (
                sp.Symbol(f"{name}_{{{tag}{i}{j}}}", positive=True)
                for name, tag in (("I^a", "1,"), ("I^a", "2,"), ("L", ""), ("C", "1,"), ("C", "2,"))
            )
            rowK.append(T / L_)
            rowu1.append(g.subs(x, L_ - a1) - w * c1)
            rowu2.append(g.subs(x, L_ - a2) - w * c2)
            rowe1.append(-(a1 + w * c1) / L_)
            rowe2.append(-(a2 + w * c2) / L_)
        for key, row in zip(mats, (rowK, rowu1, rowu2, rowe1, rowe2), strict=True):
            mats[key].append(row)
    K, u1, u2, e1, e2 = (sp.Matrix(mats[k]) for k in ("K", "u1", "u2", "e1", "e2"))
    ind1 = K.multiply_elementwise(u1)
    ind2 = K.multiply_elementwise(u2)
    residual = (
        (ind1 - T * (sp.ones(n, n) + e1)).applyfunc(sp.simplify),
        (ind2 - T * (sp.ones(n, n) + e2)).applyfunc(sp.simplify),
    )
    return {
        "team": (ind1 + ind2).applyfunc(sp.simplify),
        "individual": (ind1, ind2),
        "neg_ei": (e1, e2),
        "residual": residual,
    }


@dataclass(frozen=True)
class AlignedDerivation:
    """Symbolic team and aligned games of an ``n``-method symmetric −EI game.

    Attributes
    ----------
    n : int
    baseline : str
        ``"default"`` (robot i's method replaced by method ``default``) or ``"mix"``
        (by a mixed strategy with symbolic weights ``x_k``).
    A : sympy Matrix
        Local (selfish) payoffs ``A[i, j] = −EI_{ij}`` (own method i, opponent j).
    team : sympy Matrix
        ``S = A + Aᵀ``: the pair's total ``−(EI_{ij} + EI_{ji})``.
    counterfactual : sympy Matrix, 1 x n
        ``c[j]``: the pair's total with robot i's method replaced, against ``j``.
    aligned : sympy Matrix
        ``D[i, j] = S[i, j] − c[j]``: ``r_i = −(EI_i + EI_j) + b_i`` with
        ``b_i = −c[j]`` independent of i's choice.
    opponent : sympy Matrix, n x 1
        Symbolic opponent mix ``q``.
    shift : sympy Matrix, n x 1
        ``simplify(D q − S q)``: every entry ``−(c·q)``.
    advantage_gap : sympy Matrix, n x n
        ``[(Dq)_i − (Dq)_k] − [(Sq)_i − (Sq)_k]``, simplified: the zero matrix.
    externality : sympy Matrix, n x n
        ``[(Sq)_i − (Sq)_k] − [(Aq)_i − (Aq)_k]``: how the team's advantage of ``i``
        over ``k`` differs from the selfish one (nonzero in general).
    """

    n: int
    baseline: str
    A: sp.Matrix
    team: sp.Matrix
    counterfactual: sp.Matrix
    aligned: sp.Matrix
    opponent: sp.Matrix
    shift: sp.Matrix
    advantage_gap: sp.Matrix
    externality: sp.Matrix

    @property
    def same_best_responses(self) -> bool:
        """True when the aligned and team games rank own methods identically against
        every opponent mix (all advantage gaps are identically zero)."""
        return all(e == 0 for e in self.advantage_gap) and len(set(self.shift)) == 1


def derive_aligned(n: int = 2, baseline: str = "mix", default: int = 0) -> AlignedDerivation:
    """Derive, with sympy, that the aligned game has the team game's best responses.

    Parameters
    ----------
    n : int
        Number of methods (>= 2).
    baseline : {"mix", "default"}
        The counterfactual replacing robot i's method: a mixed strategy with symbolic
        weights ``x_1..x_n`` (any weights: the identity does not need them to sum to
        1), or the fixed method ``default``.
    default : int
        Index of the default method.

    Returns
    -------
    AlignedDerivation

    Examples
    --------
    >>> d = derive_aligned(3, "mix")
    >>> d.same_best_responses, d.advantage_gap.is_zero_matrix
    (True, True)
    >>> derive_aligned(2, "default").externality[0, 1] != 0
    True

    References
    ----------
    Wolpert & Tumer (2002), difference rewards; :mod:`lctgames.team`.
    """
    if int(n) != n or n < 2:
        raise LctInputError(f"n must be an integer >= 2, got {n}")
    n = int(n)
    if baseline not in ("mix", "default"):
        raise LctInputError(f"baseline must be 'mix' or 'default', got {baseline!r}")
    if not 0 <= default < n:
        raise LctInputError(f"default must be a method index in 0..{n - 1}, got {default}")
    E = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"EI_{{{i + 1}{j + 1}}}", positive=True))
    A = -E
    S = A + A.T
    if baseline == "default":
        c = S[default, :]
    else:
        xs = sp.Matrix(1, n, lambda _, k: sp.Symbol(f"x_{k + 1}", nonnegative=True))
        c = xs * S
    D = S - sp.ones(n, 1) * c
    q = sp.Matrix(n, 1, lambda j, _: sp.Symbol(f"q_{j + 1}", nonnegative=True))
    Dq, Sq, Aq = D * q, S * q, A * q
    shift = (Dq - Sq).applyfunc(sp.expand)
    gap = sp.Matrix(n, n, lambda i, k: sp.expand((Dq[i] - Dq[k]) - (Sq[i] - Sq[k])))
    ext = sp.Matrix(n, n, lambda i, k: sp.expand((Sq[i] - Sq[k]) - (Aq[i] - Aq[k])))
    return AlignedDerivation(n, baseline, A, S, c, D, q, shift, gap, ext)
