"""README's Python examples run as they are printed (so the README stays true)."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_examples_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)                       # the example writes a model file
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 2
    ns: dict = {}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), ns)  # noqa: S102 - the README's own example code
    assert (tmp_path / "dense0-K8.mps.gz").stat().st_size > 0
    assert ns["result"].status.value == "optimal"
    assert ns["r"].extra.get("broken_rules")          # the relaxed model's walk breaks (14)
