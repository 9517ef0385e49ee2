"""Validation reports and their tables (validation/report.py)."""

from cosmos_lang.validation.report import Measure, Report, Row, side_by_side_markdown


def _report(plant: str, error_mm: float, cross: float) -> Report:
    rows = (
        Row("decoupling", "static error", (Measure("max |error|", error_mm, "mm", 0.5),), "3 steps"),
        Row("decoupling", "cross", (Measure("cross", cross, "%", 2.0),)),
    )
    return Report(rows, "quick", 1.0, plant=plant)


def test_side_by_side_puts_each_plant_s_figure_and_verdict_in_its_own_column():
    table = side_by_side_markdown(_report("realistic, seed 1", 14.8, 1.7), _report("ideal", 0.3, 0.7))
    lines = table.splitlines()
    assert lines[2] == "| section | claim | realistic, seed 1 | ideal | threshold | realistic, seed 1 | ideal |"
    # a `|` in a cell is escaped, or it would end the cell
    assert lines[4] == r"| decoupling | static error (3 steps) | max \|error\| 14.8 mm | max \|error\| 0.3 mm | max \|error\| <= 0.5 mm | **FAIL** | pass |"
    assert lines[5] == "| decoupling | cross | cross 1.7 % | cross 0.7 % | cross <= 2 % | pass | pass |"


def test_a_row_the_other_plant_lacks_is_marked_missing():
    beside = Report(_report("ideal", 0.3, 0.7).rows[:1], "quick", 1.0, plant="ideal")
    last = side_by_side_markdown(_report("realistic, seed 1", 14.8, 1.7), beside).splitlines()[-1]
    assert last == "| decoupling | cross | cross 1.7 % | - | cross <= 2 % | pass | - |"
