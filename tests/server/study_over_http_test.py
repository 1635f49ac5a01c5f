#!/usr/bin/python3
"""A whole study over HTTP, with the server killed under it (issue 31).

Usage: study_over_http_test.py SOURCE_DIR sqlite|postgres [PARTICIPANTS]   (BALLISTIC_EXE: the program)

PARTICIPANTS (default 200) simulated participants run `participate` against `serve` while the server is killed with
SIGKILL five times and started again; with postgres, two server processes share the database
(BALLISTIC_POSTGRES_URL, from scripts/with-postgres.sh) and every request goes to one of them
at random, and they are killed in turn. Then the database is exported, the export verifies,
every participant's trials.jsonl equals `simulate`'s for the same seed and ids byte for byte
(so no answer was lost or stored twice), and the report equals the simulated study's report.
The kills are placed by progress (trials stored), not by time.
"""
import json
import os
import pathlib
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

EXE = os.environ["BALLISTIC_EXE"]
KILLS = 5
TOKEN = "admin-token-of-the-http-test"


def free_port():
    """A free port outside the ephemeral range. While a killed server is down, its clients keep
    connecting to its port; were it an ephemeral one, a connection could be given it as its own
    local port (and even connect to itself), and the restarted server could not bind it."""
    low, high = map(int, pathlib.Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    candidates = [p for p in range(10000, 65536) if not low <= p <= high]
    for _ in range(1000):
        port = random.choice(candidates)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
                return port
            except OSError:
                continue
    raise AssertionError("no free port outside the ephemeral range")


class Server:
    def __init__(self, config, db, port, log):
        self.args = [EXE, "serve", str(config), "--db", db, "--listen", f"127.0.0.1:{port}"]
        self.port, self.log, self.proc = port, log, None

    def start(self):
        """Starts it; wait_serving() waits until it listens."""
        env = dict(os.environ, BALLISTIC_ADMIN_TOKEN=TOKEN)
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=self.log, text=True, env=env)
        self.serving = False

    def wait_serving(self):
        if not self.serving:
            line = self.proc.stdout.readline()
            assert line.startswith("serving "), f"serve did not start: {line!r}"
            self.serving = True

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        assert self.proc.wait(timeout=60) == 0, "serve did not stop cleanly on SIGTERM"

    def url(self):
        return f"http://127.0.0.1:{self.port}"


def get(url, path, token=None):
    req = urllib.request.Request(url + path, headers={"Authorization": f"Bearer {token}"} if token else {})
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())


def stored_trials(servers):
    for s in servers:
        try:
            return get(s.url(), "/api/v1/admin/status", TOKEN)["trials"]
        except OSError:
            continue  # that one is down just now
    return None


def check_http_refusals(url):
    """What only HTTP can send: a body over the limit, and bytes that are not HTTP at all."""
    req = urllib.request.Request(url + "/api/v1/sessions", data=b"{" + b" " * (100 << 10) + b"}", method="POST")
    try:
        urllib.request.urlopen(req, timeout=30)
        raise AssertionError("a 100 KiB body was accepted")
    except urllib.error.HTTPError as e:
        assert e.code == 413 and "error" in json.loads(e.read()), e.code
    with socket.create_connection(("127.0.0.1", int(url.rsplit(":", 1)[1])), timeout=30) as s:
        s.sendall(b"\x00\xffNOT HTTP\r\n\r\n")
        assert s.recv(100).startswith(b"HTTP/1.1 400"), "bytes that are not HTTP got no 400"
    assert get(url, "/api/v1/study")["study"], "the server stopped serving"


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r.stdout


def main():
    source, mode = pathlib.Path(sys.argv[1]), sys.argv[2]
    participants = int(sys.argv[3]) if len(sys.argv) > 3 else 200
    config = source / "examples" / "human-vs-sphere.toml"
    work = pathlib.Path(tempfile.mkdtemp(prefix="ballistic-http-"))
    try:
        run([EXE, "simulate", str(config), "--participants", str(participants), "--out", str(work / "simulated")])
        expected = sum(len(p.read_text().splitlines()) for p in (work / "simulated").rglob("trials.jsonl"))
        if mode == "postgres":
            db = os.environ.get("BALLISTIC_POSTGRES_URL")
            assert db, "the postgres mode runs through scripts/with-postgres.sh"
            count = 2
        else:
            db = str(work / "study.sqlite")
            count = 1
        log = open(work / "serve.log", "w")
        servers = [Server(config, db, free_port(), log) for _ in range(count)]
        for s in servers:  # at once: one creates the schema, the other waits for it
            s.start()
        for s in servers:
            s.wait_serving()
        client = subprocess.Popen([EXE, "participate", *[s.url() for s in servers], "--participants", str(participants),
                                   "--patience", "120"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Kill k when the first k/12 of the trials are stored (all five in the first half), each
        # victim started again at once, without waiting: the other server (postgres) serves on
        # meanwhile, and no server means no progress, so how fast it restarts cannot matter.
        kills = 0
        while kills < KILLS and client.poll() is None:
            n = stored_trials(servers)
            if n is not None and n >= expected * (kills + 1) / (2 * (KILLS + 1)):
                victim = servers[kills % count]
                victim.wait_serving()  # (still starting after an earlier kill: then nothing serves now)
                victim.kill()
                victim.start()
                kills += 1
            time.sleep(0.02)
        out, err = client.communicate(timeout=600)
        assert client.returncode == 0, f"participate failed:\n{out}\n{err}\n{(work / 'serve.log').read_text()}"
        assert kills == KILLS, f"the study ended after {kills} kills of {KILLS}"
        for s in servers:
            s.wait_serving()
        assert f"{participants} of {participants} participants complete" in out, out
        status = get(servers[0].url(), "/api/v1/admin/status", TOKEN)
        assert status["complete"] == participants and status["trials"] == expected, status
        for s in servers:
            s.wait_serving()
        check_http_refusals(servers[0].url())
        for s in servers:
            s.stop()

        run([EXE, "export", "--db", db, "--out", str(work / "exported")])
        verified = run([EXE, "verify", str(work / "exported")])
        assert f"{participants} sessions: {participants} verify ({expected} trials), 0 damaged" in verified, verified
        for sim in sorted((work / "simulated").rglob("trials.jsonl")):
            online = work / "exported" / sim.relative_to(work / "simulated")
            assert online.read_bytes() == sim.read_bytes(), f"{online} differs from {sim}"
        run([EXE, "report", str(work / "simulated"), "--out", str(work / "report-simulated")])
        run([EXE, "report", str(work / "exported"), "--out", str(work / "report-online")])
        for name in ("report.json", "report.md", "trials.csv"):
            a, b = (work / "report-online" / name).read_bytes(), (work / "report-simulated" / name).read_bytes()
            assert a == b, f"{name} of the online study differs from the simulated study's"
        print(f"{mode}: {participants} participants, {expected} trials, {kills} kills with {count} server(s); "
              f"{out.strip().splitlines()[0]}; exported study equals simulate's, report included")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
