"""The code identity of the results database's rows (vesfem.io.database)."""
import shutil
from pathlib import Path

import pytest

import vesfem
from vesfem.io.database import SOLVER_CODE, code_hash, source_hash


def test_the_code_hash_follows_the_solver_code_and_only_it(tmp_path, monkeypatch):
    """source_hash of a subpackage changes when one of its files changes (a copy of the
    sources with one byte more in vesfem/fem), not with the others; the code hash of the
    rows changes with vesfem/fem (whose stability verdicts budding rows and bifurcations
    hold) and not with vesfem/io; an unknown subpackage is refused by name."""
    here = Path(vesfem.__file__).resolve().parent
    copy = tmp_path / "vesfem"
    for sub in {*SOLVER_CODE, "io"}:
        shutil.copytree(here / sub, copy / sub, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "__init__.py").write_text("")
    monkeypatch.setattr(vesfem, "__file__", str(copy / "__init__.py"))
    source_hash.cache_clear()
    code_hash.cache_clear()
    try:
        fem, io, code = source_hash("fem"), source_hash("io"), code_hash()
        assert len(fem) == 64 and fem != io and source_hash("fem", "io") not in (fem, io)
        with open(copy / "io" / "plain.py", "a") as f:
            f.write("\n")
        source_hash.cache_clear()
        code_hash.cache_clear()
        assert source_hash("io") != io and code_hash() == code
        with open(copy / "fem" / "onsets.py", "a") as f:
            f.write("\n")
        source_hash.cache_clear()
        code_hash.cache_clear()
        assert source_hash("fem") != fem and code_hash() != code
        with pytest.raises(ValueError, match="no vesfem subpackage 'femm'"):
            source_hash("femm")
    finally:
        monkeypatch.undo()
        source_hash.cache_clear()
        code_hash.cache_clear()
