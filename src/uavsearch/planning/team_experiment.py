"""The paper's experiment (Sect. 5, Figs. 10-11) flown by a team of two aircraft.

Per instance (dense or scattered, a seed, a lookahead K; free starts, expected mode) five missions of
the same length over the same map:

* ``joint``: the joint K-step plan each stage (:class:`~uavsearch.planning.team_mission.JointPlanner`,
  the native team branch and bound with the stage budget ``K x seconds_per_step``);
* ``sequential``: one aircraft after the other on the residual map, each optimal;
* ``independent``: each aircraft plans alone (two single-aircraft plans on the shared map);
* ``parallel-split``: IAMSAR parallel tracks, the sweep box split into one strip per aircraft;
* ``single``: one aircraft (the paper's planner), for scale.

Each stage of the joint mission also records the sequential plan's value on the same stage problem, so
the sequential heuristic's gap to the joint optimum is measured where the joint solve is proved.
Each finished instance is written at once (atomically): an interrupted run resumes where it stopped.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic
from ..scenario import generate
from .bilp import BILPPlanner
from .experiment import ResumableRuns, by_type_and_K
from .mission import simulate
from .team_planners import IndependentPlanner, JointPlanner, SplitPatternPlanner

PLANNERS = ("joint", "sequential", "independent", "parallel-split", "single")


def stage_gaps(stage_log: list[dict]) -> list[float]:
    """Per proved joint stage: ``(joint - sequential) / joint`` on the same stage problem."""
    out = []
    for g in stage_log:
        if g["status"] == "optimal" and g.get("sequential_objective") is not None and g["objective"]:
            out.append((g["objective"] - g["sequential_objective"]) / g["objective"])
    return out


def run_team_experiment(out: str | os.PathLike, instances=("dense", "scattered"), Ks=(6, 8), seeds=range(10),
                        steps: int = 60, aircraft: int = 2, seconds_per_step: float = 20.0,
                        progress: bool = True) -> list[dict]:
    from tqdm import tqdm

    from .. import __version__, validate
    from ..problem.team import MAX_TEAM
    from .experiment import check_experiment

    instances, Ks, seeds, steps, seconds_per_step = check_experiment(instances, Ks, seeds, steps, "bnb",
                                                                     seconds_per_step)
    aircraft = validate.integer("aircraft", aircraft, 2, MAX_TEAM)
    options = {"steps": steps, "aircraft": aircraft, "seconds_per_step": seconds_per_step, "version": __version__}
    store = ResumableRuns(out, options, instances, Ks, seeds, header={"options": options})
    bar = tqdm(total=len(store.plan), initial=len(store.plan) - len(store.todo), disable=not progress,
               unit="instance", desc="team experiment")
    for inst, K, seed in store.todo:
        sc = generate(inst, seed)
        team = [sc.platform] * aircraft
        runs = {
            "joint": simulate(sc, JointPlanner(K, seconds_per_step=seconds_per_step), steps, platforms=team),
            "sequential": simulate(sc, JointPlanner(K, solver="sequential"), steps, platforms=team),
            "independent": simulate(sc, IndependentPlanner(K, aircraft, seconds_per_step=seconds_per_step), steps,
                                    platforms=team),
            "parallel-split": simulate(sc, SplitPatternPlanner(aircraft), steps, platforms=team),
            "single": simulate(sc, BILPPlanner(K, seconds_per_step=seconds_per_step), steps),
        }
        log = runs["joint"].stage_log
        gaps = stage_gaps(log)
        store.add(inst, K, seed, **{f"pod_{name}": r.pod for name, r in runs.items()},
                  joint_stages=len(log), joint_stages_optimal=sum(g["status"] == "optimal" for g in log),
                  joint_stage_seconds_max=max((g["solve_seconds"] for g in log), default=0.0),
                  sequential_stage_gap_mean=float(np.mean(gaps)) if gaps else None,
                  sequential_stage_gap_max=float(np.max(gaps)) if gaps else None,
                  fallbacks={name: r.fallbacks for name, r in runs.items()})
        bar.update(1)
    bar.close()
    return store.rows()


def summary_table(rows: list[dict]) -> str:
    head = " | ".join(f"POD {p}" for p in PLANNERS)
    lines = [f"| type | K | instances | {head} | joint vs independent % | joint vs parallel-split % | "
             "sequential stage gap mean / max % | joint stages proved |",
             "|---|---:|---:|" + "---:|" * len(PLANNERS) + "---:|---:|---:|---:|"]
    for (inst, K), rs in by_type_and_K(rows):
        pods = " | ".join(f"{np.mean([r[f'pod_{p}'] for r in rs]):.4f}" for p in PLANNERS)
        vs_ind = np.mean([100 * (r["pod_joint"] - r["pod_independent"]) / r["pod_independent"] for r in rs])
        vs_par = np.mean([100 * (r["pod_joint"] - r["pod_parallel-split"]) / r["pod_parallel-split"] for r in rs])
        gm = [r["sequential_stage_gap_mean"] for r in rs if r["sequential_stage_gap_mean"] is not None]
        gx = [r["sequential_stage_gap_max"] for r in rs if r["sequential_stage_gap_max"] is not None]
        gap = f"{100 * np.mean(gm):.2f} / {100 * np.max(gx):.2f}" if gm else "n/a"
        proved = f"{sum(r['joint_stages_optimal'] for r in rs)}/{sum(r['joint_stages'] for r in rs)}"
        lines.append(f"| {inst} | {K} | {len(rs)} | {pods} | {vs_ind:+.1f} | {vs_par:+.1f} | {gap} | {proved} |")
    return "\n".join(lines)


def figure(rows: list[dict], path: str | os.PathLike) -> Path:
    """Cumulative POD of each team planner per K (box per planner), dense and scattered side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = sorted({r["instance"] for r in rows})
    fig, axes = plt.subplots(1, len(kinds), figsize=(6.4 * len(kinds), 4.6), squeeze=False, layout="constrained")
    from ..field.palette import planner_colour

    colours = {p: planner_colour(p) for p in PLANNERS}
    for ax, kind in zip(axes[0], kinds):
        rs = [r for r in rows if r["instance"] == kind]
        Ks = sorted({r["K"] for r in rs})
        width = 0.8 / len(PLANNERS)
        for p_i, p in enumerate(PLANNERS):
            data = [[r[f"pod_{p}"] for r in rs if r["K"] == K] for K in Ks]
            pos = np.arange(len(Ks)) + (p_i - (len(PLANNERS) - 1) / 2) * width
            b = ax.boxplot(data, positions=pos, widths=width * 0.85, patch_artist=True, showfliers=False,
                           medianprops={"color": "black", "linewidth": 1.2})
            for patch in b["boxes"]:
                patch.set_facecolor(colours[p])
                patch.set_alpha(0.55)
            if ax is axes[0][0]:
                ax.plot([], [], "s", color=colours[p], alpha=0.7, label=p)
        ax.set_xticks(range(len(Ks)), [str(k) for k in Ks])
        ax.set_xlabel("lookahead K (steps per stage)")
        ax.set_ylabel("cumulative POS (probability of success)")
        ax.set_title(f"{kind} map, two aircraft ({len(rs)} instances)")
        ax.grid(alpha=0.3, axis="y")
    fig.legend(loc="outside lower center", ncol=len(PLANNERS), fontsize=8, frameon=False)
    return save_figure_atomic(fig, path)
