"""Every registered planner passes the public conformance check (sedmag.checks)."""

import pytest

from sedmag.checks import check_planner
from sedmag.planners import get_planner, planner_names


@pytest.mark.parametrize("name", planner_names())
def test_registered_planner_conforms(name):
    check_planner(get_planner(name), seeds=(0, 1))


def test_every_contract_name_is_registered():
    required = {"sedmag", "ssedmag", "ssedmag-reduced", "ssedmag-reduced-balanced", "zcurve",
                "dreams"}  # SPEC section 7
    assert required <= set(planner_names())
