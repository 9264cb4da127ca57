"""The README's Python API snippets and the docstring examples of the public API run as
doctests, so the documentation cannot drift from the code."""
from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

import vesfem

README = Path(__file__).resolve().parents[1] / "README.md"
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _run(text: str, name: str) -> None:
    test = doctest.DocTestParser().get_doctest(text, {}, name, str(README), 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0, f"{name}: no examples found"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


@pytest.mark.slow
def test_readme_python_api_snippets():
    blocks = re.findall(r"```pycon\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 3
    _run("\n".join(blocks), "README.md")


@pytest.mark.parametrize("module", ["vesfem", "vesfem.core.model", "vesfem.fem.spectrum"])
def test_docstring_examples(module):
    import importlib

    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    tests = [t for t in finder.find(mod) if t.examples]
    assert tests, f"{module} has no examples"
    for t in tests:
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0


def test_public_api_names_resolve():
    for name in vesfem.__all__:
        assert getattr(vesfem, name) is not None, name
    assert vesfem.__version__.count(".") == 2
