"""A page as a person sees it: headless Chromium (Debian's package, which .ci/run installs)
opens a copy of the page with a probe script and reports, after load, how many images there
are, how many failed to load, and how many elements reach past the window's width or spill
their content past their own box (text that does not wrap), and whether the page scrolls
sideways."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

PROBE = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).length;
  const w = document.documentElement.clientWidth;
  const wide = [...document.querySelectorAll('body *')]
    .filter(e => e.getBoundingClientRect().right > w + 1 ||
                 (e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1 &&
                  getComputedStyle(e).overflowX === 'visible')).length;
  const scroll = document.documentElement.scrollWidth > w + 1;
  document.title = `PROBE images=${imgs.length} broken=${broken} wide=${wide} scroll=${scroll}`;
});
</script>"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1280,900", "--virtual-time-budget=10000", "--dump-dom"]


def chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI"):
            pytest.fail("CI has no chromium: .ci/run installs Debian's package")
        pytest.skip("needs Chromium (Debian: apt-get install chromium)")
    return found


def seen(page: Path) -> dict:
    """What Chromium saw of a page: images, broken, wide (elements past the width), scroll."""
    text = page.read_text(encoding="utf-8")
    probed = text.replace("</body>", PROBE + "</body>") if "</body>" in text else text + PROBE
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / page.name
        copy.write_text(probed, encoding="utf-8")
        proc = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={tmp}/profile",
                               copy.as_uri()], capture_output=True, text=True, timeout=120)
    m = re.search(r"PROBE images=(\d+) broken=(\d+) wide=(\d+) scroll=(\w+)", proc.stdout)
    assert m, f"Chromium did not run the probe: {proc.stderr[-1500:]}"
    return {"images": int(m[1]), "broken": int(m[2]), "wide": int(m[3]),
            "scroll": m[4] == "true"}


def assert_reads_well(page: Path, images: int) -> None:
    got = seen(page)
    assert got == {"images": images, "broken": 0, "wide": 0, "scroll": False}, (page, got)
