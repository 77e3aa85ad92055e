import json
import pathlib

import pytest

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE / "data"
REPO = HERE.parents[2]


@pytest.fixture(scope="session")
def data_dir():
    return DATA


@pytest.fixture(scope="session")
def repo():
    return REPO


def load(name):
    return json.loads((DATA / name).read_text())
