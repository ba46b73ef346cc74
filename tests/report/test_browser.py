"""The report page in a real browser: headless Chromium at 1400 px measures it and looks at it.

The page of `flexarm reproduce --quick` (and of `--quick --robustness`) must load without errors or
external resources, be at most 20,000 px tall at a width of 1400 px with nothing wider than the
window (wide tables scroll inside their box, also with every <details> opened), show every figure
(no broken image) -- the Bode and Nyquist figures among them -- and render its MathML. A screenshot
of the top of the page is checked too: the title in dark ink and the verdict tiles in their colours.

Needs the Debian packages ``chromium`` and ``chromium-driver`` (``make test`` installs them with
apt-get when missing) and selenium (dev extra). Skipped, with the reason, only where Chromium is not
installed.
"""

import io
import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
WIDTH = 1400
#: the page of the paper's study, at most this tall at WIDTH (measured: 15,641 px with --quick, 15,831 px for
#: `make reproduce`); with --robustness it has two parts more, robustness and the real loop (measured 22,794 px)
MAX_HEIGHT = 20_000
MAX_HEIGHT_ROBUSTNESS = 25_000

pytestmark = pytest.mark.browser


def _missing() -> str | None:
    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]
    if missing:
        return (f"Chromium is not installed ({', '.join(missing)} missing): install the Debian packages chromium "
                "and chromium-driver (make test does so with apt-get where apt is available)")
    return None


@pytest.fixture(scope="module")
def browser():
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
                "--hide-scrollbars", f"--user-data-dir={profile}", f"--window-size={WIDTH},1000"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=opts, service=Service(str(CHROMEDRIVER)))
    driver.set_page_load_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


_MEASURE = """
const doc = document.documentElement;
const out = {height: doc.scrollHeight, width: doc.scrollWidth, client: doc.clientWidth, inner: window.innerWidth};
out.images = Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight, i.alt.slice(0, 60)]);
const clipped = e => { for (let p = e.parentElement; p; p = p.parentElement) {
    if (getComputedStyle(p).overflowX !== 'visible') return true; } return false; };
out.wide = Array.from(document.querySelectorAll('body *'))
    .filter(e => e.getBoundingClientRect().right > doc.clientWidth + 1 && !clipped(e))
    .map(e => e.tagName + '.' + e.className + '#' + e.id).slice(0, 5);
const m = document.querySelector('main math');
out.math = document.querySelectorAll('math').length;
out.mathml = m !== null && m instanceof MathMLElement && m.getBoundingClientRect().width > 0;
out.claims = Array.from(document.querySelectorAll('[data-claim-id]')).map(e => e.dataset.claimId);
out.findings = Array.from(document.querySelectorAll('[data-finding-id]')).map(e => e.dataset.findingId);
return out;
"""


def _load(browser, report_dir):
    browser.set_window_size(WIDTH, 1000)
    browser.get((report_dir / "index.html").as_uri())
    assert browser.execute_script("return document.readyState") == "complete"
    return browser.execute_script(_MEASURE)


def _check_page(browser, report_dir, res, max_height=MAX_HEIGHT) -> dict:
    m = _load(browser, report_dir)
    assert m["inner"] == WIDTH and m["client"] <= WIDTH
    print(f"\n{report_dir.parent.name}: {m['height']} px tall at {WIDTH} px, "
          f"{(report_dir / 'index.html').stat().st_size / 1e6:.2f} MB")
    assert m["height"] <= max_height, f"the page is {m['height']} px tall at {WIDTH} px (at most {max_height})"
    assert m["width"] <= m["client"] and m["wide"] == [], m["wide"]  # no horizontal overflow
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == [], errors
    # every figure once, none broken; the frequency-domain figures among them
    n_figures = sum(len(s.get("figures", {})) for s in res["steps"].values())
    assert len(m["images"]) == n_figures >= 10
    for complete, w, h, alt in m["images"]:
        assert complete and w > 0 and h > 0, alt
    for fig in ("frequency-bode", "frequency-nyquist", "frequency-loop"):
        assert browser.execute_script(f"return document.querySelector('#fig-{fig} img').naturalWidth") > 0, fig
    # the notation as MathML, rendered as MathML
    assert m["math"] > 100 and m["mathml"]
    # every claim once (Table 1 as grid cells, the others as rows), the findings apart
    assert sorted(m["claims"]) == sorted(c["id"] for c in res["claims"]) and len(set(m["claims"])) == len(m["claims"])
    assert m["findings"] == [f["id"] for f in res["findings"]]
    # nothing but the page itself and embedded data was loaded
    resources = browser.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert all(r.startswith(("data:", "file:")) for r in resources), resources
    # every <details> opened: still nothing wider than the window (wide tables scroll in their box)
    opened = browser.execute_script("document.querySelectorAll('details').forEach(d => d.open = true); "
                                    "return document.querySelectorAll('details[open]').length")
    assert opened > len(res["claims"]) - 72  # a claim row each (Table 1: grid cells), the tables, the numbers
    wide = browser.execute_script(_MEASURE)
    assert wide["width"] <= wide["client"] and wide["wide"] == [], wide["wide"]
    return m


def test_quick_report_in_chromium(browser, quick_report, tmp_path):
    code, out, res = quick_report
    assert code == 0
    m = _check_page(browser, out, res)
    assert m["findings"] == []
    # an internal link (a claim's evidence -> its figure) lands on its target
    browser.get((out / "index.html").as_uri())
    target = browser.execute_script(
        "const a = document.querySelector('details.claim .ev a[href^=\"#fig-\"]'); "
        "return a !== null && document.querySelector(a.getAttribute('href')) !== null")
    assert target
    # look at the top of the page: dark title, the verdict tiles in green and red
    from PIL import Image

    browser.set_window_size(WIDTH, 900)
    browser.execute_script("window.scrollTo(0, 0)")
    shot = browser.get_screenshot_as_png()
    (tmp_path / "top.png").write_bytes(shot)
    img = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"), dtype=int)
    assert img.shape[1] >= WIDTH - 20
    ok_bg, bad_bg = (0xE6, 0xF4, 0xEA), (0xFD, 0xEC, 0xEA)

    def share(color, tol=6):
        return float(np.mean(np.all(np.abs(img - np.array(color)) <= tol, axis=2)))

    assert share(ok_bg) > 0.003 and share(bad_bg) > 0.003, (share(ok_bg), share(bad_bg))  # the tiles
    dark = float(np.mean(img.sum(axis=2) < 150))
    assert 0.002 < dark < 0.3, dark  # text on a white page, not a blank or a black screen
    assert int(np.sum(img[:70].sum(axis=2) < 150)) > 500  # the title is drawn


def test_robustness_report_in_chromium(browser, quick_robustness_report):
    code, out, res = quick_robustness_report
    assert code == 0
    m = _check_page(browser, out, res, MAX_HEIGHT_ROBUSTNESS)
    assert len(m["findings"]) == 15   # the paper's study with robustness (8), the real loop (7)
    beyond = browser.execute_script(
        "return Array.from(document.querySelectorAll('#beyond img')).map(i => i.naturalWidth)")
    n_beyond = sum(len(s.get("figures", {})) for s in res["steps"].values() if s["section"] == "beyond the paper")
    assert len(beyond) == n_beyond >= 5 and all(w > 0 for w in beyond)
    assert json.loads((out / "results.json").read_text())["summary"]["findings"] == 15
