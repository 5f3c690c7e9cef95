"""The Moodle grades CSV (server/classroom/moodle.py) read back as Moodle reads it: the BOM dropped,
the cells split by the chosen separator, and the same grades found on each exercise's scale."""

from __future__ import annotations

import codecs
import csv
import io

import pytest

from server.classroom.moodle import IDENTIFIERS, NO_GRADE, GradeColumn, StudentGrades, grades_csv

COLUMNS = [
    GradeColumn("transparency-alpha", "Transparencia: el alpha", 10),
    GradeColumn("shadow-lookup", "Mapa de sombras, «PCF»", 2.5),
]

STUDENTS = [
    StudentGrades("al100001", "ana@uji.es", "Ana María Peñalver Muñoz",
                  {"transparency-alpha": 87.5, "shadow-lookup": 100}),
    StudentGrades("al100002", None, "García, José \"Pepe\"",
                  {"transparency-alpha": 0, "shadow-lookup": None}),
    StudentGrades("al100003", "ines@uji.es", "Inés\nÑúñez", {"transparency-alpha": None}),
]


def read_back(data: bytes, delimiter: str = ",") -> list[list[str]]:
    assert data.startswith(codecs.BOM_UTF8)
    return list(csv.reader(io.StringIO(data[len(codecs.BOM_UTF8):].decode("utf-8"), newline=""), delimiter=delimiter))


def test_the_same_grades_come_back_on_each_exercises_scale():
    data, left_out = grades_csv(STUDENTS, COLUMNS, "university_id")
    header, *rows = read_back(data)
    assert header == ["ID number", "Nombre / Name", "Transparencia: el alpha (10)", "Mapa de sombras, «PCF» (2.5)"]
    assert rows == [
        ["al100001", "Ana María Peñalver Muñoz", "8.75", "2.50"],
        ["al100002", "García, José \"Pepe\"", "0.00", NO_GRADE],
        ["al100003", "Inés Ñúñez", NO_GRADE, NO_GRADE],  # a line break kept from an old record: a space
    ]
    assert left_out == []
    assert all(len(row) == len(header) for row in rows)  # Moodle refuses a file whose rows differ


def test_no_submission_is_no_grade_and_not_zero():
    data, _ = grades_csv([StudentGrades("al1", None, "A", {"transparency-alpha": None, "shadow-lookup": 0.0})],
                         COLUMNS, "university_id")
    assert read_back(data)[1][2:] == ["-", "0.00"]


@pytest.mark.parametrize("score, points, cell", [
    (26.75, 10, "2.68"),   # half up, as a person rounds: round(2.675, 2) is 2.67 in binary floats
    (26.65, 10, "2.67"),   # and not to the even neighbour (2.66)
    (12.5, 1, "0.13"),
    (33.333, 10, "3.33"),
    (100, 10, "10.00"),
    (50, 2.5, "1.25"),
    (1 / 3 * 100, 3, "1.00"),
    (0, 7, "0.00"),
])
def test_points_are_scaled_and_rounded_to_two_decimals_with_a_point(score, points, cell):
    data, _ = grades_csv([StudentGrades("al1", None, "A", {"e": score})], [GradeColumn("e", "E", points)],
                         "university_id", ";")
    assert read_back(data, ";")[1][2] == cell


def test_by_email_students_without_one_are_left_out_and_reported():
    data, left_out = grades_csv(STUDENTS, COLUMNS, "email")
    header, *rows = read_back(data)
    assert header[0] == "Email address"
    assert [row[0] for row in rows] == ["ana@uji.es", "ines@uji.es"]
    assert left_out == [STUDENTS[1]]


def test_an_empty_email_counts_as_none():
    _, left_out = grades_csv([StudentGrades("al1", "", "A", {})], COLUMNS, "email")
    assert [student.university_id for student in left_out] == ["al1"]


def test_a_semicolon_file_reads_back_with_semicolons():
    data, _ = grades_csv(STUDENTS, COLUMNS, "university_id", delimiter=";")
    assert data.decode("utf-8-sig").splitlines()[:2] == [
        "ID number;Nombre / Name;Transparencia: el alpha (10);Mapa de sombras, «PCF» (2.5)",
        "al100001;Ana María Peñalver Muñoz;8.75;2.50",
    ]
    assert read_back(data, ";")[2][:2] == ["al100002", "García, José \"Pepe\""]


def test_a_cell_that_starts_like_a_formula_is_shown_as_text():
    data, _ = grades_csv([StudentGrades("=1+1", None, "@SUM(A1)", {})], COLUMNS, "university_id")
    assert read_back(data)[1][:2] == ["'=1+1", "'@SUM(A1)"]


def test_no_students_is_a_header_alone():
    data, left_out = grades_csv([], COLUMNS, "email")
    assert read_back(data) == [["Email address", "Nombre / Name", "Transparencia: el alpha (10)",
                                "Mapa de sombras, «PCF» (2.5)"]]
    assert left_out == []


@pytest.mark.parametrize("identifier", ["idnumber", "name", ""])
def test_an_unknown_identifier_is_refused(identifier):
    assert identifier not in IDENTIFIERS
    with pytest.raises(ValueError, match="identifier"):
        grades_csv(STUDENTS, COLUMNS, identifier)


@pytest.mark.parametrize("delimiter", ["|", ",,", "comma", ""])
def test_an_unknown_delimiter_is_refused(delimiter):
    with pytest.raises(ValueError, match="delimiter"):
        grades_csv(STUDENTS, COLUMNS, "university_id", delimiter)
