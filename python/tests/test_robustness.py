import json
import subprocess

import pytest

import strata


def test_robustness_agrees_with_the_cli(cli, tmp_path):
    done = []
    r = strata.robustness(["tagsize"], levels=[0, 1.5], scenes=2, seed=5, jobs=2,
                          progress=lambda d, t: done.append((d, t)))
    assert len(r["sweeps"]) == 1 and "summary" not in r
    s = r["sweeps"][0]
    assert s["knob"] == "tagsize" and s["errors"] == 0
    assert set(s["files"]) == {"robustness.json", "scenes.jsonl", "robustness.svg", "reliability.svg"}
    assert json.loads(s["files"]["robustness.json"]) == s["result"]
    assert done[-1] == (4, 4) and len(done) == 4
    out = tmp_path / "rob"
    subprocess.run([cli, "robustness", "--noise", "tagsize", "--levels", "0,1.5", "--scenes", "2", "--seed", "5",
                    "--out", str(out)], check=True, capture_output=True)
    for name, text in s["files"].items():
        assert (out / name).read_text() == text, name
    assert "probabilistic" in s["report"] and "crisp" in s["report"]


def test_robustness_several_knobs_and_errors():
    r = strata.robustness(["pixel", "contrast"], levels=[0], scenes=1, seed=2)
    assert [s["knob"] for s in r["sweeps"]] == ["pixel", "contrast"]
    assert "summary.json" in r["summary_files"] and r["summary"]
    with pytest.raises(ValueError):
        strata.robustness([])
    with pytest.raises(strata.WorldError, match="unknown knob 'sparkle'"):
        strata.robustness(["pixel+sparkle"], levels=[0], scenes=1)
    with pytest.raises(strata.WorldError, match="ascending"):
        strata.robustness(["pixel"], levels=[1, 0], scenes=1)
    with pytest.raises(strata.PlanError):
        strata.robustness(["pixel"], levels=[0], scenes=1, rules="this is not :- prolog(")
