"""Packed vectors, each defined once as an ordered tuple of named fields with sizes.

The CasADi Functions of :mod:`models.dynamics` take their inputs as flat vectors (``sea``,
``tank``, ``hyd``, ``forcing``) and the simulators pack everything a segment needs into one
parameter vector; their states (:data:`STATE`, :data:`STATE_COLUMNS`, the collocated and
forced forms), the openings u (:data:`OPENINGS`) and the irregular-sea step's state and
stacked forcings (:data:`STEP_STATE`, :data:`STEP_FORCING`) are flat vectors too. A
:class:`Layout` is the single place that says which entry is which: code elsewhere names the
field (``SEA.index("omega")``, ``SIM_PARAMS.slice("tank")``, ``STATE.index("zt")``) instead
of writing its position.

>>> SEA.index("omega"), SEA.size
(1, 4)
>>> SIM_PARAMS.slice("tank")
slice(6, 11, None)
>>> STATE_COLUMNS.span("V_out", "V_in")
slice(5, 7, None)
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Layout:
    """An ordered packing of named fields into a flat vector.

    Parameters
    ----------
    name : str
        Name of the vector (for messages and CasADi symbols).
    fields : tuple of (str, int)
        The fields in order, each with its size (number of entries, >= 1).
    """

    name: str
    fields: tuple[tuple[str, int], ...]
    _offsets: dict[str, tuple[int, int]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        offsets: dict[str, tuple[int, int]] = {}
        start = 0
        for fname, size in self.fields:
            if fname in offsets or int(size) < 1:
                raise ValueError(f"layout {self.name}: field {fname!r} repeated or of size "
                                 f"{size} (need unique names of size >= 1)")
            offsets[fname] = (start, int(size))
            start += int(size)
        object.__setattr__(self, "_offsets", offsets)

    @classmethod
    def scalars(cls, name: str, names: tuple[str, ...]) -> "Layout":
        """A layout of scalar fields ``names`` (each of size 1)."""
        return cls(name, tuple((n, 1) for n in names))

    @property
    def names(self) -> tuple[str, ...]:
        """The field names in order."""
        return tuple(n for n, _ in self.fields)

    @property
    def size(self) -> int:
        """Length of the packed vector."""
        return sum(s for _, s in self.fields)

    def _field(self, fname: str) -> tuple[int, int]:
        try:
            return self._offsets[fname]
        except KeyError:
            raise KeyError(f"layout {self.name} has no field {fname!r} "
                           f"(fields: {', '.join(self.names)})") from None

    def index(self, fname: str) -> int:
        """Position of the scalar field ``fname`` in the packed vector."""
        start, size = self._field(fname)
        if size != 1:
            raise KeyError(f"layout {self.name}: field {fname!r} has {size} entries; "
                           "use slice()")
        return start

    def slice(self, fname: str) -> slice:
        """Positions of field ``fname`` (any size) in the packed vector."""
        start, size = self._field(fname)
        return slice(start, start + size)

    def span(self, first: str, last: str) -> slice:
        """Positions of the fields ``first`` through ``last`` (in layout order), one slice."""
        start, stop = self.slice(first).start, self.slice(last).stop
        if stop <= start:
            raise KeyError(f"layout {self.name}: field {last!r} comes before {first!r}")
        return slice(start, stop)

    def get(self, vec: Any, fname: str) -> Any:
        """Field ``fname`` of ``vec``: an element for a scalar field, else a sub-vector."""
        start, size = self._field(fname)
        return vec[start] if size == 1 else vec[start:start + size]

    def unpack(self, vec: Any) -> dict[str, Any]:
        """Every field of ``vec`` (numpy array or CasADi SX/MX/DM) by name, in order; scalar
        fields as elements, the others as sub-vectors."""
        return {fname: self.get(vec, fname) for fname in self.names}

    def pack(self, **values: Any) -> Any:
        """The packed vector of ``values`` (every field, by name).

        Numbers and arrays give a 1-D float numpy array; if any value is a CasADi SX/MX the
        result is their ``vertcat``.
        """
        missing = [n for n in self.names if n not in values]
        extra = [n for n in values if n not in self._offsets]
        if missing or extra:
            raise KeyError(f"layout {self.name}: missing {missing}, unknown {extra}")
        parts = [values[n] for n in self.names]
        if any(isinstance(v, (ca.SX, ca.MX)) for v in parts):
            return ca.vertcat(*parts)
        out = np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)).ravel()
                              for v in parts])
        if out.size != self.size:
            raise ValueError(f"layout {self.name}: packed {out.size} entries, want {self.size}")
        return out

    def sym(self, kind: type = ca.SX) -> Any:
        """A CasADi symbol (``kind`` = ``ca.SX`` or ``ca.MX``) of the whole vector."""
        return kind.sym(self.name, self.size)


#: ``sea`` input of the model Functions: one regular component met at the boat.
SEA = Layout.scalars("sea", ("A0", "omega", "k", "cos_phi"))  # m, rad/s, rad/m, -
#: ``tank`` input: damping (N s/m), stiffness (N/m), nozzle area (m^2), inlet area (m^2),
#: discharge coefficient (-).
TANK = Layout.scalars("tank", ("b_t", "c_t", "A2", "A_in", "C_dis"))
#: ``hyd`` input of the consistent Functions: water-column lengths (m), plate mass (kg),
#: tank-water inertia switch (0/1), spring neutral position (m), tank header h_0 (m: the water
#: height above the plate at the top of its stroke).
HYD = Layout.scalars("hyd", ("L_out", "L_in", "m_p", "water_inertia", "z_n", "h_0"))
#: ``forcing`` input of the forced forms: the wave at the boat (m, m/s, m/s^2), the hull's heave
#: (m, m/s, m/s^2) and the plate force F_w (N).
FORCING = Layout.scalars("forcing", ("zeta", "zeta_dot", "zeta_ddot", "z", "z_dot", "z_ddot",
                                     "Fw"))
#: Packed parameters of the consistent simulator's compiled Functions (one segment):
#: openings, sea, tank, hyd, blocked flag, surge switch (the inputs of ``rhs`` after x).
SIM_PARAMS = Layout("prm", (("u", 2), ("sea", SEA.size), ("tank", TANK.size),
                            ("hyd", HYD.size), ("blocked", 1), ("surge", 1)))
#: Packed parameters of the paper simulator's compiled Function (the inputs of the paper
#: ``rhs`` after x).
PAPER_PARAMS = Layout("prm", (("gate", 1), ("stop", 1), ("fw_override", 1),
                              ("use_override", 1), ("sea", SEA.size), ("tank", TANK.size),
                              ("speed0", 1), ("hydro_force", 1), ("keep_stop_force", 1),
                              ("drag_area", 1)))

#: Openings of the two valves, 0..1 (-): the ``u`` input of the consistent Functions.
OPENINGS = Layout.scalars("u", ("outlet", "inlet"))
#: State of the exact quasi-steady form (``rhs``): heave (m), heave rate (m/s), plate position
#: z_t (m), wave phase theta (rad), boat speed U (m/s).
STATE = Layout.scalars("x", ("z", "z_dot", "zt", "theta", "speed"))
#: State of the exact water-column form (``inertial_rhs``): :data:`STATE` and the outlet and
#: inlet column velocities V_out, V_in (m/s).
STATE_COLUMNS = Layout.scalars("x", STATE.names + ("V_out", "V_in"))
#: Collocated state of the quasi-steady form (``smooth``): z (m), z' (m/s), z_t (m).
COLLOCATED = Layout.scalars("x", ("z", "z_dot", "zt"))
#: Collocated state of the water-column form (``inertial_smooth``): :data:`COLLOCATED` and
#: V_out, V_in (m/s).
COLLOCATED_COLUMNS = Layout.scalars("x", COLLOCATED.names + ("V_out", "V_in"))
#: Algebraic variable of ``smooth`` and ``forced_smooth``: the signed orifice velocity w (m/s).
ALGEBRAIC = Layout.scalars("z", ("w",))
#: Algebraic variables of ``inertial_smooth``: tank pressure (Pa), column accelerations
#: V_out', V_in' (m/s^2).
COLUMN_ALGEBRAIC = Layout.scalars("z", ("p", "a_out", "a_in"))
#: State of the forced form (``forced``): z_t (m), U (m/s).
FORCED_STATE = Layout.scalars("x", ("zt", "speed"))
#: State of the forced collocated form (``forced_smooth``): z_t (m).
FORCED_COLLOCATED = Layout.scalars("x", ("zt",))
#: State of the paper variant (``rhs`` of the paper model): z (m), z' (m/s), z_t (m),
#: theta (rad).
PAPER_STATE = Layout.scalars("x", ("z", "z_dot", "zt", "theta"))
#: Collocated state of the paper variant's OCP (plate on its stop): z (m), z' (m/s).
PAPER_COLLOCATED = Layout.scalars("x", ("z", "z_dot"))
#: Control of the paper variant's OCP: the outlet gate, 0..1 (-).
PAPER_OPENINGS = Layout.scalars("u", ("gate",))
#: State of the irregular-sea RK4 step (simulation/irregular.py), before its quadratures (which
#: follow it): z_t (m), U (m/s), distance run x (m), openings in effect (-), the previous
#: step's tank pressure (Pa).
STEP_STATE = Layout("X", (("zt", 1), ("speed", 1), ("x", 1), ("u", OPENINGS.size),
                          ("p_prev", 1)))
#: Stage state of that RK4 step, before the quadratures: z_t (m), U (m/s), x (m).
STEP_STAGE = Layout.scalars("s", ("zt", "speed", "x"))
#: Forcing of one RK4 step: :data:`FORCING` at the step's start, middle and end.
STEP_FORCING = Layout("F", (("start", FORCING.size), ("mid", FORCING.size),
                            ("end", FORCING.size)))
#: Gains of that step: surge (0 holds the speed), plate (speeds the plate up in the pilot), -.
STEP_GAINS = Layout.scalars("gain", ("surge", "plate"))
