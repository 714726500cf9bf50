"""What people read: rounding noise prints as 0, sympy conditions print as math, and demo
options that do not apply to the chosen data are refused."""

import json

import numpy as np

from lctgames.core.numeric import clean_zero
from lctgames.extensive import model_from_dict
from lctgames.extensive.symbolic import OrderingCondition, ordering_condition, thesis_tables

MODEL = {
    "methods": ["repel", "aggr"],
    "active": [[2.0, 3.0], [1.0, 4.0]],
    "passive": [[8.0, 7.0], [9.0, 6.0]],
    "cost": [[0.5, 0.8], [0.2, 1.5]],
}


def test_clean_zero_is_relative_to_the_scale():
    assert clean_zero(1.3e-15) == 0.0
    assert clean_zero(1.3e-15, scale=1e-20) == 0.0  # the scale never shrinks below 1
    assert clean_zero(-2e-7, scale=1e3) == -2e-7
    assert clean_zero(-2e-7, scale=1e3, rel=1e-9) == 0.0
    np.testing.assert_array_equal(clean_zero([1e-16, 0.5, -3e-14]), [0.0, 0.5, 0.0])


def test_tree_report_prints_an_exact_reduction_as_zero(tmp_path, cli):
    path = tmp_path / "model.json"
    path.write_text(json.dumps(MODEL))
    code, out, err = cli("tree", path, "--horizon", "60")
    assert code == 0, err
    # the tree and K*u agree to rounding error (about 7e-15 here): printed as 0
    assert "max |tree - K*u| = 0 (relative 0)" in out
    assert "regret 0, 0 (an equilibrium of the tree)" in out
    assert not [w for w in out.split() if "e-1" in w], out


def test_thesis_tables_print_a_zero_payoff_as_zero():
    # passive 0.3 against weight 3 x cost 0.1: the payoff 0.3 - 0.30000000000000004
    model = model_from_dict(
        {
            "methods": ["a", "b"],
            "active": [[1.0, 1.0], [1.0, 1.0]],
            "passive": [[0.3, 2.0], [2.0, 2.0]],
            "cost": [[0.1, 0.1], [0.1, 0.1]],
            "weight": 3.0,
        },
        "noise",
    )
    tabs = thesis_tables(model, 13.0)
    assert 0 < abs(tabs.individual[0, 0, 0]) < 1e-12  # the raw value is rounding noise
    text = tabs.latex()
    assert "a & 0, 0 &" in text
    assert "e-1" not in text


def test_ordering_condition_prints_as_an_inequality_and_still_unpacks():
    cond = ordering_condition({"type": "power", "gamma": 0.5})
    assert isinstance(cond, OrderingCondition)
    text = str(cond)
    assert not text.startswith("(") and "> 0" in text and "where rho =" in text
    assert cond._repr_latex_().startswith("$") and r"> 0" in cond.latex()
    condition, rho = cond
    assert condition == cond.condition and rho == cond.rho
    assert ordering_condition("identity").rho == 0


def test_demo_refuses_synthetic_options_for_foraging_data(cli):
    for args in (["--agents", "5"], ["--trials", "3", "--minutes", "2"]):
        code, out, err = cli("demo", *args)
        assert code == 2 and out == ""
        assert "apply to --data synthetic" in err or "applies to --data synthetic" in err
        assert err.count("\n") == 1 and args[0] in err


def test_demo_uses_the_synthetic_options(cli):
    code, out, err = cli("demo", "--data", "synthetic", "--agents", "4", "--trials", "2")
    assert code == 0, err
    assert "synthetic model, 4 robots x 20 min" in out
    assert "in 2 trials" in out
