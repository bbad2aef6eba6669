import pytest

from .bases import Bases


@pytest.fixture(scope="session")
def bases(tmp_path_factory):
    return Bases(tmp_path_factory.mktemp("bad_input_bases"))
