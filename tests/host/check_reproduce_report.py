"""Checks a `gpsplace reproduce` output folder: report.md, every CSV and figure exists, and
every number in the CSVs (and in the report's tables) is finite."""
import csv as csv_module
import io
import math
import pathlib
import re
import sys

out = pathlib.Path(sys.argv[1])
expected_csv = sys.argv[2].split(",")
expected_fig = sys.argv[3].split(",") if len(sys.argv) > 3 and sys.argv[3] else []

report = out / "report.md"
assert report.is_file(), f"{report} missing"
text = report.read_text()
for name in expected_csv:
    csv = out / f"{name}.csv"
    assert csv.is_file(), f"{csv} missing"
    rows = csv.read_text().strip().splitlines()
    assert len(rows) >= 2, f"{csv}: no data rows"
    parsed = list(csv_module.reader(io.StringIO(csv.read_text())))
    for cells in parsed[1:]:
        assert len(cells) == len(parsed[0]), f"{csv}: {len(cells)} cells in {cells}, header has {len(parsed[0])}"
    for row in rows[1:]:
        for value in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?|nan|inf|n/a", row, re.IGNORECASE):
            assert value.lower() not in ("nan", "inf", "-inf", "n/a"), f"{csv}: non-finite value in '{row}'"
            assert math.isfinite(float(value)), f"{csv}: '{value}'"
    assert f"{name}.csv" in text, f"report.md does not include {name}"
for name in expected_fig:
    for ext in ("png", "svg"):
        f = out / f"{name}.{ext}"
        assert f.is_file() and f.stat().st_size > 1000, f"{f} missing or empty"
for bad in ("nan", "inf", "n/a"):
    assert not re.search(rf"\|[^|\n]*\b{bad}\b", text, re.IGNORECASE), f"report.md has a '{bad}' table cell"
print("report ok:", report)
