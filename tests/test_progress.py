"""JobProgress: stages and updates count right; nothing is printed off a terminal."""
from __future__ import annotations

from strapdown.progress import JobProgress


def test_stages_and_updates(capsys):
    with JobProgress("job", total=3, enabled=False) as p:
        p.stage("a")
        p.stage("b")
        assert p._done == 1
        p.stage(None)
        assert p._done == 2
        p.update(7, 10)
        assert p.total == 10 and p._done == 7
    with JobProgress("job", enabled=True) as p:      # rich on stderr, hidden for < 1 s
        p.update(5, 10)
        p.stage("x")
    out = capsys.readouterr()
    assert out.out == ""


def test_off_a_terminal_by_default(capsys):
    with JobProgress("job") as p:
        p.update(1, 2)
    assert capsys.readouterr().err == ""
