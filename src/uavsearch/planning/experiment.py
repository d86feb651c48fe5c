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


class ResumableRuns:
    """The runs of a design of ``(instance, K, seed)`` stored in ``out`` and flown with ``options``.

    A stored run counts only if every option it was flown with is the same (its version included);
    :meth:`add` writes the file whole after each new run, so an interrupted experiment resumes where it
    stopped without losing or repeating a run.  ``header`` adds top-level fields to the file.
    """

    def __init__(self, out, options: dict, instances, Ks, seeds, header: dict | None = None) -> None:
        self.out, self.options, self.header = Path(out), options, dict(header or {})
        self.all = self._read() if self.out.exists() else []
        self.plan = [(i, K, s) for i in instances for K in Ks for s in seeds]
        done = {self._key(r) for r in self.all}
        self.todo = [p for p in self.plan if self._key(self._row(*p)) not in done]

    def _read(self) -> list[dict]:
        """The runs already in ``out``: only a file this class wrote is read (a device, another program's JSON or a
        broken file is refused, naming it, and never overwritten)."""
        from .. import validate
        from ..errors import InputError

        p = validate.input_file("output", self.out, "uavsearch experiment file (JSON)")
        refuse = "is not a uavsearch experiment file ({}); give a new file name"
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, ValueError) as exc:
            raise InputError("output", str(p), refuse.format(type(exc).__name__)) from None
        runs = data.get("runs") if isinstance(data, dict) else None
        if not isinstance(runs, list) or not all(isinstance(r, dict) and {"instance", "K", "seed"} <= r.keys()
                                                 for r in runs):
            raise InputError("output", str(p), refuse.format("no list of runs"))
        return runs

    def _row(self, instance, K, seed) -> dict:
        return {"instance": instance, "K": K, "seed": seed, **self.options}

    def _key(self, r: dict) -> tuple:
        return (r["instance"], r["K"], r["seed"], *(r.get(k) for k in self.options))

    def add(self, instance, K, seed, **results) -> None:
        self.all.append({**self._row(instance, K, seed), **results})
        write_text_atomic(self.out, json.dumps({**self.header, "runs": self.all}, indent=1))

    def rows(self) -> list[dict]:
        """The design's runs (never another option set's stale results)."""
        wanted = {self._key(self._row(*p)) for p in self.plan}
        return [r for r in self.all if self._key(r) in wanted]


def check_experiment(instances, Ks, seeds, steps, solver, seconds_per_step):
    """An experiment's design and mission, checked once (the command line and Python alike): the instance design
    (:func:`~uavsearch.scenario.check_design`), the mission length, the solver and the stage budget per step."""
    from .. import validate
    from ..defaults import MAX_MISSION_STEPS, MAX_TIME_LIMIT
    from ..scenario import check_design
    from ..solvers.registry import get_backend_class

    instances, Ks, seeds = check_design(instances, Ks, seeds)
    steps = validate.integer("steps", steps, 1, MAX_MISSION_STEPS)
    get_backend_class(solver)
    seconds_per_step = validate.number("seconds_per_step", seconds_per_step, 0, MAX_TIME_LIMIT, lo_open=True)
    return instances, Ks, seeds, steps, seconds_per_step


def run_experiment(out: str | os.PathLike, instances=("dense", "scattered"), Ks=(6, 8, 10, 12, 14),
                   seeds=range(20), steps: int = DEFAULT_STEPS, solver: str = "bnb", seconds_per_step: float = 20.0,
                   progress: bool = True) -> list[dict]:
    from tqdm import tqdm

    from .. import __version__

    instances, Ks, seeds, steps, seconds_per_step = check_experiment(instances, Ks, seeds, steps, solver,
                                                                     seconds_per_step)
    options = {"steps": steps, "solver": solver, "seconds_per_step": seconds_per_step, "version": __version__}
    runs = ResumableRuns(out, options, instances, Ks, seeds, header={"steps": steps, "solver": solver})
    bar = tqdm(total=len(runs.plan), initial=len(runs.plan) - len(runs.todo), disable=not progress, unit="instance",
               desc="experiment")
    for inst, K, seed in runs.todo:
        sc = generate(inst, seed)
        bilp = simulate(sc, BILPPlanner(K, solver=solver, seconds_per_step=seconds_per_step), steps)
        apf = simulate(sc, APFPlanner(), steps)
        runs.add(inst, K, seed, pod_bilp=bilp.pod, pod_apf=apf.pod,
                 improvement_pct=100.0 * (bilp.pod - apf.pod) / apf.pod if apf.pod > 0 else None,
                 fallbacks=bilp.fallbacks,
                 stage_seconds_max=max((g["solve_seconds"] for g in bilp.stage_log), default=0.0))
        bar.update(1)
    bar.close()
    return runs.rows()


def by_type_and_K(rows: list[dict]) -> list[tuple[tuple[str, int], list[dict]]]:
    """The runs grouped by (instance type, K), in order: the rows of a summary table."""
    groups = defaultdict(list)
    for r in rows:
        groups[(r["instance"], r["K"])].append(r)
    return sorted(groups.items())


def summary_table(rows: list[dict]) -> str:
    lines = ["| type | K | instances | mean POD BILP | mean POD APF | mean improvement % | max improvement % | "
             "BILP better on |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for (inst, K), rs in by_type_and_K(rows):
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
