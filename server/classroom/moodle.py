"""A class's grades as the CSV file that Moodle's «Import grades → CSV file» takes.

One row per student: the identifier Moodle finds the user by (the university ID, which
Moodle calls «ID number», or the email address), the name for a person checking the
preview (Moodle's mapping leaves it on «ignore»), then one column per exercise with the
score on the exercise's scale. What Moodle does with the file, from its source
(grade/import/csv/classes/load_data.php, lib/csvlib.class.php, grade/import/grade_import_form.php):

- it drops a UTF-8 byte-order mark before reading the header, so the BOM that makes Excel
  read the file as UTF-8 does not end up in the first column's name;
- it selects the identifier column by itself when a header is exactly the label of a «Map
  to» option in the importing user's language: hence "ID number" and "Email address",
  Moodle's English labels (in another language the instructor picks the column by hand);
- every row must have as many cells as the header, or the whole file is refused;
- a user it cannot find stops the whole import, and a row whose identifier cell is empty
  keeps the previous row's user, so its grades would land on someone else: students
  without the chosen identifier are left out here, and returned to the caller.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from decimal import ROUND_HALF_UP, Decimal

from server.classroom.identities import without_invisible

IDENTIFIER_HEADERS = {"university_id": "ID number", "email": "Email address"}
IDENTIFIERS = tuple(IDENTIFIER_HEADERS)  # ("university_id", "email")
NAME_HEADER = "Nombre / Name"

# Moodle's own names for the separators its import form offers (csv_import_reader's list).
DELIMITERS = {"comma": ",", "semicolon": ";", "colon": ":", "tab": "\t"}

# Moodle reads both "" and "-" as «no grade» in a column mapped to an existing grade item,
# but in a column imported as a new grade item only "-": an empty cell there is stored as 0.
NO_GRADE = "-"

# What Excel and LibreOffice take for the start of a formula. Students type their own names
# and IDs; a cell that starts like a formula gets a leading apostrophe, so that the
# spreadsheet shows it as text instead of running it (no real ID or email starts so, and
# Moodle ignores the name).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


@dataclass(frozen=True)
class GradeColumn:
    exercise_id: str
    title: str
    points: float  # the exercise's scale: a score of 0..100 is 0..points here


@dataclass(frozen=True)
class StudentGrades:
    university_id: str
    email: str | None
    name: str
    scores: dict[str, float | None]  # exercise id → 0..100 after any late penalty; None: no submission


def grades_csv(students: list[StudentGrades], columns: list[GradeColumn], identifier: str,
               delimiter: str = ",") -> tuple[bytes, list[StudentGrades]]:
    """The CSV file (UTF-8 with BOM) and the students left out for lack of `identifier`."""
    if identifier not in IDENTIFIERS:
        raise ValueError(f"identifier must be one of {IDENTIFIERS}, not {identifier!r}")
    if delimiter not in DELIMITERS.values():
        raise ValueError(f"delimiter must be one of {tuple(DELIMITERS.values())}, not {delimiter!r}")
    text = io.StringIO()
    writer = csv.writer(text, delimiter=delimiter)
    writer.writerow([IDENTIFIER_HEADERS[identifier], NAME_HEADER]
                    + [f"{column.title} ({column.points:g})" for column in columns])
    left_out = []
    for student in students:
        key = getattr(student, identifier)
        if not key:
            left_out.append(student)
            continue
        writer.writerow([_as_text(key), _as_text(student.name)]
                        + [_points(student.scores.get(column.exercise_id), column.points) for column in columns])
    return text.getvalue().encode("utf-8-sig"), left_out


def _points(score: float | None, points: float) -> str:
    if score is None:
        return NO_GRADE
    # In decimal, half up, as a person rounds a grade (binary floats round 2.675 down to
    # 2.67). Always a '.': Moodle swaps the importing user's decimal separator for '.'
    # before it checks the number, so "7.50" reads the same in every language, and a
    # column imported as a new grade item takes the text as it is.
    value = Decimal(str(score)) * Decimal(str(points)) / 100
    return str(value.quantize(Decimal("0.01"), rounding=ROUND_HALF_UP))


def _as_text(cell: str) -> str:
    """A student's own text as a cell: its line breaks and tabs one space, without invisible
    or control characters (a record kept from before they were refused:
    server/classroom/identities.py), and never a formula."""
    cell = without_invisible(" ".join(cell.split()))
    return "'" + cell if cell.startswith(FORMULA_STARTS) else cell
