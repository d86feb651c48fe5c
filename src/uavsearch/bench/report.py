"""Reports: markdown tables beside the paper's Table 1, a performance profile and time plots.

Times are build + solve wall seconds (build includes the problem's
preprocessing).  A run not proved optimal counts at its time limit in the
time statistics (the usual convention of solver benchmarks) and as unsolved.
The shifted geometric mean uses a shift of 10 s.
"""

from __future__ import annotations

import json
import math
import os
import platform
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..atomic import save_figure_atomic, write_text_atomic

#: Table 1 of the paper: K -> (available s, BILP avg, BILP max, APF avg, APF max), Gurobi on an i7-4810MQ.
PAPER_TABLE1 = {6: (120.0, 0.40, 0.69, 0.03, 0.06), 8: (160.0, 0.94, 2.35, 0.19, 0.22),
                10: (200.0, 3.10, 8.39, 0.23, 0.27), 12: (240.0, 14.74, 40.14, 0.28, 0.33),
                14: (280.0, 110.18, 341.13, 0.30, 0.32)}
SHIFT = 10.0


def run_time(row: dict) -> float:
    total = (row.get("build_seconds") or 0.0) + (row.get("solve_seconds") or 0.0)
    if row.get("status") != "optimal":
        return max(total, row.get("time_limit") or total)
    return total


def shifted_geomean(times, shift: float = SHIFT) -> float:
    t = np.asarray(list(times), dtype=float)
    return float(np.exp(np.mean(np.log(t + shift))) - shift) if t.size else math.nan


def solver_label(row: dict) -> str:
    return row["backend"] if row["formulation"] == "native" else f"{row['backend']}/{row['formulation']}"


def summarize(rows: list[dict], by_instance: bool = False) -> list[dict]:
    groups = defaultdict(list)
    for r in rows:
        key = (r["instance"] if by_instance else "all", r["K"], solver_label(r))
        groups[key].append(r)
    out = []
    for (inst, K, label), rs in sorted(groups.items()):
        times = [run_time(r) for r in rs]
        gaps = [0.0 if r["status"] == "optimal" else r["gap"] for r in rs if r["status"] == "optimal" or r["gap"] is not None]
        out.append({"instance": inst, "K": K, "solver": label, "runs": len(rs),
                    "solved": sum(r["status"] == "optimal" for r in rs), "avg": float(np.mean(times)),
                    "max": float(np.max(times)), "sgm": shifted_geomean(times),
                    "mean_gap": float(np.mean(gaps)) if gaps else math.nan,
                    "errors": sum(r["status"] == "error" for r in rs)})
    return out


def table_markdown(summary: list[dict], with_paper: bool = True) -> str:
    head = "| type | K | solver | runs | solved | avg s | max s | sgm10 s | mean gap |"
    sep = "|---|---:|---|---:|---:|---:|---:|---:|---:|"
    if with_paper:
        head += " paper avail. s | paper BILP avg s | paper BILP max s |"
        sep += "---:|---:|---:|"
    lines = [head, sep]
    for s in summary:
        line = (f"| {s['instance']} | {s['K']} | {s['solver']} | {s['runs']} | {s['solved']} | {s['avg']:.3f} | "
                f"{s['max']:.3f} | {s['sgm']:.3f} | {s['mean_gap']:.2e} |")
        if with_paper:
            p = PAPER_TABLE1.get(s["K"])
            line += f" {p[0]:.0f} | {p[1]:.2f} | {p[2]:.2f} |" if p else " - | - | - |"
        lines.append(line)
    return "\n".join(lines)


def profile_ratios(rows: list[dict]) -> tuple[list[str], dict[str, list[float]], int]:
    """Per solver, the time ratio to the fastest on each instance that every solver ran (inf: unsolved)."""
    inst = defaultdict(dict)
    for r in rows:
        inst[(r["instance"], r["seed"], r["K"])][solver_label(r)] = run_time(r) if r["status"] == "optimal" else math.inf
    solvers = sorted({solver_label(r) for r in rows})
    ratios = {s: [] for s in solvers}
    shared = [times for times in inst.values() if len(times) == len(solvers)]  # instances every solver ran
    for times in shared:
        best = min(times.values())
        for s in solvers:
            t = times.get(s, math.inf)
            ratios[s].append(t / best if math.isfinite(best) and best > 0 else math.inf)
    return solvers, ratios, len(shared)


def performance_profile(rows: list[dict], path: str | os.PathLike) -> Path:
    """Dolan-More profile: share of instances a solver solves within a factor tau of the best."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    solvers, ratios, n_shared = profile_ratios(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    finite = [x for v in ratios.values() for x in v if math.isfinite(x)]
    tau_max = max(2.0, max(finite) * 1.5) if finite else 10.0
    taus = np.logspace(0, math.log10(tau_max), 200)
    for s in solvers:
        r = np.array(ratios[s])
        ax.step(taus, [(r <= t).mean() for t in taus], where="post", label=s)
    ax.set_xscale("log")
    ax.set_xlabel("time ratio to the fastest solver (tau)")
    ax.set_ylabel("share of instances solved within tau")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Performance profile (Dolan-More), {n_shared} instances every solver ran", fontsize=10)
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def time_vs_K(rows: list[dict], path: str | os.PathLike) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    by = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[solver_label(r)][r["K"]].append(run_time(r))
    for label, d in sorted(by.items()):
        Ks = sorted(d)
        ax.plot(Ks, [np.median(d[k]) for k in Ks], marker="o", label=f"{label} (median)")
    Ks = sorted(PAPER_TABLE1)
    ax.plot(Ks, [PAPER_TABLE1[k][1] for k in Ks], "k--", marker="s", label="paper: Gurobi avg (Table 1)")
    ax.plot(Ks, [PAPER_TABLE1[k][0] for k in Ks], ":", color="grey", label="available time K x 20 s")
    ax.set_yscale("log")
    ax.set_xlabel("K (lookahead steps)")
    ax.set_ylabel("time to proved optimum, s (limit if unsolved)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def grid_size_plot(bench: dict, path: str | os.PathLike) -> Path | None:
    """Preprocessing time against target-grid size, from a pytest-benchmark JSON file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = defaultdict(list)
    for b in bench.get("benchmarks", []):
        if b["name"].startswith("test_preprocessing_vs_grid_size"):
            g = b["extra_info"]["grid"]
            nx, ny = (int(v) for v in g.split("x"))
            pts[b["extra_info"]["K"]].append((nx * ny, b["stats"]["median"]))
    if not pts:
        return None
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for K, p in sorted(pts.items()):
        p.sort()
        ax.plot([a for a, _ in p], [b for _, b in p], marker="o", label=f"K={K}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("target cells")
    ax.set_ylabel("preprocessing (graphs, elements, L), s")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    return save_figure_atomic(fig, path)


def bench_table(bench: dict) -> str:
    lines = ["| benchmark | median s | status | objective | gap | nodes | vars | nonzeros |",
             "|---|---:|---|---:|---:|---:|---:|---:|"]
    for b in bench.get("benchmarks", []):
        e = b.get("extra_info", {})
        size = e.get("model_size") or {}
        lines.append(f"| {b['name']} | {b['stats']['median']:.4f} | {e.get('status', '-')} | "
                     f"{_f(e.get('objective'), '.6f')} | {_f(e.get('gap'), '.1e')} | {_f(e.get('nodes'), 'd')} | "
                     f"{_f(size.get('variables'), 'd')} | {_f(size.get('nonzeros'), 'd')} |")
    return "\n".join(lines)


def machine_header(command: str) -> str:
    from ..solvers.base import _REGISTRY, _load_all

    _load_all()
    versions = ", ".join(f"{n} {c.version()}" for n, c in _REGISTRY.items() if c.available() and not c.native)
    return (f"Machine: {os.cpu_count()} cores, {platform.machine()}, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}; solvers: {versions}; native solvers: bnb (uavsearch).\n\n"
            f"Generated by: `{command}`")


def write_report(rows: list[dict], out: str | os.PathLike, command: str, bench: dict | None = None,
                 note: str = "") -> Path:
    out = Path(out)
    img = out.parent / "img"
    img.mkdir(parents=True, exist_ok=True)
    prof = performance_profile(rows, img / "performance-profile.png") if rows else None
    tk = time_vs_K(rows, img / "time-vs-K.png") if rows else None
    gs = grid_size_plot(bench, img / "time-vs-grid-size.png") if bench else None
    parts = ["# Benchmarks", "", machine_header(command), ""] + ([note, ""] if note else [])
    if rows:
        parts += ["## Table 1: time to a proved optimum per K (all instances)", "",
                  table_markdown(summarize(rows)), "",
                  "## Per instance type", "", table_markdown(summarize(rows, by_instance=True), with_paper=False), ""]
    for title, p in (("Performance profile", prof), ("Time against K", tk), ("Time against grid size", gs)):
        if p is not None:
            parts += [f"## {title}", "", f"![{title}](img/{p.name})", ""]
    if bench:
        parts += ["## pytest-benchmark runs", "", bench_table(bench), ""]
    parts += ["Times: build + solve wall seconds (build includes preprocessing). A run not proved optimal "
              "counts at its time limit and as unsolved. sgm10: shifted geometric mean, shift 10 s. "
              "Paper columns: Table 1 of the paper (Gurobi, i7-4810MQ), same K, over its 40 instances per K."]
    return write_text_atomic(out, "\n".join(parts) + "\n")


def _f(v, spec):
    return "-" if v is None else format(v, spec)


def load_bench_json(path) -> dict:
    return json.loads(Path(path).read_text())
