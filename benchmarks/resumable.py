"""The resumable JSON-lines record the ``measure_*.py`` scripts share: one line per finished run, keyed.

A run whose ``key`` is already in the file is not run again, so a measurement killed halfway resumes where it
stopped; each line is appended and flushed when its run ends, so none is lost or written twice.
"""
import json
import os


def done_keys(path: str) -> set[str]:
    """The keys of the runs already recorded in ``path`` (none if it does not exist yet)."""
    if not os.path.exists(path):
        return set()
    with open(path) as f:
        return {json.loads(line)["key"] for line in f if line.strip()}


def record(path: str, row: dict) -> None:
    """Append ``row`` (with its ``key``) to ``path`` as one line, and print it."""
    with open(path, "a") as f:
        f.write(json.dumps(row) + "\n")
    print(json.dumps(row), flush=True)
