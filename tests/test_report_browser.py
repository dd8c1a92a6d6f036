"""The HTML report in a real browser: headless Chromium loads it offline, takes a
screenshot that is not blank and shows the figures, and the page logs no console
messages (the page has no scripts: any console line is an error or a warning).

.ci/run installs Debian's chromium when it is missing; where it cannot be had the test
skips and says so.
"""

import re
import shutil
import subprocess

import pytest
from matplotlib import image

from seatfit.stages.report import report
from test_report_helpers import build_study

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no Chromium found (looked for " + ", ".join(BROWSERS) + "); install it with "
                "'apt-get install -y chromium' (.ci/run does) to run the browser test")


def test_html_report_renders_in_headless_chromium_without_console_errors(
        tmp_path, study_template):
    exe = browser()
    path, store = build_study(tmp_path, study_template, [("s1", "p1", 0.3, 1.0)],
                              ["lateral-3dof-C"])
    written = report(path, formats="html")
    shot = tmp_path / "shot.png"
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-extensions", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
           "--enable-logging=stderr", "--v=0", "--hide-scrollbars", "--window-size=1200,2400",
           f"--screenshot={shot}", "file://" + str(written["html"])]
    try:
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail("chromium did not finish within 60 s")
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    console = [line for line in run.stderr.splitlines() if re.search(r":CONSOLE[:(]", line)]
    assert not console, "the page logged:\n" + "\n".join(console)
    pixels = image.imread(shot)[..., :3]                 # floats in [0, 1]
    assert pixels.shape[0] >= 2000 and pixels.shape[1] >= 1100
    assert pixels.std() > 0.05, "the screenshot is blank"
    ink = (pixels.min(axis=2) < 0.5).mean()
    assert ink > 0.005, f"only {ink:.2%} of the page is drawn"
    # the figures rendered: the measured line and bars are blue (#1f77b4), the tables
    # are black on white and grey
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    blue = (b - r > 0.3) & (b - g > 0.1)
    assert blue.mean() > 0.002, "no figure colours on the page: the SVG images did not render"
