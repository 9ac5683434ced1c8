"""The paper's four simulation cases (Table 2) and its published results (Tables 3-7), as data.

The tables print some cycles as one lumped column ("Cycle: 12-15" in Table 3, "Cycle: 10-11"
in Table 4). They are kept as printed: a :class:`PublishedColumn` spans ``first..last`` cycles.
Table 7's cruise speed is the mean over the printed columns (a lumped column counts once: for
Case 1 that gives 4.3123 m/s, against 4.3131 m/s if it counted four times; Table 7 says 4.312).
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import InputError
from .parameters import Boat, SeaState, knots_to_m_s

#: 4 kn, the initial speed of paper cases 1-3: the default fixed speed of the OCP, m/s.
PAPER_INITIAL_SPEED_M_S = knots_to_m_s(4.0)


@dataclass(frozen=True)
class PublishedColumn:
    """One printed column of Tables 3-6: cycles first..last with one value each."""

    first: int
    last: int
    Pc_W: float  #: P_c (Eq. 31), W
    P_W: float  #: P (Eq. 30), W
    mean_V_drag_m_s: float  #: Mean V_drag (Eq. 29), m/s


@dataclass(frozen=True)
class PaperCase:
    """One of the paper's cases: sea state, tank coefficients, initial speed, published results."""

    number: int
    frequency_hz: float
    height_m: float
    heading_deg: float
    tank_damping: float  #: b_t, N s/m
    tank_stiffness: float  #: c_t, N/m
    initial_speed_knots: float  #: the "V = 4.0 / 8.0" of the table headers
    counted_cycles: int  #: crests the paper's table counts (the last N starting before 30 s)
    columns: tuple[PublishedColumn, ...]
    cruise_speed_m_s: float  #: Table 7
    efficiency_pct: float  #: Table 7, eta

    @property
    def initial_speed(self) -> float:
        """Initial (forcing) speed, m/s."""
        return knots_to_m_s(self.initial_speed_knots)

    @property
    def sea(self) -> SeaState:
        """The case's regular wave."""
        return SeaState(self.height_m, self.frequency_hz, self.heading_deg)

    @property
    def boat(self) -> Boat:
        """The default boat (``Boat()``: the BEM hull with the plate pressure, the whole tank)
        with this case's tank coefficients (b_t, c_t)."""
        return Boat().with_tank(damping=self.tank_damping, stiffness=self.tank_stiffness)

    @property
    def paper_boat(self) -> Boat:
        """The paper's published model (:meth:`Boat.paper`: the paper's hull constants, the
        plate driven by the hull's force, the quasi-steady tank) with this case's tank
        coefficients (b_t, c_t): the boat of the paper's tables."""
        return Boat.paper().with_tank(damping=self.tank_damping, stiffness=self.tank_stiffness)

    def per_cycle(self) -> list[tuple[int, PublishedColumn]]:
        """(cycle, column) for every cycle 1..N, a lumped column repeated over its span."""
        return [(i, col) for col in self.columns for i in range(col.first, col.last + 1)]


def _cols(rows: list[tuple]) -> tuple[PublishedColumn, ...]:
    return tuple(PublishedColumn(*r) for r in rows)


PAPER_CASES: dict[int, PaperCase] = {
    1: PaperCase(1, 0.4, 1.25, 180.0, 20.0, 20.0, 4.0, 15, _cols([
        (1, 1, 9621.81, 83259.0, 4.282), (2, 2, 17842.5, 87281.0, 4.329),
        (3, 3, 24538.2, 83610.3, 4.300), (4, 4, 33914.2, 87881.9, 4.323),
        (5, 5, 39691.0, 84215.3, 4.308), (6, 6, 48778.2, 86393.9, 4.323),
        (7, 7, 54813.3, 84992.1, 4.311), (8, 8, 64200.2, 87717.9, 4.313),
        (9, 9, 69229.9, 86426.4, 4.312), (10, 10, 76613.4, 88394.4, 4.316),
        (11, 11, 81309.9, 90070.8, 4.315), (12, 15, 85393.9, 94692.0, 4.316)]),
        4.312, 63.3),
    2: PaperCase(2, 0.3, 1.25, 180.0, 20.0, 20.0, 4.0, 11, _cols([
        (1, 1, 22925.9, 79094.3, 6.127), (2, 2, 33895.2, 81552.3, 6.042),
        (3, 3, 44202.3, 81651.2, 6.060), (4, 4, 53611.8, 80870.6, 6.100),
        (5, 5, 62404.0, 80703.0, 6.120), (6, 6, 71576.6, 82948.6, 6.115),
        (7, 7, 78523.3, 86387.9, 6.107), (8, 8, 80348.3, 94915.6, 6.102),
        (9, 9, 80355.8, 105155.0, 6.102), (10, 11, 80335.9, 115362.0, 6.103)]),
        6.098, 67.9),
    3: PaperCase(3, 0.2, 1.25, 180.0, 20.0, 20.0, 4.0, 6, _cols([
        (1, 1, 2923.52, 16700.1, 4.787), (2, 2, 4407.67, 16544.7, 4.700),
        (3, 3, 5248.25, 14413.7, 4.822), (4, 4, 7055.82, 15930.3, 4.760),
        (5, 5, 8132.06, 15679.1, 4.771), (6, 6, 9455.58, 16583.0, 4.768)]),
        4.768, 38.8),
    4: PaperCase(4, 0.2, 1.25, 180.0, 25.0, 40.0, 8.0, 8, _cols([
        (1, 1, 4542.35, 27125.891, 5.428), (2, 2, 7497.1, 27643.309, 5.330),
        (3, 3, 10408.998, 28221.379, 5.259), (4, 4, 13265.786, 28631.233, 5.212),
        (5, 5, 16118.897, 29268.216, 5.183), (6, 6, 18764.279, 29821.467, 5.163),
        (7, 7, 21223.052, 30550.743, 5.144), (8, 8, 23432.669, 31532.541, 5.141)]),
        5.233, 49.5),
}


def paper_case(number: object) -> PaperCase:
    """One of the paper's four cases, by number.

    Parameters
    ----------
    number : int or str
        1-4; anything else raises :class:`InputError` (one line naming ``case``).

    Returns
    -------
    PaperCase
        ``.sea`` (the regular wave), ``.boat`` (the default boat with the case's b_t, c_t),
        ``.paper_boat`` (the paper's published model with them), ``.initial_speed`` (m/s) and
        the published results (``.columns`` of Tables 3-6, ``.cruise_speed_m_s`` and
        ``.efficiency_pct`` of Table 7).

    Examples
    --------
    >>> case = paper_case(2)
    >>> case.sea.height_m, case.sea.frequency_hz, case.boat.tank.stiffness
    (1.25, 0.3, 20.0)
    >>> case.boat.hull.kind, case.boat.tank.inertial
    ('bem', True)
    >>> case.paper_boat.hull.kind, case.paper_boat.tank.inertial
    ('paper', False)
    >>> round(case.initial_speed, 4), case.cruise_speed_m_s
    (2.0578, 6.098)
    """
    try:
        n = int(str(number))
    except ValueError:
        raise InputError("case", "one of 1, 2, 3, 4", number) from None
    if n not in PAPER_CASES:
        raise InputError("case", "one of 1, 2, 3, 4", number)
    return PAPER_CASES[n]
