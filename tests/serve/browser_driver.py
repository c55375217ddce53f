#!/usr/bin/env python3
"""Drives plm-serve's page in headless Chromium over the DevTools protocol
(Python's standard library only: a minimal WebSocket client).

  browser_driver.py CHROMIUM URL OUTDIR TRIALS [--pause-at-trial K]

As a participant would: clicks the buttons and, in each trial, two quadrants
at their centres (Input.dispatchMouseEvent). Answers at most TRIALS trials
(or until the end screen), writes OUTDIR/trial.png and OUTDIR/fixation.png
(screenshots) and prints one JSON line: {"trials": n, "clicked": [[pos1,
pos2], ...], "end": the end screen's extra text, "seconds": wall time of the
session, "pause": {...}}. With --pause-at-trial K the page loses and regains
the focus while trial K is shown (window blur and focus events), and
"pause" holds the page-clock times {"trial", "lost_ms", "gained_ms"} of the
two events.

  browser_driver.py CHROMIUM URL OUTDIR 0 --render '[{"walkers": [4 ids], "phases": [4], "shot": NAME}, ...]'

Draws the first frame of each trial (t = 0 s after onset, nothing selected)
with the page's own renderer (web/render.js) on a canvas filling the window
and saves it as OUTDIR/NAME; prints {"shots": [paths]}.

The page's viewport is W x H = 1280 x 720 CSS pixels at a device pixel
ratio of 1, as the lab's window in the test.

On failure {"error": ...} and exit 1.
"""
import argparse, base64, json, os, random, re, socket, struct, subprocess, sys, tempfile, time, urllib.request

W, H = 1280, 720


class WebSocket:
    def __init__(self, url):
        m = re.match(r"ws://([^:/]+):(\d+)(/.*)", url)
        self.s = socket.create_connection((m.group(1), int(m.group(2))), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall((f"GET {m.group(3)} HTTP/1.1\r\nHost: {m.group(1)}:{m.group(2)}\r\nUpgrade: websocket\r\n"
                        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.s.recv(1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError("websocket handshake failed: " + head.decode(errors="replace"))

    def send(self, text):
        data = text.encode()
        mask = os.urandom(4)
        n = len(data)
        header = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else
                                  bytes([0x80 | 126]) + struct.pack(">H", n) if n < 65536 else
                                  bytes([0x80 | 127]) + struct.pack(">Q", n))
        self.s.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _exact(self, n):
        buf = b""
        while len(buf) < n:
            chunk = self.s.recv(n - len(buf))
            if not chunk:
                raise RuntimeError("websocket closed")
            buf += chunk
        return buf

    def recv(self):
        message = b""
        while True:
            b0, b1 = self._exact(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._exact(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._exact(8))[0]
            payload = self._exact(n)
            if b0 & 0x0F in (0x1, 0x0):
                message += payload
                if b0 & 0x80:
                    return message.decode()


class Page:
    def __init__(self, ws_url):
        self.ws = WebSocket(ws_url)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})

    def eval(self, expr, await_promise=False):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=await_promise)
        if "exceptionDetails" in r:
            raise RuntimeError("page script failed: " + json.dumps(r["exceptionDetails"])[:400])
        return r.get("result", {}).get("value")

    def frames(self, n):
        """Waits until the page has drawn n more animation frames."""
        self.eval("new Promise((r) => { let k = %d; const f = () => (--k > 0 ? requestAnimationFrame(f) : r(0)); "
                  "requestAnimationFrame(f); })" % n, await_promise=True)

    def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", buttons=1, clickCount=1)

    def screenshot(self, path):
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"]))


STATE = """JSON.stringify({
  message: !document.getElementById('message').hidden,
  fixation: !document.getElementById('fixation').hidden,
  fixation_text: document.getElementById('fixation-text').textContent,
  stage: !document.getElementById('stage').hidden,
  button: !document.getElementById('message-button').hidden,
  text: document.getElementById('message-text').textContent,
  extra: document.getElementById('message-extra').textContent})"""


# Draws trial frames with the page's renderer on a canvas of its own over the
# page: window.plmCompare.trial is drawn at every animation frame.
RENDER = """(async () => {
  const payload = await (await fetch('/api/v1/stimuli', { cache: 'no-store' })).json();
  for (const el of document.body.children) el.hidden = true;
  const c = document.createElement('canvas');
  Object.assign(c.style, { position: 'fixed', left: '0', top: '0', width: '100vw', height: '100vh', display: 'block' });
  document.body.append(c);
  const r = PlmRender.create(c);
  r.load(payload);
  window.plmCompare = { trial: null };
  const loop = () => {
    if (window.plmCompare.trial) r.draw(window.plmCompare.trial, 0, [false, false, false, false]);
    requestAnimationFrame(loop);
  };
  loop();
  return 0;
})()"""


def launch(chromium, url, out):
    profile = tempfile.mkdtemp(prefix="plm-serve-chromium-", dir=out)
    proc = subprocess.Popen([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                             "--disable-component-update", "--no-first-run", f"--user-data-dir={profile}",
                             f"--window-size={W},{H}", "--remote-debugging-port=0", url],
                            stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "chromium.log"), "w"))
    port_file = os.path.join(profile, "DevToolsActivePort")
    deadline = time.time() + 30
    while not (os.path.exists(port_file) and open(port_file).read().strip()):
        if time.time() > deadline:
            proc.kill()
            raise RuntimeError("chromium did not open its DevTools port")
        time.sleep(0.1)
    port = open(port_file).read().split()[0]
    targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
    page = Page(next(t for t in targets if t["type"] == "page")["webSocketDebuggerUrl"])
    # Headless Chromium's window size includes room for the browser's own
    # bars: fix the page's viewport (and screen) at W x H, as the lab's window.
    page.call("Emulation.setDeviceMetricsOverride", width=W, height=H, deviceScaleFactor=1, mobile=False,
              screenWidth=W, screenHeight=H)
    return proc, page


def wait_loaded(page):
    deadline = time.time() + 30
    while not page.eval("typeof PlmRender !== 'undefined' && document.readyState === 'complete'"):
        if time.time() > deadline:
            raise RuntimeError("the page did not load its scripts")
        time.sleep(0.05)


def render(page, out, trials):
    wait_loaded(page)
    page.eval(RENDER, await_promise=True)  # one download of the stimuli for every shot
    shots = []
    for t in trials:
        page.eval("window.plmCompare.trial = %s; 0" % json.dumps({"walkers": t["walkers"], "phases": t["phases"]}))
        page.frames(3)
        page.screenshot(os.path.join(out, t["shot"]))
        shots.append(os.path.join(out, t["shot"]))
    return {"shots": shots}


# Loses and regains the focus as switching to another window does; the page's clock before and after.
PAUSE = """(() => {
  const before = performance.now();
  window.dispatchEvent(new FocusEvent('blur'));
  const between = performance.now();
  window.dispatchEvent(new FocusEvent('focus'));
  return JSON.stringify([before, between, performance.now()]);
})()"""


def session(page, out, trials, pause_at):
    wait_loaded(page)
    clicked, shots, done, pause = [], set(), 0, None
    started = time.time()
    deadline = started + 30 + 8 * trials
    answered_all = None  # when the last trial was answered
    while True:
        if time.time() > deadline:
            raise RuntimeError("timed out; page state: " + (page.eval(STATE) or ""))
        s = json.loads(page.eval(STATE) or "{}")
        if answered_all and (s.get("stage") or time.time() - answered_all > 5):
            break  # more trials than asked for: stop here
        if s.get("message") and not s.get("button") and "completion code" in s.get("extra", ""):
            break  # the end screen
        if s.get("fixation") and "fixation" not in shots:
            # A short fixation may end while the shot is taken: keep it only when the same
            # fixation screen ("N trials remaining") shows before and after, else try the next one.
            page.screenshot(os.path.join(out, "fixation-try.png"))
            after = json.loads(page.eval(STATE) or "{}")
            if after.get("fixation") and after.get("fixation_text") == s.get("fixation_text"):
                os.replace(os.path.join(out, "fixation-try.png"), os.path.join(out, "fixation.png"))
                shots.add("fixation")
        elif s.get("stage") and done < trials:
            # Clicks before the trial's first frame (its onset) do not count: wait for frames.
            page.frames(3 if "trial" in shots else 20)  # the first: let the walkers move a little
            if "trial" not in shots:
                page.screenshot(os.path.join(out, "trial.png"))
                shots.add("trial")
            if done + 1 == pause_at:
                t = json.loads(page.eval(PAUSE))
                pause = {"trial": done + 1, "lost_ms": [t[0], t[1]], "gained_ms": [t[1], t[2]]}
            a, b = random.sample(range(4), 2)
            for p in (a, b):
                page.click(W * (0.25 if p % 2 == 0 else 0.75), H * (0.25 if p < 2 else 0.75))
                time.sleep(0.1)
            clicked.append([a, b])
            done += 1
            if done == trials:
                answered_all = time.time()
            # Wait until the trial screen is gone.
            while json.loads(page.eval(STATE) or "{}").get("stage") and time.time() < deadline:
                time.sleep(0.02)
            continue
        elif s.get("message") and s.get("button"):
            r = page.eval("JSON.stringify(document.getElementById('message-button').getBoundingClientRect())")
            r = json.loads(r)
            page.click(r["x"] + r["width"] / 2, r["y"] + r["height"] / 2)
            time.sleep(0.2)
        elif s.get("message") and "need" in s.get("text", ""):
            raise RuntimeError("the page refused: " + s["text"])
        time.sleep(0.02)
    end = json.loads(page.eval(STATE) or "{}")
    return {"trials": done, "clicked": clicked, "end": end.get("extra", ""), "seconds": time.time() - started,
            "pause": pause}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("chromium")
    ap.add_argument("url")
    ap.add_argument("out")
    ap.add_argument("trials", type=int)
    ap.add_argument("--pause-at-trial", type=int, default=0)
    ap.add_argument("--render", help='trials to draw, JSON [{"walkers", "phases", "shot"}, ...]')
    a = ap.parse_args()
    proc, page = launch(a.chromium, a.url, a.out)
    try:
        if a.render:
            result = render(page, a.out, json.loads(a.render))
        else:
            result = session(page, a.out, a.trials, a.pause_at_trial)
        print(json.dumps(result))
    finally:
        proc.kill()
        proc.wait()


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # one line for the test's message
        print(json.dumps({"error": str(e)}))
        sys.exit(1)
