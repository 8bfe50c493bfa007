"""Pictures of a sequencing run (matplotlib, Agg backend, imported on use).

- :func:`convergence_png`: best and mean cost per generation (seed 1 Fig. 18,
  seed 2 Fig. 13).
- :func:`paths_png`: top view of each robot's path over the block (seed 1 Fig. 17):
  welds as solid lines, travel between them dashed, robots' zones shaded.
- :func:`sparkline`: the convergence as one line of text for the terminal report.
"""

from __future__ import annotations

from pathlib import Path

_BARS = "▁▂▃▄▅▆▇█"


def sparkline(values, width: int = 60) -> str:
    """A one-line text chart of ``values`` (down-sampled to ``width`` characters)."""
    v = [float(x) for x in values]
    if not v:
        return ""
    if len(v) > width:
        step = len(v) / width
        v = [v[int(i * step)] for i in range(width - 1)] + [v[-1]]
    lo, hi = min(v), max(v)
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        return _BARS[0] * len(v)
    return "".join(_BARS[min(len(_BARS) - 1, int((x - lo) / (hi - lo) * (len(_BARS) - 1) + 0.5))] for x in v)


def _figure(size_in: tuple[float, float]):
    """A matplotlib figure drawn by the Agg canvas (no pyplot: its import and global
    figure registry cost more than the drawing)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=100)
    FigureCanvasAgg(fig)
    return fig


def convergence_png(path: Path, best, mean, *, title: str, unit: str) -> Path:
    """Write the best/mean-per-generation chart to ``path`` (PNG)."""
    fig = _figure((6.4, 3.6))
    ax = fig.subplots()
    g = list(range(len(best)))
    ax.plot(g, best, label="best", color="tab:blue")
    if mean:
        ax.plot(list(range(len(mean))), mean, label="mean", color="tab:orange", alpha=0.8)
    ax.set_xlabel("generation")
    ax.set_ylabel(f"cost [{unit}]")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    return path


def paths_png(path: Path, robots: list[dict], zones: list[tuple[str, float, float]] | None = None,
              title: str = "") -> Path:
    """Top view (X, Y in mm) of every robot's path.

    Parameters
    ----------
    robots : list of dict
        ``{"name": str, "welds": [((x0, y0), (x1, y1)), ...]}`` in weld order and
        direction (start → end of each weld as welded).
    zones : list of (name, x_min_mm, x_max_mm), optional
    """
    import matplotlib

    fig = _figure((7.0, 5.0))
    ax = fig.subplots()
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, x0, x1) in enumerate(zones or []):
        ax.axvspan(x0, x1, color=colors[i % len(colors)], alpha=0.08)
        ax.text(0.5 * (x0 + x1), 1.0, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                fontsize=8)
    from matplotlib.collections import LineCollection

    for i, r in enumerate(robots):
        col = colors[i % len(colors)]
        welds = [(tuple(a), tuple(b)) for a, b in r["welds"]]
        # one collection per kind (not one artist per weld): fast for hundreds of seams
        travel = [(welds[k - 1][1], welds[k][0]) for k in range(1, len(welds))]
        if travel:
            ax.add_collection(LineCollection(travel, linestyles="--", linewidths=0.8, colors=col, alpha=0.7))
        if welds:
            ax.add_collection(LineCollection(welds, linewidths=2.2, colors=col))
            ax.plot([a[0] for a, _ in welds], [a[1] for a, _ in welds], ls="none", marker="o", ms=2.5, color=col)
        ax.plot([], [], color=col, label=r["name"])
    ax.autoscale_view()
    ax.set_xlabel("X [mm]")
    ax.set_ylabel("Y [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title)
    if robots:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    return path
