"""wave-actuator-ocp: optimal control of boats driven by a passive wave actuator.

A flexible tank under the hull is compressed by the waves; water jets out of a nozzle and
pushes the boat, springs and an inlet valve refill it. This package models it in two variants
(``paper``, the founding paper's equations; ``consistent``, the physically consistent one),
simulates it, finds the periodic optimal valve timing with CasADi + IPOPT and checks that
timing by forward simulation. The model is documented in ``docs/model.md``.

Examples
--------
>>> import numpy as np
>>> import wave_actuator_ocp as wao
>>> case = wao.paper_case(2)
>>> case.sea
RegularWave(height_m=1.25, frequency_hz=0.3, heading_deg=180.0, gravity=9.81, phase_rad=0.0)
>>> res = wao.optimize(case.sea, boat=case.boat, intervals=20)
>>> res.status
'Solve_Succeeded'
>>> outlet, inlet = res.schedule.sample(phase_deg=np.linspace(0, 360, 5))
>>> outlet.shape
(5,)
"""
from .api import case_boat, default_boat, optimize, read_schedule, simulate, sweep, verify
from .models import (PAPER_CASES, Boat, Hull, InputError, IrregularWave, PaperCase,
                     RegularWave, Resistance, Sea, SeaState, Tank, Water, knots_to_m_s,
                     paper_case)
from .models.hull import BemHull, hull_for
from .ocp.config import OcpConfig
from .ocp.objectives import OBJECTIVES, Objective
from .ocp.plots import plot_solution, plot_verification
from .ocp.result import OptimizationResult
from .ocp.schedule_io import SchedulePair
from .ocp.verify import Verification
from .simulation.plots import plot_timeseries
from .simulation.result import SimulationResult
from .simulation.valves import PhaseSchedule
from .studies.matrix import read_matrix
from .studies.plots import plot_heat_map
from .studies.site import SiteSettings
from .studies.site_report import site_study
from .studies.spectral import SpectralStudy, spectral_study
from .studies.study import Study, load_study, study_from_grid
from .studies.sweep import SweepSummary

__version__ = "0.1.0"

__all__ = [
    # sea states, boat, paper cases
    "Sea", "RegularWave", "IrregularWave", "SeaState", "Boat", "Hull", "Tank", "Water",
    "Resistance", "paper_case", "PaperCase", "PAPER_CASES", "knots_to_m_s", "case_boat",
    "default_boat",
    # hull hydrodynamics: the paper's constants (Hull) or a BEM database (BemHull)
    "BemHull", "hull_for",
    # one sea state
    "simulate", "SimulationResult", "PhaseSchedule", "optimize", "OcpConfig", "OBJECTIVES",
    "Objective", "OptimizationResult", "verify", "Verification", "read_schedule",
    "SchedulePair",
    # many sea states
    "sweep", "Study", "load_study", "study_from_grid", "SweepSummary", "read_matrix",
    "SpectralStudy", "spectral_study",
    # one design for a site
    "site_study", "SiteSettings",
    # figures (drawn into given Axes)
    "plot_solution", "plot_verification", "plot_heat_map", "plot_timeseries",
    # errors
    "InputError",
]
