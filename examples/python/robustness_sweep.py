#!/usr/bin/env python3
"""A robustness sweep: how the plan's probability and its success in the true world change as
the images get worse, plotted with matplotlib.

    PYTHONPATH=build/python python3 examples/python/robustness_sweep.py --cli build/bin/strata \\
        --rules datasets/block_assembly/h_gt.pl --out OUT [--knob pixel] [--levels 0,1,2,3] [--scenes 4]

For each level of one noise knob (strata render --noise KNOB=LEVEL: pixel, blur, ...) the script
renders --scenes scenes (seeds 1..N, the same scenes at every level), perceives each image and
plans it (strata.Perceiver, strata.Session), and judges the best plan in the scene's true world:
a strata.Engine loaded with bk.pl, the rules, objective.pl and the scene's true atoms (its JSON
sidecar) proves objective(Towers, Sites) for the plan's towers and sites. It writes OUT/sweep.json
(per level: mean plan probability, success rate, per scene) and OUT/sweep.png (both against the
level; matplotlib's Agg backend, no display needed) and prints one line per level.
"""
import argparse
import json
import pathlib
import subprocess
import sys

import strata

try:
    import cv2
except ImportError:
    cv2 = None


def read_bgr(path):
    if cv2 is not None:
        return cv2.imread(str(path), cv2.IMREAD_COLOR)
    import matplotlib.image
    import numpy as np
    rgb = matplotlib.image.imread(str(path))
    if rgb.dtype != np.uint8:
        rgb = (rgb * 255 + 0.5).astype(np.uint8)
    return np.ascontiguousarray(rgb[:, :, 2::-1])


def judge(world_program, truth, plan, heights):
    """True when the plan's towers and sites satisfy the objective in the scene's true world."""
    e = strata.Engine(max_steps=10**7)
    e.consult_string(world_program, "world.pl")
    e.consult_string("".join("%s.\n" % a for a in truth["true_atoms"]), "true_atoms.pl")
    e.consult_string("goal_heights([%s]).\n" % ",".join(map(str, heights)), "goal.pl")
    towers = "[%s]" % ",".join("[%s]" % ",".join(t["blocks"]) for t in plan.towers)
    sites = "[%s]" % ",".join(t["site"] for t in plan.towers)
    return e.prove("objective(%s, %s)" % (towers, sites))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", required=True, help="the strata executable (for strata render)")
    ap.add_argument("--rules", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--knob", default="pixel")
    ap.add_argument("--levels", default="0,1,2,3")
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--heights", default="2,3,4")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    levels = [float(x) for x in args.levels.split(",")]
    heights = [int(h) for h in args.heights.split(",")]
    rules = pathlib.Path(args.rules)
    data = pathlib.Path(strata.default_data_dir()) / "block_assembly"
    bk = rules.parent / "bk.pl" if (rules.parent / "bk.pl").exists() else data / "bk.pl"
    objective = rules.parent / "objective.pl" if (rules.parent / "objective.pl").exists() else data / "objective.pl"
    world_program = bk.read_text() + "\n" + rules.read_text() + "\n" + objective.read_text() + "\n"

    perceiver = strata.Perceiver()
    session = strata.Session(rules, heights=heights, k=0)
    sweep = []
    for level in levels:
        frames = out / ("%s_%g" % (args.knob, level))
        noise = [] if level == 0 else ["--noise", "%s=%g" % (args.knob, level)]
        subprocess.run([args.cli, "render", "--seed", "1", "--count", str(args.scenes), "--out", str(frames)] + noise,
                       check=True, capture_output=True)
        scenes = []
        for png in sorted(frames.glob("*.png")):
            truth = json.loads(png.with_suffix(".json").read_text())
            result = session.plan(perceiver.perceive(read_bgr(png)))
            best = result.best
            scenes.append({"image": png.name, "probability": best.probability if best else 0.0,
                           "success": bool(best) and judge(world_program, truth, best, heights)})
        n = max(1, len(scenes))
        row = {"level": level, "mean_probability": sum(s["probability"] for s in scenes) / n,
               "success_rate": sum(s["success"] for s in scenes) / n, "scenes": scenes}
        sweep.append(row)
        print("%s=%g: mean P(plan) %.4f, success %.2f over %d scenes"
              % (args.knob, level, row["mean_probability"], row["success_rate"], len(scenes)), flush=True)
    (out / "sweep.json").write_text(json.dumps({"knob": args.knob, "levels": sweep}, indent=1))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.2))
    xs = [r["level"] for r in sweep]
    ax.plot(xs, [r["mean_probability"] for r in sweep], "o-", label="mean P(best plan)")
    ax.plot(xs, [r["success_rate"] for r in sweep], "s--", label="success in the true world")
    ax.set_xlabel("%s noise level" % args.knob)
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("strata: plans under worse images (%d scenes a level)" % args.scenes)
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "sweep.png", dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
