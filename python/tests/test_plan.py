import json
import subprocess

import pytest

import strata


@pytest.fixture(scope="module")
def session(h_gt):
    return strata.Session(str(h_gt))


def test_image_to_plan_agrees_with_the_cli(cli, perceiver, session, bgr, image_path, h_gt):
    r = session.plan(perceiver.perceive(bgr))
    out = subprocess.run([cli, "plan", "--json", "--rules", str(h_gt), "--atoms", str(image_path)],
                         capture_output=True, text=True)
    ref = json.loads(out.stdout)
    assert (r.best is None) == (ref["best"] is None if "best" in ref else ref.get("plan") is None)
    best = ref["best"] if "best" in ref else ref["plan"]
    assert r.best is not None
    assert abs(r.best.probability - best["probability"]) <= 1e-9
    assert r.best.towers == [{"site": t["site"], "blocks": t["blocks"]} for t in best["towers"]]
    assert len(r.alternatives) == len(ref["alternatives"])
    for a, b in zip(r.alternatives, ref["alternatives"]):
        assert abs(a.probability - b["probability"]) <= 1e-9
    # The plan's own JSON is the CLI's.
    assert json.loads(r.best.to_json()) == best


def test_result_parts(perceiver, session, bgr):
    r = session.plan(perceiver.perceive(bgr))
    p = r.best
    assert r.exact and r.reason == ""
    assert [len(t["blocks"]) for t in p.towers] == [2, 3, 4]
    assert p.actions[0].startswith("pick(") and p.actions[1].startswith("place(")
    assert len(p.actions) == 2 * 9
    assert p.explanation and {"atom", "p", "gain", "if_true", "p_goal_if_true", "p_goal_if_false"} <= set(p.explanation[0])
    probs = [p.probability] + [a.probability for a in r.alternatives]
    assert probs == sorted(probs, reverse=True)
    assert set(r.stages) == {"atoms", "towers", "sites"} and r.stages["towers"]
    assert r.stats["total_ms"] > 0 and r.stats["candidates"]
    assert "Plan P=" in repr(p) and "alternatives" in repr(r)
    json.loads(r.to_json())
    # Keyword options for one call.
    one = session.plan(perceiver.perceive(bgr), k=0, heights=[2])
    assert one.alternatives == [] and [len(t["blocks"]) for t in one.best.towers] == [2]
    assert session.options["heights"] == [2, 3, 4] and session.options["k"] == 3


def test_atoms_as_text_and_dicts(perceiver, session, bgr):
    seen = perceiver.perceive(bgr)
    a = session.plan(seen)
    b = session.plan(seen.to_problog())  # 6 digits: close, not equal
    assert b.best.probability == pytest.approx(a.best.probability, abs=1e-5)
    c = session.plan(seen.atoms, seen.groups)
    assert c.best.probability == pytest.approx(a.best.probability, abs=1e-12)
    assert c.stats["reused"]  # same atoms as the previous frame: only re-weighed


def test_rules_as_text_and_errors(source_dir, h_gt, tmp_path):
    s = strata.Session(h_gt.read_text(), heights=[2], k=1)
    r = s.plan({"block(b1)": 0.9, "block(b2)": 0.8})
    assert r.best is None and r.reason
    with pytest.raises(strata.PlanError) as ei:
        strata.Session("p :- q(.\n", bk=False, objective=False)
    assert ei.value.line == 1
    bad = tmp_path / "bad.pl"
    bad.write_text("% ok\nfoo(X :- .\n")
    with pytest.raises(strata.Error) as ei:
        strata.Session(bad, bk=False, objective=False)
    assert ei.value.file == str(bad) and ei.value.line == 2
    with pytest.raises(ValueError):
        strata.Session(h_gt, bk=tmp_path / "none.pl")
    with pytest.raises(ValueError):
        strata.Session(h_gt, heights=[0])
    with pytest.raises(ValueError):
        strata.Session(h_gt, grounding="magic")
    s2 = strata.Session(h_gt)
    with pytest.raises(ValueError):
        s2.plan("0.5::block(b1).\ngoal_heights([2]).\n")
    with pytest.raises(TypeError):
        s2.plan(12)
    with pytest.raises(strata.PlanError):
        s2.plan("0.5::block(b1")


def test_task_folder(perceiver, bgr, h_gt, tmp_path):
    # A task folder (datasets/block_assembly is one) gives the Perceiver its world, catalogue and
    # calibration and the Session its bk.pl and objective.pl: the same plan as the defaults.
    task = h_gt.parent
    via_task = strata.Perceiver(task=task).perceive(bgr)
    default = perceiver.perceive(bgr)
    assert via_task.atoms == default.atoms
    a = strata.Session(str(h_gt), task=task).plan(via_task).best
    b = strata.Session(str(h_gt)).plan(default).best
    assert a.probability == b.probability and a.towers == b.towers
    with pytest.raises(ValueError, match="not both"):
        strata.Perceiver(h_gt.parent.parent, task=task)
    with pytest.raises(ValueError, match="not both"):
        strata.Session(str(h_gt), task=task, data_dir=h_gt.parent.parent)
    empty = tmp_path / "empty-task"
    empty.mkdir()
    with pytest.raises(ValueError, match="has no bk.pl"):
        strata.Session(str(h_gt), task=empty)
    with pytest.raises(strata.Error, match="empty-task.*cannot open"):
        strata.Perceiver(task=empty)


def test_a_second_world_from_its_task_folder(cli, source_dir, tmp_path):
    # datasets/bin_sorting: groups tied to their bins (task.json "plan"), heights from its test goal.
    task = source_dir / "datasets" / "bin_sorting"
    text = (task / "atoms_example.pl").read_text()
    lines = [l.split("%")[0].strip() for l in text.splitlines()]
    crisp = "\n".join(l for l in lines if l.startswith("size("))
    weighted = "\n".join(l for l in lines if l and not l.startswith("size("))
    rules = tmp_path / "rules.pl"
    rules.write_text((task / "h_gt.pl").read_text() + "\n" + crisp + "\n")
    s = strata.Session(str(rules), task=str(task))
    r = s.plan(weighted)
    assert r.best is not None, r.reason
    out = subprocess.run([cli, "plan", "--json", "--task", str(task), "--rules", str(task / "h_gt.pl"),
                          "--atoms", str(task / "atoms_example.pl")], capture_output=True, text=True)
    ref = json.loads(out.stdout)["plan"]
    assert abs(r.best.probability - ref["probability"]) <= 1e-9
    assert r.best.towers == [{"site": t["site"], "blocks": t["blocks"]} for t in ref["towers"]]
    assert [len(t["blocks"]) for t in r.best.towers] == [4, 2, 2]
