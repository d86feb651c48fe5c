"""The results database (SQLite): one row per finished run, keyed by everything that defines the run.

A run is committed in its own transaction the moment it finishes, so an
interrupted sweep loses nothing that had finished and a resumed one runs
nothing twice (the key is the primary key).
"""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path
from collections.abc import Iterator

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    instance TEXT, seed INTEGER, K INTEGER, platform TEXT, start TEXT,
    formulation TEXT, backend TEXT, time_limit REAL, options TEXT, version TEXT,
    status TEXT, objective REAL, bound REAL, gap REAL, build_seconds REAL, solve_seconds REAL,
    nodes INTEGER, variables INTEGER, constraints INTEGER, nonzeros INTEGER,
    message TEXT, result TEXT, finished_at TEXT DEFAULT (datetime('now'))
)
"""
COLUMNS = ("instance", "seed", "K", "platform", "start", "formulation", "backend", "time_limit", "options",
           "version", "status", "objective", "bound", "gap", "build_seconds", "solve_seconds", "nodes",
           "variables", "constraints", "nonzeros", "message")


class ResultStore:
    """``ResultStore(path)``; ``has(key)``, ``add(key, spec, result)``, ``rows()``."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.db = sqlite3.connect(self.path, timeout=60)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute(SCHEMA)
        self.db.commit()

    def keys(self) -> set[str]:
        return {k for (k,) in self.db.execute("SELECT key FROM runs")}

    def has(self, key: str) -> bool:
        return self.db.execute("SELECT 1 FROM runs WHERE key = ?", (key,)).fetchone() is not None

    def add(self, key: str, row: dict) -> None:
        values = [row.get(c) for c in COLUMNS]
        with self.db:  # one transaction per run: whole or not at all
            self.db.execute(
                f"INSERT OR REPLACE INTO runs (key, {', '.join(COLUMNS)}, result) VALUES "
                f"(?, {', '.join('?' for _ in COLUMNS)}, ?)",
                [key, *values, json.dumps(row.get("result"))],
            )

    def rows(self) -> Iterator[dict]:
        yield from _rows(self.db, with_environment=False)

    def count(self) -> int:
        return int(self.db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def close(self) -> None:
        """Close, folding the write-ahead log into the database file (no rows left only in ``-wal``)."""
        try:
            self.db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        except sqlite3.Error:
            pass
        self.db.close()


def read_rows(path: str | os.PathLike, with_environment: bool = True) -> list[dict]:
    """The rows of a results database, opened read-only (a report needs no write access)."""
    p = Path(path).resolve()
    try:
        db = sqlite3.connect(f"file:{p}?mode=ro", uri=True, timeout=60)
        db.execute("SELECT 1 FROM runs LIMIT 1")
    except sqlite3.Error:
        db = sqlite3.connect(f"file:{p}?immutable=1", uri=True)
    try:
        return list(_rows(db, with_environment))
    finally:
        db.close()


def _rows(db, with_environment: bool) -> Iterator[dict]:
    """The runs as dicts of :data:`COLUMNS` (and the stored machine/versions record, if asked)."""
    extra = ", result" if with_environment else ""
    names = ["key", *COLUMNS]
    for rec in db.execute(f"SELECT key, {', '.join(COLUMNS)}{extra} FROM runs"):
        row = dict(zip(names, rec))
        if with_environment:
            try:
                row["environment"] = (json.loads(rec[-1]) or {}).get("environment")
            except (TypeError, ValueError):
                row["environment"] = None
        yield row


CSV_COLUMNS = ("key", *COLUMNS, "cores", "processor", "python", "versions")


def rows_to_csv(rows: list[dict]) -> str:
    """A small, diff-friendly export of the runs (no walks), enough to rebuild every report table."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in sorted(rows, key=lambda r: (r["instance"], r["K"], r["seed"], r["backend"], r["formulation"])):
        env = r.get("environment") or {}
        msg = (r.get("message") or "").replace("\n", " ")[:200]
        w.writerow([r.get("key"), *[msg if c == "message" else r.get(c) for c in COLUMNS], env.get("cores"),
                    env.get("processor"), env.get("python"), json.dumps(env.get("versions"), sort_keys=True)])
    return buf.getvalue()


def rows_from_csv(path: str | os.PathLike) -> list[dict]:
    import csv

    ints = {"seed", "K", "nodes", "variables", "constraints", "nonzeros", "cores"}
    floats = {"time_limit", "objective", "bound", "gap", "build_seconds", "solve_seconds"}
    out = []
    with open(path, newline="", encoding="utf-8") as fh:
        for rec in csv.DictReader(fh):
            row: dict = {}
            for k, v in rec.items():
                if v in ("", None):
                    row[k] = None
                elif k in ints:
                    row[k] = int(float(v))
                elif k in floats:
                    row[k] = float(v)
                else:
                    row[k] = v
            versions = json.loads(row.pop("versions") or "null")
            row["environment"] = {"cores": row.pop("cores"), "processor": row.pop("processor"),
                                  "python": row.pop("python"), "versions": versions}
            out.append(row)
    return out
