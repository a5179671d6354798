"""A notebook's reading of its results quotes only numbers its chapter's published claims.json holds."""

import importlib
import json

import pytest

from priorlib.experiments import CHAPTERS
from priorlib.paths import RESULTS_DIR
from priorlib.report.reading import reading_cells, unmatched_numbers

JUDGED = [k for k in CHAPTERS if (RESULTS_DIR / k / "default" / "claims.json").exists()]


@pytest.mark.parametrize("key", JUDGED)
def test_reading_the_results_matches_claims_json(key):
    cells = reading_cells(CHAPTERS[key].notebook_path)
    assert cells, f"{CHAPTERS[key].notebook}: no 'Reading the results' markdown"
    doc = json.loads((RESULTS_DIR / key / "default" / "claims.json").read_text())
    bad = [n for text in cells for n in unmatched_numbers(text, doc)]
    assert not bad, f"{CHAPTERS[key].notebook}: numbers not in claims.json: {bad}"


@pytest.mark.parametrize("key", JUDGED)
def test_the_notebook_judges_through_contract_evaluate(key):
    src = CHAPTERS[key].notebook_path.read_text()
    assert "evaluate(" in src and "evaluate_claims" not in src, key
    importlib.import_module(f"{CHAPTERS[key].module}_claims")
