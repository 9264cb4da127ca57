"""``vesfem explore``: the page of a results database; bad input (a database with nothing
to draw, a file that is not a results database, an output that cannot be written) is one
line naming the problem, exit 2."""
from __future__ import annotations

import pytest

from tests.cli.helpers import assert_one_line_error, run
from vesfem.io.database import open_db


@pytest.fixture(scope="module")
def sweep_db(tmp_path_factory):
    """A results database with one SC prolate, the cheapest drawable one."""
    path = tmp_path_factory.mktemp("explore") / "results.sqlite"
    r = run("sweep", "--v", "0.9", "--db", path, "--workers", "1")
    assert r.exit_code == 0, r.stderr
    return path


def test_explore_writes_the_page(sweep_db, tmp_path):
    out = tmp_path / "pages" / "explorer.html"
    r = run("explore", sweep_db, "--output", out)
    assert r.exit_code == 0, r.stderr
    assert r.stdout.startswith(f"wrote {out} (") and out.stat().st_size > 1e6
    assert "sweep: sc shapes" in out.read_text(encoding="utf-8")


def test_a_database_with_nothing_to_draw(tmp_path):
    empty = tmp_path / "empty.sqlite"
    open_db(empty).close()
    assert_one_line_error(run("explore", empty, "--output", tmp_path / "x.html"), 2,
                          "empty.sqlite", "nothing to draw")
    assert not (tmp_path / "x.html").exists()


@pytest.mark.parametrize("name, content, words", [
    ("notes.txt", "my notes\n", ("notes.txt", "not a results database")),
    ("missing.sqlite", None, ("missing.sqlite", "no such results database")),
])
def test_not_a_results_database(tmp_path, name, content, words):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    assert_one_line_error(run("explore", path, "--output", tmp_path / "x.html"), 2, *words)
    assert not path.exists() or path.read_text() == content          # left alone


def test_an_output_that_cannot_be_written(sweep_db, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert_one_line_error(run("explore", sweep_db, "--output", blocker / "x.html"), 2,
                          "output", "cannot be written")
    assert_one_line_error(run("explore", sweep_db, "--output", tmp_path / "x.png"), 2,
                          "output", ".html")
    (tmp_path / "dir.html").mkdir()
    assert_one_line_error(run("explore", sweep_db, "--output", tmp_path / "dir.html"), 2,
                          "output", "is a directory")


def test_help_has_the_examples_and_the_exit_status():
    r = run("explore", "--help")
    assert r.exit_code == 0
    lines = [line.strip() for line in r.stdout.splitlines()]
    assert "vesfem explore results.sqlite --output explorer.html" in lines
    assert "Exit status: 0 the page is written;" in r.stdout


def test_a_database_of_an_older_schema_is_drawn(sweep_db, tmp_path):
    """A results database written before the diagrams table (schema 3) is explored."""
    import shutil
    import sqlite3

    old = tmp_path / "old.sqlite"
    shutil.copy(sweep_db, old)
    with sqlite3.connect(old) as conn:
        conn.execute("DROP TABLE diagrams")
        conn.execute("PRAGMA user_version = 3")
    r = run("explore", old, "--output", tmp_path / "old.html")
    assert r.exit_code == 0, r.stderr
    assert "sweep: sc shapes" in (tmp_path / "old.html").read_text(encoding="utf-8")
