"""What the browser tests share: a study server serving the participant's page, and headless
Chromium (Debian's chromium and chromedriver, WebGL 2 on SwiftShader) driven by Selenium."""
import json
import os
import pathlib
import signal
import socket
import subprocess
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

EXE = os.environ.get("BALLISTIC_EXE", "ballistic")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(args, drawing=False):
    """The program with `args`; its output. With `drawing` (it renders), a sanitizer build's
    leak check is off, as for every test that draws: the GL driver's allocations, kept until the
    process ends, come from libraries it loads and unloads, which LeakSanitizer cannot name."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0") if drawing else None
    r = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, f"ballistic {' '.join(map(str, args))}: {r.stderr}"
    return r.stdout


class Server:
    """`ballistic serve CONFIG --client CLIENT` on 127.0.0.1, stopped with SIGTERM."""

    def __init__(self, config, client, work, port=None):
        self.config, self.client, self.db = config, client, pathlib.Path(work) / (pathlib.Path(config).stem + ".sqlite")
        self.port = port or free_port()
        self.log = open(pathlib.Path(work) / f"serve-{self.port}.log", "a")
        self.start()

    def start(self):
        self.process = subprocess.Popen([EXE, "serve", self.config, "--db", self.db, "--listen", f"127.0.0.1:{self.port}", "--client", self.client],
                                        stdout=self.log, stderr=subprocess.STDOUT)
        for _ in range(200):
            try:
                with urllib.request.urlopen(self.url("/api/v1/study"), timeout=1):
                    return
            except OSError:
                assert self.process.poll() is None, f"serve exited with {self.process.returncode}"
                time.sleep(0.05)
        raise AssertionError("serve did not answer")

    def url(self, path):
        return f"http://127.0.0.1:{self.port}{path}"

    def kill(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait()

    def stop(self):
        self.process.send_signal(signal.SIGTERM)
        assert self.process.wait(timeout=20) == 0

    def export(self, out):
        run(["export", "--db", self.db, "--out", out])


def browser(width=800, height=600):
    o = webdriver.ChromeOptions()
    for a in ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", f"--window-size={width},{height}",
              "--hide-scrollbars", "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
              "--disable-backgrounding-occluded-windows"]:
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def screen_of(driver):
    """The screen the page names in its title ("ballistic: STUDY [answer]" -> "answer")."""
    t = driver.title
    return t[t.rfind("[") + 1:-1] if t.endswith("]") else ""


def wait_for(driver, screens, timeout=120):
    """Waits until the page shows one of `screens`; fails on the page's error screen."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        s = screen_of(driver)
        if s == "error":
            raise AssertionError("the page failed: " + driver.execute_script("return window.page && window.page.error"))
        if s in screens:
            return s
        time.sleep(0.02)
    raise AssertionError(f"the page did not reach {screens} in {timeout} s (it shows '{screen_of(driver)}')")


def trials_of(folder):
    """study/participant -> the trial records of its one session, from an exported or simulated folder."""
    out = {}
    for log in pathlib.Path(folder).glob("*/*/session-*/trials.jsonl"):
        out[log.parts[-3]] = [json.loads(line) for line in log.read_text().splitlines()]
    return out


# What the page measures and the lab's simulation cannot: the wall clock and the frames' timing.
TIMING = {"started", "ended", "reaction_time", "dropped_frames", "frames", "crc"}


def untimed(record):
    return {k: v for k, v in record.items() if k not in TIMING}
