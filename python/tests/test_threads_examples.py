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
