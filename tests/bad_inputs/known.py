"""Cases that fail on the code of today: ``{case_id: why}``.

Applied as ``pytest.mark.xfail(strict=True)``: a case that starts passing (its defect was
fixed) turns the suite red until its entry is removed here. Made by
``python -m bad_inputs.survey`` (from ``tests/``), reviewed by hand.
"""
KNOWN_FAILURES: dict[str, str] = {}
