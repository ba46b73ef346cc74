"""The report page in a real browser: headless Chromium loads it cleanly.

Needs the Debian packages ``chromium`` and ``chromium-driver`` (``make test``
installs them with apt-get when missing) and selenium (dev extra). Skipped, with
the reason, only where Chromium is not installed.
"""

import json
import shutil
import tempfile
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")

pytestmark = pytest.mark.browser


def _missing() -> str | None:
    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]
    if missing:
        return (f"Chromium is not installed ({', '.join(missing)} missing): install the Debian packages chromium "
                "and chromium-driver (make test does so with apt-get where apt is available)")
    return None


@pytest.fixture(scope="module")
def report_dir(quick_robustness_report):
    """The page of `flexarm reproduce --quick --robustness` (tests/conftest.py): every section, the one beyond
    the paper included."""
    code, out, _ = quick_robustness_report
    assert code == 0
    return out


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    reason = _missing()
    if reason:
        pytest.skip(reason)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="flexarm-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for arg in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
                f"--user-data-dir={profile}", "--window-size=1280,2000"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=opts, service=Service(str(CHROMEDRIVER)))
    driver.set_page_load_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def test_report_in_chromium(browser, report_dir, tmp_path):
    res = json.loads((report_dir / "results.json").read_text())
    browser.get((report_dir / "index.html").as_uri())
    assert browser.execute_script("return document.readyState") == "complete"
    assert "Liu & Lin (2013)" in browser.title
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == [], errors
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight, i.alt])")
    n_figures = sum(len(s.get("figures", {})) for s in res["steps"].values())  # skipped steps have none
    assert len(images) >= n_figures >= 3
    for complete, w, h, alt in images:
        assert complete and w > 0 and h > 0, alt
    rows = browser.execute_script(
        "return Array.from(document.querySelectorAll('table.claims tbody tr.claim')).map(r => r.dataset.claimId)")
    assert rows == [c["id"] for c in res["claims"]]
    # beyond the paper: its own section and findings table (--robustness)
    found = browser.execute_script(
        "return Array.from(document.querySelectorAll('#beyond table.findings tbody tr.finding'))"
        ".map(r => r.dataset.findingId)")
    assert found == [f["id"] for f in res["findings"]] and len(found) >= 5
    beyond_imgs = browser.execute_script(
        "return Array.from(document.querySelectorAll('#beyond img')).map(i => i.naturalWidth)")
    n_beyond = sum(len(s.get("figures", {})) for s in res["steps"].values() if s["section"] == "beyond the paper")
    assert len(beyond_imgs) == n_beyond >= 5 and all(w > 0 for w in beyond_imgs)
    # nothing but the page itself and embedded data was loaded
    resources = browser.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert all(r.startswith(("data:", "file:")) for r in resources), resources
    shot = tmp_path / "report.png"
    assert browser.save_screenshot(str(shot)) and shot.stat().st_size > 10_000
    # an internal link (claims table -> evidence) lands on its target
    first = res["claims"][0]["id"]
    target = browser.execute_script(
        "const a = document.querySelector('tr.claim a[href^=\"#evidence-\"]'); a.click(); "
        "return document.querySelector(a.getAttribute('href')) !== null")
    assert target, first
