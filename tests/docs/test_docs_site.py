"""The documentation site as a reader gets it: built strictly (``mkdocs build --strict``,
as ``make docs``), served from this machine, and opened in headless Chromium (as the
report's browser tests: Debian's /usr/bin/chromium through playwright, never its own
browser download)."""

from __future__ import annotations

import functools
import http.server
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import upu3

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("UPU3_CHROMIUM", "/usr/bin/chromium")
# Where the screenshots go (a folder to look at them; default: the test's tmp folder).
SCREENSHOTS = os.environ.get("UPU3_DOCS_SCREENSHOTS")


def _mkdocs_missing() -> str | None:
    for module in ("mkdocs", "material", "mkdocstrings_handlers.python"):
        if importlib.util.find_spec(module.split(".")[0]) is None:
            return f"{module} is not installed (the docs extra: pip install -e '.[docs]')"
    return None


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site built strictly into a tmp folder, from this checkout's docs and code."""
    reason = _mkdocs_missing()
    if reason:
        print(f"\nSKIPPED LOUDLY: the documentation site was not built: {reason}")
        pytest.skip(f"NOT BUILT: {reason}")
    folder = tmp_path_factory.mktemp("site")
    environment = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    environment["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT / "src"), environment.get("PYTHONPATH", "")]
    )
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(folder)],
        cwd=ROOT,
        env=environment,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    assert "WARNING" not in done.stderr, done.stderr[-4000:]
    return folder


def test_the_api_page_has_an_entry_for_every_public_name(site):
    page = (site / "reference" / "api" / "index.html").read_text()
    missing = [name for name in upu3.__all__ if f'id="upu3.{name}"' not in page]
    assert not missing, f"the API reference has no entry for {missing}"
    # Sphinx roles became code or links, never raw ":class:" text.
    assert not re.search(r":(class|func|meth|attr|data|mod|exc):<code>", page)
    # Shapes and units as the docstrings give them.
    entry = re.sub(r"<[^>]+>", "", page.split('id="upu3.inverse_dynamics"', 1)[1][:20000])
    assert "shape(N, 3)" in entry and "m/s" in entry


def test_the_reference_pages_are_generated(site):
    cli = (site / "reference" / "cli" / "index.html").read_text()
    for command in ("reproduce", "solve", "sweep", "workspace", "export mjcf"):
        assert f"upu3 {command}</code>" in cli, command
    keys = (site / "reference" / "manipulator-file" / "index.html").read_text()
    assert "<code>base_radius</code>" in keys and "kg m^2" in keys
    performance = (site / "performance" / "index.html").read_text()
    assert "samples/s" in performance and "load average" in performance
    changelog = (site / "changelog" / "index.html").read_text()
    assert f"[{upu3.__version__}]" in changelog or f">{upu3.__version__}<" in changelog


def test_the_site_links_nothing_outside_itself(site):
    """No stylesheet, script, font or image from another host: the site works offline."""
    for page in site.rglob("*.html"):
        text = page.read_text()
        found = re.findall(
            r"""<(?:link|script|img|source|iframe)\b[^>]*?(?:href|src)=["']?(https?:|//)""", text
        )
        assert not found, f"{page.relative_to(site)} loads from outside: {found}"
    for sheet in site.rglob("*.css"):
        assert not re.search(r"url\(\s*['\"]?(https?:|//)", sheet.read_text()), sheet


# ---------------------------------------------------------------------- in a browser
class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:
        pass


@pytest.fixture(scope="module")
def served(site):
    """The site on 127.0.0.1 at a free port; the server stops after the tests or, at the
    latest, after ten minutes by itself."""
    handler = functools.partial(_Quiet, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    deadline = threading.Timer(600, server.shutdown)
    deadline.daemon = True
    deadline.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        deadline.cancel()
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="module")
def browser(served, tmp_path_factory):
    if importlib.util.find_spec("playwright") is None:
        pytest.skip("NOT TESTED in a browser: playwright is not installed (the test extra)")
    if not os.access(CHROMIUM, os.X_OK):
        print(f"\nSKIPPED LOUDLY: the docs' browser tests did not run: no Chromium at {CHROMIUM}")
        pytest.skip(f"NOT TESTED in a browser: no Chromium at {CHROMIUM} (.ci/run installs it)")
    from playwright.sync_api import sync_playwright

    shots = Path(SCREENSHOTS) if SCREENSHOTS else tmp_path_factory.mktemp("docs-screenshots")
    shots.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM,
            headless=True,
            args=[
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
            ],  # fmt: skip
            viewport={"width": 1300, "height": 1000},
        )
        outside: list[str] = []
        errors: list[str] = []

        def route(request_route) -> None:
            if request_route.request.url.startswith(served):
                request_route.continue_()
            else:
                outside.append(request_route.request.url)
                request_route.abort()

        context.route("**/*", route)
        page = context.new_page()
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda error: errors.append(f"page error: {error}"))
        try:
            yield page, served, outside, errors, shots
        finally:
            context.close()


@pytest.mark.parametrize(
    "path", ["", "how-to/manipulator-file/", "reference/api/"], ids=["home", "how-to", "api"]
)
def test_in_the_browser_pages_render_with_nothing_from_outside(browser, path):
    page, served, outside, errors, shots = browser
    outside.clear()
    errors.clear()
    page.goto(served + path)
    page.wait_for_load_state("networkidle")
    assert page.locator("article h1").first.is_visible()
    name = path.strip("/").replace("/", "-") or "home"
    page.screenshot(path=str(shots / f"{name}.png"))
    assert not errors, errors
    assert not outside, outside


def test_in_the_browser_search_finds_inverse_dynamics(browser):
    page, served, outside, errors, shots = browser
    outside.clear()
    errors.clear()
    page.goto(served)
    search = page.locator("input.md-search__input")
    search.click()
    search.press_sequentially("inverse_dynamics")
    result = page.locator(
        ".md-search-result__item a[href*='reference/api/'][href$='#upu3.inverse_dynamics']"
    )
    # Found: among the results, perhaps folded under the page's "more results" (the API
    # page has many entries that name inverse_dynamics), so attached, not always visible.
    result.first.wait_for(state="attached", timeout=30000)
    page.screenshot(path=str(shots / "search.png"))
    assert not errors, errors
    assert not outside, outside


def test_in_the_browser_the_file_reference_is_two_clicks_from_home(browser):
    """A newcomer on the home page: the Reference tab, then the Manipulator file."""
    page, served, outside, errors, shots = browser
    page.goto(served)
    page.locator(".md-tabs__link:visible", has_text="Reference").first.click()
    page.wait_for_load_state("networkidle")
    visible = page.locator(".md-nav__link:visible")
    visible.filter(has_text=re.compile(r"^\s*Manipulator file\s*$")).first.click()
    page.wait_for_load_state("networkidle")
    assert page.url.endswith("reference/manipulator-file/")
    assert page.locator("article h1").first.inner_text().rstrip("¶") == "Manipulator file"
    page.screenshot(path=str(shots / "manipulator-file.png"))
    assert not errors, errors


def test_make_docs_builds_strictly_and_ci_runs_it():
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^docs: .*\n\t.*mkdocs build --strict --site-dir site$", makefile, re.M)
    assert "-e '.[docs]'" in makefile
    assert "make docs" in (ROOT / ".ci" / "run").read_text()
    assert "site/" in (ROOT / ".gitignore").read_text().splitlines()
    if shutil.which("git"):
        tracked = subprocess.run(
            ["git", "ls-files", "docs/api.md"], cwd=ROOT, capture_output=True, text=True
        ).stdout
        assert not tracked.strip(), "docs/api.md is hand-written: the API reference is generated"
