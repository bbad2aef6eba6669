"""The generated bad-input suite: every reader and every command on bad input.

Each case (``cases.py``) must give no traceback, exit status 2, exactly one stderr line
``error: ...`` naming the file + line + column or the option/key, no warning noise, and
leave no output behind (``harness.run_case``). Known defects: ``known.py``.
"""
import pytest

from .cases import all_cases
from .harness import run_case
from .known import KNOWN_FAILURES

CASES = all_cases()


def _param(case):
    marks = ()
    if case.id in KNOWN_FAILURES:
        marks = (pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[case.id]),)
    return pytest.param(case, id=case.id, marks=marks)


def test_known_failures_name_existing_cases():
    ids = {c.id for c in CASES}
    stale = {k for k in KNOWN_FAILURES if not k.startswith("valid/")} - ids
    assert not stale, sorted(stale)


def test_at_least_350_cases():
    assert len(CASES) >= 350


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_bad_input(case, tmp_path, bases):
    run_case(case, tmp_path, bases)
