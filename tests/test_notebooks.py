"""The notebooks (scripts/notebooks, jupytext percent-format .py files) run top to bottom in a
kernel at their quick settings (FIBROTAXIS_NOTEBOOK_QUICK=1), as a user's Jupyter would run
them: none can rot. Their numbers are the tests' of each module."""

import os
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).parents[1] / "scripts" / "notebooks").glob("*.py"))


def test_there_are_the_three_notebooks():
    assert [p.stem for p in NOTEBOOKS] == ["01_first_run", "02_your_own_scene", "03_error_and_cost"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path, tmp_path, monkeypatch):
    import jupytext
    from nbclient import NotebookClient
    monkeypatch.setenv("FIBROTAXIS_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv("FIBROTAXIS_NOTEBOOK_OUT", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("PYVISTA_OFF_SCREEN", "true")
    for key in [k for k in os.environ if k.startswith(("OMPI_", "PMIX_"))]:
        monkeypatch.delenv(key)    # the kernel is no rank of this process's MPI job
    notebook = jupytext.read(path)
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [o for cell in notebook.cells for o in cell.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
