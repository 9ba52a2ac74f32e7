"""The level interface an inequality solver reads (issue 20, for the HQP solver): a level may carry bounds
lo <= J qdot <= hi, stacked like its rows; the strict solver's rows are the same with or without them."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell.control.stacked import StackedRows


def _levels(rows: StackedRows, with_bounds: bool) -> None:
    rng = np.random.default_rng(4)
    rows.reset(5)
    rows.add_level([rng.standard_normal((2, 5))], [rng.standard_normal(2)], -2.0)
    b = (np.array([-1.0, -np.inf, 0.0]), np.array([1.0, 2.0, np.inf])) if with_bounds else None
    rows.add_level([rng.standard_normal((1, 5)), rng.standard_normal((2, 5))],
                   [rng.standard_normal(1), rng.standard_normal(2)], -1.0, bounds=b)
    rows.add_level([rng.standard_normal((1, 5))], [rng.standard_normal(1)], -0.5)


def test_bounds_are_stacked_like_the_rows():
    rows = StackedRows()
    _levels(rows, True)
    assert rows.bounded_levels() == (1,)
    lo, hi = rows.assemble_bounds()
    np.testing.assert_array_equal(lo, [-np.inf, -np.inf, -1.0, -np.inf, 0.0, -np.inf])
    np.testing.assert_array_equal(hi, [np.inf, np.inf, 1.0, 2.0, np.inf, np.inf])
    J, e = rows.assemble()
    assert J.shape == (6, 5) and lo.shape == e.shape


def test_an_equality_stack_has_no_bounds_and_the_same_rows():
    a, b = StackedRows(), StackedRows()
    _levels(a, True)
    _levels(b, False)
    assert b.assemble_bounds() is None and b.bounded_levels() == ()
    Ja, ea = a.assemble()
    Jb, eb = b.assemble()
    np.testing.assert_array_equal(Ja, Jb)
    np.testing.assert_array_equal(ea, eb)
    a.reset(5)  # the next tick starts without bounds
    assert a.assemble_bounds() is None


def test_bounds_of_another_size_are_refused_naming_the_level():
    rows = StackedRows()
    rows.reset(3)
    rows.add_level([np.eye(3)], [np.zeros(3)], -1.0)
    with pytest.raises(ValueError) as info:
        rows.add_level([np.eye(2, 3)], [np.zeros(2)], -1.0, bounds=(np.zeros(3), np.ones(3)))
    assert "for a level of 2 rows" in info.value.args[0] and info.value.args[1] == 1
