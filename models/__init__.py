"""Physics of a boat with a wave actuator: parameters, waves, hull heave, tank and valves in
two variants (``paper`` and ``consistent``), resistance, metrics. The symbolic model is built
once in :mod:`models.dynamics` and serves the simulator and the OCP alike."""
from .errors import InputError
from .parameters import Boat, Hull, Resistance, SeaState, Tank, Water, knots_to_m_s
from .paper_cases import PAPER_CASES, PaperCase, paper_case
from .waves import IrregularWave, RegularWave, Sea, WaveComponents, regular_wave

VARIANTS = ("paper", "consistent")

__all__ = ["Boat", "Hull", "Resistance", "SeaState", "Tank", "Water", "knots_to_m_s",
           "PAPER_CASES", "PaperCase", "paper_case", "InputError", "VARIANTS",
           "Sea", "RegularWave", "IrregularWave", "WaveComponents", "regular_wave"]
