"""Pictures of missions: map snapshots with path and FOV footprints (as Figs. 8-9), a GIF, POD curves."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw(ax, scenario, result, t: int, title: str | None = None) -> None:
    from matplotlib.patches import Circle

    pc = result.maps[t - 1] if result.maps else scenario.prior
    w, h = scenario.extent
    ax.imshow(pc, origin="lower", extent=(0, w, 0, h), cmap="viridis", interpolation="nearest")
    pts = [p for p in result.positions[:t] if p is not None]
    if pts:
        xs, ys = zip(*pts)
        ax.plot(xs, ys, "-", color="white", lw=1.0, alpha=0.9)
        ax.plot(xs[-1], ys[-1], "o", color="red", ms=4)
        for x, y in pts[-6:]:
            ax.add_patch(Circle((x, y), scenario.sensor.fov_radius, fill=False, color="orange", lw=0.8))
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_title(title or f"t = {t}, POD = {result.cumulative_pod[t - 1]:.3f}", fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def snapshots(scenario, result, path: str | os.PathLike, times: list[int] | None = None) -> Path:
    """A row of map snapshots (the remaining probability after observations), path and footprints."""
    plt = _plt()
    times = times or sorted({max(1, result.steps // 4), max(1, result.steps // 2), max(1, 3 * result.steps // 4),
                             result.steps})
    fig, axes = plt.subplots(1, len(times), figsize=(3.2 * len(times), 3.4))
    for ax, t in zip(np.atleast_1d(axes), times):
        _draw(ax, scenario, result, t)
    fig.suptitle(f"{result.planner}: {scenario.name}", fontsize=10)
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def animation(scenario, result, path: str | os.PathLike, every: int = 1) -> Path:
    """An animated GIF of the mission (Pillow, which matplotlib already needs)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.2, 4.2))
    frames = list(range(1, result.steps + 1, every))

    def update(t):
        ax.clear()
        _draw(ax, scenario, result, t)

    anim = FuncAnimation(fig, update, frames=frames)
    path = Path(path)
    tmp = path.with_name(path.stem + ".tmp.gif")
    anim.save(tmp, writer=PillowWriter(fps=6))
    plt.close(fig)
    os.replace(tmp, path)
    return path


def pod_curves(results: list, path: str | os.PathLike, title: str = "") -> Path:
    """Cumulative probability of detection over time, one curve per planner."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for r in results:
        ax.plot(np.arange(1, r.steps + 1), r.cumulative_pod, label=f"{r.planner} ({r.pod:.3f})")
    ax.set_xlabel("time step")
    ax.set_ylabel("cumulative probability of detection")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure_atomic(fig, path)
