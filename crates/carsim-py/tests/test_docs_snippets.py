"""Every Python snippet the documentation shows runs: each ```python block of the README and
of docs/*.md is executed as it stands, in a fresh folder of its own, so a renamed function, a
changed argument or a stale shape in the docs fails here, naming the file and line."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.MULTILINE | re.DOTALL)


def snippets():
    found = []
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = doc.read_text()
        for match in BLOCK.finditer(text):
            line = text.count("\n", 0, match.start()) + 2
            found.append(pytest.param(match.group(1), id=f"{doc.name}:{line}"))
    return found


def test_the_docs_show_python_snippets():
    # Finding none would mean the extraction broke, and the test below would test nothing.
    assert len(snippets()) >= 2


@pytest.mark.parametrize("code", snippets())
def test_a_snippet_of_the_docs_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "<docs snippet>", "exec"), {"__name__": "__docs__"})
