"""The standing hostile-input campaign of the command line (issue 21): every option of every command, given values
a hostile or careless user would type, must end in exit 0 (a legitimate value) or exit 2 with one error line --
never a traceback, another exit code, a hang or a memory blow-up.

The cases are generated from the parser itself (:func:`cases`), so a new option joins the campaign by being
added.  Run the whole campaign, each case in a forked child with a time and memory limit, with::

    python tests/hostile_campaign.py OUT.jsonl            # resumable; prints the outcome table

``tests/test_fuzz.py`` runs a slice of it in the quick suite and the whole of it in the slow set.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

#: a cheap valid command line per command ({tmp}: a fresh folder per case); an option's hostile value replaces or
#: joins it
BASE = {
    "solve": ["solve", "--instance", "scattered", "-K", "2", "--solver", "bnb"],
    "plan": ["plan", "--instance", "scattered", "-K", "2", "--solver", "bnb", "--origin", "54,7",
             "--export", "{tmp}/m.plan"],
    "export": ["export", "--instance", "scattered", "-K", "2", "-o", "{tmp}/m.lp"],
    "instance": ["instance", "-o", "{tmp}/i.json"],
    "sweep": ["sweep", "--db", "{tmp}/r.db", "--seeds", "1", "-K", "2", "--instances", "scattered", "--solvers", "bnb",
              "--formulations", "paper-corrected", "--no-progress", "--workers", "1"],
    "show": ["show", "--instance", "scattered", "-K", "2"],
    "library": ["library", "-o", "{tmp}/lib", "--seeds", "1", "-K", "2", "--instances", "scattered", "--solu-only",
                "--no-progress"],
    "report": ["report", "--csv", "{tmp}/missing.csv", "-o", "{tmp}/r.md"],
    "simulate": ["simulate", "--instance", "scattered", "-K", "2", "--steps", "2"],
    "experiment": ["experiment", "-o", "{tmp}/x.json", "--seeds", "1", "-K", "2", "--instances", "scattered",
                   "--steps", "2", "--no-progress"],
    "validate": ["validate", "{tmp}/missing.mps", "{tmp}/missing.sol"],
    "conformance": ["conformance", "--solver", "bnb", "--quick"],
    "solvers": ["solvers"],
    "formulations": ["formulations"],
}

#: values no option takes: each must be refused (exit 2)
INVALID = ["nan", "abc", "", "inf", "-inf", "1e309", "0x10", "\x1b[31mred"]
#: odd but possibly legitimate values: exit 0 or exit 2, nothing else
ODD = ["-1", "0", "1e300", "1e-300", "true", "3.5", "999999999999", "１２"]   # full-width digits: Python reads 12
#: paths a hostile user gives for a file option
PATHS = ["/", "{tmp}/no/such/dir/f.json", "{tmp}/" + "a" * 300, "/dev/null", "/proc/self/mem", "{tmp}/loop"]
#: options whose values are not parsed (free text, printed or stored as given)
FREE_TEXT = {"--note", "--generated-by", "--scheduler", "--name"}
#: options that name a file (their values also get PATHS)
PATHY = ("output", "out", "db", "csv", "export", "plot", "html", "gif", "json", "particles", "team", "instance",
         "solu", "figure", "trials_plot", "pod_plot", "export_csv", "bench_json", "model", "solution", "raster")


@dataclass(frozen=True)
class Case:
    id: str
    argv: tuple[str, ...]
    must_refuse: bool          # a value no option takes: exit 2 is the only right answer


def _options(sub: argparse.ArgumentParser):
    for act in sub._actions:
        if isinstance(act, (argparse._HelpAction, argparse._VersionAction)) or act.nargs == 0:
            continue
        name = act.option_strings[-1] if act.option_strings else act.dest
        yield name, act


def cases() -> list[Case]:
    """Every (command, option, hostile value) of the parser."""
    from uavsearch.cli import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    out = []
    for command, sub in subs.items():
        base = BASE[command]
        for name, act in _options(sub):
            # a value no parsed option takes must be refused; a text option's value is text, and its fate is
            # the command's to decide (exit 0 or 2)
            parsed = (act.type is not None or act.choices is not None) and name not in FREE_TEXT
            values = [(v, parsed and v in INVALID) for v in INVALID + ODD]
            if any(p in act.dest for p in PATHY):
                values += [(p, False) for p in PATHS]
            for value, refuse in values:
                if act.option_strings:
                    argv = _replace(base, act.option_strings, value)
                else:                                         # a positional (validate's files)
                    pos = [i for i, a in enumerate(base) if "{tmp}" in a and i > 0]
                    argv = list(base)
                    argv[pos[0] if act.dest == "model" else pos[-1]] = value
                out.append(Case(f"{command}{name}={value[:40]!r}", tuple(argv), refuse))
    return out


def _replace(base: list[str], flags: list[str], value: str) -> list[str]:
    argv = list(base)
    for i, a in enumerate(argv):
        if a in flags:
            argv[i + 1] = value
            return argv
    return argv + [flags[-1], value]


def wait_or_kill(pid: int, deadline: float):
    """Wait for child ``pid`` until ``deadline`` (``time.perf_counter()``); its wait status, or None after killing
    it there (a hang)."""
    while time.perf_counter() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        time.sleep(0.01)
    os.kill(pid, 9)
    os.waitpid(pid, 0)
    return None


def run_case(case: Case, timeout: float = 60.0, memory_gib: float = 4.0) -> dict:
    """Run one case in a forked child (the package already imported), with its own folder, a time limit and an
    address-space limit; classify how it ended."""
    tmp = tempfile.mkdtemp(prefix="uavsearch-hostile-")
    os.symlink(Path(tmp) / "loop", Path(tmp) / "loop")
    argv = [a.replace("{tmp}", tmp) for a in case.argv]
    out, err = Path(tmp) / ".stdout", Path(tmp) / ".stderr"
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:                                                  # the child: run main and exit with its code
        code = 70
        try:
            lim = int(memory_gib * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
            os.chdir(tmp)
            fo, fe = os.open(out, os.O_WRONLY | os.O_CREAT, 0o644), os.open(err, os.O_WRONLY | os.O_CREAT, 0o644)
            os.dup2(fo, 1)
            os.dup2(fe, 2)
            sys.stdout = os.fdopen(1, "w", closefd=False)
            sys.stderr = os.fdopen(2, "w", closefd=False)
            from uavsearch.cli import main

            code = main(argv)
        except MemoryError:
            code = 71
        except BaseException:                                     # noqa: BLE001 - a traceback is the finding
            import traceback

            traceback.print_exc()
            code = 70
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code if isinstance(code, int) else 70)
    status = wait_or_kill(pid, t0 + timeout)
    seconds = time.perf_counter() - t0
    stderr = err.read_text(errors="replace") if err.exists() else ""
    code = os.waitstatus_to_exitcode(status) if status is not None else None
    lines = [ln for ln in stderr.splitlines() if ln.strip() and not ln.startswith(("usage:", "      ", " "))]
    if code is None:
        outcome = "hang"
    elif code == 71:
        outcome = "memory"
    elif "Traceback" in stderr or code == 70:
        outcome = "traceback"
    elif code == 2:
        outcome = "refused" if len(lines) <= 1 else "refused, several lines"
    elif code == 0:
        outcome = "wrongly accepted" if case.must_refuse else "accepted"
    else:
        outcome = f"exit {code}"
    import shutil

    shutil.rmtree(tmp, ignore_errors=True)
    return {"id": case.id, "argv": list(case.argv), "outcome": outcome, "code": code, "seconds": round(seconds, 2),
            "error": lines[-1][:300] if lines else ""}


GOOD = ("refused", "accepted")


def table(rows: list[dict]) -> str:
    from collections import Counter

    by = Counter(r["outcome"] for r in rows)
    cols = ["refused", "accepted", "wrongly accepted", "refused, several lines", "traceback", "hang", "memory"]
    cols += sorted(set(by) - set(cols))
    head = "| inputs | " + " | ".join(cols) + " |"
    return "\n".join([head, "|" + "---:|" * (len(cols) + 1), f"| {len(rows)} | " + " | ".join(str(by[c]) for c in cols)
                      + " |"])


def main(argv: list[str]) -> int:
    out = Path(argv[0])
    done = {}
    if out.exists():
        done = {json.loads(line)["id"]: json.loads(line) for line in out.read_text().splitlines() if line.strip()}
    import uavsearch.cli  # noqa: F401 - imported once, before the children fork

    todo = [c for c in cases() if c.id not in done]
    print(f"{len(done)} cases done, {len(todo)} to run", file=sys.stderr)
    with out.open("a") as f:
        for i, c in enumerate(todo, 1):
            row = run_case(c)
            f.write(json.dumps(row) + "\n")
            f.flush()
            done[c.id] = row
            if row["outcome"] not in GOOD:
                print(f"[{i}/{len(todo)}] {row['outcome']}: {c.id}: {row['error']}", file=sys.stderr)
    print(table(list(done.values())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
