"""The package's metadata: its version, and the type information it ships."""

import importlib.metadata
import pathlib
import tomllib

import feedfreq
from conftest import HERE

PYPROJECT = HERE.parent / "pyproject.toml"
CARGO = HERE.parent / "Cargo.toml"


def test_the_version_is_pyprojects_and_the_crates():
    pyproject = tomllib.loads(PYPROJECT.read_text())["project"]["version"]
    cargo = tomllib.loads(CARGO.read_text())["package"]["version"]
    assert feedfreq.__version__ == pyproject == cargo
    assert importlib.metadata.version("feedfreq") == pyproject


def test_the_stubs_and_the_typed_marker_are_installed():
    package = pathlib.Path(feedfreq.__file__).parent
    assert (package / "py.typed").is_file()
    stub = (package / "_core.pyi").read_text()
    for name in ("class Task", "class VecTask", "class ActorPolicy", "def evaluate", "RENDER_SIZE"):
        assert name in stub, name
