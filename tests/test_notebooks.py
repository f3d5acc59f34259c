"""The validation notebook runs top to bottom (on reduced settings)."""

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat", reason="notebook tests need the 'test' extra (nbformat, nbclient)")
nbclient = pytest.importorskip("nbclient", reason="notebook tests need the 'test' extra (nbformat, nbclient)")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def test_validation_notebook_executes(monkeypatch, tmp_path):
    monkeypatch.setenv("ROTOR_GYM_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NOTEBOOKS / "validation.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
