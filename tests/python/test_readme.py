"""The README's "Python" section runs as written: its code blocks in order, from a directory that
looks like the repository's root (issue 23: `osid.capture` was not an attribute after
`import osid`). The one block outside it, a 21 s MuJoCo armchair run in "Engines", is what
`tests/python/test_mujoco_plant.py` runs."""
from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_python_blocks_run(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    text = text[text.index("\n## Python\n"):]
    text = text[: text.find("\n## ", 1)] if "\n## " in text[1:] else text
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 3, "the README's Python section moved"
    for d in ("robots", "scenarios", "crates"):
        os.symlink(ROOT / d, tmp_path / d)
    monkeypatch.chdir(tmp_path)
    env: dict = {}
    for k, block in enumerate(blocks):
        try:
            exec(compile(block, f"README.md python block {k}", "exec"), env)
        except Exception as e:  # pragma: no cover - the message names the block
            raise AssertionError(f"README python block {k} failed: {e!r}\n{block}") from e
    assert (tmp_path / "run.mcap").exists() and any((tmp_path / "figures").iterdir())
