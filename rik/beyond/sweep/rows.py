"""A sweep's cells and results as rows of text: what identifies a cell, how a result is
written to the result file and read back, and which rows of a file are damaged."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

STATUS = ("status", "reason")  # the columns the runner writes after the task's outputs


def _names(what, names) -> list:
    """Column names given as a sequence of strings (a single string is not split into letters)."""
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise TypeError(f"{what} must be a sequence of column names, e.g. ('length_deg',); got "
                        f"{names!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"{what} names a column twice: {list(names)}")
    return list(names)


# configurations (robots) and points s = j/DIGEST_SAMPLES (paths) a digest is computed from
DIGEST_SAMPLES = 16


def _digest(arrays) -> str:
    """Twelve hex digits of a sha1 over the arrays' values written to 12 significant digits,
    those under 1e-12 as 0 (so that a last-bit difference of another machine's arithmetic, a
    coordinate that is 0 here and 1e-17 there, does not change them)."""
    import hashlib

    h = hashlib.sha1()
    for a in arrays:
        a = np.asarray(a, dtype=float)
        a = np.where(np.abs(a) < 1e-12, 0.0, a)
        h.update(repr(a.shape).encode())
        h.update(" ".join(f"{v:.12g}" for v in a.ravel()).encode())
    return h.hexdigest()[:12]


def robot_digest(robot) -> str:
    """What tells two robots apart in a result file, beyond their name: twelve hex digits
    digested from the robot's task point (``fk``) at DIGEST_SAMPLES configurations drawn the
    same way every time and, where it has them, its joint limits, neutral posture and a pose
    task's length scale. Two pendulums with other links, or one URDF arm with other limits,
    get other digests.

    >>> from rik import PlanarPendulum
    >>> robot_digest(PlanarPendulum()) == robot_digest(PlanarPendulum())
    True
    >>> robot_digest(PlanarPendulum()) == robot_digest(PlanarPendulum(a=(0.6, 0.6, 0.6)))
    False
    """
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (DIGEST_SAMPLES, robot.n_joints))
    own = [getattr(robot, name) for name in ("lower", "upper", "neutral", "length_scale")
           if hasattr(robot, name)]
    return _digest([robot.fk(q), *own])


def path_digest(path) -> str:
    """What tells two paths apart in a result file, beyond their name: twelve hex digits
    digested from the points x(s) at s = j/DIGEST_SAMPLES (any callable path has them)."""
    return _digest([path(np.arange(DIGEST_SAMPLES + 1) / DIGEST_SAMPLES)])


# the input column of every row that names the rik that computed it (:func:`run_sweep`)
VERSION_COLUMN = "rik_version"


def cell_inputs(cell) -> dict:
    """The values that identify ``cell`` in the result file (column name -> scalar).

    A cell class may define ``inputs()``; otherwise every dataclass field must be a scalar
    (str, int, float, bool) and all of them are used.
    """
    if hasattr(cell, "inputs"):
        return dict(cell.inputs())
    if not dataclasses.is_dataclass(cell) or isinstance(cell, type):
        raise TypeError(f"a sweep cell is a dataclass instance (or has inputs()), not {cell!r}")
    values = {f.name: getattr(cell, f.name) for f in dataclasses.fields(cell)}
    bad = [k for k, v in values.items() if not isinstance(v, (str, int, float, bool, np.number))]
    if bad:
        raise TypeError(f"{type(cell).__name__}: field {bad[0]!r} is not a scalar; "
                        "define inputs() to say which values identify the cell")
    return values


def _text(value) -> str:
    """How a value is written to the result file (floats exactly, NaN as an empty field)."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return "" if math.isnan(value) else repr(float(value))
    # one line per row: a reason's line breaks would make the file hard to read back
    return "" if value is None else " ".join(str(value).splitlines())


def _value(text: str):
    """An output read back from the file: a float where it is a number, else the text."""
    if text == "":
        return float("nan")
    if "_" in text:  # '1_0' is 10 to float, but no number the file writes (nor a spreadsheet)
        return text
    try:
        return float(text)
    except ValueError:
        return text


def run_cell(task, cell) -> dict:
    """``task(cell)`` with ``status``/``reason`` filled in; an exception becomes a failed row."""
    try:
        out = dict(task(cell))
    except Exception as exc:  # noqa: BLE001 - a failing cell is a row, not an abort
        return _failed(exc)
    out.setdefault("status", "ok")
    out.setdefault("reason", "")
    return out


def _failed(exc) -> dict:
    return {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}


def row_texts(result, columns) -> list:
    """A task's result as the texts of its row in the result file, in ``columns`` order; a
    result with a value the row has no column for fails its cell (it would be lost unseen)."""
    extra = [k for k in result if k not in columns]
    if extra:
        return row_texts(_failed(TypeError(
            f"the task returned {', '.join(map(repr, extra))}, not among the sweep's outputs "
            f"({', '.join(c for c in columns if c not in STATUS)}); name "
            f"{'it' if len(extra) == 1 else 'them'} in run_sweep(outputs=...)")), columns)
    try:
        return [_text(result.get(c, float("nan"))) for c in columns]
    except Exception as exc:  # noqa: BLE001 - an output that cannot be written fails its cell
        return row_texts(_failed(exc), columns)


def _number_key(text: str) -> str:
    """A number's text as cells and rows are matched by: a whole number as its digits (exact,
    however large: 6, 6.0 and 6e0 alike), any other by its float; other text as it is."""
    if text == "" or "_" in text:  # NaN, or no number ('1_0' is 10 to int and float)
        return text
    try:
        return str(int(text))
    except ValueError:
        pass
    try:
        value = float(text)
    except (ValueError, OverflowError):
        return text
    if value.is_integer():  # a whole float is an exact integer: 1e+16 is 10000000000000000
        return str(int(value))  # (and -0.0 is 0)
    return repr(value)


def _is_number(value) -> bool:
    """Whether a cell's input is a number (written as one by :func:`_text`; a bool is not)."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


class _Layout:
    """The columns of a sweep's rows: inputs, then outputs; which of them are numbers.

    ``numbers`` names the outputs that hold a number (or nothing, or NaN) in each row.
    ``input_numbers`` names the inputs that are a number in every cell of this sweep: in a
    row of this sweep (its other inputs, the text ones, those of one of its cells: ``own``)
    each holds one as :func:`_text` writes it (never 'nan'; empty for NaN). A row of another
    sweep kept in the same file may hold anything there.
    """

    def __init__(self, inputs, outputs, numbers=(), input_numbers=(), own=(), input_bools=()):
        self.columns, self.n_in = list(inputs) + list(outputs), len(inputs)
        self.numbers = [self.columns.index(c) for c in numbers]
        self.input_numbers = [self.columns.index(c) for c in input_numbers]
        self.input_bools = [self.columns.index(c) for c in input_bools]
        # the text inputs that tell this sweep's rows from another's (rik's version does not)
        self.others = [j for j in range(self.n_in) if j not in self.input_numbers
                       and self.columns[j] != VERSION_COLUMN]
        # the other inputs' texts of this sweep's cells, as rows are matched (match)
        words = [k for k, j in enumerate(self.others) if j in self.input_bools]
        self.own = {tuple(t.strip().lower() if k in words else t for k, t in enumerate(o))
                    for o in own}

    def match(self, key) -> tuple:
        """The inputs of a row (texts) as a cell's are compared with them: a number input by its
        value and a yes/no one by its word, so that a file saved again by a spreadsheet ('0'
        for 0.0, 'TRUE' for True) still matches."""
        key = list(key)
        for j in self.input_numbers:
            key[j] = _number_key(key[j])
        for j in self.input_bools:
            key[j] = key[j].strip().lower()
        return tuple(key)

    def damage(self, row) -> str:
        """What is wrong with a row of texts ('' when nothing): its length, or text where a
        number belongs."""
        if len(row) != len(self.columns):
            return f"has {len(row)} fields, not {len(self.columns)}"
        # with no text input, a row of this sweep cannot be told from another's: none is
        key = self.match(row[: self.n_in])
        mine = bool(self.others) and tuple(key[j] for j in self.others) in self.own
        for j in self.numbers + (self.input_numbers if mine else []):
            value = _value(row[j])
            if not isinstance(value, float) or (j < self.n_in
                                                and row[j].strip().lower() == "nan"):
                return f"has {self.columns[j]} = {row[j]!r}, not a number"
        return ""
