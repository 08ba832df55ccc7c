import os
import tomllib
from pathlib import Path

import pytest

import fibrotaxis.compat  # noqa: F401  (loads VTK before dolfinx, see compat)

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def reported() -> dict:
    return tomllib.loads((DATA / "paper_reported.toml").read_text())
