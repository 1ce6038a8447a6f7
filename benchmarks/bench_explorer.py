"""Size and load time of the explorer page (issue 14 targets: < 5 MB for the default granular page,
first paint < 1 s).

    python benchmarks/bench_explorer.py [PAGE.html]

Without an argument, writes the default page (``swimkit explore --out``, granular, 41 x 41 grid, 24
directions, 6 emergent loops, the optimum) to a temporary directory first. Opens the page from its
file in Debian's headless chromium (network disabled) five times and prints the size, the first
contentful paint, the time until the script is ready, and the time of the first prediction of a
200-point loop (it builds the spline tables) and of a later one.
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    if len(sys.argv) > 1:
        page = Path(sys.argv[1])
    else:
        page = Path(tempfile.mkdtemp()) / "explorer.html"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "swimkit.cli", "explore", "--out", str(page), "--quiet"], check=True)
        print(f"built the default page in {time.perf_counter() - t0:.1f} s")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    os.environ["SE_OFFLINE"] = "true"
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1500,1400",
              "--proxy-server=127.0.0.1:9"):
        opts.add_argument(a)
    d = webdriver.Chrome(service=Service(executable_path="/usr/bin/chromedriver"), options=opts)
    d.execute_cdp_cmd("Network.emulateNetworkConditions", {"offline": True, "latency": 0, "downloadThroughput": 0,
                                                           "uploadThroughput": 0})
    loop = [[60 * math.cos(2 * math.pi * k / 200), 60 * math.sin(2 * math.pi * k / 200)] for k in range(200)]
    paint, ready, first, later = [], [], [], []
    try:
        for i in range(5):
            d.get(page.as_uri() + f"?run={i}")  # a new load each time
            paint.append(d.execute_script("return performance.getEntriesByType('paint').filter("
                                          "function (e) { return e.name === 'first-contentful-paint'; })[0].startTime"))
            ready.append(d.execute_script("return window.swimkit.readyMs"))
            first.append(d.execute_script("var t = performance.now(); window.swimkit.predict(arguments[0]); "
                                          "return performance.now() - t", loop))
            later.append(d.execute_script("var t = performance.now(); window.swimkit.predict(arguments[0]); "
                                          "return performance.now() - t", loop))
    finally:
        d.quit()
    med = statistics.median
    print(f"page {page}: {page.stat().st_size / 1e6:.2f} MB")
    print(f"first contentful paint {med(paint):.0f} ms (max {max(paint):.0f}); script ready {med(ready):.0f} ms")
    print(f"prediction of a 200-point loop: first {med(first):.0f} ms (spline tables), then {med(later):.1f} ms")


if __name__ == "__main__":
    main()
