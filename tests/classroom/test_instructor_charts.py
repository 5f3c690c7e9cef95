"""The instructor's two charts per exercise (server/templates/partials/exercise_charts.html,
web/js/instructor/charts.js), tested on their own: the partial is rendered into a page of this
test's, which the browser is given at the live server's origin under the site's
Content-Security-Policy, so that Chart.js (/vendor/chartjs/) and the script (/static/) come
from the real server and run as they would on the dashboard."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, timezone

import pytest
from markupsafe import Markup

from server.site.http_policy import CONTENT_SECURITY_POLICY
from server.site.i18n import translate
from server.site.pages import templates
from server.site.static import IMPORT_MAP
from tests.browser_page import IGNORED_CONSOLE
from tests.site.test_accessibility import assert_no_blocking, axe_violations


@dataclass
class ExerciseChart:
    """What the partial takes for one exercise."""

    id: str
    title: str
    score_bins: list[int]
    hours: list[tuple[datetime, int]]
    deadline: datetime | None


def hours_from(start: datetime, counts: list[int]) -> list[tuple[datetime, int]]:
    return [(start + timedelta(hours=index), count) for index, count in enumerate(counts)]


# The night Madrid moves from CET to CEST (30 March 2025, 02:00 → 03:00): the hour after
# 01:00 is 03:00. The deadline falls in the third hour, at 01:30 CET.
SPRING_FORWARD = datetime(2025, 3, 29, 22, tzinfo=timezone.utc)
CHARTS = [
    ExerciseChart("alpha-blend", "Mezcla alfa", [0, 1, 2, 3, 5, 8, 6, 4, 2, 1],
                  hours_from(SPRING_FORWARD, [1, 0, 3, 5, 2]), SPRING_FORWARD + timedelta(hours=2, minutes=30)),
    # Naive times, as SQLite gives them back: UTC all the same.
    ExerciseChart("shadow-lookup", "Consulta del mapa de sombras", [3, 0, 0, 0, 0, 0, 0, 0, 0, 2],
                  hours_from(datetime(2025, 7, 1, 8), [4, 1]), None),
    ExerciseChart("nobody-yet", "Todavía sin entregas", [0] * 10, [], None),
]
MADRID_HOURS = {
    "alpha-blend": ["29/03/2025 23:00 CET", "30/03/2025 00:00 CET", "30/03/2025 01:00 CET", "30/03/2025 03:00 CEST",
                    "30/03/2025 04:00 CEST"],
    "shadow-lookup": ["01/07/2025 10:00 CEST", "01/07/2025 11:00 CEST"],
    "nobody-yet": [],
}
ACCENT, WRONG = (0x1F, 0x6F, 0x8B), (0xC0, 0x39, 0x2B)  # web/css/site.css: --accent (bars), --wrong (deadline)

# Each chart's canvas, its Chart.js data and how many of its pixels are near each colour.
DRAWN = """([accent, wrong]) => [...document.querySelectorAll("canvas")].map((canvas) => {
    const chart = Chart.getChart(canvas);
    const { data } = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height);
    const near = (colour, i) => colour.every((value, channel) => Math.abs(data[i + channel] - value) <= 8);
    const counts = { painted: 0, accent: 0, wrong: 0 };
    for (let i = 0; i < data.length; i += 4) {
        counts.painted += data[i + 3] > 0;
        counts.accent += data[i + 3] === 255 && near(accent, i);
        counts.wrong += data[i + 3] === 255 && near(wrong, i);
    }
    return { id: canvas.id, label: canvas.getAttribute("aria-label"), role: canvas.getAttribute("role"),
             labels: chart.data.labels, counts: chart.data.datasets[0].data, title: chart.options.plugins.title.text,
             animation: chart.options.animation, pixels: counts };
})"""
TABLES = """() => [...document.querySelectorAll(".exercise-chart")].map((figure) =>
    [...figure.querySelectorAll("table")].map((table) => ({
        caption: table.caption.textContent,
        header: [...table.querySelectorAll("thead th")].map((th) => th.getAttribute("scope")),
        rows: [...table.tBodies[0].rows].map((row) => [row.cells[0].scope, row.cells[0].textContent.trim(),
                                                       Number(row.cells[1].textContent)]),
    })))"""
CHARTS_DRAWN = """() => window.Chart !== undefined
    && [...document.querySelectorAll("canvas")].every((canvas) => Chart.getChart(canvas) !== undefined)"""


def translator(lang: str):
    """The pages' t() (server/site/pages.py: page_context), without a request."""
    def t(key: str, **values) -> Markup:
        return Markup(translate(key, lang).format(**{name: Markup.escape(value) for name, value in values.items()}))
    return t


def charts_page(lang: str) -> str:
    """A page as base.html starts one (the site's style sheet, the import map), holding the partial."""
    partial = templates.env.get_template("partials/exercise_charts.html").render(
        charts=CHARTS, t=translator(lang), lang=lang)
    return f"""<!doctype html>
<html lang="{lang}">
<head>
  <meta charset="utf-8">
  <meta name="viewport" content="width=device-width, initial-scale=1">
  <title>Charts</title>
  <link rel="stylesheet" href="/static/css/site.css">
  <script type="importmap">{IMPORT_MAP}</script>
</head>
<body><main><h1>Charts</h1>{partial}</main></body>
</html>"""


class ChartsPage:
    """The test page in a page of the worker's context, with what it logged as errors."""

    def __init__(self, browser_context, server_url: str, lang: str):
        self.page = browser_context.new_page()
        self.problems: list[str] = []
        self.page.on("console", lambda message: message.type == "error" and not any(
            text in message.text for text in IGNORED_CONSOLE) and self.problems.append(message.text))
        self.page.on("pageerror", lambda error: self.problems.append(f"page error: {error}"))
        html = charts_page(lang)
        # The site's own policy on the page: no inline script, no eval, only its own files.
        self.page.route(f"{server_url}/__charts-test", lambda route: route.fulfill(
            body=html, content_type="text/html", headers={"Content-Security-Policy": CONTENT_SECURITY_POLICY}))
        self.page.set_viewport_size({"width": 900, "height": 700})
        self.page.goto(f"{server_url}/__charts-test")
        self.page.wait_for_function(CHARTS_DRAWN, timeout=30_000)

    def drawn(self) -> list[dict]:
        return self.page.evaluate(DRAWN, [ACCENT, WRONG])


@pytest.fixture(scope="module")
def spanish(browser_context, server_url):
    page = ChartsPage(browser_context, server_url, "es")
    yield page
    page.page.close()


def test_each_exercise_has_both_charts_drawn_with_its_numbers(spanish):
    drawn = spanish.drawn()
    assert [chart["id"] for chart in drawn] == [f"chart-{chart.id}-{kind}" for chart in CHARTS
                                                for kind in ("scores", "hours")]
    for chart, scores, hours in zip(CHARTS, drawn[0::2], drawn[1::2]):
        assert scores["counts"] == chart.score_bins
        assert scores["labels"] == ["0–9", "10–19", "20–29", "30–39", "40–49", "50–59", "60–69", "70–79",
                                    "80–89", "90–100"]
        assert hours["counts"] == [count for _, count in chart.hours]
        # The chart's labels are the table's hours, without the year and the offset's name.
        assert hours["labels"] == [hour[:5] + hour[10:16] for hour in MADRID_HOURS[chart.id]]
        for canvas in (scores, hours):
            assert canvas["role"] == "img" and canvas["animation"] is False
            assert canvas["pixels"]["painted"] > 500, canvas  # the title and the axes at least
        assert (scores["pixels"]["accent"] > 0) == any(chart.score_bins), scores
        assert (hours["pixels"]["accent"] > 0) == any(count for _, count in chart.hours), hours
        # The deadline's dashed line and its name, only where there is a deadline.
        assert (hours["pixels"]["wrong"] > 20) == (chart.deadline is not None), hours
        assert scores["pixels"]["wrong"] == 0
    assert spanish.problems == []


def test_the_charts_speak_the_page_language_and_summarise_their_numbers(spanish):
    alpha_scores, alpha_hours, *_, empty_scores, empty_hours = spanish.drawn()
    assert alpha_scores["title"] == translate("instructor.charts.scores-title", "es")
    assert alpha_hours["title"] == translate("instructor.charts.hours-title", "es")
    assert alpha_scores["label"] == ("Gráfico de barras de la mejor nota de 32 estudiantes, en tramos de 10 puntos: "
                                     "el tramo con más es 50–59, con 8.")
    assert alpha_hours["label"] == ("Gráfico de barras de 11 entregas por hora, de las 29/03/2025 23:00 CET a las "
                                    "30/03/2025 04:00 CEST: la hora con más es la de las 30/03/2025 03:00 CEST, "
                                    "con 5. Plazo: 30/03/2025 01:30 CET.")
    assert empty_scores["label"] == translate("instructor.charts.scores-empty", "es")
    assert empty_hours["label"] == " ".join(translate(key, "es") for key in ("instructor.charts.hours-empty",
                                                                            "instructor.charts.no-deadline"))


def test_the_tables_hold_the_same_numbers_on_madrids_clock(spanish):
    tables = spanish.page.evaluate(TABLES)
    for chart, (scores, hours) in zip(CHARTS, tables):
        assert scores["caption"].startswith(chart.title) and hours["caption"].startswith(chart.title)
        assert scores["header"] == hours["header"] == ["col", "col"]
        assert [count for *_, count in scores["rows"]] == chart.score_bins
        assert all(scope == "row" for scope, *_ in scores["rows"] + hours["rows"])
        assert [(label[:len("dd/mm/yyyy hh:mm")], count) for _, label, count in hours["rows"]] == [
            (hour[:16], count) for hour, (_, count) in zip(MADRID_HOURS[chart.id], chart.hours)]
        assert [label for _, label, _ in hours["rows"]] == [
            hour + (" (hora del plazo: 01:30)" if hour == "30/03/2025 01:00 CET" else "")
            for hour in MADRID_HOURS[chart.id]]
    assert tables[0][1]["caption"].endswith("Plazo: 30/03/2025 01:30 CET.")
    assert tables[1][1]["caption"].endswith("Sin plazo.")


def test_the_charts_and_their_tables_pass_axe(spanish):
    spanish.page.evaluate("() => document.querySelectorAll('.exercise-chart details').forEach((d) => { d.open = true; })")
    assert_no_blocking(axe_violations(spanish.page))
    assert spanish.problems == []


def test_in_english_the_charts_say_it_in_english(browser_context, server_url):
    english = ChartsPage(browser_context, server_url, "en")
    try:
        scores, hours = english.drawn()[:2]
        assert scores["title"] == "Each student's best score" and hours["title"] == "Submissions per hour"
        assert english.page.evaluate("() => Chart.getChart(document.querySelector('canvas')).options.scales.x.title.text") \
            == translate("instructor.charts.scores-axis", "en")
        assert hours["label"].endswith("Deadline: 30/03/2025 01:30 CET.")
        assert english.problems == []
    finally:
        english.page.close()
