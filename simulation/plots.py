"""Time-series figure of a simulation (wave and hull motion as in the paper's Figs. 11-14,
then plate force, plate position, thrust and speed)."""
from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .result import SimulationResult  # noqa: E402


def plot_timeseries(res: SimulationResult, path: Path, title: str = "") -> None:
    """Write a five-panel PNG of ``res`` to ``path``."""
    o, t = res.outputs, res.t
    paper = res.variant == "paper"
    fig = Figure(figsize=(10, 11))
    ax = fig.subplots(5, 1, sharex=True)
    ax[0].plot(t, o["zeta"], color="tab:orange", label="wave ζ")
    ax[0].plot(t, o["z"], color="tab:blue", label="hull z")
    ax[0].set_ylabel("elevation (m)")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, o["Fw"] / 1e3, color="tab:blue")
    ax[1].set_ylabel("F_w (kN)")
    ax[2].plot(t, o["zt"], color="tab:green")
    ax[2].set_ylabel("plate z_t (m)")
    ax[3].plot(t, o["F_r"] if paper else o["thrust"], color="tab:red")
    ax[3].set_ylabel("jet force F_r (N)" if paper else "thrust T (N)")
    ax[4].plot(t, o["V_drag"] if paper else o["speed"], color="tab:purple")
    ax[4].set_ylabel("V_drag (m/s)" if paper else "speed U (m/s)")
    ax[4].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle(title or f"{res.variant} variant")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
