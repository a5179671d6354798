"""Results store, provenance, claim verdicts and the figures/claims report."""

from priorlib.report.claims import VERDICTS, Claim, load_claims, verdict_from_checks, write_claims
from priorlib.report.gallery import build_report
from priorlib.report.provenance import provenance
from priorlib.report.store import ExperimentRecord, ResultStore, read_json, write_json

__all__ = [
    "VERDICTS", "Claim", "ExperimentRecord", "ResultStore", "build_report", "load_claims", "provenance",
    "read_json", "verdict_from_checks", "write_claims", "write_json",
]
