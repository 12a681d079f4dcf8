"""Open every page of the built book in headless Chromium and fail on broken pages.

A page fails if it logs a JavaScript error, an image does not load, or a math element is
left unrendered by MathJax (or rendered as an error).  Screenshots of the intro and one
chapter are written to _build/screenshots/.  Run by `make check-html` after `make book`.
"""

import functools
import http.server
import pathlib
import sys
import threading

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait

ROOT = pathlib.Path(__file__).resolve().parent.parent
HTML = ROOT / "_build" / "html"
SHOTS = ROOT / "_build" / "screenshots"
SCREENSHOT_PAGES = ("book/intro.html", "book/servo_loop.html")

PAGE_STATE = """
const imgs = Array.from(document.images);
const bad_imgs = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
const maths = Array.from(document.querySelectorAll('.math'));
const unrendered = maths.filter(m => !m.querySelector('mjx-container')).length;
const errors = document.querySelectorAll('mjx-merror, .MathJax_Error').length;
return {images: imgs.length, bad_imgs: bad_imgs, maths: maths.length, unrendered: unrendered, math_errors: errors};
"""


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def serve(directory):
    handler = functools.partial(QuietHandler, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def driver():
    opts = Options()
    opts.binary_location = "/usr/bin/chromium"
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--window-size=1280,1600"):
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def mathjax_done(drv):
    return drv.execute_script(
        "if (!document.querySelector('.math')) return true;"
        "if (!window.MathJax || !MathJax.startup || !MathJax.startup.promise) return false;"
        "if (window.__mj === undefined) { window.__mj = false; MathJax.startup.promise.then(() => window.__mj = true); }"
        "return window.__mj;")


def main():
    if not (HTML / "index.html").exists():
        sys.exit("no _build/html/index.html: run `make book` first")
    pages = sorted(p.relative_to(HTML).as_posix() for p in HTML.rglob("*.html")
                   if not p.relative_to(HTML).as_posix().startswith("_"))
    server = serve(HTML)
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    SHOTS.mkdir(parents=True, exist_ok=True)
    drv = driver()
    failures = []
    try:
        for page in pages:
            drv.get(base + page)
            WebDriverWait(drv, 60).until(lambda d: d.execute_script("return document.readyState") == "complete")
            WebDriverWait(drv, 60).until(mathjax_done)
            state = drv.execute_script(PAGE_STATE)
            # the browser's own request for /favicon.ico is not part of the book
            js_errors = [e["message"] for e in drv.get_log("browser")
                         if e["level"] == "SEVERE" and "favicon.ico" not in e["message"]]
            problems = []
            if js_errors:
                problems.append(f"JavaScript errors: {js_errors}")
            if state["bad_imgs"]:
                problems.append(f"images not loaded: {state['bad_imgs']}")
            if state["unrendered"] or state["math_errors"]:
                problems.append(f"math: {state['unrendered']} of {state['maths']} unrendered, {state['math_errors']} errors")
            print(f"{'FAIL' if problems else 'ok  '} {page}: {state['images']} images, {state['maths']} math elements")
            for p in problems:
                print(f"     {p}")
            if problems:
                failures.append(page)
            if page in SCREENSHOT_PAGES:
                drv.save_screenshot(str(SHOTS / (pathlib.Path(page).stem + ".png")))
    finally:
        drv.quit()
        server.shutdown()
    print(f"{len(pages) - len(failures)} passed, {len(failures)} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
