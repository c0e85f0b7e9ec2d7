import json

from conftest import ROOT

import forcegen


def test_reproduce_table1_is_the_xtasks(tmp_path):
    report = forcegen.reproduce_table1(tmp_path / "out", seeds=0)
    assert report["schema"] == "forcegen-table1/3"
    cases = {r["case"] for r in report["records"]}
    assert {"TC1", "TC2", "TC3"} <= cases
    written = json.loads((tmp_path / "out" / "table1.json").read_text())
    assert written == report
    for name in ("table1.md", "table1.csv", "figures/TC1.svg", "figures/movements.svg"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    # The README shows rows of `cargo xtask reproduce-table1`'s table; the ideal-sensor
    # figures do not depend on the noisy runs, so they appear here unchanged.
    readme = (ROOT / "README.md").read_text()
    rows = [line for line in readme.splitlines() if line.startswith("| TC1 | E_")]
    assert rows, "the README shows no TC1 row"
    table = (tmp_path / "out" / "table1.md").read_text()
    for row in rows:
        assert row in table, row
