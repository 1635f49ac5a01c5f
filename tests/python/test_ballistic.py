"""The Python module against independent expectations: closed forms, a direct posterior, the
program's own output. Run by CTest with PYTHONPATH at build/python and BALLISTIC_EXE set."""
import json
import math
import os
import subprocess

import numpy as np
import pytest

import ballistic


def phi(z):
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


def test_the_module_documents_itself():
    assert "Reitsma" in ballistic.__doc__
    for name in ("Staircase", "Observer", "fit", "QuestPlus"):
        assert getattr(ballistic, name).__doc__, name
    assert ballistic.__version__.count(".") == 2


def test_observer_probability_is_the_closed_form():
    o = ballistic.Observer("cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02")
    for x in (0.1, 0.5, 0.8):
        assert o.probability(x) == pytest.approx(0.5 + 0.48 * phi((x - 0.5) / 0.2), abs=1e-14)
    # Responses are the seed's: the same seed, the same answer; a rate near the probability.
    assert all(o.respond(0.6, s) == o.respond(0.6, s) for s in range(20))
    rate = sum(o.respond(0.6, s) for s in range(4000)) / 4000
    assert rate == pytest.approx(o.probability(0.6), abs=0.025)
    with pytest.raises(ValueError, match="beta"):
        ballistic.Observer("cumnorm:alpha=0.5,beta=-1")


def level_for(observer, p, lo=0.0, hi=2.0):
    for _ in range(100):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if observer.probability(mid) < p else (lo, mid)
    return (lo + hi) / 2


def test_a_python_driven_staircase_converges_on_its_target():
    observer = ballistic.Observer("cumnorm:alpha=0.5,beta=0.15,gamma=0.5,lambda=0.02")
    estimates = []
    for run in range(200):
        s = ballistic.Staircase(rule="1-up-3-down", start=0.9, steps=[0.16, 0.08, 0.04], min=0.0, max=2.0, reversals=14)
        trial = 0
        while not s.finished:
            s.update(observer.respond(s.level, 1000 * run + trial))
            trial += 1
        assert s.reversals == 14
        estimates.append(s.estimate()["mean"])
    target = ballistic.Staircase(rule="1-up-3-down", steps=[0.04]).target_probability
    assert target == pytest.approx(0.5 ** (1 / 3), abs=1e-12)  # Levitt: 0.794
    assert np.mean(estimates) == pytest.approx(level_for(observer, target), abs=0.03)


def test_a_python_loop_meets_the_same_levels_as_the_programs_simulation():
    # Same seed, same levels: run i answers from Random(seed, i) as staircase-sim's run i does, so
    # every run's trials and reversal levels, and hence the summary, are the program's exactly.
    spec = "cumnorm:alpha=0.5,beta=0.15,gamma=0.5,lambda=0.02"
    observer = ballistic.Observer(spec)
    runs, seed = 50, 11
    estimates, trials = [], 0
    for run in range(runs):
        stream = ballistic.Random(seed, run)
        s = ballistic.Staircase(rule="1-up-3-down", start=0.9, steps=[0.16, 0.08, 0.04], min=0.0, max=2.0, reversals=14)
        while not s.finished:
            s.update(observer.respond(s.level, stream))
        estimates.append(s.estimate()["mean"])
        trials += s.trials
    program = json.loads(run_program("staircase-sim", "--rule", "1-up-3-down", "--start", 0.9, "--steps", "0.16,0.08,0.04",
                                     "--min", 0.0, "--max", 2.0, "--reversals", 14, "--observer", spec,
                                     "--runs", runs, "--seed", seed, "--json"))
    assert program["mean_trials"] * runs == trials
    assert program["valid_runs"] == runs
    assert program["mean_estimate"] == pytest.approx(np.mean(estimates), abs=1e-12)
    assert program["sd_estimate"] == pytest.approx(np.std(estimates, ddof=1), abs=1e-9)
    # A different seed meets different responses.
    other = ballistic.Random(seed + 1, 0)
    first = ballistic.Random(seed, 0)
    assert [observer.respond(0.5, first) for _ in range(40)] != [observer.respond(0.5, other) for _ in range(40)]


def test_staircase_state_round_trips_and_continues_the_same():
    s = ballistic.Staircase(rule="3-down-1-up", start=0.6, steps=[0.08, 0.04], min=0.0, trials=40, reversals=None)
    for i in range(15):
        s.update(i % 4 != 0)
    t = ballistic.Staircase.from_json(s.to_json())
    for i in range(20):
        assert s.level == t.level
        s.update(i % 3 != 0)
        t.update(i % 3 != 0)
    assert s.to_json() == t.to_json()
    assert s.finished is False and s.trials == 35
    with pytest.raises(ValueError, match="rule 'sideways' is not like"):
        ballistic.Staircase(rule="sideways")
    with pytest.raises(ValueError):
        ballistic.Staircase.from_json("{}")


def test_fit_equals_the_programs_fit(tmp_path):
    levels = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8]
    k = [16, 17, 20, 24, 27, 29, 30]
    n = [30] * 7
    data = tmp_path / "data.tsv"
    data.write_text("level\tk\tn\n" + "".join(f"{x}\t{a}\t{b}\n" for x, a, b in zip(levels, k, n)))
    out = subprocess.run([os.environ["BALLISTIC_EXE"], "fit", str(data), "--task", "2afc", "--family", "cumnorm",
                          "--target", "0.75", "--bootstrap", "200", "--seed", "3", "--json"],
                         check=True, capture_output=True, text=True).stdout
    cli = json.loads(out)
    f = ballistic.fit(levels, k, n, task="2afc", family="cumnorm", bootstrap=200, seed=3, p=0.75)
    for mine, theirs in ((f.alpha, cli["alpha"]), (f.beta, cli["beta"]), (f.lambda_, cli["lambda"]),
                         (f.gamma, cli["gamma"]), (f.deviance, cli["deviance"]), (f.threshold(p=0.75), cli["threshold"])):
        assert mine == pytest.approx(theirs, rel=1e-9, abs=1e-12)
    assert f.threshold_ci() == pytest.approx(tuple(cli["threshold_ci"]), rel=1e-9)
    assert f.threshold_ci(p=0.75) == pytest.approx(tuple(cli["threshold_ci"]), rel=1e-9)
    # At another target, the interval is the one the CLI gives there, not the fit's own.
    at_90 = json.loads(subprocess.run([os.environ["BALLISTIC_EXE"], "fit", str(data), "--task", "2afc", "--family", "cumnorm",
                                       "--target", "0.9", "--bootstrap", "200", "--seed", "3", "--json"],
                                      check=True, capture_output=True, text=True).stdout)
    assert f.threshold(p=0.9) == pytest.approx(at_90["threshold"], rel=1e-9)
    assert f.threshold_ci(p=0.9) == pytest.approx(tuple(at_90["threshold_ci"]), rel=1e-9)
    assert f.threshold_ci(p=0.9)[0] > f.threshold_ci()[0]  # a higher target lies at higher levels
    assert ballistic.fit(levels, k, n).threshold_ci() is None
    with pytest.raises(ValueError, match="row 2"):
        ballistic.fit([0.1, 0.2], [3, 40], [30, 30])


def test_quest_plus_posterior_is_the_direct_product():
    stimuli = np.linspace(0.05, 2.0, 12)
    thresholds = np.linspace(0.1, 1.5, 6)
    slopes = np.array([1.0, 2.0, 4.0])
    lapses = np.array([0.01, 0.04])
    q = ballistic.QuestPlus(list(stimuli), list(thresholds), list(slopes), list(lapses), guess=[0.5], trials=15)
    t, b, d = np.meshgrid(thresholds, slopes, lapses, indexing="ij")

    def likelihood(x, correct):
        p = 1 - d - (1 - 0.5 - d) * np.exp(-(x / t) ** b)
        return p if correct else 1 - p

    post = np.ones_like(t)
    observer = ballistic.Observer("weibull:alpha=0.6,beta=3,gamma=0.5,lambda=0.02")
    while not q.finished:
        x = q.next_stimulus
        assert x in stimuli
        r = observer.respond(x, q.trials)
        q.update(x, r)
        post *= likelihood(x, r)
        direct = (post / post.sum()).ravel()
        assert np.allclose(q.posterior, direct, rtol=1e-9, atol=1e-300)
    e = q.estimate()
    assert e["threshold"] == pytest.approx(float((post / post.sum() * t).sum()), rel=1e-12)
    assert set(e) >= {"threshold", "slope", "guess", "lapse", "level", "sd", "mode"}
    assert e["sd"]["threshold"] > 0
    assert q.entropy < math.log(t.size)
    r = ballistic.QuestPlus.from_json(q.to_json())
    assert r.next_stimulus == q.next_stimulus and r.posterior == q.posterior
    with pytest.raises(ValueError, match="slope"):
        ballistic.QuestPlus([0.1, 0.2], [0.5], [-1.0], [0.02], trials=5)


def run_program(*args):
    return subprocess.run([os.environ["BALLISTIC_EXE"], *map(str, args)], check=True, capture_output=True, text=True).stdout


def test_motions_load_perturb_and_save_as_the_program_does(tmp_path):
    run_program("synth", "--out", tmp_path)
    source = tmp_path / "jump03.bvh"
    m = ballistic.load_bvh(source)
    s = ballistic.synthetic_jump(3)
    assert m.frames == s.frames and m.frame_time == pytest.approx(1 / 120)
    assert np.allclose(m.root_positions, s.root_positions, atol=1e-6)
    start, end = m.flight()
    inspect = json.loads(run_program("inspect", source, "--json"))
    assert (start, end) == (inspect["flight_start_frame"], inspect["flight_end_frame"])
    # In flight the root rises and falls: its height peaks strictly inside the flight.
    y = m.root_positions[start:end, 1]
    assert 0 < int(np.argmax(y)) < len(y) - 1
    out = tmp_path / "python.bvh"
    ballistic.perturb(m, error="vertical", magnitude=0.2).save_bvh(out)
    run_program("perturb", source, "--error", "vertical", "--magnitude", 0.2, "--out", tmp_path / "program.bvh")
    assert out.read_bytes() == (tmp_path / "program.bvh").read_bytes()
    # The other seam placement, the same way: a different flight, the same after landing.
    after = ballistic.perturb(m, error="vertical", magnitude=0.2, deseam="after-landing")
    after.save_bvh(tmp_path / "python-after.bvh")
    run_program("perturb", source, "--error", "vertical", "--magnitude", 0.2, "--deseam", "after-landing",
                "--out", tmp_path / "program-after.bvh")
    assert (tmp_path / "python-after.bvh").read_bytes() == (tmp_path / "program-after.bvh").read_bytes()
    paper = ballistic.load_bvh(out)
    assert not np.allclose(after.root_positions[start:end], paper.root_positions[start:end], atol=1e-4)
    assert np.allclose(after.root_positions[-20:], paper.root_positions[-20:], atol=1e-9)
    with pytest.raises(ValueError, match="vertical"):
        ballistic.perturb(m, error="vertical", magnitude=50.0)
    with pytest.raises(Exception, match="nothing.bvh"):
        ballistic.load_bvh(tmp_path / "nothing.bvh")


def test_metric_equals_the_programs(tmp_path):
    run_program("synth", "--out", tmp_path)
    ballistic.perturb(ballistic.load_bvh(tmp_path / "jump01.bvh"), error="gravity", magnitude=-14.0).save_bvh(tmp_path / "g.bvh")
    for f in (tmp_path / "jump01.bvh", tmp_path / "g.bvh"):
        mine = ballistic.metric(ballistic.load_bvh(f))
        theirs = json.loads(run_program("metric", f, "--json"))
        for key, value in mine.items():
            expected = len(theirs[key]) if key == "failing_windows" else theirs[key]
            assert value == pytest.approx(expected, rel=1e-12), key
    assert ballistic.metric(ballistic.load_bvh(tmp_path / "g.bvh"))["gravity_pass"] is False


EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python")


def test_the_examples_run_and_the_csv_analysis_matches_the_report(tmp_path):
    env = dict(os.environ)
    out = subprocess.run(["/usr/bin/python3", os.path.join(EXAMPLES, "trial_loop.py")], check=True, capture_output=True,
                         text=True, env=env).stdout
    assert out.startswith("120 trials")
    config = os.path.join(os.path.dirname(__file__), "..", "data", "configs", "good.toml")
    run_program("simulate", config, "--participants", 2, "--out", tmp_path / "sim")
    run_program("report", tmp_path / "sim" / "tiny", "--out", tmp_path / "report", "--bootstrap", 20)
    report = json.loads((tmp_path / "report" / "report.json").read_text())
    out = subprocess.run(["/usr/bin/python3", os.path.join(EXAMPLES, "analyse_trials.py"), str(tmp_path / "report" / "trials.csv")],
                         check=True, capture_output=True, text=True, env=env).stdout
    mine = {line.split(":")[0]: float(line.rsplit(":", 1)[1]) for line in out.splitlines()}
    assert set(mine) == {c["id"] for c in report["conditions"]}
    for c in report["conditions"]:
        # The report gives Table 2's terms: signed m/s, or the effective constant -9.8 -+ level in m/s^2.
        level = abs(c["threshold"] + 9.8) if c["unit"] == "m/s^2" else abs(c["threshold"])
        assert mine[c["id"]] == pytest.approx(level, abs=6e-4), c["id"]


def test_trials_csv_groups_a_staircase_study_into_its_true_levels(tmp_path):
    """human-vs-sphere.toml's staircases start at 0.5 and step by 0.1, 0.05 and 0.025: every level
    is a multiple of 0.025, and Python's csv module, grouping by the text, finds one group per level."""
    import csv
    import collections
    config = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "human-vs-sphere.toml")
    exe = os.environ["BALLISTIC_EXE"]
    subprocess.run([exe, "simulate", config, "--participants", "2", "--seed", "3", "--out", str(tmp_path / "logs")],
                   check=True, capture_output=True)
    subprocess.run([exe, "report", str(tmp_path / "logs"), "--out", str(tmp_path / "report"), "--bootstrap", "20"],
                   check=True, capture_output=True)
    with open(tmp_path / "report" / "trials.csv", newline="") as f:
        tests = [row for row in csv.DictReader(f) if row["kind"] == "test"]
    assert len(tests) > 100
    groups = collections.Counter(row["level"] for row in tests)
    grid = {round(float(text) * 40) for text in groups}
    assert len(groups) == len(grid)  # one text per true level
    for text in groups:
        assert float(text) == round(float(text) * 40) / 40, text
        assert len(text) <= 5, text  # written as the grid makes it: 0.35, not 0.3499999999999999


def test_check_design_on_a_dask_cluster_equals_check_design(tmp_path):
    """examples/python/check_design_dask.py on a LocalCluster of 2 workers gives check-design's
    figures for the same 40 studies, number for number."""
    root = os.path.join(os.path.dirname(__file__), "..", "..")
    config = os.path.join(root, "examples", "study1-acceleration.toml")
    size = ["--studies", "40", "--participants", "2", "--bootstrap", "20"]
    # With 2 participants a study can give no threshold, which fails study 1's tolerances: exit 1,
    # with the figures printed all the same.
    run = subprocess.run([os.environ["BALLISTIC_EXE"], "check-design", config, *size, "--json"], capture_output=True, text=True)
    cli = json.loads(run.stdout)
    assert run.returncode == (0 if cli["ok"] else 1), run.stderr
    dask = json.loads(subprocess.run(["/usr/bin/python3", os.path.join(root, "examples", "python", "check_design_dask.py"),
                                      config, *size, "--workers", "2"], check=True, capture_output=True, text=True,
                                     cwd=tmp_path).stdout)
    assert dask == cli
    assert len(dask["conditions"]) == 4
    one = ballistic.simulate_study(config, None, 2, index=3, bootstrap=20)
    assert one["study"] == 3 and len(one["conditions"]) == 4
