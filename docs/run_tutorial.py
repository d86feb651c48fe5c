"""Execute the tutorial's code cells in order, as a notebook kernel would (no Jupyter needed).

    python docs/run_tutorial.py                 # run in docs/, re-making docs/img/tutorial-*.png
    python docs/run_tutorial.py --workdir DIR   # run elsewhere (CI: a temporary directory)

Every ```python block of docs/tutorial.md runs in one namespace; the output of each is printed under
its number.  A failing cell (an exception or a failed ``assert``) ends the run with exit 1 and names
the cell.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CELL = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def cells(path: Path = HERE / "tutorial.md") -> list[str]:
    return CELL.findall(path.read_text(encoding="utf-8"))


def run(workdir: Path, path: Path = HERE / "tutorial.md", echo: bool = True) -> list[str]:
    """Run every cell with ``workdir`` as the current directory; returns each cell's output."""
    workdir = Path(workdir)
    (workdir / "img").mkdir(parents=True, exist_ok=True)
    namespace: dict = {"__name__": "__tutorial__"}
    outputs = []
    old = os.getcwd()
    os.chdir(workdir)
    try:
        for i, code in enumerate(cells(path), 1):
            buf = io.StringIO()
            t0 = time.perf_counter()
            try:
                with contextlib.redirect_stdout(buf):
                    exec(compile(code, f"{path.name} cell {i}", "exec"), namespace)
            except BaseException as exc:
                raise RuntimeError(f"tutorial cell {i} failed: {type(exc).__name__}: {exc}\n{buf.getvalue()}") from exc
            outputs.append(buf.getvalue())
            if echo:
                print(f"--- cell {i} ({time.perf_counter() - t0:.1f} s)\n{buf.getvalue()}", end="")
    finally:
        os.chdir(old)
        import matplotlib.pyplot as plt

        plt.close("all")
    return outputs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", default=str(HERE))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        run(Path(args.workdir))
    except RuntimeError as exc:
        print(exc, file=sys.stderr)
        return 1
    print(f"tutorial ran in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
