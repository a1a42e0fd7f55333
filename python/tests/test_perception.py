import numpy as np
import pytest

import strata


def test_perceive_bgr_and_grey(perceiver, bgr):
    r = perceiver.perceive(bgr)
    assert r.detections, "the rendered scene has blocks"
    d = r.detections[0]
    assert set(d) >= {"id", "block", "hamming", "margin", "p_correct", "site", "level", "corners", "center",
                      "attributes"}
    assert len(d["corners"]) == 4 and all(len(c) == 2 for c in d["corners"])
    assert 0 <= d["p_correct"] <= 1 and d["block"] == "b%d" % d["id"]
    for x in r.detections:  # a site and a level on the grid, None off it
        assert (x["site"] is None) == (x["level"] is None)
        assert x["level"] is None or x["level"].startswith("z")
    assert r.atoms and all(0 <= p <= 1 for p in r.atoms.values())
    assert any(a.startswith("block(") for a in r.atoms)
    assert r.groups and {"name", "atoms", "condition"} <= set(r.groups[0])
    assert r.sites and {"site", "seen", "p_blocked"} <= set(r.sites[0])
    text = r.to_problog()
    assert "::block(" in text and text.count("\n") >= len(r.atoms)
    assert r.to_json().startswith("[")
    assert "detections" in repr(r)
    grey = np.ascontiguousarray(bgr[:, :, 1])
    g = perceiver.perceive(grey)
    assert {x["id"] for x in g.detections} == {x["id"] for x in r.detections}
    assert perceiver.perceive(grey[:, :, None]).atoms == g.atoms  # H x W x 1


def test_perceive_reads_the_array_in_place(perceiver, bgr):
    # A crop of a larger frame (rows padded) is taken without copying, and gives the same result
    # as the frame itself.
    big = np.zeros((bgr.shape[0] + 20, bgr.shape[1] + 30, 3), np.uint8)
    big[10:10 + bgr.shape[0], 5:5 + bgr.shape[1]] = bgr
    view = big[10:10 + bgr.shape[0], 5:5 + bgr.shape[1]]
    assert not view.flags["C_CONTIGUOUS"]
    assert perceiver.perceive(view).atoms == perceiver.perceive(bgr).atoms
    assert perceiver.perceive(np.asarray(bgr, dtype=np.dtype("B"))).atoms == perceiver.perceive(bgr).atoms
    ro = bgr.copy()
    ro.setflags(write=False)
    assert perceiver.perceive(ro).atoms == perceiver.perceive(bgr).atoms


@pytest.mark.parametrize("bad, exc, words", [
    (np.zeros((48, 64, 3), np.float32), TypeError, "uint8"),
    (np.zeros((48, 64, 3), np.uint16), TypeError, "uint8"),
    (np.zeros((48, 64, 3), np.int8), TypeError, "uint8"),
    (np.zeros((48, 64, 3), bool), TypeError, "uint8"),
    (np.zeros((48, 64, 4), np.uint8), ValueError, "BGRA"),
    (np.zeros((48, 64, 2), np.uint8), ValueError, "channels"),
    (np.zeros((2, 48, 64, 3), np.uint8), ValueError, "dimensions"),
    (np.zeros((48,), np.uint8), ValueError, "dimensions"),
    (np.zeros((0, 64, 3), np.uint8), ValueError, "empty"),
    (np.zeros((48, 128, 3), np.uint8)[:, ::2], ValueError, "contiguous"),
    (np.zeros((48, 64, 3), np.uint8)[::-1], ValueError, "contiguous"),
    (np.zeros((3, 48, 64), np.uint8).transpose(1, 2, 0), ValueError, "contiguous"),
    ([[0, 1], [2, 3]], TypeError, "numpy.ndarray"),
    ("image.png", TypeError, "numpy.ndarray"),
])
def test_bad_arrays_raise_clear_errors(perceiver, bad, exc, words):
    with pytest.raises(exc) as ei:
        perceiver.perceive(bad)
    assert words in str(ei.value)


def test_small_and_blank_images_are_fine(perceiver):
    assert perceiver.perceive(np.zeros((1, 1), np.uint8)).detections == []
    r = perceiver.perceive(np.full((120, 160, 3), 255, np.uint8))
    assert r.detections == [] and not any(a.startswith("block(") for a in r.atoms)


def test_perceive_detections_from_another_detector(perceiver, bgr):
    r = perceiver.perceive(bgr)
    dets = [{"id": d["id"], "corners": d["corners"], "hamming": d["hamming"], "margin": d["margin"]}
            for d in r.detections]
    again = perceiver.perceive_detections(dets, bgr)
    assert [d["id"] for d in again.detections] == [d["id"] for d in r.detections]
    assert [d["site"] for d in again.detections] == [d["site"] for d in r.detections]
    for a, b in zip(again.detections, r.detections):
        assert a["p_correct"] == pytest.approx(b["p_correct"], abs=0.05)
    blind = perceiver.perceive_detections(dets)  # no image: no attributes, sites at the prior
    assert all(d["attributes"] == {} for d in blind.detections)
    with pytest.raises(ValueError):
        perceiver.perceive_detections([{"id": 1, "corners": [(0, 0)]}])
    with pytest.raises(TypeError):
        perceiver.perceive_detections([3])


def test_perceiver_options(source_dir):
    p = strata.Perceiver(population="plain")
    assert p.camera_size[0] > 0 and "catalogue" in repr(p)
    with pytest.raises(ValueError):
        strata.Perceiver(population="nosuch")
    with pytest.raises(strata.PerceptionError) as ei:
        strata.Perceiver("/nonexistent")
    assert "/nonexistent" in ei.value.path
    assert strata.default_data_dir()


def test_a_task_folders_predicates_and_attributes(source_dir, cli, tmp_path):
    # datasets/bin_sorting: items, its catalogue's constants, category from the texture, size read
    # from the catalogue through the tag id; the same atoms as `strata perceive --task`.
    import subprocess
    cv2 = pytest.importorskip("cv2")
    task = source_dir / "datasets" / "bin_sorting"
    subprocess.run([cli, "render", "--task", str(task), "--seed", "2", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    image = tmp_path / "workspace_2.png"
    p = strata.Perceiver(task=str(task))
    seen = p.perceive(cv2.imread(str(image)))
    names = {a.split("(")[0] for a in seen.atoms}
    assert "item" in names and "block" not in names, names
    groups = {g["name"].split("(")[0] for g in seen.groups}
    assert {"category", "color", "shape", "size"} <= groups, groups
    out = subprocess.run([cli, "perceive", "--task", str(task), str(image), "--emit", "problog",
                          "--out", str(tmp_path / "a.jsonl")], capture_output=True, text=True, check=True)
    assert "::item(o" in out.stdout and "::size(o" in out.stdout and "::category(o" in out.stdout
