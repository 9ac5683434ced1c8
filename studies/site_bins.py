"""The counted sea bins of a site's scatter diagram, their keys and the occurrence-weighted
site mean: what the site study (:mod:`studies.site`) and its irregular figures
(:mod:`studies.site_irregular`) both read."""
from __future__ import annotations

import math

from wave_actuator_ocp.models.scatter import ScatterDiagram, SiteBin


def bin_key(i: int) -> str:
    """Folder name of the i-th counted sea bin."""
    return f"bin{i:03d}"


def sea_bins(diagram: ScatterDiagram) -> list[SiteBin]:
    """The counted bins that are seas (not calms), in the diagram's order."""
    return [b for b in diagram.bins if b.status == "sea"]


def site_mean(diagram: ScatterDiagram, speeds: dict[str, float]) -> tuple[float, list[str]]:
    """sum_i p_i U_i over the counted rows (calms at U = 0), m/s, and the sea bins without a
    speed (then NaN)."""
    total, missing = 0.0, []
    for i, b in enumerate(sea_bins(diagram)):
        u = speeds.get(bin_key(i), math.nan)
        if not math.isfinite(u):
            missing.append(bin_key(i))
        total += b.probability * u
    return (math.nan if missing else total), missing
