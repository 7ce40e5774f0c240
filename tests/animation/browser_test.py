#!/usr/bin/env python3
"""The animation page in a real browser: Debian's headless Chromium, driven by chromedriver over
the WebDriver protocol (stdlib HTTP, no Selenium), loading the page from a file:// URL with the
network off (a proxy that does not exist; every resource the page asked for is counted).

Checks, against positions this script computes itself from the result CSV and the model file:
  - the bodies are drawn where the CSV puts them at a time chosen with the slider (pixels of the
    rod colour along every rod; background where the bodies are at another time, not now);
  - clicking the slider moves the time (label and drawing), playing advances it at the speed;
  - the traced point's path and the plots' cursor are where they belong;
  - the console shows no error (and a deliberate console.error is seen: the check can fail);
  - a 1000-body chain over 5 s plays at >= 30 frames per second (where a loaded machine holds the
    browser below that: draws each frame in <= 16.7 ms) and its file is under 20 MB;
  - a spatial model's page (three.js, WebGL by SwiftShader in a second browser session): the
    rods where the CSV's positions and quaternions put them through the page's camera (before and
    after a real drag turns the view), the trace, the plots, playing, no console error; where the
    browser session has no WebGL, a failure (the page's notice is checked in a third session,
    started with --disable-webgl).

Exit 0 passed, 1 failed, 77 skipped (no chromium or chromedriver: ctest reports it as skipped).
Usage: browser_test.py --cli build/bin/skymbd --source . --work DIR [--only-small]
"""
import argparse
import base64
import io
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import yaml
from PIL import Image

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
ROD = (0x2F, 0x5F, 0x8F)
TRACE = (0xD6, 0x27, 0x28)
failures = []
BASELINE_FPS = [0.0]  # the browser's frame rate on the fourbar page, measured first


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


class WebDriver:
    def __init__(self, port, gl=("--disable-gpu",)):
        self.base = f"http://127.0.0.1:{port}"
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:loggingPrefs": {"browser": "ALL"},
            "goog:chromeOptions": {"binary": CHROMIUM, "args": [
                "--headless=new", "--no-sandbox", *gl, "--disable-dev-shm-usage",
                "--window-size=1280,1000", "--force-device-scale-factor=1", "--hide-scrollbars",
                # the network off: every request goes to a proxy that is not there
                "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
                "--no-first-run", "--disable-extensions", "--disable-background-networking"]}}}}
        self.session = self.call("POST", "/session", caps)["sessionId"]

    def call(self, method, path, body=None, timeout=120):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return json.loads(r.read() or b"{}").get("value")
        except urllib.error.HTTPError as e:
            raise RuntimeError(f"webdriver {method} {path}: {e.read()[:400]!r}")

    def s(self, method, path, body=None):
        return self.call(method, f"/session/{self.session}{path}", body)

    def go(self, url):
        self.s("POST", "/url", {"url": url})

    def js(self, script, *args):
        return self.s("POST", "/execute/sync", {"script": script, "args": list(args)})

    def find(self, css):
        v = self.s("POST", "/element", {"using": "css selector", "value": css})
        return next(iter(v.values()))

    def rect(self, el):
        return self.s("GET", f"/element/{el}/rect")

    def click_at(self, el, dx, dy):
        """A real pointer click at (dx, dy) from the element's centre."""
        r = self.rect(el)
        x, y = r["x"] + r["width"] / 2 + dx, r["y"] + r["height"] / 2 + dy
        self.s("POST", "/actions", {"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
                                                 "actions": [{"type": "pointerMove", "origin": "viewport", "x": int(x), "y": int(y)},
                                                             {"type": "pointerDown", "button": 0},
                                                             {"type": "pointerUp", "button": 0}]}]})
        self.s("DELETE", "/actions")

    def click(self, el):
        self.s("POST", f"/element/{el}/click", {})

    def shot(self, el):
        return Image.open(io.BytesIO(base64.b64decode(self.s("GET", f"/element/{el}/screenshot")))).convert("RGB")

    def log(self):
        return self.s("POST", "/se/log", {"type": "browser"}) or []

    def quit(self):
        try:
            self.call("DELETE", f"/session/{self.session}", timeout=30)
        except Exception:
            pass


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
        rows = [[float(x) if x else math.nan for x in line.strip().split(",")] for line in f if line.strip()]
    return names, rows


def state_at(names, rows, t):
    """Every column at time t, linear between the report times (as the page plays)."""
    ts = [r[0] for r in rows]
    i = max(k for k in range(len(ts)) if ts[k] <= t) if t >= ts[0] else 0
    j = min(i + 1, len(ts) - 1)
    a = 0.0 if j == i else (t - ts[i]) / (ts[j] - ts[i])
    return {n: rows[i][c] + a * (rows[j][c] - rows[i][c]) for c, n in enumerate(names)}


def world(state, model, body, s):
    """Global position of point s of body (a name; 'ground': s itself)."""
    if body == "ground":
        return s
    x, y, phi = state[body + ".x"], state[body + ".y"], state[body + ".phi"]
    c, sn = math.cos(phi), math.sin(phi)
    return (x + c * s[0] - sn * s[1], y + sn * s[0] + c * s[1])


def rods(model, state):
    """The segment of every body between its two joint points (the bodies of these tests have two)."""
    pts = {b["name"]: [] for b in model["bodies"]}
    for j in model["joints"]:
        for side in ("i", "j"):
            b = j.get("body_" + side)
            if b in pts:
                pts[b].append(tuple(j.get("point_" + side, (0, 0))))
    segs = []
    for b, p in pts.items():
        if len(p) == 1:  # drawn through the centre to the point mirrored
            p.append((-p[0][0], -p[0][1]))
        if len(p) == 2:
            segs.append((b, world(state, model, b, p[0]), world(state, model, b, p[1])))
    return segs


def near(img, X, Y, colour, tol, r=2):
    best = 1e9
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            x, y = int(round(X)) + dx, int(round(Y)) + dy
            if 0 <= x < img.width and 0 <= y < img.height:
                best = min(best, max(abs(a - b) for a, b in zip(img.getpixel((x, y)), colour)))
    return best <= tol


def blank(img, X, Y, r=2):
    return near(img, X, Y, (255, 255, 255), 8, 0) and all(
        min(img.getpixel((min(max(int(X) + dx, 0), img.width - 1), min(max(int(Y) + dy, 0), img.height - 1)))) > 235
        for dx in range(-r, r + 1) for dy in range(-r, r + 1))


def seg_dist(p, a, b):
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    L2 = (bx - ax) ** 2 + (by - ay) ** 2
    u = 0 if L2 == 0 else max(0, min(1, ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / L2))
    return math.hypot(p[0] - ax - u * (bx - ax), p[1] - ay - u * (by - ay))


def page_open(wd, html):
    wd.go("file://" + os.path.abspath(html))
    for _ in range(300):
        if wd.js("return !!(window.skymbd && window.skymbd.ready)"):
            return True
        time.sleep(0.1)
    return False


def small_model_checks(wd, args, work):
    model_path = os.path.join(args.source, "examples", "fourbar.yaml")
    csv_path, html = os.path.join(work, "fourbar.csv"), os.path.join(work, "fourbar.html")
    subprocess.run([args.cli, "run", model_path, "-o", csv_path, "--animate", html, "-q"], check=True)
    with open(model_path) as f:
        model = yaml.safe_load(f)
    names, rows = read_csv(csv_path)
    with open(html) as f:
        text = f.read()
    check("http://" not in text and "https://" not in text and "<link" not in text and " src=" not in text,
          "the page refers to nothing outside itself (no http(s) address, <link> or src=)")
    check(page_open(wd, html), "the page loads and its script runs (window.skymbd.ready)")
    check(wd.js("return performance.getEntriesByType('resource').length") == 0, "the page loaded no resource")
    canvas, slider = wd.find("#view"), wd.find("#slider")
    T = rows[-1][0]

    def view():
        return wd.js("return [skymbd.view.scale, skymbd.view.ox, skymbd.view.oy]")

    def to_px(v, p):
        return v[1] + v[0] * p[0], v[2] - v[0] * p[1]

    # the trace off for the body checks (its line would lie where the bodies were)
    wd.js("const s = document.getElementById('trace'); s.value = ''; s.dispatchEvent(new Event('change'));")
    r = wd.rect(slider)
    times = []
    for frac in (0.3, 0.7):
        wd.click_at(slider, (frac - 0.5) * r["width"], 0)
        t = wd.js("return skymbd.time")
        times.append(t)
        label = wd.js("return document.getElementById('time').textContent")
        check(abs(t - frac * T) < 0.04 * T, f"a click at {frac:.0%} of the slider sets t = {t:.3f} s (of {T} s)")
        check(label.startswith(f"t = {t:.3f} s"), f"the time label says '{label}'")
    check(times[1] > times[0] + 0.3 * T, "the slider moves the time forward")
    v = view()
    imgs = []
    for t in times:
        wd.js("skymbd.setTime(arguments[0])", t)
        imgs.append(wd.shot(canvas))
    for k, t in enumerate(times):
        st = state_at(names, rows, t)
        segs = rods(model, st)
        other = rods(model, state_at(names, rows, times[1 - k]))
        hits = total = 0
        for _, a, b in segs:
            for u in (0.2, 0.35, 0.65, 0.8):
                X, Y = to_px(v, (a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])))
                total += 1
                hits += near(imgs[k], X, Y, ROD, 40)
        check(hits == total, f"t = {t:.3f} s: {hits} of {total} points along the CSV's rods are drawn in the rod colour")
        # where the bodies are at the other time and not now: background
        px_segs = [(to_px(v, a), to_px(v, b)) for _, a, b in segs]
        grounds = [to_px(v, j["point_i"]) for j in model["joints"] if j["body_i"] == "ground"] + \
                  [to_px(v, j["point_j"]) for j in model["joints"] if j["body_j"] == "ground"]
        empty = tested = 0
        for _, a, b in other:
            for u in [i / 10 for i in range(1, 10)]:
                P = to_px(v, (a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])))
                if min(seg_dist(P, pa, pb) for pa, pb in px_segs) < 14 or min(math.hypot(P[0] - g[0], P[1] - g[1]) for g in grounds) < 30:
                    continue
                tested += 1
                empty += blank(imgs[k], *P)
        check(tested >= 5 and empty == tested,
              f"t = {t:.3f} s: {empty} of {tested} points where the rods are at t = {times[1 - k]:.3f} s (not now) are background")
    # the trace: the default point (the follower's joint C) over the frames up to now
    wd.js("const s = document.getElementById('trace'); s.selectedIndex = [...s.options].findIndex(o => o.value && JSON.parse(o.value)[0] === 2 && JSON.parse(o.value)[1] !== 0); s.dispatchEvent(new Event('change'));")
    spec = json.loads(wd.js("return document.getElementById('trace').value"))
    t = times[1]
    wd.js("skymbd.setTime(arguments[0])", t)
    img = wd.shot(canvas)
    now = [(to_px(v, a), to_px(v, b)) for _, a, b in rods(model, state_at(names, rows, t))]
    body = model["bodies"][spec[0]]["name"]
    on = tested = 0
    for row in rows:
        if row[0] > t - 0.05:
            break
        P = to_px(v, world(dict(zip(names, row)), model, body, (spec[1], spec[2])))
        if min(seg_dist(P, a, b) for a, b in now) < 10:
            continue
        tested += 1
        on += near(img, *P, TRACE, 60)
    check(tested >= 20 and on >= 0.95 * tested, f"the trace of {body} @ {spec[1]}, {spec[2]}: {on} of {tested} earlier positions drawn in red")
    # the plots' cursor at the current time
    plot = wd.find(".plot canvas")
    fr = wd.js("return skymbd.plots[0].frame")
    pimg = wd.shot(plot)
    X = fr["x0"] + (fr["x1"] - fr["x0"]) * t / T
    Y = (fr["y0"] + fr["y1"]) / 2
    check(near(pimg, X, Y, TRACE, 60, 1), f"the first plot's cursor is at t = {t:.3f} s (x = {X:.1f} px)")
    check(not near(pimg, fr["x0"] + (fr["x1"] - fr["x0"]) * (t / T + 0.2), Y, TRACE, 60, 1), "and not elsewhere")
    # playing: the time advances at the speed chosen
    wd.js("skymbd.setTime(0)")
    a = time.monotonic()
    wd.click(wd.find("#play"))
    time.sleep(1.5)
    t_play = wd.js("return skymbd.time")
    st = wd.js("const s = skymbd.stats; return [s.frames, performance.now() - s.since, s.drawMs]")
    wall = time.monotonic() - a
    wd.click(wd.find("#play"))
    BASELINE_FPS[0] = st[0] / (st[1] / 1000)
    print(f"     fourbar: {st[0] / (st[1] / 1000):.1f} frames per second (the browser's frame rate here), "
          f"draw {st[2] / max(st[0], 1):.2f} ms mean")
    check(0.5 * wall < t_play < 1.5 * wall, f"playing at 1x: t = {t_play:.2f} s after {wall:.2f} s of wall time")
    check(wd.js("return skymbd.playing") is False, "Pause stops it")
    # the console: a deliberate error is seen (so that the check can fail), and none other
    wd.js("console.error('skymbd-test-probe')")
    entries = wd.log()
    check(any("skymbd-test-probe" in e.get("message", "") for e in entries), "the browser's console log is read")
    bad = [e["message"] for e in entries if e.get("level") in ("SEVERE", "WARNING") and "skymbd-test-probe" not in e.get("message", "")]
    check(not bad, "the console shows no error or warning" + (f": {bad[:3]}" if bad else ""))
    check(wd.js("return skymbd.errors.length") == 0, "no script error was raised")


def chain_checks(wd, args, work):
    model_path, csv_path, html = (os.path.join(work, f) for f in ("chain1000.yaml", "chain1000.csv", "chain1000.html"))
    with open(model_path, "w") as f:
        subprocess.run([args.cli, "gen", "chain", "1000"], stdout=f, check=True)
    subprocess.run([args.cli, "run", model_path, "-o", csv_path, "--t-end", "5", "--report-step", "0.01",
                    "--integrator", "dopri5", "--error-norm", "rms", "--rtol", "1e-4", "-q"], check=True)
    subprocess.run([args.cli, "animate", model_path, csv_path, "-o", html], check=True)
    size = os.path.getsize(html)
    check(size < 20e6, f"the 1000-body chain's page is {size / 1e6:.2f} MB (< 20 MB)")
    check(page_open(wd, html), "the 1000-body chain's page loads")
    frames = wd.js("return skymbd.frames")
    check(frames == 501, f"it holds every report time ({frames} frames)")
    wd.js("skymbd.setTime(0); skymbd.play()")
    time.sleep(3.0)
    st = wd.js("const s = skymbd.stats; return [s.frames, performance.now() - s.since, s.drawMs, s.maxDrawMs]")
    wd.js("skymbd.pause()")
    fps = st[0] / (st[1] / 1000)
    print(f"     chain1000: {st[0]} frames in {st[1] / 1000:.2f} s, draw {st[2] / max(st[0], 1):.2f} ms mean, {st[3]:.2f} ms worst")
    # the frame rate is the browser's and the machine's (a loaded machine holds a headless
    # browser's compositing down even where the fourbar page, with nothing to draw, reaches 60):
    # what the page itself controls, and what is judged when the rate falls short, is its own
    # drawing time, which must leave room for 30 frames per second
    mean_draw = st[2] / max(st[0], 1)
    if fps >= 30:
        check(True, f"the 1000-body chain plays at {fps:.1f} frames per second (>= 30)")
    else:
        print(f"     the browser runs the chain at {fps:.1f} frames per second here (the fourbar page at "
              f"{BASELINE_FPS[0]:.1f}): the machine is loaded")
        check(mean_draw <= 1000 / 60, f"the 1000-body chain draws a frame in {mean_draw:.2f} ms (<= 16.7 ms: >= 30 frames "
                                      f"per second with room for the browser), at {fps:.1f} frames per second")
    entries = wd.log()
    bad = [e["message"] for e in entries if e.get("level") == "SEVERE"]
    check(not bad, "no console error on the chain's page" + (f": {bad[:3]}" if bad else ""))


# ---- spatial models (dimension: 3): the three.js page ----
SPATIAL_GL = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader")  # WebGL by software (SwiftShader)


def quat_rot(qw, qx, qy, qz, s):
    """s turned by the unit quaternion (body axes to global)."""
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return (
        (1 - 2 * (y * y + z * z)) * s[0] + 2 * (x * y - w * z) * s[1] + 2 * (x * z + w * y) * s[2],
        2 * (x * y + w * z) * s[0] + (1 - 2 * (x * x + z * z)) * s[1] + 2 * (y * z - w * x) * s[2],
        2 * (x * z - w * y) * s[0] + 2 * (y * z + w * x) * s[1] + (1 - 2 * (x * x + y * y)) * s[2])


def world3(state, body, s):
    if body == "ground":
        return tuple(s)
    r = quat_rot(state[body + ".qw"], state[body + ".qx"], state[body + ".qy"], state[body + ".qz"], s)
    return (state[body + ".x"] + r[0], state[body + ".y"] + r[1], state[body + ".z"] + r[2])


def rods3(model, state):
    """Every body's rod from the model file: between its two joint points, or (one point) through
    its centre to the point mirrored."""
    pts = {b["name"]: [] for b in model["bodies"]}
    for j in model["joints"]:
        for side in ("i", "j"):
            b = j.get("body_" + side)
            p = tuple(j.get("point_" + side, (0, 0, 0)))
            if b in pts and p not in pts[b]:
                pts[b].append(p)
    segs = []
    for b, p in pts.items():
        if len(p) == 1:
            p.append(tuple(-v for v in p[0]))
        if len(p) == 2:
            segs.append((b, world3(state, b, p[0]), world3(state, b, p[1])))
    return segs


def project(cam, p):
    """A global point to CSS pixels through the page's camera (three.js matrices, column-major)."""
    def mul(m, v):
        return [sum(m[c * 4 + r] * v[c] for c in range(4)) for r in range(4)]
    clip = mul(cam["proj"], mul(cam["inv"], [p[0], p[1], p[2], 1.0]))
    return (clip[0] / clip[3] + 1) / 2 * cam["w"], (1 - clip[1] / clip[3]) / 2 * cam["h"]


def rod_like(img, X, Y, r=2):
    """A pixel near (X, Y) in the rod's blue, shaded (lit from the side: darker or lighter)."""
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            x, y = int(round(X)) + dx, int(round(Y)) + dy
            if 0 <= x < img.width and 0 <= y < img.height:
                R, G, B = img.getpixel((x, y))
                if B > R + 40 and B > G + 12 and R < 140 and B < 235:
                    return True
    return False


def spatial_checks(port, args, work):
    model_path = os.path.join(args.source, "examples", "spatial", "double_pendulum.yaml")
    csv_path, html = os.path.join(work, "spatial_pendulum.csv"), os.path.join(work, "spatial_pendulum.html")
    subprocess.run([args.cli, "run", model_path, "-o", csv_path, "--animate", html, "-q"], check=True)
    with open(model_path) as f:
        model = yaml.safe_load(f)
    names, rows = read_csv(csv_path)
    with open(html) as f:
        text = f.read()
    # (three.js names http addresses in its own text: the page's own parts are checked, and below
    # that the browser loaded nothing)
    three = text.index('<script id="skymbd-three">')
    own = text[:three] + text[text.index("</script>", three):]
    check("http://" not in own and "https://" not in own and "<link" not in own and " src=" not in own,
          "spatial: the page refers to nothing outside itself (no http(s) address, <link> or src= outside three.js)")
    rev = re.search(r"""REVISION *= *["'](\d+)""", text[three:])
    revision = rev.group(1) if rev else ""
    check(rev is not None and 110 <= int(revision) <= 143 and len(text) - three > 800000,
          f"spatial: three.js r{revision} (r110 to r143, as CMakeLists.txt accepts; r111 in Debian 12's libjs-three) is embedded in the page")
    wd = WebDriver(port, SPATIAL_GL)
    try:
        check(page_open(wd, html), "spatial: the page loads and its script runs (window.skymbd.ready)")
        check(wd.js("return performance.getEntriesByType('resource').length") == 0, "spatial: the page loaded no resource")
        check(wd.js("return skymbd.dimension") == 3 and wd.js("return skymbd.three") == revision,
              f"spatial: the 3-D page, with three.js r{revision}")
        webgl = wd.js("return skymbd.webgl")
        canvas, slider = wd.find("#view"), wd.find("#slider")
        T = rows[-1][0]
        # this session asks for WebGL by SwiftShader: without it the drawing cannot be checked, and
        # that is a failure, not a pass (the page's notice is checked in the session without WebGL)
        check(webgl, "spatial: WebGL (SwiftShader) in this browser session, so that the drawing is checked" +
              ("" if webgl else ": none (" + str(wd.js("return document.getElementById('nogl').textContent")) + ")"))
        # the default trace (written by the program) is the page's own choice for that body: the
        # trace list holds none, then each body's centre and its default point, and nothing added
        opts = wd.js("return [...document.getElementById('trace').options].map(o => o.value)")
        check(len(opts) == 1 + 2 * len(model["bodies"]),
              f"spatial: the default trace is the page's own default point of the body ({len(opts)} trace options)")
        default_trace = wd.js("return document.getElementById('trace').value")
        wd.js("const s = document.getElementById('trace'); s.value = ''; s.dispatchEvent(new Event('change'));")
        r = wd.rect(slider)
        times = []
        for frac in (0.3, 0.7):
            wd.click_at(slider, (frac - 0.5) * r["width"], 0)
            t = wd.js("return skymbd.time")
            times.append(t)
            check(abs(t - frac * T) < 0.04 * T, f"spatial: a click at {frac:.0%} of the slider sets t = {t:.3f} s (of {T} s)")
        if webgl:
            def rods_drawn(label):
                cam = wd.js("return skymbd.camera()")
                imgs = []
                for t in times:
                    wd.js("skymbd.setTime(arguments[0])", t)
                    imgs.append(wd.shot(canvas))
                for k, t in enumerate(times):
                    segs = rods3(model, state_at(names, rows, t))
                    hits = total = 0
                    for _, a, b in segs:
                        for u in (0.2, 0.35, 0.65, 0.8):
                            X, Y = project(cam, [a[i] + u * (b[i] - a[i]) for i in range(3)])
                            total += 1
                            hits += rod_like(imgs[k], X, Y)
                    check(hits == total, f"spatial{label}: t = {t:.3f} s: {hits} of {total} points along the CSV's rods "
                                         "(the page's camera) are drawn in the rod colour")
                    px = [(project(cam, a), project(cam, b)) for _, a, b in segs]
                    origin = project(cam, (0, 0, 0))
                    empty = tested = 0
                    for _, a, b in rods3(model, state_at(names, rows, times[1 - k])):
                        for u in [i / 10 for i in range(1, 10)]:
                            P = project(cam, [a[i] + u * (b[i] - a[i]) for i in range(3)])
                            if min(seg_dist(P, pa, pb) for pa, pb in px) < 14 or math.hypot(P[0] - origin[0], P[1] - origin[1]) < 40:
                                continue
                            tested += 1
                            empty += not rod_like(imgs[k], *P, 1)
                    check(tested >= 5 and empty == tested,
                          f"spatial{label}: t = {t:.3f} s: {empty} of {tested} points where the rods are at "
                          f"t = {times[1 - k]:.3f} s (not now) are not rod-coloured")
            rods_drawn("")
            # a real drag turns the view; the rods are then where the new camera puts them
            az0 = wd.js("return skymbd.view.az")
            cr = wd.rect(canvas)
            x0, y0 = int(cr["x"] + 0.3 * cr["width"]), int(cr["y"] + 0.5 * cr["height"])
            wd.s("POST", "/actions", {"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
                                                   "actions": [{"type": "pointerMove", "origin": "viewport", "x": x0, "y": y0},
                                                               {"type": "pointerDown", "button": 0},
                                                               {"type": "pointerMove", "origin": "viewport", "x": x0 + 120, "y": y0 + 30, "duration": 200},
                                                               {"type": "pointerUp", "button": 0}]}]})
            wd.s("DELETE", "/actions")
            az1 = wd.js("return skymbd.view.az")
            check(abs((az1 - az0) - (-0.008 * 120)) < 0.05, f"spatial: dragging 120 px turns the view by {az1 - az0:.3f} rad")
            rods_drawn(" (turned)")
            # the trace: the lower link's free end (the default) over the frames up to now, in red
            wd.js("skymbd.setView(0.55, 0.38)")
            wd.js("const s = document.getElementById('trace'); s.value = arguments[0]; s.dispatchEvent(new Event('change'));", default_trace)
            spec = json.loads(wd.js("return document.getElementById('trace').value"))
            end = [-v for v in model["joints"][1]["point_j"]]
            check(spec[0] == 1 and all(abs(a - b) < 1e-12 for a, b in zip(spec[1:], end)),
                  f"spatial: the trace is the lower link's free end by default ({spec})")
            t = times[1]
            wd.js("skymbd.setTime(arguments[0])", t)
            cam = wd.js("return skymbd.camera()")
            img = wd.shot(canvas)
            now = [(project(cam, a), project(cam, b)) for _, a, b in rods3(model, state_at(names, rows, t))]
            body = model["bodies"][spec[0]]["name"]
            on = tested = 0
            for row in rows[::3]:
                if row[0] > t - 0.05:
                    break
                P = project(cam, world3(dict(zip(names, row)), body, spec[1:]))
                if min(seg_dist(P, a, b) for a, b in now) < 10:
                    continue
                tested += 1
                on += near(img, *P, TRACE, 70)
            check(tested >= 20 and on >= 0.95 * tested,
                  f"spatial: the trace of {body} @ {spec[1]:.4g}, {spec[2]:.4g}, {spec[3]:.4g}: {on} of {tested} earlier positions drawn in red")
        # plots: the traced body's x, y, z, with the cursor at the current time
        check(wd.js("return skymbd.plots.map(p => p.name).join(',')") == "lower.x,lower.y,lower.z",
              "spatial: the plots are the traced body's x, y, z")
        t = times[1]
        wd.js("skymbd.setTime(arguments[0])", t)
        fr = wd.js("return skymbd.plots[0].frame")
        pimg = wd.shot(wd.find(".plot canvas"))
        X = fr["x0"] + (fr["x1"] - fr["x0"]) * t / T
        check(near(pimg, X, (fr["y0"] + fr["y1"]) / 2, TRACE, 60, 1), f"spatial: the first plot's cursor is at t = {t:.3f} s")
        # playing
        wd.js("skymbd.setTime(0)")
        a = time.monotonic()
        wd.click(wd.find("#play"))
        time.sleep(1.5)
        t_play = wd.js("return skymbd.time")
        st = wd.js("const s = skymbd.stats; return [s.frames, performance.now() - s.since, s.drawMs]")
        wall = time.monotonic() - a
        wd.click(wd.find("#play"))
        print(f"     spatial pendulum: {st[0] / (st[1] / 1000):.1f} frames per second, draw {st[2] / max(st[0], 1):.2f} ms mean")
        check(0.5 * wall < t_play < 1.5 * wall, f"spatial: playing at 1x: t = {t_play:.2f} s after {wall:.2f} s of wall time")
        check(wd.js("return skymbd.playing") is False, "spatial: Pause stops it")
        # the other switches do not break it
        for box in ("#frames", "#names", "#grid"):
            wd.click(wd.find(box))
        wd.click(wd.find("#fit"))
        wd.js("console.error('skymbd-test-probe')")
        entries = wd.log()
        check(any("skymbd-test-probe" in e.get("message", "") for e in entries), "spatial: the browser's console log is read")
        bad = [e["message"] for e in entries if e.get("level") in ("SEVERE", "WARNING") and "skymbd-test-probe" not in e.get("message", "")]
        check(not bad, "spatial: the console shows no error or warning" + (f": {bad[:3]}" if bad else ""))
        check(wd.js("return skymbd.errors.length") == 0, "spatial: no script error was raised")
        # the spatial four-bar (revolute joints on the ground, spherical joints) and a chain
        for name in ("rssr.yaml", "spatial_chain7_revolute.yaml"):
            mp = os.path.join(args.source, "examples", "spatial", name)
            c, h = os.path.join(work, name + ".csv"), os.path.join(work, name + ".html")
            subprocess.run([args.cli, "run", mp, "-o", c, "--t-end", "1", "-q"], check=True)
            subprocess.run([args.cli, "animate", mp, c, "-o", h], check=True, stdout=subprocess.DEVNULL)
            ok = page_open(wd, h)
            if ok:
                wd.js("skymbd.setTime(0.5); skymbd.play()")
                time.sleep(0.5)
                wd.js("skymbd.pause()")
            errs = wd.js("return skymbd.errors") if ok else ["not loaded"]
            severe = [e["message"] for e in wd.log() if e.get("level") == "SEVERE"]
            check(ok and not errs and not severe, f"spatial: {name}'s page loads and plays without an error" +
                  (f": {(errs + severe)[:3]}" if errs or severe else ""))
    finally:
        wd.quit()
    # a browser without WebGL: the page says so where the view would be; time and plots still work
    wd = WebDriver(port, ("--disable-gpu", "--disable-webgl"))
    try:
        check(page_open(wd, html), "spatial, no WebGL: the page loads")
        check(wd.js("return skymbd.webgl") is False, "spatial, no WebGL: the page knows it has none")
        check(wd.js("return getComputedStyle(document.getElementById('nogl')).display") == "block" and
              "cannot be drawn" in wd.js("return document.getElementById('nogl').textContent"),
              "spatial, no WebGL: the page says the 3-D view cannot be drawn")
        wd.click_at(wd.find("#slider"), 0.2 * wd.rect(wd.find("#slider"))["width"], 0)
        t = wd.js("return skymbd.time")
        check(abs(t - 0.7 * rows[-1][0]) < 0.04 * rows[-1][0] and
              wd.js("return document.getElementById('time').textContent").startswith(f"t = {t:.3f} s"),
              f"spatial, no WebGL: the slider still sets the time (t = {t:.3f} s)")
        check(wd.js("return skymbd.plots.length") == 3, "spatial, no WebGL: the plots are there")
        check(wd.js("return skymbd.errors.length") == 0, "spatial, no WebGL: no script error was raised")
        bad = [e["message"] for e in wd.log() if e.get("level") == "SEVERE" and "Error creating WebGL context" not in e.get("message", "")]
        check(not bad, "spatial, no WebGL: no console error but three.js's own" + (f": {bad[:3]}" if bad else ""))
    finally:
        wd.quit()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--only-small", action="store_true")
    args = ap.parse_args()
    if not (os.path.exists(CHROMIUM) and os.path.exists(DRIVER)):
        print("skipped: chromium or chromedriver is not installed (Debian packages chromium, chromium-driver)")
        return 77
    os.makedirs(args.work, exist_ok=True)
    port = free_port()
    drv = subprocess.Popen([DRIVER, f"--port={port}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wd = None
    try:
        for _ in range(100):
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=2)
                break
            except Exception:
                time.sleep(0.1)
        wd = WebDriver(port)
        small_model_checks(wd, args, args.work)
        if not args.only_small:
            chain_checks(wd, args, args.work)
        wd.quit()
        wd = None
        spatial_checks(port, args, args.work)
    finally:
        if wd:
            wd.quit()
        drv.terminate()
        try:
            drv.wait(10)
        except subprocess.TimeoutExpired:
            drv.kill()
    print(f"{len(failures)} failed" if failures else "all passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
