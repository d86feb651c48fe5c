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
from typing import Iterator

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
        cur = self.db.execute(f"SELECT key, {', '.join(COLUMNS)} FROM runs")
        names = ["key", *COLUMNS]
        for rec in cur:
            yield dict(zip(names, rec))

    def count(self) -> int:
        return int(self.db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def close(self) -> None:
        self.db.close()
