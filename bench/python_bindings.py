#!/usr/bin/env python3
"""The Python bindings' figures (a benchmark, not a test; docs/python.md quotes them):

1. Threads: N rendered frames perceived by one thread, then by two threads of a
   ThreadPoolExecutor sharing one strata.Perceiver (perceive releases the GIL). Goal: >= 1.5x
   on a 2-core machine.
2. Overhead: per frame, Perceiver.perceive + Session.plan called from Python against the same
   two C++ calls in `strata batch -j 1` (its per-image perceive_ms and plan_ms: the C++ library
   with no Python), on the same frames with the same rules, heights and k. Goal: <= 5%.

    PYTHONPATH=build/python python3 bench/python_bindings.py [--cli build/bin/strata] [--frames 16] [--reps 3]

Each figure is the best of --reps runs (the machine is shared: the minimum is the least disturbed).
"""
import argparse
import concurrent.futures
import json
import pathlib
import subprocess
import sys
import tempfile
import threading
import time

import numpy

import strata

try:
    import cv2
except ImportError:
    sys.exit("bench/python_bindings.py needs OpenCV-Python to read the frames (python3-opencv)")

HERE = pathlib.Path(__file__).resolve().parents[1]


def best_of(reps, f):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=str(HERE / "build" / "bin" / "strata"))
    ap.add_argument("--frames", type=int, default=16)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--rules", default=str(HERE / "datasets" / "block_assembly" / "h_gt.pl"))
    args = ap.parse_args()
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="strata-pybench-"))
    frames_dir = tmp / "frames"
    subprocess.run([args.cli, "render", "--seed", "7", "--count", str(args.frames), "--out", str(frames_dir)],
                   check=True, capture_output=True)
    paths = sorted(frames_dir.glob("*.png"))
    images = [cv2.imread(str(p), cv2.IMREAD_COLOR) for p in paths]
    perceiver = strata.Perceiver()
    perceiver.perceive(images[0])  # warm up (detector pools, pages)

    # 1. Threads.
    def one():
        for img in images:
            perceiver.perceive(img)

    def two():
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            list(pool.map(perceiver.perceive, images))

    t1 = best_of(args.reps, one)
    c0, w0 = time.process_time(), time.perf_counter()
    t2 = best_of(args.reps, two)
    cores = (time.process_time() - c0) / (time.perf_counter() - w0)
    print("perceive, %d frames of %dx%d: 1 thread %.1f ms/frame, 2 threads %.1f ms/frame: speed-up %.2fx (goal >= 1.5x); "
          "the 2 threads kept %.2f cores busy" % (len(images), images[0].shape[1], images[0].shape[0],
                                                  1000 * t1 / len(images), 1000 * t2 / len(images), t1 / t2, cores))
    with open("/proc/loadavg") as f:
        print("load average before the run: %s (other work on the cores caps the speed-up)" % f.read().split()[0])

    # 2. Overhead against the C++ calls of strata batch -j 1 (k = 1, heights 2,3,4: batch's defaults).
    session = strata.Session(args.rules, k=1)
    session.plan(perceiver.perceive(images[0]))

    # Per frame, the best of --reps: Python's perceive + plan calls, and the C++ perceive_ms +
    # plan_ms of strata batch -j 1 (its first frame, which also builds its Session, is left out
    # of both sums, as Python's Session was built before the runs).
    py_ms = [float("inf")] * len(images)
    for _ in range(args.reps):
        for i, img in enumerate(images):
            t0 = time.perf_counter()
            session.plan(perceiver.perceive(img))
            py_ms[i] = min(py_ms[i], 1000 * (time.perf_counter() - t0))
    t_py = sum(py_ms) / 1000
    cpp_ms = [float("inf")] * len(images)
    for _ in range(args.reps):
        out = tmp / "batch.jsonl"
        if out.exists():
            out.unlink()
        subprocess.run([args.cli, "batch", str(frames_dir), "--rules", args.rules, "--out", str(out), "-j", "1",
                        "--quiet"], check=True, capture_output=True)
        lines = [json.loads(x) for x in out.read_text().splitlines()]
        for i, x in enumerate(lines):
            cpp_ms[i] = min(cpp_ms[i], x["timings"]["perceive_ms"] + x["timings"]["plan_ms"])
    # What the machine gives two threads now: the C++ batch's own speed-up, -j 2 against -j 1.
    walls = {}
    for j in (1, 2):
        runs = []
        for _ in range(args.reps):
            out = tmp / ("batch-j%d.jsonl" % j)
            if out.exists():
                out.unlink()
            t0 = time.perf_counter()
            subprocess.run([args.cli, "batch", str(frames_dir), "--rules", args.rules, "--out", str(out), "-j", str(j),
                            "--quiet"], check=True, capture_output=True)
            runs.append(time.perf_counter() - t0)
        walls[j] = min(runs)
    local = threading.local()

    def frame(img):
        if not hasattr(local, "s"):
            local.s = strata.Session(args.rules, k=1)
        return local.s.plan(perceiver.perceive(img))

    def py_two():
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            list(pool.map(frame, images))

    py_two()  # each thread's Session compiled once
    t_py2 = best_of(args.reps, py_two)
    print("perceive + plan, 2 threads against 1: Python %.2fx; C++ strata batch -j 2 against -j 1 (whole process) %.2fx"
          % (t_py / t_py2, walls[1] / walls[2]))
    n = len(images) - 1
    py_sum, cpp_sum = sum(py_ms[1:]), sum(cpp_ms[1:])
    print("perceive + plan per frame (frames 2..%d, best of %d each): Python %.2f ms, C++ (strata batch -j 1) %.2f ms: "
          "overhead %+.1f%% (goal <= 5%%)" % (len(images), args.reps, py_sum / n, cpp_sum / n,
                                            100 * (py_sum - cpp_sum) / cpp_sum))

    # The binding's own cost, directly: Session.plan's wall time in Python against the C++ plan's
    # own clock (stats total_ms), and a whole perceive call on a 1 x 1 image (an upper bound on
    # the fixed cost of the call: argument checks, the cv::Mat header, the GIL, the result).
    seen = [perceiver.perceive(img) for img in images]
    gaps = []
    for s in seen:
        t0 = time.perf_counter()
        r = session.plan(s)
        gaps.append((time.perf_counter() - t0) * 1000 - r.stats["total_ms"])
    tiny = numpy.zeros((1, 1), numpy.uint8)
    t_tiny = best_of(args.reps, lambda: [perceiver.perceive(tiny) for _ in range(1000)]) / 1000
    per_frame = 1000 * t_py / len(images)
    fixed = sorted(gaps)[len(gaps) // 2] + 1000 * t_tiny
    print("binding cost per frame: plan %.3f ms beyond the C++ plan's clock (median), perceive call on a 1x1 image "
          "%.3f ms: %.3f ms, %.2f%% of a frame's %.2f ms" % (sorted(gaps)[len(gaps) // 2], 1000 * t_tiny, fixed,
                                                             100 * fixed / per_frame, per_frame))


if __name__ == "__main__":
    main()
