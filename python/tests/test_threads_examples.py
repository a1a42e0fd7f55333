import concurrent.futures
import json
import os
import subprocess
import sys
import threading
import time

import pytest

import strata


def frames(rendered):
    cv2 = pytest.importorskip("cv2")
    return [cv2.imread(str(p), cv2.IMREAD_COLOR) for p in sorted(rendered.glob("*.png"))]


def test_threads_share_a_perceiver_and_get_the_same_results(perceiver, rendered, h_gt):
    imgs = frames(rendered) * 3
    seq = [perceiver.perceive(i).atoms for i in imgs]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        par = list(pool.map(lambda i: perceiver.perceive(i).atoms, imgs))
    assert par == seq
    local = threading.local()

    def plan(img):
        if not hasattr(local, "s"):
            local.s = strata.Session(h_gt, k=0)
        return local.s.plan(perceiver.perceive(img)).best.probability

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        probs = list(pool.map(plan, imgs))
    ref = strata.Session(h_gt, k=0)
    assert probs == [ref.plan(perceiver.perceive(i)).best.probability for i in imgs]


def test_an_object_used_by_two_threads_at_once_refuses_the_second():
    e = strata.Engine()
    errors = []
    started = threading.Event()

    def long_query():
        q = e.query("between(1, inf, _), fail", timeout=1.0)
        started.set()
        try:
            list(q)  # one answer step of a second, without the GIL
        except strata.LimitExceeded as x:
            errors.append(x.limit)

    t = threading.Thread(target=long_query)
    t.start()
    started.wait()
    refused = None
    deadline = time.monotonic() + 0.9
    while refused is None and time.monotonic() < deadline:
        try:
            e.consult_string("p.")  # until the other thread is inside its answer step
        except RuntimeError as x:
            refused = str(x)
        time.sleep(0.01)
    t.join()
    assert refused is not None and "in use by another thread" in refused
    assert errors == ["time"]
    e.consult_string("p.")  # free again
    assert e.prove("p")


def run_example(source_dir, *args):
    env = dict(os.environ)
    return subprocess.run([sys.executable, str(source_dir / "examples" / "python" / "capture_loop.py"), *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=600)


def test_capture_loop_example(source_dir, rendered, h_gt, perceiver, tmp_path):
    pytest.importorskip("cv2")
    out = tmp_path / "drawn"
    r = run_example(source_dir, rendered, "--rules", h_gt, "--out", out, "-j", "2")
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert [x["frame"] for x in lines] == sorted(p.stem for p in rendered.glob("*.png"))
    s = strata.Session(h_gt, k=1)
    for line, img in zip(lines, frames(rendered)):
        best = s.plan(perceiver.perceive(img)).best
        assert line["probability"] == best.probability and line["towers"] == best.towers
        assert line["blocks"]
    import cv2
    for x in lines:
        drawn = cv2.imread(str(out / (x["frame"] + ".png")))
        assert drawn is not None and drawn.shape == frames(rendered)[0].shape
    t = run_example(source_dir, rendered, "--rules", h_gt, "--out", tmp_path / "text", "--text")
    assert t.returncode == 0, t.stderr
    report = (tmp_path / "text" / (lines[0]["frame"] + ".txt")).read_text()
    assert "plan P = " in report and "actions: pick(" in report


def test_robustness_sweep_example(source_dir, cli, h_gt, tmp_path):
    pytest.importorskip("matplotlib")
    script = source_dir / "examples" / "python" / "robustness_sweep.py"
    r = subprocess.run([sys.executable, str(script), "--cli", cli, "--rules", str(h_gt), "--out", str(tmp_path),
                        "--levels", "0,3", "--scenes", "2"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    sweep = json.loads((tmp_path / "sweep.json").read_text())
    assert [x["level"] for x in sweep["levels"]] == [0, 3]
    clean, noisy = sweep["levels"]
    assert clean["success_rate"] == 1.0 and clean["mean_probability"] > 0.9
    assert noisy["mean_probability"] < clean["mean_probability"]
    assert (tmp_path / "sweep.png").stat().st_size > 1000
    # The judge refuses a plan in a world without its blocks.
    import importlib.util
    spec = importlib.util.spec_from_file_location("robustness_sweep", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    perceiver = strata.Perceiver()
    img = mod.read_bgr(sorted((tmp_path / "pixel_0").glob("*.png"))[0])
    best = strata.Session(h_gt, k=0).plan(perceiver.perceive(img)).best
    program = "".join((h_gt.parent / f).read_text() + "\n" for f in ("bk.pl", "h_gt.pl", "objective.pl"))
    truth = json.loads(sorted((tmp_path / "pixel_0").glob("*.json"))[0].read_text())
    assert mod.judge(program, truth, best, [2, 3, 4])
    assert not mod.judge(program, {"true_atoms": []}, best, [2, 3, 4])


def loop_rate(seconds=0.05):
    n, end = 0, time.perf_counter() + seconds
    while time.perf_counter() < end:
        n += 1
    return n / seconds


def python_progress_during(call):
    """The share of its own speed at which a Python loop in this thread runs while `call` runs in
    another thread: near 0 if the call holds the GIL (the loop gets a switch interval or two
    before the call starts, then waits), a good part of 1 if the call releases it."""
    base = loop_rate()
    done = threading.Event()
    started = threading.Event()

    def run():
        started.set()
        try:
            call()
        finally:
            done.set()

    t = threading.Thread(target=run)
    t0 = time.perf_counter()  # (a call holding the GIL blocks this thread from here to its end)
    t.start()
    started.wait()
    n = 0
    while not done.is_set():
        n += 1
        time.perf_counter()  # (the same loop body as loop_rate's)
    elapsed = time.perf_counter() - t0
    t.join()
    return n / elapsed / base


def test_long_calls_release_the_gil(perceiver, rendered, h_gt):
    # Not a speed test: a call holding the GIL for its 0.3 s or more leaves the loop under 2% of
    # its speed (measured: 0.5%), one releasing it leaves it most of it even on a busy machine.
    import re
    assert python_progress_during(lambda: re.match("(a*)*b", "a" * 23)) < 0.05  # holds the GIL
    e = strata.Engine()
    assert python_progress_during(lambda: pytest.raises(strata.LimitExceeded, lambda: list(
        e.query("between(1, inf, _), fail", timeout=0.5)))) > 0.2
    imgs = frames(rendered)
    assert python_progress_during(lambda: [perceiver.perceive(imgs[0]) for _ in range(20)]) > 0.2
    s = strata.Session(h_gt, k=0)
    seen = perceiver.perceive(imgs[0])
    assert python_progress_during(lambda: [s.plan(seen, heights=[2, 3, 4][: 1 + i % 3]) for i in range(30)]) > 0.2
    assert python_progress_during(lambda: strata.batch([sorted(rendered.glob("*.png"))[0]] * 12, h_gt, jobs=1)) > 0.2
    pl = strata.ProbLog("p(N) :- between(1, 40000, N). q :- p(_). query(q).")
    assert python_progress_during(pl.probabilities) > 0.2
