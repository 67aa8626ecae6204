"""Make docs/images/viewer-session.png, viewer-session-web.png, viewer-study-overview.png
and viewer-assist.png: the Rerun viewer (native, and its web viewer in a headless
Chromium with --web) opening a session recording, a study's overview and an assist
recording with their stored blueprints.

    hri-sim session --seconds 27 --seed 2 --out logs/viewer-session
    hri-sim assist --case b --seconds 20 --out logs/viewer-assist
    python docs/scripts/make_viewer_screenshots.py logs/viewer-session/session.rrd \
        docs/images/viewer-session.png
    python docs/scripts/make_viewer_screenshots.py --web logs/viewer-session/session.rrd \
        docs/images/viewer-session-web.png
    python docs/scripts/make_viewer_screenshots.py logs/viewer-assist/assist.rrd \
        docs/images/viewer-assist.png

(viewer-study-overview.png: the overview recording of `hri-sim study --participants 4
--seconds 6-6 --record all --save FILE`, study.overview.write_overview, on its own.)

The web viewer: the `rerun` binary serves the recording and its web viewer on free
ports (`--serve-web`), and Debian's chromium, headless with SwiftShader's WebGL
(`renderer=webgl`: its WebGPU fails to allocate Rerun's buffers), loads it and saves
a screenshot after a virtual-time budget; then the server is stopped.

The viewer (the ``rerun`` beside this Python) renders into an X virtual framebuffer
(``xvfb-run``, Debian's xvfb) with whatever GPU the machine has, or Mesa's software
Vulkan (lavapipe, mesa-vulkan-drivers) without one, and saves a screenshot
(``--screenshot-to``) once the recording is loaded. Its window is 1600 x 1000 points;
the framebuffer is far larger, so that the pointer, which X puts at the screen's
centre, stays off the window (on it, it would raise a tooltip in the picture).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

WINDOW = "1600x1000"
SCREEN = "6600x4400x24"       # > twice the window at the viewer's scale of 2: pointer off it
WIDTH = 2400                  # the picture's width in pixels (downscaled from 3200)


def screenshot(recording: Path, target: Path) -> None:
    rerun = Path(sys.executable).with_name("rerun")
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        sys.exit("make_viewer_screenshots: needs xvfb-run (apt install xvfb)")
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "screenshot.png"
        subprocess.run([xvfb, "-a", "-s", f"-screen 0 {SCREEN}", str(rerun), "--window-size",
                        WINDOW, "--screenshot-to", str(raw), str(recording)],
                       check=True, capture_output=True, timeout=300)
        _save(raw, target)


def _free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def web_screenshot(recording: Path, target: Path) -> None:
    import time
    import urllib.parse
    import urllib.request
    chromium = shutil.which("chromium")
    if chromium is None:
        sys.exit("make_viewer_screenshots: --web needs chromium (apt install chromium)")
    from hri_sim.infra.progress import rerun_binary
    web, grpc = _free_port(), _free_port()
    server = subprocess.Popen([rerun_binary(), str(recording), "--serve-web", "--web-viewer-port",
                               str(web), "--port", str(grpc)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        for _ in range(120):                # the server up: at most a minute
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=1)
                break
            except OSError:
                time.sleep(0.5)
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{grpc}/proxy", safe="")
        with tempfile.TemporaryDirectory() as tmp:
            raw = Path(tmp) / "screenshot.png"
            subprocess.run([chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
                            "--enable-unsafe-swiftshader", f"--window-size={WINDOW.replace('x', ',')}",
                            "--virtual-time-budget=90000", f"--screenshot={raw}",
                            f"http://127.0.0.1:{web}/?url={source}&renderer=webgl"],
                           check=True, capture_output=True, timeout=300)
            _save(raw, target)
    finally:
        server.terminate()
        server.wait(timeout=10)


def _save(raw: Path, target: Path) -> None:
    from PIL import Image
    image = Image.open(raw).convert("RGB")
    height = round(image.height * WIDTH / image.width)
    image = image.resize((WIDTH, height), Image.LANCZOS)
    # 256 colours: the viewer's flat panels take them well, and the file is a quarter
    # of its true-colour size.
    image.quantize(256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE).save(
        target, optimize=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    web = args[:1] == ["--web"]
    args = args[1:] if web else args
    if len(args) != 2 or not Path(args[0]).is_file():
        print("usage: python docs/scripts/make_viewer_screenshots.py [--web] RECORDING.rrd "
              "OUT.png (RECORDING.rrd: an existing recording)", file=sys.stderr)
        sys.exit(2)
    (web_screenshot if web else screenshot)(Path(args[0]), Path(args[1]))
