"""The documentation tells the truth: README code runs, public API is documented."""

import inspect
import re
from pathlib import Path

import pytest

import wingctl

ROOT = Path(__file__).resolve().parents[1]


def test_readme_python_blocks_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)


@pytest.mark.parametrize("name", wingctl.__all__)
def test_public_api_has_numpydoc_docstrings(name):
    obj = getattr(wingctl, name)
    if not (inspect.isfunction(obj) or inspect.isclass(obj)):
        return
    doc = inspect.getdoc(obj)
    assert doc and len(doc) > 40, name
    if inspect.isfunction(obj) and inspect.signature(obj).parameters:
        sig_params = [p for p in inspect.signature(obj).parameters if p not in ("kwargs",)]
        if len(sig_params) > 2:
            assert "Parameters\n----------" in doc, name


def test_every_paper_note_cites_a_test_that_exists():
    notes = (ROOT / "docs" / "paper-notes.md").read_text()
    for fname in set(re.findall(r"(test_[a-z_]+\.py)", notes)):
        assert (ROOT / "tests" / fname).exists(), fname


def test_environment_yml_is_in_step_with_pyproject():
    import tomllib

    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = [
        re.split(r"[<>=\[ ]", d)[0].lower()
        for d in deps["dependencies"] + deps["optional-dependencies"]["dev"]
    ]
    env = (ROOT / "environment.yml").read_text().lower()
    listed = set(re.findall(r"^\s*-\s*([a-z0-9_.-]+)", env, flags=re.M))
    for name in names:
        assert name in listed, f"{name} is in pyproject.toml but not in environment.yml"
