"""The explorer in a real browser: `qcar explore` started as a user starts it, its page
driven by Playwright in headless Chromium (the system's /usr/bin/chromium).

Without Chromium the tests skip, unless QCAR_REQUIRE_BROWSER=1 (as CI sets it), which
makes a missing browser a failure. QCAR_CLI names the `qcar` program (default: the debug
build in target/). With QCAR_EXPLORE_SCREENSHOTS=DIR the page's screenshots are written
there (docs/images/ holds the ones the guide shows); the measured slider-to-redraw
latencies are written to target/explore-latency.json and printed.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[4]
CHROMIUM = os.environ.get("QCAR_CHROMIUM", "/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REQUIRED = os.environ.get("QCAR_REQUIRE_BROWSER") == "1"


def _qcar() -> str:
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return os.environ.get("QCAR_CLI", str(target / "debug" / "qcar"))


def _missing() -> str | None:
    if not Path(CHROMIUM).exists():
        return f"no Chromium at {CHROMIUM}"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "Playwright is not installed"
    if not Path(_qcar()).exists():
        return f"no qcar program at {_qcar()}"
    return None


if _missing():
    if REQUIRED:
        raise RuntimeError(f"the browser tests are required here: {_missing()}")
    pytest.skip(_missing(), allow_module_level=True)

from playwright.sync_api import Page, sync_playwright  # noqa: E402


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen(
        [_qcar(), "explore", "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    assert "http://127.0.0.1:" in line, line + proc.stderr.read()
    url = line.split()[2]
    yield url
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def api(url: str, path: str, body: dict) -> dict:
    req = urllib.request.Request(
        url + path.lstrip("/"),
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
    )
    with urllib.request.urlopen(req) as r:
        return json.load(r)


class Watch:
    """A page and everything it asked the network for or said on its console."""

    def __init__(self, page: Page, base: str) -> None:
        self.page, self.base = page, base
        self.requests: list[str] = []
        self.problems: list[str] = []
        page.on("request", lambda r: self.requests.append(r.url))
        page.on("pageerror", lambda e: self.problems.append(f"page error: {e}"))
        page.on(
            "console",
            lambda m: (
                self.problems.append(f"console {m.type}: {m.text}")
                if m.type == "error" and "400" not in m.text and "422" not in m.text
                else None
            ),
        )

    def updates(self) -> int:
        return self.page.evaluate("window.__qcar.updates")

    def wait_update(self, before: int, timeout: float = 10_000) -> None:
        self.page.wait_for_function(f"window.__qcar.updates > {before}", timeout=timeout)

    def select(self, selector: str, value: str) -> None:
        """Choose `value` in a menu and wait for the page to redraw."""
        n = self.updates()
        self.page.select_option(selector, value)
        self.wait_update(n)

    def fill(self, selector: str, value: str) -> None:
        """Type `value` into a box and wait for the page to redraw."""
        n = self.updates()
        self.page.fill(selector, value)
        self.wait_update(n)

    def request(self) -> dict:
        return self.page.evaluate(
            "JSON.parse(JSON.stringify({scenario: window.__qcar.state.scenario,"
            " frf: window.__qcar.state.frf, metrics: window.__qcar.state.metrics}))"
        )

    def cell(self, label: str) -> str:
        return self.page.locator(f'td[data-metric="{label}"]').inner_text()

    def offline(self) -> None:
        outside = [u for u in self.requests if not u.startswith((self.base, "blob:"))]
        assert not outside, outside
        assert not self.problems, self.problems


def fmt(v: float) -> str:
    """The page's number format (app.js `fmt`, 4 significant digits)."""
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e5 or a < 1e-3:
        m, e = f"{v:.3e}".split("e")
        return f"{m}e{int(e):+d}"
    text = f"{float(f'{v:.4g}'):.10f}".rstrip("0").rstrip(".")
    return text


def open_page(browser, url: str) -> Watch:
    # The page's Content-Security-Policy forbids eval, which Playwright's waits use.
    page = browser.new_page(viewport={"width": 1500, "height": 1050}, bypass_csp=True)
    w = Watch(page, url.split("#")[0])
    page.goto(url)
    w.wait_update(0)
    return w


def shots_dir() -> Path | None:
    d = os.environ.get("QCAR_EXPLORE_SCREENSHOTS")
    if not d:
        return None
    p = Path(d)
    p.mkdir(parents=True, exist_ok=True)
    return p


def press(w: Watch, selector: str, key: str, times: int = 1) -> None:
    for _ in range(times):
        n = w.updates()
        w.page.locator(selector).press(key)
        w.wait_update(n)


def test_a_slider_move_redraws_plots_and_numbers_with_the_apis_values(server, browser):
    w = open_page(browser, server)
    page = w.page
    # Every vehicle parameter has a slider, a number box and a unit, from the library.
    meta = json.load(urllib.request.urlopen(server + "api/meta"))
    for p in meta["parameters"]:
        assert page.locator(f"#p-{p['name']}-slider").count() == 1
        assert page.locator(f"#p-{p['name']}").count() == 1
    # Every road kind is offered; each one's fields appear when chosen.
    kinds = page.eval_on_selector_all("#road-type option", "os => os.map(o => o.value)")
    assert kinds == [k["name"] for k in meta["roads"]]
    before_aw = w.cell("a_w (weighted r.m.s.)")
    before_x1 = page.evaluate("window.__qcar.plots['plot-disp'].data[2].slice(0, 400)")
    press(w, "#p-c1-slider", "ArrowRight", 40)
    req = w.request()
    assert req["scenario"]["vehicle"]["c1"] > 1400
    expected = api(server, "/api/run", req)
    aw = expected["summary"]["metrics"]["comfort"]["a_w"]
    assert w.cell("a_w (weighted r.m.s.)") == fmt(aw)
    assert w.cell("a_w (weighted r.m.s.)") != before_aw
    assert w.cell("VDV") == fmt(expected["summary"]["metrics"]["comfort"]["vdv"])
    dlc = expected["summary"]["metrics"]["road_holding"]["dynamic_load_coefficient"]
    assert w.cell("dynamic load coefficient") == fmt(dlc)
    # The plots hold the API's signals, point for point.
    data = page.evaluate("window.__qcar.plots['plot-disp'].data")
    assert data[0] == expected["time"]
    assert data[2] == expected["signals"]["sprung_displacement"]
    assert data[2][:400] != before_x1
    frf = page.evaluate("window.__qcar.plots['plot-frf'].data")
    assert frf[1] == expected["frf"]["sprung_displacement"]
    assert frf[2] == expected["frf"]["unsprung_displacement"]
    # Typing a value works as the slider does; a bad one is named beside its control.
    w.fill("#p-k1", "30000")
    assert w.request()["scenario"]["vehicle"]["k1"] == 30000
    errors = page.evaluate("window.__qcar.errors")
    page.fill("#p-k1", "-5")
    page.wait_for_function(f"window.__qcar.errors > {errors}")
    slot = page.locator('[data-error-for="vehicle.k1"]')
    assert slot.is_visible() and "expected a finite number > 0" in slot.inner_text()
    assert "vehicle.k1" in page.locator("#banner").inner_text()
    assert "invalid" in page.locator("#p-k1").get_attribute("class")
    if shots_dir():
        page.screenshot(
            path=str(shots_dir() / "explore-error.png"),
            clip={"x": 0, "y": 0, "width": 1500, "height": 560},
        )
    w.fill("#p-k1", "21500")
    assert not slot.is_visible() and page.locator("#banner").is_hidden()
    # A road of another kind, a field of it, and a solver.
    w.select("#road-type", "bump")
    w.fill("#r-height", "0.08")
    w.select("#method", "dopri5")
    req = w.request()
    assert req["scenario"]["road"] == {"type": "bump", "height": 0.08}
    assert req["scenario"]["solver"] == {"method": "dopri5"}
    expected = api(server, "/api/run", req)
    assert w.cell("suspension travel peak") == fmt(expected["summary"]["metrics"]["travel"]["peak"])
    # A choice the library refuses in combination is named beside its menu.
    w.select("#tyre", "unilateral")
    errors = page.evaluate("window.__qcar.errors")
    page.select_option("#method", "exact")
    page.wait_for_function(f"window.__qcar.errors > {errors}")
    slot = page.locator('[data-error-for="solver.method"]')
    assert slot.is_visible() and "unilateral tyre" in slot.inner_text()
    w.select("#method", "dopri5")
    assert not slot.is_visible()
    # The model's own frequency response, by stepped sine, drawn as points.
    n = w.updates()
    page.check("#frf-stepped")
    w.wait_update(n)
    labels = page.evaluate("window.__qcar.plots['plot-frf'].series.map(s => s.label)")
    assert "body |x1/r| stepped" in labels and "wheel |x2/r| stepped" in labels
    stepped = api(server, "/api/run", {**w.request(), "stepped": {}})["frf_stepped"]
    assert page.evaluate("window.__qcar.result.frf_stepped") == stepped
    w.offline()


def test_pin_export_and_the_address_round_trip(server, browser, tmp_path):
    w = open_page(browser, server)
    page = w.page
    w.select("#preset", "car-nl")
    w.select("#road-type", "bump")
    w.fill("#r-speed", "8")
    page.click("#pin")
    page.wait_for_function("window.__qcar.state.pin !== null")
    pinned_aw = w.cell("a_w (weighted r.m.s.)")
    # The pinned design is drawn beside the current one: its own series in each plot.
    assert page.locator("th.pinned-col").is_visible()
    series = page.evaluate("window.__qcar.plots['plot-acc'].series.map(s => s.label)")
    assert series == ["t [s]", "a1", "a1 (pinned)"]
    w.select("#model", "linear")
    press(w, "#p-c1-slider", "ArrowLeft", 30)
    assert page.locator("td.pinned-col").first.inner_text() == pinned_aw
    assert w.cell("a_w (weighted r.m.s.)") != pinned_aw
    acc = page.evaluate("window.__qcar.plots['plot-acc'].data")
    pin = page.evaluate("window.__qcar.state.pin.result")
    assert acc[2] == pin["signals"]["sprung_acceleration"]
    # Export: the file `qcar run -c` runs to the page's numbers.
    with page.expect_download() as dl:
        page.click("#export")
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    out = tmp_path / "run.json"
    subprocess.run([_qcar(), "run", "-c", str(path), "--json", str(out), "--quiet"], check=True)
    ran = json.loads(out.read_text())
    expected = api(server, "/api/run", w.request())
    assert ran == expected["summary"]
    assert w.cell("a_w (weighted r.m.s.)") == fmt(ran["metrics"]["comfort"]["a_w"])
    # The address holds the view: a new page opened on it shows the same.
    page.wait_for_function("location.hash.includes('pin=')")
    link = page.url
    other = open_page(browser, link)
    other.page.wait_for_function(
        "window.__qcar.state.pin !== null && window.__qcar.state.pin.result"
    )
    assert other.request() == w.request()
    assert other.cell("a_w (weighted r.m.s.)") == w.cell("a_w (weighted r.m.s.)")
    assert other.page.locator("td.pinned-col").first.inner_text() == pinned_aw
    assert other.page.input_value("#preset") == "car-nl"
    assert other.page.input_value("#model") == "linear"
    if shots_dir():
        other.page.screenshot(path=str(shots_dir() / "explore.png"), full_page=True)
    # The animation runs, and its time is marked on the plots.
    t0 = page.locator("#anim-time").inner_text()
    page.click("#play")
    page.wait_for_timeout(400)
    page.click("#play")
    assert page.locator("#anim-time").inner_text() != t0
    assert page.evaluate("window.__qcar.anim.t") > 0
    # Scrubbing moves the animation to a time: the wheel on the bump.
    page.locator("#scrub").fill("112")
    assert page.locator("#anim-time").inner_text() == "t = 0.560 s"
    if shots_dir():
        page.locator("#top").screenshot(path=str(shots_dir() / "explore-pinned.png"))
    w.offline()
    other.offline()


def test_slider_to_redraw_latency(server, browser):
    """A 5 s run of the non-linear car and its frequency response per slider step."""
    w = open_page(browser, server)
    page = w.page
    w.select("#preset", "car-nl")
    assert w.request()["scenario"]["duration"] == 5
    # Warm up, then measure each step alone: key press to the frame after the redraw.
    press(w, "#p-k1-slider", "ArrowRight", 5)
    start = len(page.evaluate("window.__qcar.latencies"))
    press(w, "#p-k1-slider", "ArrowRight", 20)
    press(w, "#p-c1-slider", "ArrowLeft", 20)
    lat = page.evaluate("window.__qcar.latencies")[start:]
    total = [x["total_ms"] for x in lat]
    server_ms = [x["server_us"] / 1000 for x in lat]
    result = {
        "cases": len(total),
        "scenario": "car-nl (non-linear), sine road, RK4 0.005 s for 5 s, 1001 samples; "
        "linear frequency response at 200 frequencies; metrics with exact Wk weighting",
        "median_ms": statistics.median(total),
        "p90_ms": sorted(total)[int(0.9 * len(total)) - 1],
        "max_ms": max(total),
        "median_server_ms": statistics.median(server_ms),
        "median_round_trip_ms": statistics.median(x["round_trip_ms"] for x in lat),
        "median_draw_ms": statistics.median(x["draw_ms"] for x in lat),
        "median_render_ms": statistics.median(x["render_ms"] for x in lat),
        "qcar": _qcar(),
    }
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    target.mkdir(parents=True, exist_ok=True)
    (target / "explore-latency.json").write_text(json.dumps(result, indent=2) + "\n")
    print("\nslider-to-redraw latency:", json.dumps(result))
    assert len(total) == 40
    # The target is 50 ms; a loaded machine is allowed a margin before this fails.
    limit = float(os.environ.get("QCAR_EXPLORE_LATENCY_LIMIT_MS", "250"))
    assert result["median_ms"] < limit, result
    w.offline()


def test_the_page_loads_nothing_from_outside_and_says_why_it_cannot_reach_a_dead_server(
    browser,
):
    qcar = _qcar()
    proc = subprocess.Popen(
        [qcar, "explore", "--no-open", "--port", "0"], stdout=subprocess.PIPE, text=True
    )
    url = proc.stdout.readline().split()[2]
    w = open_page(browser, url)
    w.offline()
    proc.terminate()
    proc.wait(timeout=10)
    # A change with the server gone is an error shown on the page, not a silent failure.
    w.page.locator("#p-ms").fill("400")
    w.page.wait_for_function("window.__qcar.errors > 0")
    assert w.page.locator("#banner").is_visible()
