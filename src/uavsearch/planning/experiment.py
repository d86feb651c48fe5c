"""The paper's experiment (Sect. 5, Figs. 10-11): BILP planner against APF over the same mission length.

200 instances by default: 20 seeds for each K in {6, 8, 10, 12, 14}, dense and
scattered, free start (s_reloc = M), expected mode.  Each finished instance is
written at once (atomically) to the results JSON, so an interrupted run
resumes where it stopped.
"""

from __future__ import annotations

import json
import os
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic, write_text_atomic
from ..scenario import generate
from .baselines import APFPlanner
from .bilp import BILPPlanner
from .mission import simulate

DEFAULT_STEPS = 60


def run_experiment(out: str | os.PathLike, instances=("dense", "scattered"), Ks=(6, 8, 10, 12, 14),
                   seeds=range(20), steps: int = DEFAULT_STEPS, solver: str = "bnb", seconds_per_step: float = 20.0,
                   progress: bool = True) -> list[dict]:
    from tqdm import tqdm

    from .. import __version__

    out = Path(out)
    rows = json.loads(out.read_text())["runs"] if out.exists() else []
    options = {"steps": steps, "solver": solver, "seconds_per_step": seconds_per_step, "version": __version__}

    def key(r):    # a stored run counts only if every option it was flown with is the same
        return (r["instance"], r["K"], r["seed"], *(r.get(k) for k in options))

    done = {key(r) for r in rows}
    plan = [(i, K, s) for i in instances for K in Ks for s in seeds]
    todo = [p for p in plan if key({"instance": p[0], "K": p[1], "seed": p[2], **options}) not in done]
    bar = tqdm(total=len(plan), initial=len(plan) - len(todo), disable=not progress, unit="instance",
               desc="experiment")
    for inst, K, seed in todo:
        sc = generate(inst, seed)
        bilp = simulate(sc, BILPPlanner(K, solver=solver, seconds_per_step=seconds_per_step), steps)
        apf = simulate(sc, APFPlanner(), steps)
        rows.append({"instance": inst, "K": K, "seed": seed, **options, "pod_bilp": bilp.pod, "pod_apf": apf.pod,
                     "improvement_pct": 100.0 * (bilp.pod - apf.pod) / apf.pod if apf.pod > 0 else None,
                     "fallbacks": sum("fallback" in s for s in bilp.sources),
                     "stage_seconds_max": max((g["solve_seconds"] for g in bilp.stage_log), default=0.0)})
        write_text_atomic(out, json.dumps({"steps": steps, "solver": solver, "runs": rows}, indent=1))
        bar.update(1)
    bar.close()
    wanted = {key({"instance": i, "K": K, "seed": sd, **options}) for i, K, sd in plan}
    return [r for r in rows if key(r) in wanted]     # never another option set's (stale) results


def summary_table(rows: list[dict]) -> str:
    groups = defaultdict(list)
    for r in rows:
        groups[(r["instance"], r["K"])].append(r)
    lines = ["| type | K | instances | mean POD BILP | mean POD APF | mean improvement % | max improvement % | "
             "BILP better on |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for (inst, K), rs in sorted(groups.items()):
        imp = [r["improvement_pct"] for r in rs if r["improvement_pct"] is not None]
        better = sum(r["pod_bilp"] > r["pod_apf"] + 1e-12 for r in rs)
        lines.append(f"| {inst} | {K} | {len(rs)} | {np.mean([r['pod_bilp'] for r in rs]):.4f} | "
                     f"{np.mean([r['pod_apf'] for r in rs]):.4f} | {np.mean(imp):.1f} | {np.max(imp):.1f} | "
                     f"{better}/{len(rs)} |")
    return "\n".join(lines)


def figure(rows: list[dict], path: str | os.PathLike) -> Path:
    """Figs. 10-11 of the paper: improvement of the cumulative POD over APF, per K, dense and scattered."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = sorted({r["instance"] for r in rows})
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.2 * len(kinds), 3.8), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        rs = [r for r in rows if r["instance"] == kind and r["improvement_pct"] is not None]
        Ks = sorted({r["K"] for r in rs})
        data = [[r["improvement_pct"] for r in rs if r["K"] == K] for K in Ks]
        ax.boxplot(data, positions=range(len(Ks)))
        for i, d in enumerate(data):
            ax.plot(np.full(len(d), i) + np.linspace(-0.15, 0.15, len(d)), d, ".", alpha=0.6)
        ax.set_xticks(range(len(Ks)), [str(k) for k in Ks])
        ax.axhline(0, color="grey", lw=0.8)
        ax.set_xlabel("K")
        ax.set_ylabel("improvement of cumulative POD over APF, %")
        ax.set_title(f"{kind} pdf (as Fig. {10 if kind == 'dense' else 11})")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure_atomic(fig, path)
