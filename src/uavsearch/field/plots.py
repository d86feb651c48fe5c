"""Pictures of missions: map snapshots with path and FOV footprints (as Figs. 8-9), a GIF, POS curves."""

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


def _units(scenario) -> tuple[float, str]:
    """Display unit per model length unit, and its name: km when the scenario is on the Earth."""
    if scenario.geo is not None:
        return scenario.geo.metres_per_unit / 1000.0, "km"
    return 1.0, "units" if scenario.cell_size != 1 else "cells"


def decorate_map(ax, scenario, box=None, scale: bool = True, north: bool = True) -> None:
    """Axes an operator reads: distances east and north of the area's south-west corner (km on the Earth),
    equal aspect, a scale bar and a north arrow; ``box`` = ``(x0, x1, y0, y1)`` zooms (model units)."""
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    f, unit = _units(scenario)
    w, h = scenario.extent
    x0, x1, y0, y1 = box or (0.0, w, 0.0, h)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    fmt = FuncFormatter(lambda v, _: f"{v * f:.3g}")
    ax.xaxis.set_major_formatter(fmt)
    ax.yaxis.set_major_formatter(fmt)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(f"east ({unit})", fontsize=8)
    ax.set_ylabel(f"north ({unit})", fontsize=8)
    ax.tick_params(labelsize=7)
    if scale:
        from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

        span = (x1 - x0) * f / 4                          # a round length near a quarter of the view
        mag = 10 ** np.floor(np.log10(span))
        length = next(m * mag for m in (5, 2, 1) if m * mag <= span)
        label = (f"{length * 1000:g} m" if unit == "km" and length < 1 else f"{length:g} {unit}")
        ax.add_artist(AnchoredSizeBar(ax.transData, length / f, label, "lower left", pad=0.4, color="white",
                                      frameon=False, size_vertical=(y1 - y0) / 150, fontproperties={"size": 7}))
    if north:
        grid = scenario.geo is not None and scenario.geo.crs is not None
        ax.annotate("N" if not grid else "GN", xy=(0.94, 0.95), xytext=(0.94, 0.80), xycoords="axes fraction",
                    ha="center", va="center", color="white", fontsize=8, fontweight="bold",
                    arrowprops={"arrowstyle": "-|>", "color": "white", "lw": 1.2})


def _draw(ax, scenario, result, t: int, title: str | None = None, box=None, vmax=None):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    pc = result.maps[t - 1] if result.maps else scenario.prior
    w, h = scenario.extent
    im = ax.imshow(pc, origin="lower", extent=(0, w, 0, h), cmap="viridis", interpolation="nearest", vmin=0,
                   vmax=vmax)
    pts = [p for p in result.positions[:t] if p is not None]
    if pts:
        xs, ys = zip(*pts)
        ax.plot(xs, ys, "-", color="white", lw=1.0, alpha=0.9)
        ax.plot(xs[0], ys[0], "^", color="deepskyblue", ms=6, mec="black", mew=0.5)
        ax.plot(xs[-1], ys[-1], "o", color="red", ms=5, mec="black", mew=0.5)
        for x, y in pts[-6:]:
            ax.add_patch(Circle((x, y), scenario.sensor.fov_radius, fill=False, color="orange", lw=0.8))
    det = result.detected_at
    if det is not None and det <= t and result.positions[det - 1] is not None:
        ax.plot(*result.positions[det - 1], "*", color="magenta", ms=13, mec="white", mew=0.6)
    decorate_map(ax, scenario, box)
    ax.set_title(title or f"t = {t}{_clock(scenario, t)}, POS = {result.cumulative_pod[t - 1]:.3f}", fontsize=9)
    handles = [Line2D([], [], color="white", lw=1, label="path"),
               Line2D([], [], color="orange", marker="o", mfc="none", ls="", ms=8, label="sensor FOV"),
               Line2D([], [], color="deepskyblue", marker="^", ls="", label="start"),
               Line2D([], [], color="red", marker="o", ls="", label="aircraft")]
    if det is not None:
        handles.append(Line2D([], [], color="magenta", marker="*", ls="", ms=10, label="detection"))
    return im, handles


def _clock(scenario, t: int) -> str:
    """`` (0:03:20 elapsed)`` on the Earth, nothing in the abstract mode."""
    if scenario.geo is None:
        return ""
    s = t * scenario.geo.step_seconds
    return f" ({int(s // 3600):d}:{int(s % 3600 // 60):02d}:{int(s % 60):02d} elapsed)"


def _mission_box(scenario, result):
    r = scenario.sensor.fov_radius
    pts = [p for p in result.positions if p is not None]
    return zoom_box(scenario, [scenario.prior] + list(result.maps[:: max(1, len(result.maps) // 8)]), pts, 2 * r)


def snapshots(scenario, result, path: str | os.PathLike, times: list[int] | None = None) -> Path:
    """A row of map snapshots (the probability not yet detected, after the observations), with the path, the
    FOV footprints, a colour bar, a scale bar, a north arrow and a legend, zoomed to where the mass is."""
    plt = _plt()
    times = times or sorted({max(1, result.steps // 4), max(1, result.steps // 2), max(1, 3 * result.steps // 4),
                             result.steps})
    fig, axes = plt.subplots(1, len(times), figsize=(3.4 * len(times) + 1.0, 3.9), layout="constrained")
    box = _mission_box(scenario, result)
    vmax = max(float(scenario.prior.max()), 1e-300)
    im = handles = None
    for ax, t in zip(np.atleast_1d(axes), times):
        im, handles = _draw(ax, scenario, result, t, box=box, vmax=vmax)
    fig.colorbar(im, ax=list(np.atleast_1d(axes)), fraction=0.025, pad=0.01, label="probability per cell (undetected)")
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=7, facecolor="0.3",
               labelcolor="white", framealpha=1.0)
    fig.suptitle(f"{result.planner}: {scenario.name}, POS {result.pod:.3f} after {result.steps} steps", fontsize=10)
    return save_figure_atomic(fig, path)


def animation(scenario, result, path: str | os.PathLike, every: int = 1) -> Path:
    """An animated GIF of the mission (Pillow, which matplotlib already needs)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.6, 4.6))
    frames = list(range(1, result.steps + 1, every))
    box = _mission_box(scenario, result)
    vmax = max(float(scenario.prior.max()), 1e-300)

    def update(t):
        ax.clear()
        _, handles = _draw(ax, scenario, result, t, box=box, vmax=vmax)
        ax.legend(handles=handles, loc="upper left", fontsize=6, facecolor="0.3", labelcolor="white", framealpha=0.8)

    anim = FuncAnimation(fig, update, frames=frames)
    from ..atomic import write_atomic

    try:               # whole or not at all: a full disk leaves neither a part GIF nor a temporary file
        return write_atomic(path, lambda tmp: anim.save(tmp, writer=PillowWriter(fps=6)), field="gif")
    finally:
        plt.close(fig)


def pod_curves(results: list, path: str | os.PathLike, title: str = "", scenario=None) -> Path:
    """The cumulative probability of success over time, one curve per planner.

    In IAMSAR's terms the chance of finding the target so far is the probability of success
    ``POS = sum_t POC_t x POD_t`` (the probability of containment of what was searched at step ``t`` times
    the sensor's probability of detection there), which is what the paper calls the cumulative probability
    of detection (eq. 7)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    step_s = scenario.geo.step_seconds if scenario is not None and scenario.geo is not None else None
    from .palette import planner_colour

    for r in results:
        t = np.arange(1, r.steps + 1) * (step_s / 60.0 if step_s else 1.0)
        ax.plot(t, r.cumulative_pod, color=planner_colour(r.planner), lw=1.6, label=f"{r.planner} (POS {r.pod:.3f})")
    ax.set_xlabel("time (min)" if step_s else "time step")
    ax.set_ylabel("cumulative POS (probability of success)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def zoom_box(scenario, maps, points, margin: float) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)``: the part of the area where the mass is (cells above 2 % of the peak of any map)
    and the points are, grown by ``margin``, clipped to the area."""
    w, h = scenario.extent
    cs = scenario.cell_size
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    for m in maps:
        iy, ix = np.nonzero(m >= 0.02 * max(float(m.max()), 1e-300))
        xs += [float(ix.min()) * cs, float(ix.max() + 1) * cs] if ix.size else []
        ys += [float(iy.min()) * cs, float(iy.max() + 1) * cs] if iy.size else []
    if not xs:
        return 0.0, w, 0.0, h
    return (max(0.0, min(xs) - margin), min(w, max(xs) + margin), max(0.0, min(ys) - margin), min(h, max(ys) + margin))


def walk_figure(problem, walk, path: str | os.PathLike, title: str = "", broken: list | None = None,
                max_panels: int = 12) -> Path:
    """One planning stage: the lattice, the drifted map at each step, the sensor discs and the walk with step numbers.

    The left panel is the map at step 1 with every lattice node (grey), the reduced graph's nodes (black), the
    whole walk numbered by step and its FOV discs; the small panels show the map drifted to each step ``k``
    with the walk so far and the disc of waypoint ``k``.  ``broken`` (the rules a changed model's walk breaks:
    :func:`~uavsearch.problem.walk.rule_breaks` records, or plain sentences) is printed under the panels in red,
    numbered, and each record's move is marked on the map with its number and equation (a dashed crimson segment
    from where the move leaves to where it lands, or a ring on the node at fault), in the small panel of the step
    it lands on too.
    """
    from matplotlib.patches import Circle

    plt = _plt()
    sc, lat = problem.scenario, problem.lattice
    w, h = sc.extent
    r = sc.sensor.fov_radius
    xs = [wp.x for wp in walk.waypoints]
    ys = [wp.y for wp in walk.waypoints]
    steps = list(range(1, problem.K + 1))
    if len(steps) > max_panels:
        steps = sorted({int(round(s)) for s in np.linspace(1, problem.K, max_panels)})
    ncol = min(4, len(steps))
    nrow = -(-len(steps) // ncol)
    fig = plt.figure(figsize=(5.6 + 2.4 * ncol, max(4.6, 2.0 * nrow + 1.0)), layout="constrained")
    gs = fig.add_gridspec(nrow, ncol + 2, width_ratios=[1.1, 1.1] + [1.0] * ncol)
    ax = fig.add_subplot(gs[:, :2])
    maps = {k: sc.map_at(problem.time_offset + k) for k in range(1, problem.K + 1)}
    vmax = max(float(max(m.max() for m in maps.values())), 1e-300)
    x0, x1, y0, y1 = zoom_box(sc, list(maps.values()), list(zip(xs, ys)), 1.5 * r)
    im = ax.imshow(maps[1], origin="lower", extent=(0, w, 0, h), cmap="viridis",
                   vmin=0, vmax=vmax, interpolation="nearest")
    ax.plot(lat.x, lat.y, ".", color="0.55", ms=2, label="lattice node")
    ax.plot(lat.x[problem.nodes], lat.y[problem.nodes], "o", mfc="none", mec="white", mew=0.6, ms=3.5,
            label="reduced graph node")
    if xs:
        ax.plot(xs, ys, "-", color="white", lw=1.6)
        at: dict[int, list[int]] = {}                 # a node visited twice gets one label "3,5"
        for wp in walk.waypoints:
            ax.add_patch(Circle((wp.x, wp.y), r, fill=False, color="orange", lw=0.8))
            at.setdefault(wp.node, []).append(wp.k)
        for wp in walk.waypoints:
            if at[wp.node][0] == wp.k:
                ax.annotate(",".join(map(str, at[wp.node])), (wp.x, wp.y), color="white", fontsize=8, ha="center",
                            va="center", bbox={"boxstyle": "round,pad=0.2", "fc": "crimson", "ec": "none"})
    marks = [(n, b) for n, b in enumerate(broken or [], 1) if getattr(b, "points", ())]
    for n, b in marks:
        _mark_break(ax, n, b, label=n == marks[0][0])
    decorate_map(ax, sc, box=(x0, x1, y0, y1))         # km east and north of the corner on the Earth, else cells
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)       # the north arrow is upper right
    ax.set_title("map at step 1, walk numbered by step" + (" (zoomed)" if (x1 - x0, y1 - y0) != (w, h) else ""),
                 fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02, label="probability per cell")
    by_step = {wp.k: wp for wp in walk.waypoints}
    for j, k in enumerate(steps):
        a = fig.add_subplot(gs[j // ncol, 2 + j % ncol])
        a.imshow(maps[k], origin="lower", extent=(0, w, 0, h), cmap="viridis",
                 vmin=0, vmax=vmax, interpolation="nearest")
        done = [wp for wp in walk.waypoints if wp.k <= k]
        if done:
            a.plot([wp.x for wp in done], [wp.y for wp in done], "-", color="white", lw=1.0)
        if k in by_step:
            wp = by_step[k]
            a.add_patch(Circle((wp.x, wp.y), r, fill=False, color="orange", lw=1.2))
            a.plot(wp.x, wp.y, "o", color="crimson", ms=4)
        here = [(n, b) for n, b in marks if _break_lands(b) == k]
        for n, b in here:
            _mark_break(a, n, b, small=True)
        a.set_xlim(x0, x1)
        a.set_ylim(y0, y1)
        a.set_aspect("equal")
        a.set_xticks([])
        a.set_yticks([])
        a.set_title(f"k = {k}" + ("" if k in by_step else " (no waypoint)") + (" - breaks a rule" if here else ""),
                    fontsize=8, color="crimson" if here else "black")
    fig.suptitle(title or f"{sc.name}: K = {problem.K}", fontsize=10)
    if broken:
        # one rule per line: each names the step, the coordinates and the equation, too long to share a line
        more = f"\n... and {len(broken) - 4} more" if len(broken) > 4 else ""
        lines = [f"[{n}] {b}" for n, b in enumerate(broken[:4], 1)]
        fig.supxlabel("breaks:\n" + "\n".join(lines) + more, color="crimson", fontsize=8, ha="center")
    return save_figure_atomic(fig, path)


def _break_lands(b) -> int | None:
    """The step whose panel shows a broken rule: where its move lands (``step + 1``), or the node's own step."""
    if b.step is None:
        return None
    return b.step + 1 if len(b.points) == 2 else b.step


def _mark_break(ax, n: int, b, label: bool = False, small: bool = False) -> None:
    """Mark broken rule number ``n`` (a :class:`~uavsearch.problem.walk.RuleBreak`) on ``ax``."""
    style = {"color": "crimson", "zorder": 7}
    if len(b.points) == 2:
        (xa, ya), (xb, yb) = b.points
        ax.plot([xa, xb], [ya, yb], linestyle=(0, (3, 2)), lw=1.4 if small else 2.2,
                label="broken rule (number, equation)" if label else None, **style)
        if small:                                   # the big panel keeps the step label on the node readable
            ax.plot([xb], [yb], marker="X", ms=5, mec="white", mew=0.6, linestyle="none", **style)
        tx, ty = (xa + xb) / 2, (ya + yb) / 2
    else:
        (tx, ty), = b.points
        ax.plot([tx], [ty], marker="o", ms=8 if small else 14, mfc="none", mew=1.6, linestyle="none",
                label="broken rule (number, equation)" if label else None, **style)
    if not small:
        ax.annotate(f"[{n}] eq. {b.equation}", (tx, ty), xytext=(6, 6), textcoords="offset points", fontsize=7,
                    color="white", bbox={"boxstyle": "round,pad=0.2", "fc": "crimson", "ec": "none", "alpha": 0.9},
                    zorder=8)


def trials_figure(trials: list, path: str | os.PathLike, scenario=None, title: str = "") -> Path:
    """Sampled targets: the empirical probability of success over time (solid; the expected mission's POS
    dashed) and the distribution of the time to detection of the targets found, one per planner."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10.5, 4.0), layout="constrained", width_ratios=[1.5, 1])
    step_s = scenario.geo.step_seconds if scenario is not None and scenario.geo is not None else None
    scale, unit = (step_s / 60.0, "min") if step_s else (1.0, "steps")
    from .palette import planner_colour

    for tr in trials:
        colour = planner_colour(tr.planner)
        t = np.arange(1, tr.steps + 1) * scale
        a.step(t, tr.empirical_pos, where="post", color=colour, label=f"{tr.planner}: {tr.found.size}/{tr.trials} found")
        a.plot(t, tr.expected_pos, "--", color=colour, lw=0.9)
    a.set_xlabel(f"time ({unit})")
    a.set_ylabel("POS: fraction of targets detected")
    a.grid(alpha=0.3)
    a.legend(fontsize=8, title="solid: sampled targets, dashed: expected POS", title_fontsize=7)
    data = [tr.found * scale for tr in trials]
    bp = b.boxplot([d if d.size else np.array([np.nan]) for d in data], showmeans=True, patch_artist=True,
                   medianprops={"color": "black"}, meanprops={"markerfacecolor": "white", "markeredgecolor": "black"})
    for patch, tr in zip(bp["boxes"], trials):
        patch.set_facecolor(planner_colour(tr.planner))
        patch.set_alpha(0.5)
    b.set_xticks(range(1, len(trials) + 1), [tr.planner for tr in trials], fontsize=8)
    b.set_ylabel(f"time to detection ({unit}), targets found")
    b.grid(alpha=0.3, axis="y")
    fig.suptitle(title or "time to detection over sampled targets", fontsize=10)
    return save_figure_atomic(fig, path)


#: one colour per aircraft, chosen to stand out on viridis (no blues or greens)
TEAM_COLOURS = ("#ff7f0e", "#ffffff", "#e377c2", "#d62728", "#bcbd22", "#17becf", "#8c564b", "#7f7f7f")


def team_figure(team, walks, path: str | os.PathLike, title: str = "") -> Path:
    """A team's stage: the map at step 1 and every aircraft's walk in its own colour, numbered by step, with FOV
    discs; zoomed to the mass and the walks."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    plt = _plt()
    sc = team.scenario
    w, h = sc.extent
    fig, ax = plt.subplots(figsize=(7.5, 6.0), layout="constrained")
    prob = sc.map_at(team.members[0].time_offset + 1)
    im = ax.imshow(prob, origin="lower", extent=(0, w, 0, h), cmap="viridis", interpolation="nearest", vmin=0)
    pts = [(wp.x, wp.y) for walk in walks for wp in walk.waypoints]
    box = zoom_box(sc, [prob], pts, 2 * sc.sensor.fov_radius)
    handles = []
    for j, (m, walk) in enumerate(zip(team.members, walks)):
        c = TEAM_COLOURS[j % len(TEAM_COLOURS)]
        text = "black" if c in ("#ffffff", "#bcbd22") else "white"
        xs, ys = [wp.x for wp in walk.waypoints], [wp.y for wp in walk.waypoints]
        ax.plot(xs, ys, "-", color=c, lw=2)
        for wp in walk.waypoints:
            ax.add_patch(Circle((wp.x, wp.y), sc.sensor.fov_radius, fill=False, color=c, lw=0.7, alpha=0.7))
            # aircraft j's labels sit a little up and right of the node, so shared nodes show every label
            ax.annotate(str(wp.k), (wp.x, wp.y), xytext=(7 * j, 7 * j), textcoords="offset points", color=text,
                        fontsize=7, ha="center", va="center", bbox={"boxstyle": "circle,pad=0.15", "fc": c, "ec": "none"})
        handles.append(Line2D([], [], color=c, lw=2, label=f"aircraft {j + 1} ({m.scenario.platform.kind})"))
    decorate_map(ax, sc, box)
    fig.colorbar(im, ax=ax, fraction=0.04, pad=0.02, label="probability per cell at step 1")
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    ax.set_title(title or f"{sc.name}: team of {len(walks)}, K = {team.K}", fontsize=10)
    return save_figure_atomic(fig, path)


def team_mission_figure(scenario, result, path: str | os.PathLike, platforms=None, title: str = "") -> Path:
    """A team's mission: the map at the start and the mass left at the end, every aircraft's track in its own
    colour (start square, end triangle), zoomed to the mass and the tracks."""
    from matplotlib.lines import Line2D

    plt = _plt()
    w, h = scenario.extent
    fig, axes = plt.subplots(1, 2, figsize=(12.0, 5.4), layout="constrained")
    start = scenario.map_at(0)
    end = result.final_map if result.final_map is not None else start
    pts = [p for track in result.tracks for p in track if p is not None]
    box = zoom_box(scenario, [start, end], pts, 2 * scenario.sensor.fov_radius)
    vmax = float(start.max()) or 1.0
    f, unit = _units(scenario)
    for ax, prob, label in ((axes[0], start, "at the start"), (axes[1], end, f"left after {result.steps} steps")):
        im = ax.imshow(prob, origin="lower", extent=(0, w, 0, h), cmap="viridis", interpolation="nearest",
                       vmin=0, vmax=vmax)
        handles = []
        for j, track in enumerate(result.tracks):
            c = TEAM_COLOURS[j % len(TEAM_COLOURS)]
            xy = [p for p in track if p is not None]
            if not xy:
                continue
            xs, ys = zip(*xy)
            ax.plot(xs, ys, "-", color=c, lw=1.6, alpha=0.9)
            ax.plot(xs[0], ys[0], "s", color=c, ms=8, mec="black")
            ax.plot(xs[-1], ys[-1], "^", color=c, ms=9, mec="black")
            kind = f" ({platforms[j].kind})" if platforms is not None else ""
            handles.append(Line2D([], [], color=c, lw=2, label=f"aircraft {j + 1}{kind}"))
        handles += [Line2D([], [], marker="s", ls="", color="grey", mec="black", label="first waypoint"),
                    Line2D([], [], marker="^", ls="", color="grey", mec="black", label="last waypoint")]
        decorate_map(ax, scenario, box)
        ax.legend(handles=handles, loc="upper left", fontsize=7)
        ax.set_title(f"probability {label}", fontsize=9)
    fig.colorbar(im, ax=axes, fraction=0.03, pad=0.01, label="probability per cell (not yet detected)")
    fig.suptitle(title or f"{scenario.name}: {result.planner}, team of {result.aircraft}, "
                          f"POS {result.pod:.3f}", fontsize=10)
    return save_figure_atomic(fig, path)
