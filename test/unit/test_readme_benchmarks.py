"""One source of numbers: every figure the README's benchmark table quotes is in bench/results/latest.json.

The README's figures are copied from one `make bench` run, whose JSON is committed; a figure the README names but
the run does not have (renamed, dropped, never measured) fails here.
"""

import json
import os
import re

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
LATEST = os.path.join(ROOT, "bench", "results", "latest.json")


def _table_rows(readme):
    """(benchmark, [figure names]) of every row of the table under '## Benchmarks'."""
    section = readme.split("\n## Benchmarks", 1)[1].split("\n## ", 1)[0]
    benchmark = None
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        separator = cells[0] != "" and set(cells[0]) <= set("-: ")
        if len(cells) < 3 or separator or cells[0] == "benchmark":
            continue
        named = re.findall(r"`([^`]+)`", cells[0])
        if named:
            benchmark = named[0]
        figures = [f for f in re.findall(r"`([^`]+)`", cells[1]) if re.fullmatch(r"[a-z0-9_]+", f)]
        yield benchmark, figures


def _quoted():
    with open(os.path.join(ROOT, "README.md")) as handle:
        readme = handle.read()
    return [(b, f) for b, figures in _table_rows(readme) for f in figures]


def test_the_readme_quotes_benchmark_figures():
    assert len(_quoted()) >= 5


@pytest.mark.parametrize("benchmark,figure", _quoted())
def test_quoted_figure_is_in_the_committed_results(benchmark, figure):
    with open(LATEST) as handle:
        results = json.load(handle)
    assert benchmark in results, "README quotes benchmark %s, absent from %s" % (benchmark, LATEST)
    assert figure in results[benchmark], "README quotes %s.%s, absent from %s" % (benchmark, figure, LATEST)
