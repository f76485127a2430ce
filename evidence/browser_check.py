#!/usr/bin/python3
"""Opens HTML pages in a real browser (Debian's headless Chromium, chromium-headless-shell) and checks
what a reader would see (issue 16 item 5): every <img> (PNG or SVG) loaded with a non-zero size, every
inline <svg> laid out with a non-zero size, no console error, no uncaught exception, no failed
resource load; with --verdict, the element #verdict of the first page says PASS or FAIL as expected.
Talks to the browser over its DevTools protocol on a pipe (--remote-debugging-pipe: fd 3 in, fd 4 out,
NUL-terminated JSON), so it needs no port and no module beyond the standard library.
Writes a JSON report with --out. Exit 0 when every page passes, 1 when one fails, 2 on bad use.

Usage: browser_check.py PAGE.html [PAGE.html ...] [--verdict pass|fail] [--out FILE]
"""
import argparse
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time

BROWSERS = ("chromium-headless-shell", "chromium")
PROBE = """JSON.stringify({
  images: Array.from(document.images).map(i => ({src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0})),
  svgs: Array.from(document.querySelectorAll('svg')).filter(s => !s.parentElement.closest('svg'))
        .map((s, k) => { const r = s.getBoundingClientRect(); const d = s.closest('details');
                         if (d) d.open = true; const q = s.getBoundingClientRect();
                         return {index: k, ok: q.width > 0 && q.height > 0}; }),
  verdict: (document.getElementById('verdict') || {}).textContent || null,
  title: document.title})"""


class Browser:
    def __init__(self, exe):
        self.profile = tempfile.mkdtemp(prefix="emb-browser-")
        cmd_r, self.cmd_w = os.pipe()
        self.res_r, res_w = os.pipe()

        def child():  # via fresh copies: a pipe end that already is fd 3 would keep its close-on-exec
            a, b = os.dup(cmd_r), os.dup(res_w)
            os.dup2(a, 3)
            os.dup2(b, 4)
        args = [exe, "--headless", "--remote-debugging-pipe", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", f"--user-data-dir={self.profile}", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # root (CI): Chromium refuses its sandbox
        self.proc = subprocess.Popen(args, preexec_fn=child, close_fds=False, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        os.close(cmd_r)
        os.close(res_w)
        self.buf, self.next_id, self.events = b"", 0, []

    def _read(self, deadline):
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.res_r], [], [], left)[0]:
                raise TimeoutError("the browser did not answer in time")
            chunk = os.read(self.res_r, 1 << 16)
            if not chunk:
                raise RuntimeError("the browser closed its pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=None, timeout_s=30.0):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.cmd_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            m = self._read(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error'].get('message')}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method, session, timeout_s=60.0):
        deadline = time.monotonic() + timeout_s
        while True:
            for k, m in enumerate(self.events):
                if m.get("method") == method and m.get("sessionId") == session:
                    del self.events[k]
                    return m
            self.events.append(self._read(deadline))

    def close(self):
        try:
            self.call("Browser.close", timeout_s=5.0)
        except (TimeoutError, RuntimeError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def check_page(b, path):
    url = "file://" + os.path.abspath(path)
    target = b.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = b.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log", "Network"):
        b.call(f"{domain}.enable", session=session)
    b.events.clear()
    b.call("Page.navigate", {"url": url}, session=session)
    b.wait_event("Page.loadEventFired", session)
    time.sleep(0.3)  # late console messages
    probe = json.loads(b.call("Runtime.evaluate", {"expression": PROBE, "returnByValue": True},
                              session=session)["result"]["value"])
    problems = []
    urls = {m["params"]["requestId"]: m["params"]["request"]["url"] for m in b.events
            if m.get("method") == "Network.requestWillBeSent" and m.get("sessionId") == session}
    for m in b.events:
        p, meth = m.get("params", {}), m.get("method")
        if m.get("sessionId") != session:
            continue
        if meth == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            problems.append("console error: " + " ".join(str(a.get("value", a.get("description", "")))
                                                         for a in p.get("args", []))[:300])
        elif meth == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            problems.append("uncaught exception: " + str((d.get("exception") or {}).get("description")
                                                         or d.get("text"))[:300])
        elif meth == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            problems.append(f"browser error: {p['entry'].get('text')} {p['entry'].get('url', '')}"[:300])
        elif meth == "Network.loadingFailed":
            problems.append(f"resource failed: {p.get('errorText')} {urls.get(p.get('requestId'), '')}")
    problems += [f"image did not load: {i['src']}" for i in probe["images"] if not i["ok"]]
    problems += [f"inline svg #{s['index']} has no size" for s in probe["svgs"] if not s["ok"]]
    b.call("Target.closeTarget", {"targetId": target})
    b.events.clear()
    return {"page": path, "title": probe["title"], "images": len(probe["images"]), "svgs": len(probe["svgs"]),
            "verdict": (probe["verdict"] or "").strip()[:200] or None, "problems": problems}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pages", nargs="+")
    ap.add_argument("--verdict", choices=("pass", "fail"), help="what the first page's #verdict must say")
    ap.add_argument("--out")
    a = ap.parse_args()
    exe = next((shutil.which(x) for x in BROWSERS if shutil.which(x)), None)
    if exe is None:
        print("browser_check: no chromium-headless-shell or chromium on PATH (ci/deps installs it)", file=sys.stderr)
        return 2
    for p in a.pages:
        if not os.path.isfile(p):
            print(f"browser_check: no such page: {p}", file=sys.stderr)
            return 2
    b = Browser(exe)
    try:
        results = [check_page(b, p) for p in a.pages]
    except (TimeoutError, RuntimeError, OSError, ValueError, KeyError) as e:
        print(f"browser_check: the browser failed: {e}", file=sys.stderr)
        return 1
    finally:
        b.close()
    if a.verdict:
        v = results[0]["verdict"] or ""
        if not v.upper().startswith(a.verdict.upper()):
            results[0]["problems"].append(f"the summary shows {v[:60]!r}, the gate's verdict is {a.verdict.upper()}")
    ok = all(not r["problems"] for r in results)
    for r in results:
        print(f"browser_check: {r['page']}: {r['images']} images, {r['svgs']} inline svg, verdict "
              f"{r['verdict'][:40] if r['verdict'] else '-'}: {'ok' if not r['problems'] else 'FAILED'}")
        for p in r["problems"]:
            print(f"browser_check:   {p}")
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"browser": exe, "ok": ok, "pages": results}, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
