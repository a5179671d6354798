"""Results store, provenance, claim verdicts and the figures/claims report."""

from priorlib.report.claims import KINDS, VERDICTS, Claim, ClaimRule, claims_text, load_claims, verdict_from_checks, write_claims
from priorlib.report.files import read_json, write_json
from priorlib.report.gallery import build_report
from priorlib.report.provenance import provenance
from priorlib.report.store import ExperimentRecord, ResultStore, UnitKey

__all__ = [
    "KINDS", "VERDICTS", "Claim", "ClaimRule", "claims_text", "ExperimentRecord", "ResultStore", "build_report", "load_claims", "provenance",
    "UnitKey", "read_json", "verdict_from_checks", "write_claims", "write_json",
]
