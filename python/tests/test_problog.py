import math

import pytest

import strata

ALARM = """0.3::burglary. 0.2::earthquake.
alarm :- burglary. alarm :- earthquake.
0.9::calls(X) :- alarm, person(X).
person(john). person(mary).
query(alarm). query(calls(john)).
"""


def test_probabilities_set_probability_and_gradient():
    pl = strata.ProbLog(ALARM, "alarm.pl")
    p = pl.probabilities()
    assert list(p) == ["alarm", "calls(john)"]
    assert p["alarm"] == pytest.approx(0.44, abs=1e-12)
    assert p["calls(john)"] == pytest.approx(0.9 * 0.44, abs=1e-12)
    assert pl.log_probabilities()["alarm"] == pytest.approx(math.log(0.44))
    pl.set_probability("burglary", 0.5)
    assert pl.probabilities()["alarm"] == pytest.approx(1 - 0.5 * 0.8, abs=1e-12)
    g = pl.gradient("alarm")
    assert [x["atom"] for x in g][:2] == ["burglary", "earthquake"]  # largest |d| first
    assert g[0]["d"] == pytest.approx(0.8) and g[0]["p"] == pytest.approx(0.5)
    assert g[1]["d"] == pytest.approx(0.5)
    assert pl.gradient(0) == g
    assert len(pl.gradient(1)) >= 2
    with pytest.raises(KeyError):
        pl.gradient("nosuch")
    with pytest.raises(IndexError):
        pl.gradient(7)
    with pytest.raises(strata.ProbLogError):
        pl.set_probability("nosuch", 0.5)
    with pytest.raises(strata.ProbLogError):
        pl.set_probability("burglary", 1.5)
    assert repr(pl) == "<strata.ProbLog alarm.pl>"


def test_mpe_explain_sample_ground():
    pl = strata.ProbLog(ALARM)
    pl.add_evidence("calls(john)", True)
    post = pl.probabilities()
    assert post["alarm"] == pytest.approx(1.0)
    m = pl.mpe()
    assert m["facts"]["burglary"] is True and m["facts"]["earthquake"] is False
    assert 0 < m["p"] < 1
    ex = pl.explain("alarm", k=2)
    assert len(ex) == 2 and ex[0]["p"] >= ex[1]["p"]
    assert "burglary" in ex[0]["literals"]
    with pytest.raises(ValueError):
        pl.explain("alarm", k=0)
    # explain() after set_probability() uses the new probability.
    q = strata.ProbLog("0.3::a. 0.6::b. c :- a, b. query(c).")
    q.set_probability("a", 0.5)
    assert q.explain("c", k=1)[0]["p"] == pytest.approx(0.3)
    assert q.probabilities()["c"] == pytest.approx(0.3)
    s = strata.ProbLog(ALARM).sample(samples=2000, seed=1)
    p, lo, hi = s["alarm"]
    assert lo <= 0.44 <= hi and lo <= p <= hi
    text = strata.ProbLog(ALARM).ground()
    assert "burglary" in text and "alarm" in text
    assert "digraph" in strata.ProbLog(ALARM).circuit_dot()


def test_weighted_atoms_and_from_file(tmp_path):
    f = tmp_path / "w.pl"
    f.write_text("ok :- block(b1), material(b1, stone).\nquery(ok).\n")
    pl = strata.ProbLog.from_file(f)
    pl.add_weighted({"block(b1)": 0.9},
                    [{"name": "material(b1)", "atoms": {"material(b1,stone)": 0.5, "material(b1,glass)": 0.3},
                      "condition": "block(b1)"}])
    assert pl.probabilities()["ok"] == pytest.approx(0.45)
    pl2 = strata.ProbLog("ok :- a. query(ok).")
    pl2.add_weighted([("a", 0.25)])
    assert pl2.probabilities()["ok"] == pytest.approx(0.25)
    with pytest.raises(ValueError):
        strata.ProbLog("q. query(q).").add_weighted({"a": 1.5})
    with pytest.raises(TypeError):
        strata.ProbLog("q. query(q).").add_weighted("a")
    with pytest.raises(ValueError):
        strata.ProbLog("q. query(q).").add_weighted({}, [{"atoms": {"a": 0.7, "b": 0.6}}])


def test_errors_are_located():
    with pytest.raises(strata.ProbLogError) as ei:
        strata.ProbLog("a.\n1.5::b.\nquery(b).\n", "bad.pl").probabilities()
    assert str(ei.value).startswith("bad.pl:2:")
    with pytest.raises(strata.Error) as ei:
        strata.ProbLog("a.\n0.5::b(.\n", "syn.pl").probabilities()
    assert ei.value.file == "syn.pl" and ei.value.line == 2
    with pytest.raises(strata.ProbLogError):
        strata.ProbLog.from_file("/nonexistent/x.pl")
    # A grounding limit is strata.LimitExceeded naming the limit, its message saying what to try.
    with pytest.raises(strata.LimitExceeded) as ei:
        strata.ProbLog("p(N) :- p(M), N is M + 1. p(0). query(p(1)).", max_steps=10000).probabilities()
    assert ei.value.limit == "steps" and "step limit (10000)" in str(ei.value)
    assert "may be infinite" in str(ei.value)
