#!/usr/bin/env python3
"""A capture loop: perceive and plan every frame of a folder of images (or a video file), and
draw the plan and each block's probability onto the frame.

    PYTHONPATH=build/python python3 examples/python/capture_loop.py FRAMES --rules RULES.pl --out OUT

FRAMES is a folder of images (.png, .jpg) or a video file (read with cv2.VideoCapture). For each
frame the script writes OUT/<name>.png with the plan drawn on it (each detected block outlined,
labelled with P(block) and, when it is in the plan, its tower; the plan's probability at the top)
and one JSON line per frame on stdout: {"frame", "probability", "towers", "actions", "blocks"}. With
--text, or without
OpenCV-Python (Debian python3-opencv) it reads PNG frames through matplotlib and writes
OUT/<name>.txt instead of drawing. -j N perceives and plans N frames at once (a thread each: the
calls release the GIL; each thread has its own strata.Session).
"""
import argparse
import concurrent.futures
import json
import os
import pathlib
import sys
import threading

import numpy as np

import strata

try:
    import cv2
except ImportError:  # text output only
    cv2 = None


def frames(source):
    """Yields (name, BGR uint8 array) for every frame of a folder or a video file."""
    src = pathlib.Path(source)
    if src.is_dir():
        for p in sorted(src.iterdir()):
            if p.suffix.lower() not in (".png", ".jpg", ".jpeg"):
                continue
            if cv2 is not None:
                img = cv2.imread(str(p), cv2.IMREAD_COLOR)
            else:
                import matplotlib.image
                rgb = matplotlib.image.imread(str(p))
                if rgb.dtype != np.uint8:
                    rgb = (rgb * 255 + 0.5).astype(np.uint8)
                img = np.ascontiguousarray(rgb[:, :, 2::-1]) if rgb.ndim == 3 else rgb
            if img is not None:
                yield p.stem, img
        return
    if cv2 is None:
        sys.exit("capture_loop: reading a video needs OpenCV-Python (python3-opencv)")
    cap = cv2.VideoCapture(str(src))
    i = 0
    while True:
        ok, img = cap.read()
        if not ok:
            break
        yield "%s_%05d" % (src.stem, i), img
        i += 1


def draw(img, seen, result):
    """The plan and the blocks' probabilities drawn on a copy of the frame."""
    out = img.copy() if img.ndim == 3 else cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    tower_of = {}
    if result.best is not None:
        for i, t in enumerate(result.best.towers):
            for level, b in enumerate(t["blocks"]):
                tower_of[b] = (i, level)
    for d in seen.detections:
        p_block = seen.atoms.get("block(%s)" % d["block"], 0.0)
        pts = np.array(d["corners"], np.int32).reshape(-1, 1, 2)
        in_plan = d["block"] in tower_of
        colour = (0, 200, 0) if in_plan else (0, 160, 255)
        cv2.polylines(out, [pts], True, colour, 2)
        label = "%s %.2f" % (d["block"], p_block)
        if in_plan:
            i, level = tower_of[d["block"]]
            label += " T%d.%d" % (i + 1, level + 1)
        x, y = int(d["center"][0]), int(d["center"][1])
        cv2.putText(out, label, (x - 30, y - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, label, (x - 30, y - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
    if result.best is not None:
        head = "plan P = %.4f" % result.best.probability
        lines = [head] + ["T%d @ %s: %s" % (i + 1, t["site"], " ".join(t["blocks"]))
                          for i, t in enumerate(result.best.towers)]
    else:
        lines = ["no plan: " + result.reason]
    for i, line in enumerate(lines):
        cv2.putText(out, line, (8, 18 + 16 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 3, cv2.LINE_AA)
        cv2.putText(out, line, (8, 18 + 16 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (40, 40, 40), 1, cv2.LINE_AA)
    return out


def text_report(seen, result):
    lines = ["%s: P(block) = %.4f, site %s, level %s" % (d["block"], seen.atoms.get("block(%s)" % d["block"], 0.0),
                                                        d["site"], d["level"]) for d in seen.detections]
    if result.best is None:
        lines.append("no plan: " + result.reason)
    else:
        lines.append("plan P = %.6f" % result.best.probability)
        lines += ["tower %d at %s: %s" % (i + 1, t["site"], " ".join(t["blocks"]))
                  for i, t in enumerate(result.best.towers)]
        lines.append("actions: " + " ".join(result.best.actions))
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames", help="a folder of images or a video file")
    ap.add_argument("--rules", required=True, help="the rule set H (bk.pl and objective.pl are found beside it "
                                                   "or in the data folder)")
    ap.add_argument("--out", required=True, help="folder for the annotated frames")
    ap.add_argument("--data", default=None, help="the data folder (default: strata.default_data_dir())")
    ap.add_argument("--heights", default="2,3,4")
    ap.add_argument("-j", type=int, default=1, help="frames in flight (threads)")
    ap.add_argument("--text", action="store_true", help="write OUT/<name>.txt reports even when cv2 is there")
    args = ap.parse_args(argv)
    heights = [int(h) for h in args.heights.split(",")]
    out_dir = pathlib.Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)

    perceiver = strata.Perceiver(args.data)  # thread-safe: one for all threads
    local = threading.local()  # a Session per thread

    def process(item):
        name, img = item
        if not hasattr(local, "session"):
            local.session = strata.Session(args.rules, data_dir=args.data, heights=heights, k=1)
        seen = perceiver.perceive(img)
        result = local.session.plan(seen)
        if cv2 is not None and not args.text:
            cv2.imwrite(str(out_dir / (name + ".png")), draw(img, seen, result))
        else:
            (out_dir / (name + ".txt")).write_text(text_report(seen, result))
        best = result.best
        return {"frame": name, "probability": best.probability if best else None,
                "towers": best.towers if best else None, "actions": best.actions if best else None,
                "blocks": {d["block"]: seen.atoms.get("block(%s)" % d["block"], 0.0) for d in seen.detections}}

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.j)) as pool:
        for line in pool.map(process, frames(args.frames)):
            print(json.dumps(line), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
