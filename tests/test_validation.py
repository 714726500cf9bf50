"""Shared validators and run seeds (lctgames.core.validation)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.core.validation import (
    MAX_MAGNITUDE,
    check_nonnegative,
    check_number,
    check_positive,
    check_unit,
    concrete_seed,
)
from lctgames.errors import LctInputError

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)


@given(ANY_FLOAT)
def test_unit_accepts_exactly_the_closed_or_half_open_interval(x):
    for open_low, inside in ((False, 0.0 <= x <= 1.0), (True, 0.0 < x <= 1.0)):
        if inside:
            assert check_unit("beta", x, open_low=open_low) == x
        else:
            interval = r"\(0, 1\]" if open_low else r"\[0, 1\]"
            with pytest.raises(LctInputError, match=f"beta must be (a number in {interval}|a f)"):
                check_unit("beta", x, open_low=open_low)


@given(ANY_FLOAT)
def test_positive_and_nonnegative_accept_finite_numbers_in_range(x):
    finite = math.isfinite(x) and abs(x) <= MAX_MAGNITUDE
    for check, inside in (
        (check_positive, finite and x > 0),
        (check_nonnegative, finite and x >= 0),
    ):
        if inside:
            assert check("T", x) == x
        else:
            with pytest.raises(LctInputError, match="^T must be a"):
                check("T", x)


@pytest.mark.parametrize("bad", [True, False, "0.5", None, [0.5], np.bool_(True)])
def test_non_numbers_and_bools_are_rejected_naming_the_parameter(bad):
    for check in (check_number, check_unit, check_positive, check_nonnegative):
        with pytest.raises(LctInputError, match="^rho must be"):
            check("rho", bad)


def test_numpy_scalars_are_plain_floats():
    x = check_unit("beta", np.float32(0.25))
    assert type(x) is float and x == 0.25
    assert type(check_positive("T", np.int64(3))) is float


def test_concrete_seed_keeps_integers_and_none():
    assert concrete_seed(None) is None
    assert concrete_seed(0) == 0 and concrete_seed(np.int64(12)) == 12
    assert type(concrete_seed(np.int64(12))) is int
    for bad in (-1, True):
        with pytest.raises(LctInputError, match="seed"):
            concrete_seed(bad)
    with pytest.raises(LctInputError, match="seed"):
        concrete_seed("abc")


def test_concrete_seed_draws_one_integer_from_a_generator():
    g = np.random.default_rng(5)
    a, b = concrete_seed(g), concrete_seed(g)
    assert isinstance(a, int) and 0 <= a < 2**63
    assert a != b  # the generator advanced
    # the same generator state gives the same integer
    assert concrete_seed(np.random.default_rng(5)) == a
    # seed sequences and integer lists are drawn from too, deterministically
    ss = np.random.SeedSequence(9)
    assert concrete_seed(ss) == concrete_seed(np.random.SeedSequence(9))
    assert concrete_seed([1, 2]) == concrete_seed([1, 2]) != concrete_seed([2, 1])
