"""Every Python snippet of the docs runs: the code blocks of docs/python.md and both READMEs, and the
README tour's Python line, each in a fresh folder, with training budgets cut to a test's size (a Ray
sweep on a local instance)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Budgets as written → as run here: a snippet shows a real run's size, the test only that it runs.
SMALLER = [
    (r"total_timesteps=[\d_]+", "total_timesteps=512"),
    (r'"episodes": \[[\d_]+\]', '"episodes": [20]'),
    (r'"episodes": [\d_]+', '"episodes": 30'),
    (r"seeds=range\(\d+\)", "seeds=range(1)"),
    (r'"terrain": \["paper-10x10", "paper-20x20", "paper-20x30"\]', '"terrain": ["paper-10x10"]'),
    (r'"algo": \["dqn-her", "gdh-dqn", "h-dqn"\]', '"algo": ["dqn-her"]'),
]


def _blocks(path: Path) -> list:
    text = path.read_text()
    return [(f"{path.relative_to(ROOT)} #{i}", b) for i, b in enumerate(re.findall(r"```python\n(.*?)```", text, re.S))]


SNIPPETS = _blocks(ROOT / "docs" / "python.md") + _blocks(ROOT / "python" / "README.md") + _blocks(ROOT / "README.md")


def test_the_docs_hold_snippets():
    assert len(SNIPPETS) >= 6, [name for name, _ in SNIPPETS]


@pytest.mark.parametrize("name,code", SNIPPETS, ids=[n for n, _ in SNIPPETS])
def test_a_snippet_runs(name, code, tmp_path):
    for pattern, small in SMALLER:
        code = re.sub(pattern, small, code)
    # Each block stands alone: the imports the page's first block makes are made for all.
    prelude = "import gymnasium, marsnav\n"
    if "marsnav.ray" in code:
        prelude += "import ray\nray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)\n"
    if "policy = marsnav.Policy.load" in code and "marsnav.train(" not in code:
        pytest.fail(f"{name} loads a policy it does not train")
    env = {**os.environ, "RAY_AUTH_MODE": "disabled"}
    done = subprocess.run([sys.executable, "-c", prelude + code], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, f"{name} failed:\n{code}\n{done.stderr[-3000:]}"


def test_the_readme_tours_python_line_runs(tmp_path):
    tour = (ROOT / "README.md").read_text().split("## A tour", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    lines = [l.split("  #")[0].strip() for l in tour.splitlines() if l.strip().startswith("python ")]
    assert lines, "the tour has a Python line"
    for line in lines:
        code = re.match(r'python -c "(.*)"$', line)
        assert code, line
        done = subprocess.run([sys.executable, "-c", code.group(1)], cwd=tmp_path, capture_output=True, text=True)
        assert done.returncode == 0, f"{line}: {done.stderr}"
