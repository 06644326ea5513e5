#!/usr/bin/env python3
"""Drives headless Chromium through the DevTools protocol over --remote-debugging-pipe (standard
library only: the pipe carries NUL-terminated JSON messages, we write on the browser's fd 3 and
read its fd 4). Opens URL, waits for the labelling page to be ready, types KEYS one at a time
(each a rating, so it waits for the server's confirmation before the next), and optionally saves
a screenshot. Exit status 0 on success; a message on stderr otherwise.

usage: cdp_drive.py --url URL [--keys K ...] [--then K ...] [--screenshot FILE]
                    [--width W --height H]
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, chromium, width, height):
        self.profile = tempfile.mkdtemp(prefix="terrafis-chromium-")
        to_browser_r, to_browser_w = os.pipe()
        from_browser_r, from_browser_w = os.pipe()

        def wire_fds():
            # Via fresh copies, in case a pipe end already is fd 3 or 4; dup2 makes them
            # inheritable.
            read_end, write_end = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self.process = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", "--remote-debugging-pipe",
             "--user-data-dir=" + self.profile, f"--window-size={width},{height}",
             "about:blank"],
            preexec_fn=wire_fds, close_fds=False,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.out = os.fdopen(to_browser_w, "wb", buffering=0)
        self.inp = os.fdopen(from_browser_r, "rb", buffering=0)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            if time.time() > deadline:
                raise TimeoutError("no answer from chromium")
            chunk = self.inp.read(65536)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, params=None, session=None, timeout=30):
        self.next_id += 1
        request = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            request["sessionId"] = session
        self.out.write(json.dumps(request).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            message = self._read_message(deadline)
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


def evaluate(browser, session, expression):
    result = browser.call("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                          session)
    return result.get("result", {}).get("value")


def wait_for(browser, session, expression, what, timeout=20):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if evaluate(browser, session, expression):
            return
        time.sleep(0.05)
    raise TimeoutError("timed out waiting for " + what)


def press(browser, session, key):
    if key == "Enter":
        params = {"key": "Enter", "code": "Enter", "windowsVirtualKeyCode": 13, "text": "\r"}
    elif key in ("ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown"):
        codes = {"ArrowLeft": 37, "ArrowUp": 38, "ArrowRight": 39, "ArrowDown": 40}
        params = {"key": key, "code": key, "windowsVirtualKeyCode": codes[key]}
    else:
        code = ("Digit" + key) if key.isdigit() else ("Key" + key.upper())
        params = {"key": key, "code": code, "text": key,
                  "windowsVirtualKeyCode": ord(key.upper())}
    browser.call("Input.dispatchKeyEvent", dict(params, type="keyDown"), session)
    browser.call("Input.dispatchKeyEvent", dict(params, type="keyUp"), session)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--url", required=True)
    parser.add_argument("--keys", nargs="*", default=[], help="rating keys: 0-9 or t (10)")
    parser.add_argument("--then", nargs="*", default=[],
                        help="keys pressed after the ratings, not waited on (e.g. f)")
    parser.add_argument("--screenshot")
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args()

    browser = Browser(args.chromium, args.width, args.height)
    try:
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.call("Target.attachToTarget",
                               {"targetId": target, "flatten": True})["sessionId"]
        browser.call("Page.enable", session=session)
        browser.call("Emulation.setDeviceMetricsOverride",
                     {"width": args.width, "height": args.height, "deviceScaleFactor": 1,
                      "mobile": False}, session)
        browser.call("Page.navigate", {"url": args.url}, session)
        wait_for(browser, session, "window.labelReady === true", "the page to load", timeout=60)
        for i, key in enumerate(args.keys):
            before = evaluate(browser, session, "window.labelSaved")
            press(browser, session, key)
            wait_for(browser, session, f"window.labelSaved > {before}",
                     f"the rating of key {key!r} (#{i + 1}) to be stored")
        for key in args.then:
            press(browser, session, key)
        wait_for(browser, session,
                 "document.getElementById('image').complete && "
                 "document.getElementById('image').naturalWidth > 0", "the image")
        progress = evaluate(browser, session, "document.getElementById('progress-text').textContent")
        print("progress:", progress)
        if args.screenshot:
            shot = browser.call("Page.captureScreenshot", {"format": "png"}, session)
            with open(args.screenshot, "wb") as f:
                f.write(base64.b64decode(shot["data"]))
    finally:
        browser.close()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as error:  # a message instead of a traceback
        print(f"cdp_drive: error: {error}", file=sys.stderr)
        sys.exit(1)
