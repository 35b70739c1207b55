"""Planner parameters built from command-line strings: casts, and errors that name the parameter."""

import pytest

from planner.appa import ACSParams
from planner.params import build_params


def test_strings_are_cast_to_the_field_types():
    """'20' becomes the int 20, '0.5' a float, 'false' the bool False."""
    params = build_params(ACSParams, {"ants": "20", "q0": "0.5", "keep_allocation_order": "false"})
    assert params.ants == 20 and params.q0 == 0.5 and params.keep_allocation_order is False


@pytest.mark.parametrize("key, value", [("ants", "1.5"), ("ants", 2.5), ("ants", True),
                                        ("keep_allocation_order", "maybe"), ("q0", "high")])
def test_a_value_of_the_wrong_type_names_the_parameter(key, value):
    """A fractional int, a non-boolean word or a non-number is an error naming ACSParams.<key>."""
    with pytest.raises(ValueError, match=rf"ACSParams\.{key}"):
        build_params(ACSParams, {key: value})


def test_an_instance_passes_through_and_none_gives_defaults():
    """An already built parameter object is used as is; None gives the defaults."""
    given = ACSParams(ants=3)
    assert build_params(ACSParams, given) is given
    assert build_params(ACSParams, None) == ACSParams()


def test_a_milp_warm_start_iteration_count_without_its_local_search_is_refused():
    """``warm_iterations`` counts the rounds of the ``best`` warm start: with ``warm_start=appa`` or ``none`` it
    would do nothing, and is refused naming it (the default count is accepted with any warm start)."""
    from planner.errors import ParamError
    from planner.milp import MILPParams

    with pytest.raises(ParamError, match="warm_iterations"):
        build_params(MILPParams, {"warm_start": "appa", "warm_iterations": "50"})
    assert build_params(MILPParams, {"warm_start": "none"}).warm_iterations == MILPParams().warm_iterations
    assert build_params(MILPParams, {"warm_iterations": "50"}).warm_iterations == 50
