#!/usr/bin/python3
"""Check that a PIP .glb plays in a browser: serve this page, screenshot it in headless Chromium, look.

    /usr/bin/python3 examples/gltf_viewer/check_viewer.py PIP.glb [SCREENSHOT.png]

Serves index.html, main.js, node_modules/ and the .glb (as pip.glb) from a temporary folder on 127.0.0.1
(http.server on a free port), loads the page with ?t=0.5 in headless Chromium with software WebGL
(SwiftShader), first reading the page's state (main.js sets body[data-state] to "rendered" or "error: …"),
then taking a screenshot, and checks that the middle of the screenshot shows a shape: enough pixels differ
from the background colour. Exit 0: it plays; 1: it does not (the reason is printed); 77: skipped (no Chromium,
no node_modules/three — run `npm install` here — or no PIL), with a message.
"""
import functools
import http.server
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

HERE = Path(__file__).resolve().parent
SKIP = 77  # the exit code automake and pytest wrappers read as "skipped"
WINDOW = (800, 600)
#: Virtual time Chromium lets the page run before it dumps or shoots: loading three.js and the .glb and a few
#: frames of software WebGL fit well inside (virtual time advances as fast as the page allows).
VIRTUAL_TIME_MS = 20000
TIMEOUT_S = 180  # wall-clock limit per Chromium run (SwiftShader on 2 shared cores)
#: A pixel differs from the background when a channel differs by more than this (8-bit PNG, anti-aliasing).
PIXEL_TOLERANCE = 8
#: The middle of the screenshot must be at least this much shape: the PIP fills ~15-25 % of it.
MIN_SHAPE_FRACTION = 0.03
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars",
    f"--window-size={WINDOW[0]},{WINDOW[1]}", f"--virtual-time-budget={VIRTUAL_TIME_MS}",
]


def skip(message):
    """Print why the check cannot run here and exit with SKIP."""
    print(f"SKIP: {message}")
    sys.exit(SKIP)


def find_chromium():
    """Path of Debian's chromium (or another Chromium on PATH), or None."""
    return next(filter(None, (shutil.which(name) for name in ("chromium", "chromium-browser", "google-chrome"))),
                None)


def stage(glb, folder):
    """Put the page, three.js and the .glb (as pip.glb) into ``folder``: links, except the model, copied."""
    for name in ("index.html", "main.js", "node_modules"):
        os.symlink(HERE / name, folder / name)
    shutil.copyfile(glb, folder / "pip.glb")


def serve(folder):
    """An HTTP server on 127.0.0.1 at a free port serving ``folder``, in a daemon thread; returns it."""
    handler = functools.partial(QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Serves files without a log line per request, with the .js MIME type module scripts require."""
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".glb": "model/gltf-binary"}

    def log_message(self, *args):
        pass


def chromium(binary, profile, *arguments):
    """Run headless Chromium with the fixed flags and a fresh profile; returns the CompletedProcess."""
    command = [binary, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *arguments]
    return subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S)


def page_state(binary, profile, url):
    """The body's data-state after the page ran (loading / rendered / error: …), from --dump-dom."""
    dom = chromium(binary, profile, "--dump-dom", url).stdout
    match = re.search(r'<body[^>]*data-state="([^"]*)"', dom)
    return match.group(1) if match else f"no page ({dom[:200]!r})"


def shape_fraction(screenshot):
    """Fraction of the screenshot's middle (central half of each side) that differs from its corner colour."""
    from PIL import Image
    image = Image.open(screenshot).convert("RGB")
    width, height = image.size
    background = image.getpixel((2, 2))
    middle = image.crop((width // 4, height // 4, 3 * width // 4, 3 * height // 4))
    pixels = list(middle.getdata())
    differs = sum(1 for p in pixels if max(abs(a - b) for a, b in zip(p, background)) > PIXEL_TOLERANCE)
    return differs / len(pixels)


def check(glb, screenshot):
    """Serve, dump, shoot and measure; returns the exit code and prints what it found."""
    binary = find_chromium()
    if binary is None:
        skip("no Chromium found (Debian: apt-get install chromium)")
    if not (HERE / "node_modules" / "three" / "build" / "three.module.js").is_file():
        skip(f"three.js is not installed: run `npm install` in {HERE}")
    try:
        import PIL  # noqa: F401
    except ImportError:
        skip("PIL is missing (Debian: apt-get install python3-pil)")
    with tempfile.TemporaryDirectory() as temporary:
        folder, profile = Path(temporary) / "site", Path(temporary) / "profile"
        folder.mkdir()
        stage(glb, folder)
        server = serve(folder)
        try:
            url = f"http://127.0.0.1:{server.server_address[1]}/index.html?t=0.5"
            state = page_state(binary, profile, url)
            print(f"page state: {state}")
            if state != "rendered":
                print(f"FAIL: the page did not render the model ({url})")
                return 1
            chromium(binary, profile, f"--screenshot={screenshot}", url)
        finally:
            server.shutdown()
    if not Path(screenshot).is_file():
        print("FAIL: Chromium wrote no screenshot")
        return 1
    fraction = shape_fraction(screenshot)
    print(f"screenshot {screenshot}: {100 * fraction:.1f} % of its middle is shape")
    if fraction < MIN_SHAPE_FRACTION:
        print(f"FAIL: the screenshot shows (almost) only background (< {100 * MIN_SHAPE_FRACTION:.0f} %)")
        return 1
    print("OK: the PIP plays in the browser")
    return 0


def main():
    """Arguments: the .glb, optionally where the screenshot goes (default: a file next to the .glb)."""
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    glb = Path(sys.argv[1]).resolve()
    if not glb.is_file():
        sys.exit(f"{glb}: no such file (make it with export_glb.py)")
    screenshot = Path(sys.argv[2]).resolve() if len(sys.argv) > 2 else glb.with_name("viewer_screenshot.png")
    sys.exit(check(glb, screenshot))


if __name__ == "__main__":
    main()
