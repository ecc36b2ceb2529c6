"""gebt report: one self-contained HTML file, checked statically and in headless Chromium.

The browser test drives Chromium over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: JSON messages separated by NUL bytes on file descriptors 3 and
4), so it needs no websocket client and no driver: it records every console message, every
uncaught exception, every log entry and every network request while the page loads, then
measures the page's figures, trees and replay with a script and saves a screenshot.
"""

import base64
import json
import os
import pathlib
import re
import select
import shutil
import subprocess
import time

import pytest
from conftest import require_tool

ROOT = pathlib.Path(__file__).resolve().parent.parent


class Result:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def gebt(*args):
    """``gebt ARGS`` in this process (Taichi is initialised once per test session)."""
    import contextlib
    import io

    from gebt.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in args])
    return Result(code, out.getvalue(), err.getvalue())


# ---- a small real run folder (gebt run), with a replay ---------------------------------------


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, ti_cpu):
    # The world settings of tests/test_replay.py (30 agents; 2 test runs): shared kernels.
    d = tmp_path_factory.mktemp("report") / "run"
    r = gebt("run", ROOT / "configs" / "foraging.yaml", "-o", d, "--set", "evolution.steps=200", "--set",
             "test.runs=2", "--set", "test.steps=200", "--set", "agents.count=30")
    assert r.returncode == 0, r.stderr
    r = gebt("replay", d, "--bt", "handcoded", "--every", "40", "-o", d / "replay.gif")
    assert r.returncode == 0, r.stderr
    # The replay is the test phase's run 0 of the hand-coded team: the same score at the end.
    row = next(ln.split(",") for ln in (d / "test_scores.csv").read_text().splitlines()
               if ln.startswith("handcoded,") and ln.split(",")[2:4] == ["0", "200"])
    replayed = float(r.stdout.split("final score")[1].split("%")[0])
    assert replayed == pytest.approx(float(row[4]), abs=0.005) and replayed > 0
    return d


@pytest.fixture(scope="module")
def report(run_dir):
    out = run_dir / "report.html"
    r = gebt("report", run_dir, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout
    return out


def _distinct_trees(run_dir):
    """Distinct sampled trees, counted from the JSON files (independently of the report)."""
    trees = {json.dumps(json.loads(p.read_text())["tree"], sort_keys=True) for p in (run_dir / "sampled").glob("*.json")}
    return len(trees)


def test_report_is_self_contained(report, run_dir):
    text = report.read_text()
    assert text.startswith("<!DOCTYPE html>")
    # Nothing that a browser would fetch: no script, no stylesheet link, no URL but data: and #ids.
    assert "<script" not in text.lower()
    assert "<link" not in text.lower()
    assert "@import" not in text and "@font-face" not in text
    for attr, value in re.findall(r'\b(src|href|xlink:href)\s*=\s*["\']([^"\']*)', text):
        assert value.startswith(("data:", "#")), (attr, value[:80])
    for value in re.findall(r"url\(([^)]*)\)", text):
        assert value.startswith("#"), value
    assert not re.search(r"https?://", text)
    # The pieces the report must hold.
    n_trees = _distinct_trees(run_dir)
    assert n_trees >= 1
    assert len(re.findall(r"<figure class=tree ", text)) == n_trees
    assert len(re.findall(r"<figure class=fig>", text)) == 2  # test scores (Figure 4), evolution history
    assert text.count("<svg") == n_trees + 2
    assert "data:image/gif;base64," in text
    cfg_text = (run_dir / "config.yaml").read_text()
    assert "task: foraging" in cfg_text and "task: foraging" in text
    meta = json.loads((run_dir / "meta.json").read_text())
    assert f'&quot;git&quot;: &quot;{meta["git"]}&quot;' in text or meta["git"] is None
    summary = json.loads((run_dir / "summary.json").read_text())
    med = summary["final_scores"]["handcoded"]["median"]
    assert f"<td>{med:.2f}</td>" in text
    # SVG ids are unique across the page (each figure's ids are prefixed).
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))


def test_report_of_a_batch(tmp_path, run_dir):
    # A batch folder: two "points" holding run folders (copies of the real one).
    batch = tmp_path / "batch"
    for point in ("a=1", "a=2"):
        shutil.copytree(run_dir, batch / "runs" / point / "seed-0")
    (batch / "batch.json").write_text(json.dumps({"title": "tiny sweep", "points": ["a=1", "a=2"]}))
    out = tmp_path / "b.html"
    r = gebt("report", batch, "-o", out)
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert "tiny sweep" in text
    assert text.count("<section class=run>") == 2
    n = _distinct_trees(run_dir)
    assert len(re.findall(r"<figure class=tree ", text)) == 2 * n
    assert "<td class=l>a=1</td>" in text and "<td class=l>a=2</td>" in text
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))


def test_report_errors(tmp_path, run_dir):
    r = gebt("report", tmp_path / "nope", "-o", tmp_path / "x.html")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "no such results folder" in r.stderr, r.stderr
    r = gebt("report", tmp_path, "-o", tmp_path / "x.html")  # an empty folder
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "neither" in r.stderr
    r = gebt("report", run_dir, "-o", tmp_path / "x.pdf")
    assert r.returncode == 2 and ".html" in r.stderr


# ---- headless Chromium -----------------------------------------------------------------------


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class DevTools:
    """Chromium over ``--remote-debugging-pipe``: send commands, collect events."""

    def __init__(self, binary, user_data_dir):
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def fds():  # the browser reads commands on fd 3 and writes answers on fd 4
            import fcntl

            # Out of the way first: either pipe end may itself be fd 3 or 4.
            r, w = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10), fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)
            os.dup2(r, 3)
            os.dup2(w, 4)

        args = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-extensions", "--disable-dev-shm-usage", "--hide-scrollbars", "--mute-audio",
                f"--user-data-dir={user_data_dir}", "--remote-debugging-pipe", "about:blank"]
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, preexec_fn=fds, close_fds=False)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from Chromium")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium exited: {self.proc.stderr.read().decode(errors='replace')[-2000:]}")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None, timeout=30):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method, timeout=30):
        for m in self.events:
            if m.get("method") == method:
                return m
        deadline = time.monotonic() + timeout
        while True:
            m = self._read_message(deadline)
            self.events.append(m)
            if m.get("method") == method:
                return m

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._r)
        os.close(self._w)


MEASURE = r"""
(() => {
  const box = e => { const r = e.getBoundingClientRect(); return [r.width, r.height]; };
  const svgs = [...document.querySelectorAll('figure svg')];
  const imgs = [...document.querySelectorAll('img')];
  return JSON.stringify({
    figures: [...document.querySelectorAll('figure.fig svg')].map(box),
    trees: [...document.querySelectorAll('figure.tree svg')].map(box),
    tree_paths: [...document.querySelectorAll('figure.tree svg')].map(s => s.querySelectorAll('path, use').length),
    svgs: svgs.length,
    imgs: imgs.map(i => ({complete: i.complete, w: i.naturalWidth, h: i.naturalHeight, box: box(i)})),
    tables: document.querySelectorAll('table').length,
    config: (document.querySelector('pre.config') || {textContent: ''}).textContent.length,
    meta: (document.querySelector('pre.meta') || {textContent: ''}).textContent.length,
    title: document.title,
  });
})()
"""


def test_report_in_headless_chromium(report, run_dir, tmp_path):
    binary = _chromium()
    require_tool(binary is not None, "no Chromium here (Debian: apt-get install chromium; .ci/run installs it)")
    browser = DevTools(binary, tmp_path / "profile")
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.send(f"{domain}.enable", session=session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": 1200, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session=session)
        browser.send("Page.navigate", {"url": report.resolve().as_uri()}, session=session)
        browser.wait_event("Page.loadEventFired", timeout=60)
        got = json.loads(browser.send("Runtime.evaluate", {"expression": MEASURE, "returnByValue": True},
                                      session=session)["result"]["value"])
        shot = browser.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": False},
                            session=session)["data"]
        png = base64.b64decode(shot)
        out = pathlib.Path(os.environ.get("GEBT_SCREENSHOT_DIR", tmp_path)) / "report.png"
        out.write_bytes(png)
        events = list(browser.events)
    finally:
        browser.close()

    # No console errors, no uncaught exceptions, no error log entries (failed loads included).
    errors = [e for e in events if e.get("method") == "Runtime.exceptionThrown"]
    errors += [e for e in events if e.get("method") == "Runtime.consoleAPICalled"
               and e["params"].get("type") in ("error", "assert")]
    errors += [e for e in events if e.get("method") == "Log.entryAdded" and e["params"]["entry"].get("level") == "error"]
    assert not errors, errors[:3]
    # No network fetches: only the report itself (file:) and its data: URIs.
    urls = [e["params"]["request"]["url"] for e in events if e.get("method") == "Network.requestWillBeSent"]
    assert urls and all(u.startswith(("file:", "data:")) for u in urls), urls
    assert got["title"].startswith("gebt run: Foraging")
    # The figures and every distinct tree are there and drawn at a visible size.
    assert len(got["figures"]) == 2
    assert len(got["trees"]) == _distinct_trees(run_dir)
    for w, h in got["figures"] + got["trees"]:
        assert w > 100 and h > 50, (w, h)
    assert all(n > 5 for n in got["tree_paths"])  # node shapes and glyphs, not an empty frame
    # The replay decoded: a 640 x 640 GIF shown at a non-zero size.
    assert len(got["imgs"]) == 1
    img = got["imgs"][0]
    assert img["complete"] and (img["w"], img["h"]) == (640, 640) and img["box"][0] > 100
    assert got["tables"] >= 1 and got["config"] > 100 and got["meta"] > 50
    # The screenshot is a real picture of the page: a PNG of the viewport, not a blank one.
    from PIL import Image

    im = Image.open(out)
    assert im.format == "PNG" and im.size == (1200, 900)
    colours = im.convert("RGB").getcolors(maxcolors=1 << 16)
    assert colours is None or len(colours) > 20
