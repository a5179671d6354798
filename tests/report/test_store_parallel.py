import json

from priorlib.report import ResultStore
from priorlib.report.executors import run_units_parallel


def square_unit(x):
    return {"value": x * x}, None


def test_parallel_units_match_sequential_and_keep_their_order(tmp_path):
    units = {f"u{i}": i for i in (3, 1, 2, 0)}
    a = ResultStore("chX", "smoke", root=tmp_path / "a")
    rec_a = a.experiment("e", {"p": 1}, seeds=[])
    run_units_parallel(a, rec_a, units, square_unit, workers=2)
    b = ResultStore("chX", "smoke", root=tmp_path / "b")
    rec_b = b.experiment("e", {"p": 1}, seeds=[])
    b.run_units(rec_b, units, square_unit)
    ja = json.loads((tmp_path / "a" / "chX" / "smoke" / "e.json").read_text())
    jb = json.loads((tmp_path / "b" / "chX" / "smoke" / "e.json").read_text())
    assert ja["units"] == jb["units"] and list(ja["units"]) == list(units)
    # a rerun skips finished units
    calls = []
    rec_c = a.experiment("e", {"p": 1}, seeds=[])
    run_units_parallel(a, rec_c, units, lambda x: calls.append(x) or ({"value": -1}, None), workers=2)
    assert calls == [] and rec_c.metrics("u3") == {"value": 9}
