"""Periodic optimal control of the wave actuator (docs/model.md §5): direct collocation with
IPOPT, bang-bang valve timing, schedule files and their verification.

Entry points: :func:`ocp.optimize.optimize`, :func:`ocp.optimize.write_outputs`,
:func:`ocp.verify.verify`, :class:`ocp.config.OcpConfig`.
"""
from .config import OcpConfig

__all__ = ["OcpConfig"]
