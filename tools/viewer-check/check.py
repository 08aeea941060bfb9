"""Opens recordings and a live run in Foxglove Studio 1.48 (headless Chromium), imports
assets/foxglove-layout.json through the app's own "Import layout" button, plays and seeks,
saves screenshots, and fails on what a user would see go wrong. Run by run.sh, which installs
what this needs; see assets/FOXGLOVE.md.

    python3 check.py --bin target/release/spark-rover --cache DIR --out DIR [--shots DIR]

Fails (exit 1) on: "Unknown panel type" in a panel, a Problems tab that is not "No problems
found", a "Player problem" console line, a blank pattern panel (spark: no 4 x 4 grid of cells
framed by the image's grey lines, at least 100 px across), a pattern grid missing from the 3D
panel (spark), or an arena view that is not north-up and whole (the walls' pixels: an
axis-aligned square, inside the panel, with the pattern grid to its right and top edges level).
"""

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time

from PIL import Image
from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import sync_playwright

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from serve import serve  # noqa: E402

VIEWPORT = {"width": 1400, "height": 900}
LINE_GREY = 96  # the pattern image's cell lines (src/record/scene.rs PATTERN_LINE)
TICKS = "3000"


class Failure(Exception):
    pass


def panel_rect(page, title_start):
    """The bounding box (x, y, w, h) of the mosaic window whose title starts with title_start,
    below its toolbar."""
    rect = page.evaluate(
        """(start) => {
        for (const w of document.querySelectorAll('.mosaic-window')) {
            if ((w.innerText || '').trim().startsWith(start)) {
                const body = w.querySelector('.mosaic-window-body') || w;
                const r = body.getBoundingClientRect();
                return [r.x, r.y, r.width, r.height];
            }
        }
        return null;
    }""",
        title_start,
    )
    if rect is None:
        raise Failure(f"no panel titled {title_start!r}")
    x, y, w, h = rect
    # The panel toolbar (title row) is inside the body in 1.48: skip it.
    return int(x), int(y) + 30, int(w), int(h) - 30


def crop(shot, rect):
    x, y, w, h = rect
    return shot.crop((x, y, x + w, y + h))


def bbox(img, pred, region=None):
    """Bounding box (x0, y0, x1, y1) and count of the pixels where pred(r, g, b)."""
    px = img.load()
    w, h = img.size
    x0, y0, x1, y1 = region or (0, 0, w, h)
    bx0 = by0 = 10**9
    bx1 = by1 = -1
    n = 0
    for y in range(y0, y1):
        for x in range(x0, x1):
            if pred(*px[x, y]):
                n += 1
                bx0, by0, bx1, by1 = min(bx0, x), min(by0, y), max(bx1, x), max(by1, y)
    return (bx0, by0, bx1, by1), n


def is_line(r, g, b):
    return all(abs(c - LINE_GREY) <= 4 for c in (r, g, b))


def check_pattern_image(img, label):
    """The image panel shows the pattern: a grid of 4 x 4 cells framed by grey lines, large."""
    (x0, y0, x1, y1), n = bbox(img, is_line)
    if n == 0:
        raise Failure(f"{label}: the pattern panel is blank (no cell lines)")
    w, h = x1 - x0 + 1, y1 - y0 + 1
    if min(w, h) < 100:
        raise Failure(f"{label}: the pattern grid is {w} x {h} px, not large")
    px = img.load()
    cy, cx = (y0 + y1) // 2, (x0 + x1) // 2
    hits = 0
    for k in range(5):
        x = x0 + round(k * (w - 1) / 4)
        y = y0 + round(k * (h - 1) / 4)
        # A line pixel within 2 px of where each line is due, across and down.
        across = any(is_line(*px[min(max(x + d, 0), img.size[0] - 1), cy]) for d in range(-2, 3))
        down = any(is_line(*px[cx, min(max(y + d, 0), img.size[1] - 1)]) for d in range(-2, 3))
        hits += across + down
    if hits < 8:
        raise Failure(f"{label}: the pattern panel shows no 4 x 4 grid ({hits}/10 lines found)")
    return w, h


def is_white(r, g, b):
    return r >= 245 and g >= 245 and b >= 245


def check_note_image(img, label):
    """The pattern panel of a controller without a pattern shows its caption: a white card
    (the note image, scaled to the panel) with black letters on it, at least 100 px across."""
    (x0, y0, x1, y1), n = bbox(img, is_white)
    if n < 2000:
        raise Failure(f"{label}: the pattern panel shows no caption (no white card)")
    w, h = x1 - x0 + 1, y1 - y0 + 1
    if min(w, h) < 100:
        raise Failure(f"{label}: the caption is {w} x {h} px, not large")
    _, ink = bbox(img, is_black, (x0, y0, x1 + 1, y1 + 1))
    if ink < 0.05 * w * h:
        raise Failure(f"{label}: the caption card has no letters ({ink} black px in {w} x {h})")
    return w, h


def is_wall(r, g, b):
    # Walls are grey 0.2 (lit: about 58); the floor is light, obstacles are coloured.
    return 40 <= r <= 80 and abs(r - g) <= 6 and abs(g - b) <= 6


def is_black(r, g, b):
    return r <= 30 and g <= 30 and b <= 30


def check_arena(img, label, expect_grid):
    """North-up and whole: the walls are bars along whole rows and columns of pixels (an
    arena turned by any angle but a multiple of 90 degrees has none), spanning a square inside
    the panel; the pattern grid (a black square with white cells) is to its right, top edges
    level (which tells north-up from the other three quarter turns)."""
    W, H = img.size
    px = img.load()
    rows = [0] * H
    cols = [0] * W
    for y in range(H):
        for x in range(W):
            if is_wall(*px[x, y]):
                rows[y] += 1
                cols[x] += 1
    if max(rows) < 50 or max(cols) < 50:
        raise Failure(f"{label}: no wall runs along a row or column of the 3D panel: turned or missing")
    strong_rows = [y for y in range(H) if rows[y] >= 0.6 * max(rows)]
    strong_cols = [x for x in range(W) if cols[x] >= 0.6 * max(cols)]
    y0, y1 = strong_rows[0], strong_rows[-1]
    x0, x1 = strong_cols[0], strong_cols[-1]
    w, h = x1 - x0 + 1, y1 - y0 + 1
    if max(rows) < 0.8 * w or max(cols) < 0.8 * h:
        raise Failure(f"{label}: the walls do not span their box ({max(rows)}/{w}, {max(cols)}/{h} px): turned")
    if abs(w - h) > 0.08 * max(w, h):
        raise Failure(f"{label}: the walls span {w} x {h} px, not the square arena")
    if x0 <= 1 or y0 <= 1 or x1 >= W - 2 or y1 >= H - 2:
        raise Failure(f"{label}: the arena is cut off by the panel ({x0},{y0})-({x1},{y1}) in {W}x{H}")
    if h < 0.3 * H:
        raise Failure(f"{label}: the arena fills {h}/{H} px of the panel's height, too small")
    result = {"walls": (x0, y0, x1, y1)}
    if expect_grid:
        # Where the grid is due: right of the arena, about its upper half (target outlines
        # below it are thin black lines too).
        band = (min(x1 + 1, W), max(0, y0 - h // 10), W, min(H, y0 + (6 * h) // 10))
        (gx0, gy0, gx1, gy1), gn = bbox(img, is_black, band)
        if gn < 200:
            raise Failure(f"{label}: no pattern grid right of the arena: not north-up, or missing")
        if abs(gy0 - y0) > 0.1 * h:
            raise Failure(f"{label}: the grid's top ({gy0}) is not level with the arena's ({y0}): not north-up")
        if gx1 >= W - 2:
            raise Failure(f"{label}: the pattern grid is cut off by the panel")
        result["grid"] = (gx0, gy0, gx1, gy1)
    return result


class Viewer:
    def __init__(self, browser, base, layout, out, label):
        self.label = label
        self.out = out
        self.logs = []
        self.page = browser.new_page(viewport=VIEWPORT)
        self.page.set_default_timeout(120000)
        self.page.on("console", lambda m: self.logs.append(f"{m.type}: {m.text}"))
        self.page.on("pageerror", lambda e: self.logs.append(f"pageerror: {e}"))
        # The app's import button opens the system file picker; it is given the layout file.
        self.page.add_init_script(
            "window.showOpenFilePicker = async () => [{ getFile: async () => new File(["
            + json.dumps(layout)
            + "], 'foxglove-layout.json', {type: 'application/json'}) }];"
        )
        self.base = base

    def open(self, query):
        # The bundle is 56 MB of JavaScript: slow to load on a busy machine.
        self.page.goto(f"{self.base}/index.html?{query}", timeout=240000)
        self.page.wait_for_selector('[data-sidebar-key="layouts"]', timeout=240000)
        time.sleep(3)

    def import_layout(self):
        self.page.locator('[data-sidebar-key="layouts"]').click()
        self.page.get_by_title("Import layout").click()
        try:
            # On a loaded machine the app can take a minute to lay the panels out.
            self.page.wait_for_selector('.mosaic-window:has-text("Turing pattern (first layer")', timeout=90000)
        except PlaywrightError:
            self.shot("import-failed")
            raise
        self.page.locator('[data-sidebar-key="layouts"]').click()  # closes the sidebar
        time.sleep(2)
        # The 3D panel's one-time hint covers the pattern panel: close it.
        hint = self.page.locator('[role=tooltip]:has-text("Open settings") button')
        if hint.count() > 0:
            hint.first.click()
        # Park the pointer where it shows no tooltip.
        self.page.mouse.move(VIEWPORT["width"] - 5, 5)

    def problems(self):
        self.page.locator('[data-sidebar-key="connection"]').click()
        self.page.get_by_role("tab", name="Problems").click()
        time.sleep(0.5)
        text = self.page.locator(".MuiTabs-root ~ div, [role=tabpanel]").all_inner_texts()
        body = self.page.inner_text("body")
        self.page.locator('[data-sidebar-key="connection"]').click()
        time.sleep(0.5)
        return "No problems found" in body, " ".join(text)

    def scrub(self, fraction):
        play = self.page.get_by_title("Play", exact=True).or_(self.page.get_by_title("Pause", exact=True)).first.bounding_box()
        y = play["y"] - 18
        x0, x1 = 12, VIEWPORT["width"] - 12
        self.page.mouse.click(x0 + fraction * (x1 - x0), y)
        self.page.mouse.move(VIEWPORT["width"] - 5, 5)
        time.sleep(2.5)

    def time_text(self):
        # Foxglove Studio 1.48 shows no playback bar for a live connection: "?" there.
        try:
            return self.page.locator('[data-testid="PlaybackTime-text"] input').first.input_value(timeout=2000)
        except Exception:
            return "?"

    def shot(self, name):
        path = os.path.join(self.out, f"{self.label}-{name}.png")
        self.page.screenshot(path=path)
        return Image.open(path).convert("RGB"), path

    def capture(self, name):
        """A screenshot with what verify reads of the page, to verify later (a short run)."""
        shot, path = self.shot(name)
        body = self.page.inner_text("body")
        rects = {k: panel_rect(self.page, k) for k in ("Arena", "Turing pattern")}
        return name, shot, path, body, rects, self.time_text()

    def verify(self, name, expect_pattern, captured=None):
        if captured is None:
            captured = self.capture(name)
        name, shot, path, body, rects, when = captured
        if "Unknown panel type" in body:
            raise Failure(f"{self.label} {name}: Unknown panel type")
        if "Waiting for images" in body:
            raise Failure(f"{self.label} {name}: the pattern panel is waiting for images")
        label = f"{self.label} {name}"
        pattern = crop(shot, rects["Turing pattern"])
        if expect_pattern is None:
            # Either: an experiment's stream ends with the fixed and random tests, whose
            # pattern panel shows the caption.
            try:
                check_pattern_image(pattern, label)
                expect_pattern = True
            except Failure:
                expect_pattern = False
        arena = check_arena(crop(shot, rects["Arena"]), label, expect_pattern)
        line = f"{label} at {when}: arena walls {arena['walls']}"
        if expect_pattern:
            w, h = check_pattern_image(pattern, label)
            line += f", grid in 3D {arena['grid']}, pattern image {w} x {h} px"
        else:
            w, h = check_note_image(pattern, label)
            line += f", the pattern panel's caption {w} x {h} px"
        print("  ok " + line + f" ({os.path.basename(path)})")

    def finish(self, since=0):
        """Fails on a player problem or page error logged since log line `since` (a viewer
        opened before its live run listens logs "Connection failed" until it does)."""
        bad = [l for l in self.logs[since:] if "Player problem" in l or l.startswith("pageerror")]
        if bad:
            raise Failure(f"{self.label}: " + "; ".join(b[:300] for b in bad[:5]))
        self.page.close()


def record(binary, controller, path):
    subprocess.run(
        [binary, "run", "--arena", os.path.join(ROOT, "arenas/spark-testing.ron"), "--controller",
         controller, "--ticks", TICKS, "--seed", "1", "--record", path, "--force"],
        check=True, stdout=subprocess.DEVNULL,
    )


def start_live(args):
    """Starts a live run; returns the process and the URL it printed. `live.ticking` (an
    Event) is set at the first stderr line after the address that is not the --live-wait
    notice: the run has its subscriptions and steps."""
    live = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    live.ticking = threading.Event()

    def drain():
        # Keep reading stderr (the experiment's progress lines) so that it never blocks.
        for rest in live.stderr:
            if "waiting for a client" not in rest:
                live.ticking.set()
        live.ticking.set()

    for line in live.stderr:
        if "ws://" in line:
            threading.Thread(target=drain, daemon=True).start()
            return live, line[line.index("ws://"):].split()[0]
    return live, None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def check_live(browser, base, layout, out, label, command, waits, viewer_first=False):
    """Connects the app to a live run (`command`, whose `127.0.0.1:0` is given a free port),
    imports the layout and verifies a screenshot after each of `waits` seconds. With
    `viewer_first`, the app is opened on the address and given the layout before the run
    starts (it retries the connection until the run listens), as for a run that waits for
    the viewer's subscriptions (`--live-wait`)."""
    port = free_port()
    command = [f"127.0.0.1:{port}" if a == "127.0.0.1:0" else a for a in command]
    print(f"{label}: {' '.join(command[1:])}")
    v = Viewer(browser, base, layout, out, label)
    live = None
    try:
        url = f"ws://127.0.0.1:{port}"
        if viewer_first:
            v.open(f"ds=foxglove-websocket&ds.url={url}")
            v.import_layout()
            live, url = start_live(command)
        else:
            live, url = start_live(command)
            if url is None:
                raise Failure(f"{label}: the run never said where it listens")
            v.open(f"ds=foxglove-websocket&ds.url={url}")
            v.import_layout()
        if url is None:
            raise Failure(f"{label}: the run never said where it listens")
        if viewer_first:
            # The screenshots' clock starts when the run has the viewer's subscriptions and
            # steps, not when it printed its address (the app connects with a back-off).
            if not live.ticking.wait(90):
                raise Failure(f"{label}: the run never started stepping (no viewer subscribed?)")
        # The app's problems from now on count (before, it retried a run not yet listening).
        since = len(v.logs)
        # The screenshots first, then their checks: an experiment's run is short.
        captured = []
        for name, wait in zip(("start", "middle", "end"), waits):
            time.sleep(wait)
            if live.poll() is not None:
                raise Failure(f"{label}: the run ended (exit {live.returncode}) before the {name} screenshot")
            captured.append(v.capture(name))
        for c in captured:
            # The end of an experiment's stream may be its basic or random test (a caption).
            v.verify(c[0], True if not viewer_first or c[0] == "start" else None, c)
        ok, text = v.problems()
        if not ok:
            raise Failure(f"{label}: the Problems tab lists problems: {text[:300]}")
        print(f"  ok {label}: Problems tab: No problems found")
        v.finish(since)
    finally:
        if live is not None:
            live.kill()
            live.wait()


CASES = ["spark", "basic", "live", "live-experiment"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", required=True, help="the spark-rover binary")
    ap.add_argument("--cache", required=True, help="where run.sh installed the viewer bundle")
    ap.add_argument("--out", required=True, help="where the screenshots go")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--layout", help="the layout to import (default: what `spark-rover layout` prints)")
    ap.add_argument("--only", choices=CASES, action="append",
                    help="run only these cases (repeatable; default: all)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.layout:
        layout = open(args.layout).read()
    else:
        layout = subprocess.run([args.bin, "layout"], check=True, capture_output=True, text=True).stdout
    only = set(args.only or CASES)
    rec = tempfile.mkdtemp(prefix="viewer-check-")
    for c in ("spark", "basic"):
        if c in only:
            record(args.bin, c, os.path.join(rec, f"{c}.mcap"))
    server, port = serve([
        ("/node_modules", os.path.join(args.cache, "node_modules")),
        ("/rec", rec),
        ("/", HERE),
    ])
    base = f"http://127.0.0.1:{port}"
    failures = []
    arena = os.path.join(ROOT, "arenas/spark-testing.ron")
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=args.chromium,
            args=["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                  "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"],
        )
        for c in ("spark", "basic"):
            if c not in only:
                continue
            print(f"{c}: {rec}/{c}.mcap")
            v = Viewer(browser, base, layout, args.out, c)
            try:
                v.open(f"ds=remote-file&ds.url={base}/rec/{c}.mcap")
                v.import_layout()
                v.scrub(0.0)
                v.verify("start", c == "spark")
                # Play a little, then seek to the middle and the end.
                v.page.get_by_title("Play", exact=True).click()
                time.sleep(4)
                v.page.get_by_title("Pause", exact=True).click()
                v.scrub(0.5)
                v.verify("middle", c == "spark")
                v.scrub(0.995)
                v.verify("end", c == "spark")
                ok, text = v.problems()
                if not ok:
                    raise Failure(f"{c}: the Problems tab lists problems: {text[:300]}")
                print(f"  ok {c}: Problems tab: No problems found")
                v.finish()
            except (Failure, PlaywrightError) as e:
                print(f"  FAIL {e}")
                failures.append(str(e))
        # Live: a spark run streamed at 5x real time; the viewer connects as its users do.
        live_cases = {
            "live": ([args.bin, "run", "--arena", arena, "--controller", "spark", "--ticks", "100000",
                      "--seed", "1", "--live", "127.0.0.1:0", "--speed", "5"], (6, 20, 20)),
            # The heavy case: an experiment's seeds on every core, streamed as fast as it runs;
            # it waits for the viewer's subscriptions (the layout's 9 topics) before its first
            # tick, so that the screenshots fall inside the run.
            # Seed 1 (the one streamed) learns 5000 targets in about 2 s on 2 idle cores,
            # too short for three screenshots: 20000 targets keep it learning about 8 s.
            "live-experiment": ([args.bin, "experiment", "spark", "--seeds", "4", "--max-targets",
                                 "20000", "--live", "127.0.0.1:0", "--live-wait", "9"], (2, 2, 2)),
        }
        for label, (command, waits) in live_cases.items():
            if label not in only:
                continue
            try:
                check_live(browser, base, layout, args.out, label, command, waits,
                           viewer_first=label == "live-experiment")
            except (Failure, PlaywrightError) as e:
                print(f"  FAIL {e}")
                failures.append(str(e))
        browser.close()
    server.shutdown()
    if failures:
        print(f"viewer-check: {len(failures)} failure(s)")
        sys.exit(1)
    print(f"viewer-check: all passed; screenshots in {args.out}")


if __name__ == "__main__":
    main()
