"""Time-series figure of a simulation (wave and hull motion as in the paper's Figs. 11-14,
then plate force, plate position, thrust and speed)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .result import SimulationResult


def panel_axes(ax: Any, n: int, figsize: tuple[float, float], sharex: bool = True
               ) -> np.ndarray:
    """``n`` stacked Axes: the given ones (a sequence of at least ``n``), or a new pyplot
    figure's when ``ax`` is None (shown inline in a notebook; no backend is chosen here)."""
    if ax is None:
        import matplotlib.pyplot as plt
        _, axs = plt.subplots(n, 1, figsize=figsize, sharex=sharex, squeeze=False)
        return axs[:, 0]
    axs = np.atleast_1d(np.asarray(ax, dtype=object)).ravel()
    if axs.size < n:
        raise ValueError(f"need {n} Axes, got {axs.size}")
    return axs[:n]


def prefetch_figure_modules() -> None:
    """Import matplotlib's figure and Agg modules in a background thread (about 0.3 s), so
    that a command which will write a PNG has them by then: the import runs while the main
    thread is in compiled code that releases the GIL (CasADi building an NLP solver). A
    failure is left for the real import to report."""
    import threading  # noqa: PLC0415

    def load() -> None:
        try:
            import matplotlib.backends.backend_agg  # noqa: F401, PLC0415
            import matplotlib.figure  # noqa: F401, PLC0415
        except Exception:  # noqa: BLE001 - reported by the import that needs them
            pass
    threading.Thread(target=load, name="prefetch-matplotlib", daemon=True).start()


def file_axes(n: int, figsize: tuple[float, float], dpi: float = 100.0, sharex: bool = True):
    """(figure, ``n`` stacked Axes) of a figure that is only written to a file: a bare
    :class:`matplotlib.figure.Figure`, outside pyplot, so no backend is involved."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize, dpi=dpi)
    axs = fig.subplots(n, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, axs


def save_figure(fig, path: Path, dpi: float | None = None) -> Path:
    """Lay out and write a figure from :func:`file_axes` (PNG by the file suffix)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    return path


def plot_timeseries(res: SimulationResult, path: Path | None = None, title: str = "",
                    ax: Any = None) -> np.ndarray:
    """Five panels of ``res`` (wave and hull, F_w, z_t, thrust, speed) into ``ax`` (five
    Axes; None: a new figure); with ``path``, a PNG written there instead. Returns the Axes."""
    o, t = res.outputs, res.t
    paper = res.variant == "paper"
    fig = None
    if path is not None:
        fig, ax = file_axes(5, (10, 11), dpi=110)
    ax = panel_axes(ax, 5, (10, 11))
    ax[0].plot(t, o["zeta"], color="tab:orange", label="wave ζ")
    ax[0].plot(t, o["z"], color="tab:blue", label="hull z")
    ax[0].set_ylabel("elevation (m)")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, o["Fw"] / 1e3, color="tab:blue")
    ax[1].set_ylabel("plate force F_w (kN)")
    ax[2].plot(t, o["zt"], color="tab:green")
    ax[2].set_ylabel("plate z_t (m)")
    ax[3].plot(t, o["F_r"] if paper else o["thrust"], color="tab:red")
    ax[3].set_ylabel("jet force F_r (N)" if paper else "thrust T (N)")
    ax[4].plot(t, o["V_drag"] if paper else o["speed"], color="tab:purple")
    ax[4].set_ylabel("V_drag (m/s)" if paper else "speed U (m/s)")
    ax[4].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].figure.suptitle(title or f"{res.variant} variant")
    if fig is not None:
        save_figure(fig, path, dpi=110)
    return ax
