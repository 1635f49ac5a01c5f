#!/usr/bin/python3
"""The participant's page in headless Chromium against `ballistic serve` on 127.0.0.1 (issue 32).

Usage: page_test.py TEST CLIENT_DIR WORK_DIR, TEST one of:
  still      a trial's jump frame drawn by the page equals the lab's offscreen render of it
             (figure silhouettes' intersection over union >= 0.95, mean absolute difference
             <= 3 % of the range), character and sphere; the client's download is <= 5 MB
  simulated  four simulated participants in four windows at once complete a yes/no and a 2AFC
             study; the exported trials are simulate's, but for wall clock and frame timing
  stall      the page's main loop stalled 100 ms during a stimulus: that trial's record counts
             the long frames, and the trial is put back
  keys       a person's keys through instructions, practice, a break and the end, the server
             killed and the page reloaded mid-way: nothing lost or doubled
"""
import json
import pathlib
import shutil
import statistics
import sys
import time
import urllib.error
import urllib.request

import numpy as np
from PIL import Image
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.keys import Keys

from page import Server, browser, run, screen_of, trials_of, untimed, wait_for

SPEC = "sdtyn:alpha=0.4,beta=1.5,c=0.5"  # the stall test's observer


def config(work, name, body):
    path = pathlib.Path(work) / f"{name}.toml"
    path.write_text(f'[study]\nname = "{name}"\nseed = 7\n\n' + body)
    return path


# --- still -------------------------------------------------------------------------------------

def figure(rgb):
    """The figure's pixels: skin and the ball are red above green and blue; sky, ground and
    shadow are not."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > g + 12) & (r > b + 12)


def iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


def native_render(work, trial, frame, sphere, out):
    """The lab's render of the trial's motion with its error at `frame`, from its BVH."""
    w = pathlib.Path(work)
    if not (w / "synth").exists():  # the built-in jumps as BVH, once
        run(["synth", "--out", w / "synth"])
    source = w / "synth" / (trial["source"].split(":")[1] + ".bvh")
    e = trial["error"]
    value = {"horizontal": e["horizontal"], "vertical": e["vertical"], "gravity": e["gravity"], "composite": e["horizontal"]}[e["variety"]]
    run(["perturb", source, "--error", e["variety"], "--magnitude", value, "--vertical", e["vertical"], "--deseam", e["deseam"],
         "--out", w / "shown.bvh"] if e["variety"] == "composite" else
        ["perturb", source, "--error", e["variety"], "--magnitude", value, "--deseam", e["deseam"], "--out", w / "shown.bvh"])
    flight = run(["inspect", w / "shown.bvh"]).split("flight frames ")[1].split(" ")[0]
    run(["render", w / "shown.bvh", "--frame", frame, "--width", 640, "--height", 360, "--out", out] + (["--sphere"] if sphere else []), drawing=True)
    return [int(f) for f in flight.split("-")]


def test_still(client, work):
    body = ('[task]\nkind = "yesno"\ncatch_proportion = 0.05\n\n[motions]\nbuiltin = [3]\n\n[[condition]]\nid = "V_up"\nerror = "vertical"\n'
            'direction = "acceleration"\nrender = "RENDER"\nlevels = [0.6]\nrepeats = 2\n\n[training]\ntrials = 0\n\n[display]\nwidth = 640\nheight = 360\n')
    for render in ("human", "sphere"):
        server = Server(config(work, "still-" + render, body.replace("RENDER", render)), client, work)
        d = browser()
        try:
            # The trial the server hands out first, and the middle of its flight.
            d.get(server.url(f"/s/still-{render}?participant=p1&still=0"))
            wait_for(d, ["still"])
            trial = d.execute_script("return page.session.next")
            assert trial["kind"] == "test" and trial["render"] == render, trial
            lo, hi = native_render(work, trial, 0, render == "sphere", pathlib.Path(work) / "probe.png")
            frame = (lo + hi) // 2
            native_render(work, trial, frame, render == "sphere", pathlib.Path(work) / f"native-{render}.png")
            native_render(work, trial, frame + 12, render == "sphere", pathlib.Path(work) / f"later-{render}.png")
            d.get(server.url(f"/s/still-{render}?participant=p1&still={frame / 120.0!r}"))  # the same session: its secret is kept
            wait_for(d, ["still"])
            shot = pathlib.Path(work) / f"page-{render}.png"
            d.find_element("id", "canvas").screenshot(str(shot))
        finally:
            d.quit()
            server.stop()
        page = np.asarray(Image.open(shot).convert("RGB"))
        lab = np.asarray(Image.open(pathlib.Path(work) / f"native-{render}.png").convert("RGB"))
        later = np.asarray(Image.open(pathlib.Path(work) / f"later-{render}.png").convert("RGB"))
        assert page.shape == lab.shape == (360, 640, 3), (page.shape, lab.shape)
        overlap, mad = iou(figure(page), figure(lab)), np.abs(page.astype(float) - lab).mean() / 255
        moved = iou(figure(page), figure(later))  # 0.1 s later: what a wrong frame would score
        print(f"{render}: frame {frame} (flight {lo}-{hi}): figure {figure(lab).sum()} px natively, {figure(page).sum()} in the page; "
              f"IoU {overlap:.4f}, mean |difference| {100 * mad:.3f} % of the range; 0.1 s later IoU {moved:.3f}")
        assert figure(lab).sum() > 500, "no figure in the lab's render"
        assert overlap >= 0.95, f"{render}: silhouette IoU {overlap:.4f} < 0.95"
        assert mad <= 0.03, f"{render}: mean absolute difference {mad:.4f} > 3 % of the range"
        assert moved < 0.95, f"{render}: a frame 0.1 s later matches as well ({moved:.3f}): the comparison cannot tell frames apart"
    check_download(client, work)


def check_download(client, work):
    """What a participant downloads, compressed as served, with the headers the page needs."""
    server = Server(config(work, "download", '[task]\nkind = "2afc"\n\n[motions]\nbuiltin = [1]\n\n[[condition]]\nid = "H"\nerror = "horizontal"\n'
                           'direction = "acceleration"\nlevels = [0.5]\nrepeats = 1\n'), client, work)
    try:
        total = 0
        for path, mime in (("/s/download", "text/html"), ("/client/ballistic_client.js", "text/javascript"), ("/client/ballistic_client.wasm", "application/wasm")):
            req = urllib.request.Request(server.url(path), headers={"Accept-Encoding": "gzip, deflate, br"})
            with urllib.request.urlopen(req) as r:
                body = r.read()
                assert r.headers["Content-Type"].startswith(mime), (path, r.headers["Content-Type"])
                assert r.headers["Content-Encoding"] in ("gzip", "br"), (path, r.headers["Content-Encoding"])
                assert r.headers["Cross-Origin-Opener-Policy"] == "same-origin" and r.headers["Cross-Origin-Embedder-Policy"] == "require-corp", path
                total += len(body)
                print(f"{path}: {len(body)} bytes ({r.headers['Content-Encoding']})")
        for path in ("/s/another-study", "/s/download/", "/client/", "/client/../s/download", "/client/client.html"):
            try:
                with urllib.request.urlopen(server.url(path)):
                    raise AssertionError(f"{path} was served")
            except urllib.error.HTTPError as e:
                assert e.code == 404, (path, e.code)
    finally:
        server.stop()
    print(f"download: {total / 1e6:.3f} MB compressed")
    assert total <= 5e6, f"the client's download is {total / 1e6:.2f} MB"


# --- simulated ---------------------------------------------------------------------------------

STUDIES = {
    "web-yesno": ("sdtyn:alpha=0.4,beta=1.5,c=0.5",
                  '[task]\nkind = "yesno"\ncatch_proportion = 0.2\n\n[motions]\nbuiltin = [1, 3]\n\n[[condition]]\nid = "H_accel"\n'
                  'error = "horizontal"\ndirection = "acceleration"\nrender = "human"\nlevels = [0.3, 0.6, 0.9]\nrepeats = 2\n\n'
                  '[[condition]]\nid = "H_sphere"\nerror = "horizontal"\ndirection = "acceleration"\nrender = "sphere"\nlevels = [0.6]\nrepeats = 2\n\n'
                  '[training]\ntrials = 2\n\n[breaks]\nevery = 5\n\n'),
    "web-2afc": ("sdt2afc:alpha=0.3,beta=1.5",
                 '[task]\nkind = "2afc"\n\n[motions]\nbuiltin = [2, 5]\n\n[[condition]]\nid = "V_up"\nerror = "vertical"\ndirection = "acceleration"\n'
                 'levels = [0.2, 0.5]\nrepeats = 2\n\n[training]\ntrials = 1\n\n'),
}
SIMULATED = '[display]\nwidth = 320\nheight = 180\nrepeat_dropped = false\n\n[simulation]\nobserver = "{spec}"\nin_browser = true\n'


def test_simulated(client, work):
    intervals, to_first_frame = [], []
    for name, (spec, body) in STUDIES.items():
        cfg = config(work, name, body + SIMULATED.format(spec=spec))
        server = Server(cfg, client, work)
        d = browser()
        try:
            # Four windows, each the page of one simulated participant, all at once.
            handles = []
            for p in range(4):
                if p:
                    d.switch_to.new_window("window")
                d.get(server.url(f"/s/{name}?participant=sim-{p + 1:03d}&observer={spec}&seed=7"))
                handles.append(d.current_window_handle)
            for h in handles:
                d.switch_to.window(h)
                wait_for(d, ["end"], timeout=600)
                page = d.execute_script("return {shown: page.shown, load: performance.getEntriesByType('navigation')[0].loadEventEnd}")
                to_first_frame.append(page["shown"][0]["timing"]["first_refresh"])
                for s in page["shown"]:
                    intervals.append((s["timing"]["mean_interval"], s["timing"]["sd_interval"]))
        finally:
            d.quit()
        server.stop()
        server.export(pathlib.Path(work) / f"{name}-exported")
        run(["simulate", cfg, "--participants", 4, "--out", pathlib.Path(work) / f"{name}-simulated"])
        exported, simulated = trials_of(pathlib.Path(work) / f"{name}-exported"), trials_of(pathlib.Path(work) / f"{name}-simulated")
        assert sorted(exported) == sorted(simulated) == [f"sim-{p:03d}" for p in range(1, 5)], (sorted(exported), sorted(simulated))
        for who in simulated:
            web, lab = exported[who], simulated[who]
            assert len(web) == len(lab), f"{name} {who}: {len(web)} trials in the page, {len(lab)} simulated"
            for a, b in zip(web, lab):
                assert untimed(a) == untimed(b), f"{name} {who} trial {a['index']}:\n page {untimed(a)}\n  lab {untimed(b)}"
                f = a["frames"]
                assert f["refresh_rate"] > 20 and len(f["refresh_times"]) > 60, f
            print(f"{name} {who}: {len(web)} trials equal simulate's but for timing; {sum(r['positive'] for r in web)} positive")
        for m in (pathlib.Path(work) / f"{name}-exported").glob("*/*/session-*/manifest.json"):
            manifest = json.loads(m.read_text())
            assert manifest["mode"] == "simulated online" and spec in manifest["display"], (manifest["mode"], manifest["display"])
    means = [m for m, _ in intervals]
    print(f"frame intervals over {len(intervals)} stimuli: mean {1e3 * statistics.mean(means):.4f} ms, "
          f"SD of the means {1e3 * statistics.pstdev(means):.4f} ms, median within-stimulus SD {1e3 * statistics.median(s for _, s in intervals):.4f} ms")
    print(f"page load to the first trial's first frame: median {statistics.median(to_first_frame):.2f} s, "
          f"at most {max(to_first_frame):.2f} s (welcome screen and the 60-frame refresh measurement included)")


# --- stall -------------------------------------------------------------------------------------

def test_stall(client, work):
    cfg = config(work, "web-stall", '[task]\nkind = "yesno"\ncatch_proportion = 0.2\n\n[motions]\nbuiltin = [4]\n\n[[condition]]\nid = "H"\n'
                 'error = "horizontal"\ndirection = "acceleration"\nlevels = [0.5]\nrepeats = 3\n\n[training]\ntrials = 0\n\n'
                 f'[display]\nwidth = 320\nheight = 180\n\n[simulation]\nobserver = "{SPEC}"\nin_browser = true\n')
    server = Server(cfg, client, work)
    d = browser()
    try:
        d.get(server.url(f"/s/web-stall?participant=sim-001&observer={SPEC}&seed=7"))
        # On the 30th animation frame of trial 1's stimulus (0.5 s into it, 2.9 s long), the main thread is kept busy for 100 ms: counted in the page, whatever the
        # driver's delays.
        d.execute_script("""
          let frames = 0;
          const tick = () => {
            if (page.shown.length === 1 && document.title.endsWith("[jump]") && ++frames === 30) {
              const t = performance.now();
              while (performance.now() - t < 100);
              return;
            }
            requestAnimationFrame(tick);
          };
          requestAnimationFrame(tick);""")
        wait_for(d, ["end"], timeout=300)
    finally:
        d.quit()
    server.stop()
    server.export(pathlib.Path(work) / "stall-exported")
    records = trials_of(pathlib.Path(work) / "stall-exported")["sim-001"]
    stalled = records[1]
    gaps = np.diff(stalled["frames"]["refresh_times"])
    print(f"stalled trial: longest interval {1e3 * gaps.max():.1f} ms, {stalled['frames']['longer_than_1_5']} over 1.5 refreshes, "
          f"{stalled['frames']['longer_than_1_2']} over 1.2, {stalled['dropped_frames']} late content frames, put back: {stalled['put_back']}")
    # An animation frame's time is when its frame began, which can come before the stall ended:
    # the 100 ms shows as intervals of at least 5 refreshes, one of them at least 3 long.
    assert gaps.max() >= 3 / stalled["frames"]["refresh_rate"], gaps.max()
    assert gaps[gaps > 1.5 / stalled["frames"]["refresh_rate"]].sum() >= 0.08, sorted(gaps)[-4:]
    assert stalled["frames"]["longer_than_1_5"] >= 1 and stalled["frames"]["longer_than_1_2"] >= stalled["frames"]["longer_than_1_5"]
    assert stalled["dropped_frames"] >= 1 and stalled["put_back"], stalled
    # The trial put back is shown again later, and counts then.
    again = [r for r in records[2:] if (r["kind"], r["level"], r["put_back"]) == (stalled["kind"], stalled["level"], False)]
    assert again, f"trial 1 ({stalled['kind']} at {stalled['level']}) was not shown again: {[(r['kind'], r['level'], r['put_back']) for r in records]}"
    assert sum(r["kind"] == "test" and not r["put_back"] for r in records) == 3, "the 3 test trials, each counted once"


# --- keys --------------------------------------------------------------------------------------

def test_keys(client, work):
    cfg = config(work, "web-keys", 'completion_url = "https://example.org/done?code=B4LL"\n\n[task]\nkind = "yesno"\ncatch_proportion = 0.2\n\n[motions]\nbuiltin = [6]\n\n[[condition]]\nid = "H"\n'
                 'error = "horizontal"\ndirection = "acceleration"\nlevels = [0.4, 0.8]\nrepeats = 3\n\n[training]\ntrials = 2\n\n'
                 '[breaks]\nevery = 5\n\n[display]\nwidth = 320\nheight = 180\nrepeat_dropped = false\n')
    server = Server(cfg, client, work)
    d = browser()
    seen, pressed, resumed_at = [], {}, []
    killed = reloaded = resuming = paused = asked_to_quit = False
    try:
        d.get(server.url("/s/web-keys?participant=p01"))
        keys = ActionChains(d)
        while True:
            s = wait_for(d, ["welcome", "practice", "test", "break", "answer", "pause", "quit", "resume", "end"], timeout=120)
            if not seen or seen[-1] != s:
                seen.append(s)
            if s == "resume":
                resuming = True
            if s == "answer" and resuming:  # the first trial after a resume
                resumed_at.append(d.execute_script("return page.trial.index"))
                resuming = False
            if s == "end":
                link = d.find_element("id", "completion").get_attribute("href")
                assert link == "https://example.org/done?code=B4LL", link
                break
            if s != "answer":
                keys.send_keys(" ").perform()
                while screen_of(d) == s:
                    time.sleep(0.02)
                continue
            index = d.execute_script("return page.trial.index")
            key = "e" if index % 3 else "n"
            if index == 1 and not paused:
                # Escape at the prompt: the pause screen, then the stimulus again (reshown).
                keys.send_keys(Keys.ESCAPE).perform()
                seen.append(wait_for(d, ["pause"]))
                keys.send_keys(" ").perform()
                wait_for(d, ["jump"])
                paused = True
                continue
            if index == 3 and not asked_to_quit:
                # Q at the prompt: "quit?", and any key but Y goes back to the prompt.
                keys.send_keys("q").perform()
                seen.append(wait_for(d, ["quit"]))
                keys.send_keys("n").perform()
                asked_to_quit = True
                continue
            if index == 2 and not reloaded:
                # A reload at the prompt: the page resumes at this same trial, shown again.
                d.refresh()
                reloaded = True
                wait_for(d, ["resume"])
                continue
            if index == 4 and not killed:
                # Mid-way: the server goes down, the answer is given and the tab closed before
                # the server is back; opened again, the page sends the answer it kept.
                server.kill()
                keys.send_keys(key).perform()
                time.sleep(0.5)
                d.get("about:blank")
                server.start()
                d.get(server.url("/s/web-keys?participant=p01"))
                killed = True
                pressed[index] = key
                continue
            assert index not in pressed, f"trial {index} asked again: the answer the page kept was not sent"
            pressed[index] = key
            keys.send_keys(key).perform()
            while screen_of(d) == "answer" and d.execute_script("return page.trial.index") == index:
                time.sleep(0.02)
    finally:
        d.quit()
    server.stop()
    print("screens:", " ".join(seen))
    assert resumed_at == [2, 5], f"after the reload and the closed tab the page went on at trials {resumed_at}, not 2 and 5"
    for screen in ("welcome", "practice", "test", "break", "answer", "pause", "quit", "resume", "end"):
        assert screen in seen, f"no {screen} screen in {seen}"
    server.export(pathlib.Path(work) / "keys-exported")
    records = trials_of(pathlib.Path(work) / "keys-exported")["p01"]
    assert [r["index"] for r in records] == list(range(len(records))), [r["index"] for r in records]
    assert sorted(pressed) == list(range(len(records))), (sorted(pressed), len(records))
    for r in records:
        assert r["response"] == ("error" if pressed[r["index"]] == "e" else "no error"), r
        assert r["frames"]["refresh_rate"] > 20 and r["anticipations"] == [], r
        assert r["reshown"] == (1 if r["index"] == 1 else 0), r  # trial 1 was shown again after the pause
    print(f"{len(records)} trials, one each, every answer as pressed (trial 4's sent again after the reload)")
    run(["verify", pathlib.Path(work) / "keys-exported"])


def main():
    test, client, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    assert (client / "ballistic_client.wasm").exists(), f"{client} holds no client: scripts/build-web.sh builds it (scripts/test.sh does, before the tests)"
    shutil.rmtree(work, ignore_errors=True)  # a study's database from an earlier run would hold its participants
    work.mkdir(parents=True)
    {"still": test_still, "simulated": test_simulated, "stall": test_stall, "keys": test_keys}[test](client, work)


if __name__ == "__main__":
    main()
