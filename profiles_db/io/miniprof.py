"""MiniProf wheel (``.whl``) and rail (``.ban``) files: reader.

Three header styles occur and are all read:

* ``#MINIWHEELPROF`` / ``MINIPROF 2020``: a file-name line, ``Stock.......:``-style
  fields, then the flange parameters on a line of their own (often opened with ``"``)
  followed by the label ``(Sd/Sh/qR)``;
* the old ``MINIPROF 101 <serial> <year> <month> <day>`` header, the same fields and
  ``Sd Sh qR  (Sd/Sh/qR)`` on one line;
* ``Key=Value`` lines (``Sd=``, ``XYPoints=``, ``ColumnDef=X,Y,A,C`` ...), some quoted.

Data rows hold ``X Y [more columns]`` in mm (``ColumnDef=X,Y,A,C`` adds angle and
curvature columns, ``K`` a yield column); ``ColumnDef`` says which columns are X and Y,
else they are the first two. A leading ``"`` on a data row (MiniProf's mark for an edited
point) is dropped and counted. After the numbers, a ``"`` opens a remark (``-52.77 -27.86
1.5735 -0.036 " zig-zag pattern``), kept with its line in the header's ``data_remarks``,
and a ``%`` opens one kept nowhere (``% dent`` follows some rows). MiniProf measures
wheels from the wheel back face (X = 0) with Y = radius increase, and rails with Y up; the
frame stage checks both against the shape.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import ProfileFormatError
from ._raw import RawProfile, parse_number_row, read_text_lines

__all__ = ["read_miniprof"]

_KIND_BY_SUFFIX = {".whl": "wheel", ".ban": "rail"}
_FLANGE_LABEL = "(Sd/Sh/qR)"
_NUMERIC_ROW = re.compile(r"^[\s\"]*[-+]?(\d|\.\d)")
_ROW_FIX = 'fix or remove the line (a remark after the numbers opens with " or %)'


def _unquote(line: str) -> str:
    return line.strip().strip('"').strip()


def _split_row(line: str) -> tuple[str, bool, str]:
    """A data row as ``(numbers, marked, remark)``.

    ``marked``: the row opens with ``"`` (an edited point). The numbers end at the next ``"``
    or ``%``; the text after a ``"`` (closing quote dropped) is the remark, after a ``%``
    nothing is kept.
    """
    text = line.strip()
    marked = text.startswith('"')
    if marked:
        text = text[1:]
    cut = min((i for i in (text.find('"'), text.find("%")) if i >= 0), default=len(text))
    rest = text[cut:]
    remark = rest[1:].strip().strip('"').strip() if rest.startswith('"') else ""
    return text[:cut].strip(), marked, remark


def _is_numeric_row(line: str) -> bool:
    text = _split_row(line)[0]
    if not text or not _NUMERIC_ROW.match(line):
        return False
    tokens = text.replace(",", " ").replace(";", " ").split()
    try:
        [float(token) for token in tokens]
    except ValueError:
        return False
    return len(tokens) >= 2


def read_miniprof(path: str | Path) -> RawProfile:
    """Read a MiniProf ``.whl`` or ``.ban`` file into a :class:`RawProfile`.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    RawProfile
        X and Y columns in mm, header fields verbatim (``Sd``, ``Sh``, ``qR`` as floats
        in mm where the file gives them), and the rows' ``"`` remarks as ``data_remarks``
        (``"line N: text"`` each).

    Raises
    ------
    ProfileFormatError
        No data rows, a non-numeric data row, or a ``ColumnDef`` without X and Y.
    """
    path = Path(path)
    text_lines = read_text_lines(path)
    header: dict[str, object] = {}
    label_index = next((i for i, line in enumerate(text_lines) if _FLANGE_LABEL in line), None)
    if label_index is not None:
        first_data = label_index + 1
        _read_flange_parameters(text_lines, label_index, header, path)
        header_lines = text_lines[:label_index]
    else:
        first_data = next((i for i, line in enumerate(text_lines) if _is_numeric_row(line)), len(text_lines))
        header_lines = text_lines[:first_data]
    for number, line in enumerate(header_lines, start=1):
        _read_header_line(line, number, header)

    x_column, y_column = _xy_columns(header, path)
    rows, lines, marked, remarks = [], [], 0, []
    for number, line in enumerate(text_lines[first_data:], start=first_data + 1):
        text, is_marked, remark = _split_row(line)
        if not text:
            continue
        marked += is_marked
        values = parse_number_row(text, path, number, min_columns=max(x_column, y_column) + 1, fix=_ROW_FIX)
        rows.append((values[x_column], values[y_column]))
        lines.append(number)
        if remark:
            remarks.append(f"line {number}: {remark}")
    if not rows:
        raise ProfileFormatError(f"{path}: no data rows after the MiniProf header")
    points = np.array(rows, dtype=np.float64)
    declared = header.get("XYPoints")
    if isinstance(declared, str) and declared.isdigit() and int(declared) != len(rows):
        header["note.XYPoints"] = f"header says {declared} points, file holds {len(rows)}"
    if marked:
        header["note.marked_rows"] = f'{marked} data rows opened with a " mark'
    if remarks:
        header["data_remarks"] = remarks
        header["note.data_remarks"] = (
            f'{len(remarks)} data rows end in a " remark, kept in data_remarks, not read as numbers'
        )
    return RawProfile(
        path=path,
        file_format="miniprof",
        lateral=points[:, 0],
        vertical=points[:, 1],
        lines=np.array(lines),
        header=header,
        kind=_KIND_BY_SUFFIX.get(path.suffix.lower()),
        length_factor=1000.0,
        z_up=True,
    )


def _read_flange_parameters(lines: list[str], label_index: int, header: dict, path: Path) -> None:
    """Sd, Sh, qR [mm] from the label line or, if it has no numbers, the line before."""
    for candidate in (lines[label_index].replace(_FLANGE_LABEL, ""), lines[label_index - 1]):
        tokens = _unquote(candidate).split()
        try:
            values = [float(token) for token in tokens]
        except ValueError:
            continue
        if len(values) == 3:
            header.update(zip(("Sd", "Sh", "qR"), values, strict=True))
            return
    header["note.flange_parameters"] = "label (Sd/Sh/qR) found without three numbers"


def _read_header_line(line: str, number: int, header: dict) -> None:
    text = _unquote(line)
    if not text or _is_numeric_row(line):
        return
    if number == 1 and text.upper().startswith(("#MINI", "MINIPROF")):
        header["format_line"] = text
    elif "=" in text and re.match(r"^[A-Za-z]", text):
        key, value = text.split("=", 1)
        header[key.strip()] = value.strip()
    elif text.upper().startswith("MINIPROF"):
        header["program"] = text
    elif ":" in text:
        key, value = text.split(":", 1)
        header[key.rstrip(". ").strip()] = value.strip()
    else:
        header.setdefault("text_lines", []).append(text)
    for key in ("Sd", "Sh", "qR"):
        value = header.get(key)
        if isinstance(value, str):
            try:
                header[key] = float(value)
            except ValueError:
                pass


def _xy_columns(header: dict, path: Path) -> tuple[int, int]:
    definition = header.get("ColumnDef")
    if not isinstance(definition, str) or not definition:
        return 0, 1
    names = [name.strip().upper() for name in definition.split(",")]
    if "X" not in names or "Y" not in names:
        raise ProfileFormatError(
            f"{path}: ColumnDef={definition!r} names no X and Y columns; expected e.g. ColumnDef=X,Y"
        )
    return names.index("X"), names.index("Y")
