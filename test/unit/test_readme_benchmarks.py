"""One source of numbers: every benchmark figure the README and docs/performance.md quote is in
bench/results/latest.json, with the value quoted.

The README's benchmark table names its figures in backticks in the second column and gives their values, in the
same order, in the third. In docs/performance.md every table with a `key` or `figure` column is checked: the
figure named in backticks in that column, of the section named by the row's `benchmark` column (`system` when the
table has none), must be in the JSON, and the columns `after`, `value` and `quiet` must show its value, `loaded`
that of <figure>_loaded, `loaded / quiet` that of <figure>_loaded_ratio, each rounded as printed. Columns such as
`before` (an earlier run, named in the text) are not checked. A renamed, dropped or never measured figure, or a
value copied from another run, fails here.
"""

import json
import os
import re

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
LATEST = os.path.join(ROOT, "bench", "results", "latest.json")
PERFORMANCE = os.path.join(ROOT, "docs", "performance.md")
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")
#: docs column -> suffix of the JSON figure it shows
CHECKED_COLUMNS = {"after": "", "value": "", "quiet": "", "loaded": "_loaded", "loaded / quiet": "_loaded_ratio"}


def _read(path):
    with open(path) as handle:
        return handle.read()


def _results():
    with open(LATEST) as handle:
        return json.load(handle)


def _cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _names(cell):
    return [f for f in re.findall(r"`([^`]+)`", cell) if re.fullmatch(r"[a-z0-9_]+", f)]


def _readme_rows(readme):
    """(benchmark, [figure names], value cell) of every row of the table under '## Benchmarks'."""
    section = readme.split("\n## Benchmarks", 1)[1].split("\n## ", 1)[0]
    benchmark = None
    for line in section.splitlines():
        cells = _cells(line)
        separator = cells[0] != "" and set(cells[0]) <= set("-: ")
        if len(cells) < 3 or separator or cells[0] == "benchmark":
            continue
        named = re.findall(r"`([^`]+)`", cells[0])
        if named:
            benchmark = named[0]
        yield benchmark, _names(cells[1]), cells[2]


def _docs_quotes(text):
    """(where, section, figure, shown value or None) of every checked cell of docs/performance.md's tables."""
    header = None
    for number, line in enumerate(text.splitlines(), 1):
        if not line.startswith("|"):
            header = None
            continue
        cells = _cells(line)
        if header is None:
            header = [c.lower() for c in cells]
            continue
        if all(set(c) <= set("-: ") for c in cells):
            continue
        key_column = header.index("key") if "key" in header else header.index("figure") if "figure" in header else None
        if key_column is None or key_column >= len(cells):
            continue
        names = _names(cells[key_column])
        if not names:
            continue
        section = "system"
        if "benchmark" in header:
            section = (_names(cells[header.index("benchmark")]) or [None])[0]
        for i, h in enumerate(header):
            if h in CHECKED_COLUMNS and i < len(cells):
                yield "docs/performance.md:%d" % number, section, names[0] + CHECKED_COLUMNS[h], cells[i]


def _matches(shown, value):
    """The first number of the cell is `value` rounded to the digits shown."""
    found = NUMBER.search(shown)
    if found is None or not isinstance(value, (int, float)):
        return False
    text = found.group(0)
    decimals = len(text.split(".", 1)[1]) if "." in text else 0
    return abs(float(text) - value) <= 0.5 * 10.0**-decimals + 1e-12


def _readme_quotes():
    out = []
    for benchmark, figures, value_cell in _readme_rows(_read(os.path.join(ROOT, "README.md"))):
        numbers = NUMBER.findall(value_cell)
        for k, figure in enumerate(figures):
            out.append(("README.md", benchmark, figure, numbers[k] if k < len(numbers) else None))
    return out


QUOTES = _readme_quotes() + list(_docs_quotes(_read(PERFORMANCE)))


def test_the_readme_and_the_docs_quote_benchmark_figures():
    assert sum(1 for q in QUOTES if q[0] == "README.md") >= 5
    assert sum(1 for q in QUOTES if q[0].startswith("docs/")) >= 10


@pytest.mark.parametrize("where,section,figure,shown", QUOTES)
def test_quoted_figure_is_in_the_committed_results_with_its_value(where, section, figure, shown):
    results = _results()
    assert section in results, "%s quotes benchmark %s, absent from %s" % (where, section, LATEST)
    assert figure in results[section], "%s quotes %s.%s, absent from %s" % (where, section, figure, LATEST)
    assert shown is not None, "%s names %s.%s without a value" % (where, section, figure)
    assert _matches(shown, results[section][figure]), "%s shows %s for %s.%s, the JSON has %r" % (
        where,
        shown,
        section,
        figure,
        results[section][figure],
    )


def test_the_check_reads_values_as_printed():
    assert _matches("0.92", 0.9234) and not _matches("0.92", 0.926)
    assert _matches("1556 us", 1555.6) and not _matches("1556 us", 1557.2)
    assert not _matches("n/a", 1.0)
    rows = list(_docs_quotes("| benchmark | figure | quiet | loaded |\n|---|---|---|---|\n| `b` | `f` | 1.0 | 2.0 |\n"))
    assert [r[1:] for r in rows] == [("b", "f", "1.0"), ("b", "f_loaded", "2.0")]
