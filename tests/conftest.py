"""Shared fixtures: the paper's jumps, simulated once per session."""

import itertools

import pytest

from biped.jump import simulate
from biped.parameters import Parameters

CASES = [f"{c}-{p}" for c, p in itertools.product(("config1", "config2"), ("paper", "zero-force"))]


def params_of(case: str) -> Parameters:
    config, profile = case.split("-", 1)
    return Parameters.configuration(config, profile=profile)


_cache = {}


def jump(case: str, formulation: str = "reduced", **changes):
    key = (case, formulation, tuple(sorted(changes.items())))
    if key not in _cache:
        _cache[key] = simulate(params_of(case).replace(**changes), formulation)
    return _cache[key]


@pytest.fixture(params=CASES)
def case(request):
    return request.param
