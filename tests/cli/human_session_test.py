"""A person's sessions driven by xdotool under Xvfb: every key ends in the log as specified.

Run by CTest: human_session_test.py SOURCE_DIR (BALLISTIC_EXE in the environment). The test
starts an X server of its own, so no other window takes the focus and no key state carries over
from another test. The program names the screen on show in its window title ("ballistic: STUDY
[answer]"); the driver presses a screen's keys once it sees that title, so nothing here depends
on how fast the machine is. A reaction time is at least the driver's wait after the prompt
appeared (1.3 s, above the studies' min_rt of 1 s) or, for the answer meant to be too fast, the
few milliseconds xdotool takes.

Every key is a whole press and release through XTEST, to the window given the focus first.
`xdotool key --window` would send to an unfocused window with XSendEvent (time 0) and to a
focused one through XTEST; GLFW drops a press whose time is older than that key's last press,
and a key sent down without its release (the one that ends the program) stayed down and
auto-repeated into the next session, where the same key then read as a repeat and was lost.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = os.environ["BALLISTIC_EXE"]
STOPPED = 3  # the exit status of a session the participant stopped


class Session:
    def __init__(self, config, study, out, *extra):
        self.study = study
        self.proc = subprocess.Popen([EXE, "run", str(config), "--participant", "P1", "--out", str(out), *extra],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def window(self, state, limit=120):
        """The window once its title names `state` (a safety limit, not a timing check)."""
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            found = subprocess.run(["xdotool", "search", "--name", f"ballistic: {self.study} \\[{state}\\]"],
                                   capture_output=True, text=True).stdout.split()
            if found:
                return found[0]
            if self.proc.poll() is not None:
                raise AssertionError(f"the program ended ({self.proc.returncode}) before [{state}]: {self.proc.stderr.read()}")
            time.sleep(0.05)
        raise AssertionError(f"no [{state}] screen within {limit} s")

    def press(self, state, key, wait=0.0):
        """`key` pressed and released at the screen `state`, `wait` seconds after it appeared."""
        w = self.window(state)
        time.sleep(wait)
        subprocess.run(["xdotool", "windowfocus", "--sync", w], check=True)
        subprocess.run(["xdotool", "key", key], check=True)  # XTEST: to the focus, no window named

    def answer(self, key, wait=1.3):
        """The next trial's answer: after its jump, at its prompt."""
        self.window("jump")
        self.press("answer", key, wait)

    def end(self):
        out, err = self.proc.communicate(timeout=120)
        return self.proc.returncode, out, err


def trials(out, study):
    log = out / study / "P1" / "session-001" / "trials.jsonl"
    return [json.loads(line) for line in log.read_text().splitlines()]


def manifest(out, study):
    return json.loads((out / study / "P1" / "session-001" / "manifest.json").read_text())


def rating_scheme(configs, out):
    """The paper's one 0-9 scale: number-pad and top-row digits, a key during the jump, Escape
    during a jump, a too-fast answer, Q with "no" and then with "yes"."""
    s = Session(configs / "human_rating.toml", "human-rating", out)
    s.press("welcome", "space")
    s.press("jump", "x")                  # 1: a key during the stimulus, then KP_2
    s.press("answer", "KP_2", 1.3)
    s.press("jump", "Escape")             # 2: paused at the jump's end, shown again, then 7
    s.press("pause", "space")
    s.answer("7")
    s.answer("0", wait=0.0)               # 3: too fast
    s.answer("q")                         # 4: Q, "no", then 9
    s.press("quit", "n")
    s.press("answer", "9", 1.3)
    s.answer("q")                         # Q, "yes": stopped
    s.press("quit", "y")
    status, out_text, err = s.end()
    assert status == STOPPED, (status, out_text, err)
    assert "stopped by the participant" in out_text, out_text

    t = trials(out, "human-rating")
    assert len(t) == 4, t
    assert [r["rating"] for r in t] == [2, 7, 0, 9], t
    assert [r["response"] for r in t] == ["error", "no error", "error", "no error"], t  # 0-4 is "error"
    assert [r["positive"] for r in t] == [True, False, True, False], t
    assert [r["reshown"] for r in t] == [1 if i == 1 else 0 for i in range(4)], t
    assert [r["fast"] for r in t] == [False, False, True, False], t
    assert [k["key"] for k in t[0]["anticipations"]] == ["X"], t[0]
    assert 0 < t[0]["anticipations"][0]["time"] < 10, t[0]
    assert all(r["anticipations"] == [] for r in t[1:]), t  # Escape pauses; it is no anticipation
    assert all(r["reaction_time"] >= 1.3 for i, r in enumerate(t) if i != 2), t
    m = manifest(out, "human-rating")
    assert m["state"] == "aborted" and m["trials"] == 4 and m["response_scheme"] == "rating", m
    # The report counts them per session (the session is unfinished: only with --include-incomplete).
    done = subprocess.run([EXE, "report", str(out), "--out", str(out / "report"), "--bootstrap", "20", "--include-incomplete"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = json.loads((out / "report" / "report.json").read_text())["by_session"]
    assert rows == [{"participant": "P1", "session": "session-001", "state": "aborted", "response_scheme": "rating",
                     "trials": 4, "put_backs": 0, "shown_late": sum(r["dropped_frames"] > 0 for r in t), "fast": 1,
                     "anticipated": 1, "reshown": 1}], rows
    assert "| P1 | session-001 | aborted | rating | 4 |" in (out / "report" / "report.md").read_text()
    print("rating scheme: 4 trials logged as pressed, stopped with Q and Y, exit 3, counted in the report")


def confidence_scheme(configs, out):
    """E / N then how sure: practice with feedback, Escape at the confidence question (the
    stimulus is not shown again), the window destroyed by the window system, then a resume
    whose clock goes on."""
    s = Session(configs / "human_confidence.toml", "human-confidence", out)
    s.press("welcome", "space")
    s.press("practice", "space")
    s.answer("e")                         # the practice trial: E, sure 4, feedback
    s.press("confidence", "KP_4")
    s.window("feedback")
    s.press("test", "space")
    s.answer("n")                         # 1: N, Escape, go on, sure 2
    s.press("confidence", "Escape")
    s.press("pause", "space")
    s.press("confidence", "2")
    w = s.window("jump")                  # 2: the window is destroyed during the jump
    subprocess.run(["xdotool", "windowclose", w], check=True)
    status, out_text, err = s.end()
    assert status == STOPPED, (status, out_text, err)

    t = trials(out, "human-confidence")
    assert len(t) == 2 and t[0]["kind"] == "training" and t[1]["kind"] != "training", t
    assert t[0]["response"] == "error" and t[0]["rating"] == 1, t[0]        # E, sure 4: 5 - 4
    assert t[1]["response"] == "no error" and t[1]["rating"] == 6, t[1]     # N, sure 2: 4 + 2
    assert t[1]["reshown"] == 0, t[1]  # answered before the pause: never shown again
    assert manifest(out, "human-confidence")["state"] == "aborted"

    s = Session(configs / "human_confidence.toml", "human-confidence", out, "--resume")
    s.press("welcome", "space")
    s.answer("e")
    s.press("confidence", "5")
    s.answer("q")
    s.press("quit", "y")
    status, out_text, err = s.end()
    assert status == STOPPED, (status, out_text, err)
    t = trials(out, "human-confidence")
    assert len(t) == 3 and t[2]["rating"] == 0, t
    assert t[2]["started"] >= t[1]["ended"], t  # the session's clock went on across the resume
    m = manifest(out, "human-confidence")
    assert m["state"] == "aborted" and m["response_scheme"] == "yesno+confidence", m
    print("confidence scheme: practice, feedback, pause at the question, window destroyed, resumed")


def own_x_server():
    """A fresh Xvfb on a display number it picks itself (-displayfd: no race with other servers);
    DISPLAY names it for everything started from here on. Returns the server's process."""
    read_end, write_end = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", "1280x720x24", "-noreset",
                               "-nolisten", "tcp"], pass_fds=(write_end,), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as f:
        number = f.readline().strip()
    if not number:
        raise AssertionError(f"Xvfb did not start (exit {server.wait()})")
    os.environ["DISPLAY"] = f":{number}"
    return server


def main():
    configs = Path(sys.argv[1]) / "tests" / "data" / "configs"
    server = own_x_server()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            rating_scheme(configs, Path(tmp) / "rating")
            confidence_scheme(configs, Path(tmp) / "confidence")
    finally:
        server.terminate()
        server.wait()


if __name__ == "__main__":
    main()
