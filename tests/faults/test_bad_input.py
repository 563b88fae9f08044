"""docs/errors.md's table, row by row: each row's bad input (bad_inputs.py, the function named by the
row's id) is made and run through the CLI, the C ABI and Python where the row says they see it, and
what happens must be what the row says: the message fragment, the CLI's exit code, the lf_result,
the Python exception. A row without a case, a case without a row, or a front end the row calls
"—" but the case runs (or the reverse) fails too."""
import os
import re
import shutil

import pytest

import bad_inputs
import faults_util as u

DOC = os.path.join(u.REPO, "docs", "errors.md")


def split_cells(line):
    """The cells of a markdown table line; "\\|" is a pipe inside a cell."""
    cells = re.split(r"(?<!\\)\|", line.strip().strip("|"))
    return [c.strip().replace("\\|", "|") for c in cells]


def code_spans(cell):
    return re.findall(r"`([^`]*)`", cell)


class Row:
    def __init__(self, cells, line_number):
        self.line = line_number
        self.id = code_spans(cells[0])[0]
        self.fragment = code_spans(cells[3])[0]
        self.exit = None if cells[4] == "—" else int(cells[4])
        spans = code_spans(cells[5])
        self.result = spans[0] if spans else None
        self.result_fragment = spans[1] if len(spans) > 1 else self.fragment
        self.python_fragment = self.fragment
        if cells[6] == "—":
            self.python = None
        elif cells[6].startswith("none"):
            self.python = "none"
        else:
            spans = code_spans(cells[6])
            self.python = spans[0]
            if len(spans) > 1:
                self.python_fragment = spans[1]


def table_rows():
    rows = []
    header = None
    with open(DOC, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if not line.startswith("|"):
                header = None
                continue
            cells = split_cells(line)
            if cells[0] == "id":
                header = cells
                assert header == ["id", "bad input", "run", "message (fragment)", "exit", "lf_result", "Python"], \
                    "docs/errors.md:%d: the table's columns changed: %s" % (number, cells)
                continue
            if header is None or set(cells[0]) <= set("-: "):
                continue
            rows.append(Row(cells, number))
    return rows


ROWS = table_rows()


def test_the_table_has_one_row_per_case_and_at_least_60():
    ids = [r.id for r in ROWS]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    assert not duplicates, "docs/errors.md lists these ids twice: %s" % duplicates
    assert sorted(set(ids) - set(bad_inputs.MAKERS)) == [], "rows without a case in bad_inputs.py"
    assert sorted(set(bad_inputs.MAKERS) - set(ids)) == [], "cases without a row in docs/errors.md"
    assert len(ROWS) >= 60, "docs/errors.md has %d rows, fewer than 60" % len(ROWS)


@pytest.fixture(scope="module")
def kit():
    root = os.path.join(u.scratch_root(), "bad_input")
    shutil.rmtree(root, ignore_errors=True)
    bad_inputs.KIT = bad_inputs.Kit(os.path.join(root, "kit"))
    yield root


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_row(kit, row):
    work = os.path.join(kit, row.id)
    os.makedirs(work)
    case = bad_inputs.MAKERS[row.id](work)
    where = "docs/errors.md:%d (%s)" % (row.line, row.id)

    # The CLI.
    assert (row.exit is None) == (case.cli is None), where + ": the exit column and the case disagree on a CLI run"
    if case.cli is not None:
        r = u.run_cli(case.cli, cwd=work, preexec_fn=case.preexec)
        said = r.stdout + r.stderr
        assert r.returncode == row.exit, "%s: exit %d, the table says %d\n%s" % (where, r.returncode, row.exit, said)
        assert row.fragment in (r.stdout if row.exit == 0 else r.stderr), \
            "%s: %r is not in what the CLI printed:\n%s" % (where, row.fragment, said)
        assert "unexpected error" not in said and "LF_ERROR_INTERNAL" not in said, where + ": " + said
        assert not u.temp_names(work), "%s: temporary files left: %s" % (where, u.temp_names(work))
    if case.after:
        case.after()

    # The C ABI.
    assert (row.result is None) == (case.capi is None), where + ": the lf_result column and the case disagree"
    if case.capi is not None:
        code, message = case.capi()
        assert u.result_name(code) == row.result, "%s: %s (%s), the table says %s" % (
            where, u.result_name(code), message, row.result)
        if row.result != "LF_OK":
            assert row.result_fragment in message, "%s: %r is not in lf_last_error(): %s" % (
                where, row.result_fragment, message)

    assert (row.python is None) == (case.python is None), where + ": the Python column and the case disagree"


PYTHON_ROWS = [r for r in ROWS if r.python is not None]


@pytest.mark.parametrize("row", PYTHON_ROWS, ids=[r.id for r in PYTHON_ROWS])
def test_row_python(kit, row):
    lf, reason = u.python_module()
    if lf is None:
        pytest.skip(reason)
    work = os.path.join(kit, row.id + ".python")
    os.makedirs(work)
    case = bad_inputs.MAKERS[row.id](work)
    where = "docs/errors.md:%d (%s)" % (row.line, row.id)
    if row.python == "none":
        case.python(lf)
        return
    with pytest.raises(Exception) as raised:
        case.python(lf)
    got = raised.value
    names = {type(got).__name__, type(got).__module__ + "." + type(got).__name__}
    assert row.python in names or (row.python == "loopfield.Error" and isinstance(got, lf.Error)), \
        "%s: Python raised %s (%s), the table says %s" % (where, type(got).__name__, got, row.python)
    if isinstance(got, lf.Error):
        assert row.python_fragment in str(got), "%s: %r is not in %s" % (where, row.python_fragment, got)
