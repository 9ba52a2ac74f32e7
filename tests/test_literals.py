"""Value literals: what `set` reads and `get` prints."""

import math

import numpy as np
import pytest

from sotshell.errors import ArgError
from sotshell.language.literals import (Flags, format_matrix, format_vector, parse_bool, parse_double,
                                        parse_flags, parse_homogeneous, parse_matrix, parse_vector)


@pytest.mark.parametrize("text,value", [("0.64", 0.64), ("-1e-3", -1e-3), ("inf", math.inf), ("+inf", math.inf),
                                        ("-inf", -math.inf)])
def test_doubles(text, value):
    assert parse_double(text) == value


def test_nan():
    assert math.isnan(parse_double("nan"))


def test_bools():
    assert [parse_bool(t) for t in ("true", "false", "1", "0")] == [True, False, True, False]
    with pytest.raises(ArgError):
        parse_bool("maybe")


def test_vector_and_its_size_check():
    np.testing.assert_array_equal(parse_vector("[3](0,-0,0.64)"), [0, 0, 0.64])
    assert math.copysign(1, parse_vector("[3](0,-0,0.64)")[1]) == -1
    with pytest.raises(ArgError, match="size 3 but has 2"):
        parse_vector("[3](1,2)")
    assert parse_vector("[0]()").shape == (0,)


def test_matrix_row_by_row():
    m = parse_matrix("[2,3]((1,0,0),(0,1,0))")
    np.testing.assert_array_equal(m, [[1, 0, 0], [0, 1, 0]])
    with pytest.raises(ArgError, match="2 rows but has 1"):
        parse_matrix("[2,3]((1,0,0))")


def test_homogeneous_must_be_rigid():
    ok = "[4,4]((1,0,0,0.1),(0,1,0,0),(0,0,1,0),(0,0,0,1))"
    assert parse_homogeneous(ok)[0, 3] == 0.1
    with pytest.raises(ArgError, match="rigid"):
        parse_homogeneous("[4,4]((2,0,0,0),(0,1,0,0),(0,0,1,0),(0,0,0,1))")
    with pytest.raises(ArgError, match="last row"):
        parse_homogeneous("[4,4]((1,0,0,0),(0,1,0,0),(0,0,1,0),(0,0,1,1))")


def bits(f: Flags, n=8):
    return [int(f(i)) for i in range(n)]


def test_flags_rightmost_is_bit_zero():
    assert bits(parse_flags("000111")) == [1, 1, 1, 0, 0, 0, 0, 0]
    assert bits(parse_flags("10")) == [0, 1, 0, 0, 0, 0, 0, 0]


def test_flags_ellipsis_extends_the_first_digit():
    assert bits(parse_flags("...1")) == [1] * 8
    assert bits(parse_flags("...10")) == [0, 1, 1, 1, 1, 1, 1, 1]
    assert bits(parse_flags("...01")) == [1, 0, 0, 0, 0, 0, 0, 0]


def test_flags_ranges_and_negation():
    assert bits(parse_flags("#2:5")) == [0, 0, 1, 1, 1, 1, 0, 0]
    assert bits(parse_flags("#3:")) == [0, 0, 0, 1, 1, 1, 1, 1]
    assert bits(parse_flags("#!0:2")) == [0, 0, 0, 1, 1, 1, 1, 1]
    assert bits(parse_flags("#!1:1")) == [1, 0, 1, 1, 1, 1, 1, 1]


def test_flags_combine_and_print_back():
    a, b = parse_flags("0011"), parse_flags("0110")
    assert bits(a & b) == [0, 1, 0, 0, 0, 0, 0, 0]
    assert bits(a | b) == [1, 1, 1, 0, 0, 0, 0, 0]
    for text in ["000111", "...1", "...10", "#2:5", "#3:", "#!0:2", "0"]:
        f = parse_flags(text)
        assert parse_flags(str(f)) == f, text
    np.testing.assert_array_equal(parse_flags("#2:3").indices(6), [2, 3])


def test_bad_flags():
    for t in ["012", "#5:2", "...", "abc"]:
        with pytest.raises(ArgError):
            parse_flags(t)


def test_vector_and_matrix_print_as_literals():
    v = np.array([0.0, -1.5, 1e-12, math.inf])
    np.testing.assert_array_equal(parse_vector(format_vector(v)), v)
    m = np.arange(6.0).reshape(2, 3) / 7
    np.testing.assert_array_equal(parse_matrix(format_matrix(m)), m)
