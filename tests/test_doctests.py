"""The examples in the docstrings of the public entry points run (they are the documentation
a notebook user reads first, so they must not rot). Run by their installed names: the
repository folders are mapped under ``wave_actuator_ocp``."""
from __future__ import annotations

import doctest
import importlib

import matplotlib.pyplot as plt
import pytest

#: Modules whose docstring examples are cheap enough to run in every test run.
MODULES = (
    "wave_actuator_ocp",
    "wave_actuator_ocp.api",
    "wave_actuator_ocp.models.paper_cases",
    "wave_actuator_ocp.models.parameters",
    "wave_actuator_ocp.ocp.config",
    "wave_actuator_ocp.ocp.objectives",
    "wave_actuator_ocp.ocp.plots",
    "wave_actuator_ocp.ocp.result",
    "wave_actuator_ocp.ocp.solver_options",
    "wave_actuator_ocp.simulation.valves",
    "wave_actuator_ocp.studies.plots",
    "wave_actuator_ocp.studies.study",
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    mod = importlib.import_module(name)
    try:
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                              verbose=False)
    finally:
        plt.close("all")
    assert res.attempted > 0, f"{name} has no examples"
    assert res.failed == 0
