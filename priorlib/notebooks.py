"""Committed-notebook hygiene: keep only the outputs that nbval is told to check."""

from __future__ import annotations

from pathlib import Path

import nbformat

CHECK_TAG = "nbval-check-output"


def adopt_checked_outputs(notebook: Path, executed: Path) -> int:
    """Clear every output of ``notebook`` except tagged cells, which take their outputs from ``executed``.

    Cells are matched by source, so papermill's injected-parameters cell is ignored. Returns how many
    checked cells received outputs; ValueError names a tagged cell that the executed copy lacks.
    """
    nb = nbformat.read(notebook, as_version=4)
    ran = nbformat.read(executed, as_version=4)
    by_source = {c.source: c for c in ran.cells if c.cell_type == "code"}
    adopted = 0
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        cell.execution_count = None
        if CHECK_TAG in cell.metadata.get("tags", []):
            if cell.source not in by_source:
                raise ValueError(f"tagged cell {i} of {notebook.name} is not in the executed copy {executed}")
            cell.outputs = by_source[cell.source].outputs
            adopted += 1
            cell.execution_count = adopted  # nbval refuses a checked cell that looks unrun
            for out in cell.outputs:
                if "execution_count" in out:
                    out["execution_count"] = adopted
        else:
            cell.outputs = []
    nbformat.write(nb, notebook)
    return adopted
