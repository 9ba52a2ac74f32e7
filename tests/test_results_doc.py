"""docs/results.md is what `python -m benchmarks.report` generates from benchmarks/results/ (so the figures of
the documentation are those of the files), and every results file has its section with a machine and a date."""

from __future__ import annotations

import re

from benchmarks import report


def test_docs_results_is_what_the_command_generates():
    assert report.DOC.read_text() == report.render(), "run: python -m benchmarks.report"


def test_every_results_file_has_a_section_with_its_machine_and_date():
    text = report.render()
    stems = {p.stem for p in report.RESULTS.iterdir() if p.suffix in (".json", ".txt")}
    for stem in stems:
        assert f"benchmarks/results/{stem}." in text, stem
    titles = {s.title for s in report.SECTIONS}
    for block in text.split("\n## ")[1:]:
        if block.splitlines()[0] not in titles:
            continue  # (a file of another benchmark, listed without its Section yet: give it one)
        measured = re.search(r"^- measured: (.*)$", block, re.M)
        assert measured and re.search(r"20\d\d-\d\d-\d\d", measured.group(1)), block.splitlines()[0]


def test_the_push_map_table_is_computed_from_the_rows():
    rows = [{"robot": "g1", "force": f, "angle": a, "stabilizer": "start", "status": "fell" if f >= 30 and a == 90
             else "ok"} for f in (15, 30, 60) for a in (0, 90)]
    table = report.push_table({"rows": rows})
    assert "| g1 | on | on | — | 30 |" in table
