"""Symbolic derivation of K·u = T·(1 − EI) and the ordering conditions for other gains."""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.extensive import CycleModel, Gain, assumption1_game
from lctgames.extensive.symbolic import (
    SYMBOLS,
    derive_payoff,
    gain_expression,
    ordering_agreement,
    ordering_condition,
)

Ia, Ip, C, T, w, k, c = (SYMBOLS[n] for n in ("Ia", "Ip", "C", "T", "w", "k", "c"))


def test_identity_gain_gives_T_times_one_minus_ei():
    d = derive_payoff("identity")
    assert d.residual == 0 and d.equals_T_one_minus_ei
    assert sp.simplify(d.payoff - T * (1 - (Ia + w * C) / (Ia + Ip))) == 0
    assert d.deficit_rate == 0
    assert d.closed_form == T * (1 - sp.Symbol("EI"))


@pytest.mark.parametrize("family", ["linear", "affine", "power", "log", "saturating"])
def test_exact_decomposition_for_every_gain(family):
    d = derive_payoff(family)
    assert not d.equals_T_one_minus_ei
    assert sp.simplify(d.payoff - (T * (1 - d.ei) - T * d.deficit_rate)) == 0
    for _, step in d.steps[:-1]:
        assert sp.simplify(step.doit() - d.payoff) == 0


def test_linear_and_affine_closed_forms():
    lin = derive_payoff("linear")
    ei_wk = (Ia + w / k * C) / (Ia + Ip)
    assert sp.simplify(lin.payoff - k * T * (1 - ei_wk)) == 0
    aff = derive_payoff("affine")
    assert sp.simplify(aff.payoff - (k * T * (1 - ei_wk) + c * T / (Ia + Ip))) == 0
    # k = 1 and c = 0 recover the identity
    assert sp.simplify(aff.payoff.subs({k: 1, c: 0}) - T * (1 - aff.ei)) == 0


@pytest.mark.parametrize(
    "gain",
    [
        Gain(),
        Gain("linear", {"k": 2.5}),
        Gain("affine", {"k": 0.5, "c": 1.25}),
        Gain("power", {"k": 2, "gamma": 0.5}),
        Gain("log", {"k": 1.5, "s": 2}),
        Gain("saturating", {"k": 3, "s": 4}),
    ],
)
def test_symbolic_payoff_matches_numeric_reduced_game(gain):
    rng = np.random.default_rng(1)
    L = rng.uniform(2, 5, (3, 3))
    L = (L + L.T) / 2
    act = rng.uniform(0.1, 1.5, (3, 3))
    cost = rng.uniform(0, 1, (3, 3))
    model = CycleModel.symmetric("abc", act, L - act, cost, gain=gain, weight=0.3)
    game = assumption1_game(model, 40.0)
    d = derive_payoff(gain)
    f = sp.lambdify((Ia, Ip, C, T, w), d.payoff, "numpy")
    np.testing.assert_allclose(f(act, L - act, cost, 40.0, 0.3), game.A, rtol=1e-12)


def test_linear_ordering_condition_in_time_share_and_cost_rate():
    cond, rho = ordering_condition("linear")
    a_i, p_i, c_i, a_j, p_j, c_j = sp.symbols("I^a_i I^p_i C_i I^a_j I^p_j C_j", positive=True)
    de = a_i / (a_i + p_i) - a_j / (a_j + p_j)
    dk = c_i / (a_i + p_i) - c_j / (a_j + p_j)
    want = k * (de + w * dk) * (de + w / k * dk)
    assert sp.simplify(cond - want) == 0
    assert sp.simplify(rho - (1 - k) * Ip / (Ia + Ip)) == 0


def test_linear_gain_above_one_can_flip_the_ordering_with_costs():
    # own method 0: I^a 1, I^p 9, no cost (EI 0.1); method 1: I^a 0, I^p 10, cost 1.5
    # (EI 0.15): -EI prefers 0; with gain 2x the payoff prefers 1.
    act = [[1.0, 1.0], [1e-9, 1e-9]]
    pas = [[9.0, 9.0], [10.0, 10.0]]
    cost = [[0.0, 0.0], [1.5, 1.5]]
    assert ordering_agreement(act, pas, cost).agree
    rep = ordering_agreement(act, pas, cost, gain="linear:k=2", methods=["a", "b"])
    assert not rep.agree
    assert rep.best_reply_changes == [(0, 0, 1), (1, 0, 1)]
    assert "best reply to a: -EI says a, payoff says b" in rep.summary()
    # without costs every k > 0 agrees
    assert ordering_agreement(act, pas, np.zeros((2, 2)), gain="linear:k=2").agree


cells = st.lists(st.floats(0.05, 10.0), min_size=12, max_size=12)


@functools.lru_cache
def power_condition(gamma: float):
    cond, _ = ordering_condition(Gain("power", {"gamma": gamma}))
    args = sp.symbols("I^a_i I^p_i C_i I^a_j I^p_j C_j", positive=True)
    return sp.lambdify((*args, w), cond)


@settings(max_examples=60, deadline=None)
@given(v=cells, gamma=st.sampled_from([0.25, 0.5, 0.8]), weight=st.floats(0.0, 2.0))
def test_identity_always_agrees_and_condition_predicts_numeric_check(v, gamma, weight):
    a = np.array(v[0:4]).reshape(2, 2)
    p = np.array(v[4:8]).reshape(2, 2)
    cst = np.array(v[8:12]).reshape(2, 2)
    assert ordering_agreement(a, p, cst, weight=weight).agree
    gain = Gain("power", {"gamma": gamma})
    f = power_condition(gamma)
    rep = ordering_agreement(a, p, cst, gain=gain, weight=weight)
    for o in range(2):
        value = f(a[0, o], p[0, o], cst[0, o], a[1, o], p[1, o], cst[1, o], weight)
        if abs(value) > 1e-9:
            assert (value > 0) == ((0, 1, o) not in rep.disagreements)


def test_latex_output():
    tex = derive_payoff("identity").latex()
    assert tex.startswith("\\begin{align*}") and tex.endswith("\\end{align*}")
    assert "T \\left(1 - EI\\right)" in tex
    assert "eq. 5.7" in tex
    tex2 = derive_payoff("power").latex()
    assert "\\rho" in tex2 and "gamma" in tex2


def test_gain_expression_numeric_parameters():
    assert gain_expression(Gain("power", {"k": 2, "gamma": 0.5})) == 2 * sp.sqrt(SYMBOLS["x"])
    assert gain_expression("identity") == SYMBOLS["x"]


def test_thesis_tables_numeric_and_symbolic():
    from lctgames.extensive.symbolic import symbolic_tables, thesis_tables

    rng = np.random.default_rng(3)
    L = rng.uniform(2, 5, (2, 2, 2))
    act = rng.uniform(0.1, 1.5, (2, 2, 2, 2))
    model = CycleModel(
        ["noise", "repel"], act, L[:, None] - act, rng.uniform(0, 1, (2, 2, 2, 2)), weight=0.3
    )
    tabs = thesis_tables(model, 50.0)  # two schedule entries: the mean basis
    np.testing.assert_allclose(tabs.team, tabs.individual.sum(axis=0))
    np.testing.assert_allclose(tabs.individual, 50.0 * (1 + tabs.neg_ei), rtol=1e-12)
    tex = tabs.latex()
    assert tex.count("\\begin{tabular}") == 3 and "Table 5.3" in tex
    sym = symbolic_tables(2)
    assert all(r == sp.zeros(2, 2) for r in sym["residual"])
    lin = symbolic_tables(2, "linear")
    assert any(r != sp.zeros(2, 2) for r in lin["residual"])
