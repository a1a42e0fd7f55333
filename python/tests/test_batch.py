import json
import shutil
import subprocess

import pytest

import strata


def test_batch_agrees_with_the_cli(cli, rendered, h_gt, tmp_path):
    out = tmp_path / "cli.jsonl"
    subprocess.run([cli, "batch", str(rendered), "--rules", str(h_gt), "--out", str(out), "-j", "1", "--quiet"],
                   check=True, capture_output=True)
    ref = [json.loads(x) for x in out.read_text().splitlines()]
    got = strata.batch(rendered, h_gt, jobs=2)
    assert [g["image"] for g in got] == [r["image"] for r in ref]
    for g, r in zip(got, ref):
        assert "error" not in g, g.get("error")
        assert abs(g["result"].best.probability - r["plan"]["probability"]) <= 1e-9
        assert g["result"].best.towers == [{"site": t["site"], "blocks": t["blocks"]} for t in r["plan"]["towers"]]
        assert len(g["result"].alternatives) == len(r["alternatives"]) == 1  # k = 1, as strata batch
        assert [d["id"] for d in g["perceived"].detections] == [d["id"] for d in r["detections"]]
        assert g["timings"]["perceive_ms"] > 0 and g["timings"]["plan_ms"] > 0


def test_batch_of_paths_with_a_bad_image(rendered, h_gt, perceiver, tmp_path):
    good = sorted(rendered.glob("*.png"))[0]
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    got = strata.batch([str(good), bad], h_gt, jobs=1, perceiver=perceiver, k=0, heights=[2, 3])
    assert got[0]["image"] == str(good) and got[0]["result"].best is not None
    assert [len(t["blocks"]) for t in got[0]["result"].best.towers] == [2, 3]
    assert got[1] == {"image": str(bad), "error": str(bad) + ": not a PNG, JPEG, BMP, PGM or PPM image"}
    assert strata.batch([], h_gt) == []
    with pytest.raises(ValueError):
        strata.batch(tmp_path / "nosuch", h_gt)
    with pytest.raises(ValueError):
        strata.batch([], h_gt, jobs=0)
    with pytest.raises(TypeError):
        strata.batch([], h_gt, perceiver="not a perceiver")
    with pytest.raises(strata.PlanError):
        strata.batch([], "p :- q(.", bk=False, objective=False)
