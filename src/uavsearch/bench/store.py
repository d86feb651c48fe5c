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

from ..errors import InputError

#: columns added since the first schema, with their types: the platform speed of a lattice-size design (the lattice
#: spacing in target cells; NULL: the generator's) and the lattice's node count; a database without them gets them
#: when opened for writing, and reads them as NULL; the solver's random seed of a variability design (NULL: 0)
ADDED_COLUMNS = {"speed": "REAL", "lattice_nodes": "INTEGER", "solver_seed": "INTEGER"}

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    instance TEXT, seed INTEGER, K INTEGER, platform TEXT, start TEXT,
    formulation TEXT, backend TEXT, time_limit REAL, options TEXT, version TEXT,
    status TEXT, objective REAL, bound REAL, gap REAL, build_seconds REAL, solve_seconds REAL,
    nodes INTEGER, variables INTEGER, constraints INTEGER, nonzeros INTEGER,
    message TEXT, result TEXT, finished_at TEXT DEFAULT (datetime('now')),
    """ + ", ".join(f"{c} {t}" for c, t in ADDED_COLUMNS.items()) + """
)
"""
COLUMNS = ("instance", "seed", "K", "platform", "start", "formulation", "backend", "time_limit", "options",
           "version", "status", "objective", "bound", "gap", "build_seconds", "solve_seconds", "nodes",
           "variables", "constraints", "nonzeros", "message")


SQLITE_HEADER = b"SQLite format 3\x00"
#: columns a row must have filled, and their types (a report reads every row)
REQUIRED = {"key": str, "instance": str, "seed": int, "K": int, "formulation": str, "backend": str, "status": str}
NUMERIC = ("time_limit", "objective", "bound", "gap", "build_seconds", "solve_seconds", "nodes", "variables",
           "constraints", "nonzeros", *ADDED_COLUMNS)


def check_database(path: str | os.PathLike, write: bool) -> Path:
    """Refuse, before anything is read or written, a results database that is not this package's own: not a
    regular file, not SQLite, truncated or damaged, another application's (tables but no ``runs``), a ``runs``
    table of another shape, or (``write``) a file or folder that cannot be written.  A missing or empty file is
    a new database when writing and an error when reading."""
    try:
        return _check_database(Path(path), write)
    except OSError as exc:                          # a name too long, a symlink loop, an unreadable device
        raise InputError("db", str(path)[:200], f"cannot be used ({exc.strerror or exc})") from None


def _check_database(p: Path, write: bool) -> Path:
    if p.exists() and not p.is_file():
        raise InputError("db", str(p), "is not a regular file")
    if not p.exists() or p.stat().st_size == 0:
        if not write:
            raise InputError("db", str(p), "does not exist or is empty: no runs to report")
        folder = p.parent if str(p.parent) else Path(".")
        if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
            raise InputError("db", str(p), f"its folder {folder} cannot be written")
        return p
    with open(p, "rb") as fh:
        if fh.read(16) != SQLITE_HEADER:
            raise InputError("db", str(p), "is not a SQLite database")
    if write and (not os.access(p, os.W_OK) or not os.access(p.parent if str(p.parent) else Path("."), os.W_OK)):
        raise InputError("db", str(p), "cannot be written (read-only file or folder)")
    try:
        db = sqlite3.connect(f"file:{p.resolve()}?mode=ro", uri=True, timeout=10)
        try:
            tables = [t for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
            if tables and "runs" not in tables:
                raise InputError("db", str(p), f"is another application's database (tables: {', '.join(tables[:5])}); "
                                               "give a new file")
            if "runs" in tables:
                cols = {r[1] for r in db.execute("PRAGMA table_info(runs)")}
                missing = [c for c in ("key", *COLUMNS) if c not in cols]
                if missing:
                    raise InputError("db", str(p), f"has a runs table without the columns {', '.join(missing[:5])}: "
                                                   "not a uavsearch results database")
                db.execute("PRAGMA quick_check").fetchall()
        finally:
            db.close()
    except sqlite3.DatabaseError as exc:
        raise InputError("db", str(p), f"is damaged or truncated ({exc})") from None
    return p


class ResultStore:
    """``ResultStore(path)``; ``has(key)``, ``add(key, spec, result)``, ``rows()``."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        check_database(self.path, write=True)
        try:
            self.db = sqlite3.connect(self.path, timeout=60)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute(SCHEMA)
            have = {r[1] for r in self.db.execute("PRAGMA table_info(runs)")}
            for col, kind in ADDED_COLUMNS.items():
                if col not in have:
                    self.db.execute(f"ALTER TABLE runs ADD COLUMN {col} {kind}")
            self.db.commit()
        except sqlite3.DatabaseError as exc:
            raise InputError("db", str(self.path), f"cannot be used ({exc})") from None

    def keys(self) -> set[str]:
        return {k for (k,) in self.db.execute("SELECT key FROM runs")}

    def has(self, key: str) -> bool:
        return self.db.execute("SELECT 1 FROM runs WHERE key = ?", (key,)).fetchone() is not None

    def add(self, key: str, row: dict) -> None:
        cols = (*COLUMNS, *ADDED_COLUMNS)
        values = [row.get(c) for c in cols]
        with self.db:  # one transaction per run: whole or not at all
            self.db.execute(
                f"INSERT OR REPLACE INTO runs (key, {', '.join(cols)}, result) VALUES "
                f"(?, {', '.join('?' for _ in cols)}, ?)",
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
    """The rows of a results database, opened read-only (a report needs no write access); a database that is
    not this package's, or a row with a missing or wrongly typed field, is refused naming it."""
    p = check_database(path, write=False).resolve()
    try:
        try:
            db = sqlite3.connect(f"file:{p}?mode=ro", uri=True, timeout=60)
            db.execute("SELECT 1 FROM runs LIMIT 1")
        except sqlite3.Error:
            db = sqlite3.connect(f"file:{p}?immutable=1", uri=True)
        try:
            rows = list(_rows(db, with_environment))
        finally:
            db.close()
    except sqlite3.DatabaseError as exc:
        raise InputError("db", str(path), f"cannot be read ({exc})") from None
    for row in rows:
        for col, kind in REQUIRED.items():
            v = row.get(col)
            if v is None or not isinstance(v, kind) or isinstance(v, bool):
                raise InputError("db", f"{path}: run {row.get('key')!r}", f"has {col} = {v!r}, not {'an integer' if kind is int else 'a string'}")
        for col in NUMERIC:
            v = row.get(col)
            if v is not None and (isinstance(v, (bytes, str)) or isinstance(v, bool)):
                raise InputError("db", f"{path}: run {row.get('key')!r}", f"has {col} = {v!r}, not a number")
    return rows


def _rows(db, with_environment: bool) -> Iterator[dict]:
    """The runs as dicts of :data:`COLUMNS` (and the stored machine/versions record, if asked)."""
    extra = ", result" if with_environment else ""
    have = {r[1] for r in db.execute("PRAGMA table_info(runs)")}
    added = [c for c in ADDED_COLUMNS if c in have]         # an older database (read-only) has none of them
    names = ["key", *COLUMNS, *added]
    for rec in db.execute(f"SELECT {', '.join(names)}{extra} FROM runs"):
        row = {**dict.fromkeys(ADDED_COLUMNS), **dict(zip(names, rec))}
        if with_environment:
            try:
                row["environment"] = (json.loads(rec[-1]) or {}).get("environment")
            except (TypeError, ValueError):
                row["environment"] = None
        yield row


CSV_COLUMNS = ("key", *COLUMNS, *ADDED_COLUMNS, "cores", "processor", "python", "versions")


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
        w.writerow([r.get("key"), *[msg if c == "message" else r.get(c) for c in (*COLUMNS, *ADDED_COLUMNS)],
                    env.get("cores"),
                    env.get("processor"), env.get("python"), json.dumps(env.get("versions"), sort_keys=True)])
    return buf.getvalue()


def rows_from_csv(path: str | os.PathLike) -> list[dict]:
    import csv

    try:
        return _rows_from_csv(path)
    except (UnicodeDecodeError, csv.Error, ValueError, KeyError, TypeError, AttributeError) as exc:
        # json.JSONDecodeError is a ValueError; a missing column a KeyError; a short row a None (TypeError)
        raise InputError("csv", str(path), f"is not a results CSV as --export-csv writes it ({type(exc).__name__}: "
                                           f"{exc})") from None


def _rows_from_csv(path) -> list[dict]:
    import csv

    ints = {"seed", "K", "nodes", "variables", "constraints", "nonzeros", "cores",
            *(c for c, t in ADDED_COLUMNS.items() if t == "INTEGER")}
    floats = {"time_limit", "objective", "bound", "gap", "build_seconds", "solve_seconds",
              *(c for c, t in ADDED_COLUMNS.items() if t == "REAL")}
    out = []
    with open(path, newline="", encoding="utf-8") as fh:
        for rec in csv.DictReader(fh):
            row: dict = dict.fromkeys(ADDED_COLUMNS)         # an older CSV has none of them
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
