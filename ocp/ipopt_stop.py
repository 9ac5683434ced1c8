"""IPOPT solvers that stop themselves on a wall-time limit or an interrupt.

Every ``nlpsol`` of the package is created by :func:`nlpsol`, which adds an iteration callback
reading :func:`wave_actuator_ocp.limits.should_stop`: when the limit of the running task has
passed (:func:`wave_actuator_ocp.limits.time_limit`) or Ctrl-C / SIGTERM arrived, IPOPT ends
at its next iteration with ``User_Requested_Stop`` and the caller raises the reason
(:func:`wave_actuator_ocp.limits.check`) in Python code. No exception is ever raised inside
IPOPT (CasADi would swallow it, see :mod:`wave_actuator_ocp.limits`).

The callback replaces IPOPT's own ``max_wall_time``: solvers are created once and reused
across solves and tasks (creating one costs 0.3-1.5 s at 20-60 intervals), IPOPT options are
fixed at creation (CasADi's ``change_option`` refuses them), and the remaining time differs
at every solve. The callback costs ~0.1 ms per IPOPT iteration.
"""
from __future__ import annotations

import casadi as ca

from wave_actuator_ocp.limits import should_stop


class _StopCallback(ca.Callback):
    """Iteration callback: 1 (stop) when :func:`should_stop`, else 0."""

    def __init__(self, n_x: int, n_g: int, n_p: int) -> None:
        ca.Callback.__init__(self)
        self._sizes = {"x": n_x, "f": 1, "g": n_g, "lam_x": n_x, "lam_g": n_g, "lam_p": n_p}
        self.construct("stop_check", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._sizes[ca.nlpsol_out(i)], 1)

    def eval(self, arg):
        try:
            stop = should_stop()
        except BaseException:  # noqa: BLE001 - nothing may escape into IPOPT; stop instead
            stop = True
        return [1.0 if stop else 0.0]


def _numel(nlp: dict, key: str) -> int:
    return int(nlp[key].numel()) if key in nlp else 0


def nlpsol(name: str, nlp: dict, opts: dict) -> ca.Function:
    """``casadi.nlpsol(name, "ipopt", nlp, opts)`` with the stop callback (module text)."""
    cb = _StopCallback(_numel(nlp, "x"), _numel(nlp, "g"), _numel(nlp, "p"))
    solver = ca.nlpsol(name, "ipopt", nlp, {**opts, "iteration_callback": cb})
    solver._stop_callback = cb  # the callback lives as long as the solver
    return solver
