import pytest

import strata


def test_learn_a_task_folder(source_dir):
    r = strata.learn(source_dir / "datasets" / "examples" / "learn-above", timeout=60)
    assert r.found and r.complete_search and r.optimal and r.limit == ""
    assert all(c.endswith(".") for c in r.program)
    assert r.size == sum(1 + c.count("),") + (1 if ":-" in c else 0) for c in r.program) or r.size > 0
    assert r.train["fn"] == 0 and r.train["fp"] == 0 and r.train["tp"] > 0
    assert r.stats["tested"] > 0 and r.stats["t_total"] >= 0 and r.stats["levels"]
    assert "optimal" in repr(r)


def test_learn_a_task_from_texts():
    t = strata.Task("edge(a,b). edge(b,c). edge(c,d).",
                    "head_pred(p,2). body_pred(edge,2).",
                    "pos(p(a,b)). pos(p(c,d)). neg(p(b,a)). neg(p(a,c)).")
    assert t.head == "p/2" and t.body == ["edge/2"] and (t.positives, t.negatives) == (2, 2)
    r = strata.learn(t)
    assert r.program == ["p(A,B):-edge(A,B)."] and r.size == 2 and r.optimal
    assert r.score == 2
    many = strata.Task("edge(a,b). edge(b,c). edge(c,d). edge(d,e). edge(e,f).",
                       "head_pred(p,2). body_pred(edge,2).",
                       "pos(p(a,b)). pos(p(b,c)). pos(p(c,d)). pos(p(d,e)). pos(p(a,c)). neg(p(b,a)).")
    noisy = strata.learn(many, noisy=True, timeout=30)  # p(a,c) is noise: one false negative
    assert noisy.program == ["p(A,B):-edge(A,B)."] and noisy.train["fn"] == 1 and noisy.score == 3


def test_learn_errors(tmp_path):
    with pytest.raises(strata.TaskError):
        strata.learn(tmp_path / "nosuch")
    with pytest.raises(strata.ParseError):
        strata.Task("", "head_pred(p,2). body_pred(", "")
    with pytest.raises(strata.BiasError):
        strata.Task("", "body_pred(q,1).", "")
    skipped = strata.Task("", "head_pred(p,1). body_pred(q,1).", "pos(p(a)).\npos(p(.\n")
    assert skipped.positives == 1 and "exs.pl:2" in skipped.warnings[0]  # skipped as SWI-Prolog skips it
    with pytest.raises(strata.TaskError):
        strata.learn(strata.Task("", "head_pred(p,1). body_pred(q,1).", "pos(p(a))."))
    with pytest.raises(TypeError):
        strata.learn(3)
    with pytest.raises(ValueError):
        strata.learn(strata.Task("q(a).", "head_pred(p,1). body_pred(q,1).", "pos(p(a))."), timeout=-1)


def test_learn_invents_a_predicate_and_reports_partial_programs():
    t = strata.Task("mother(ann,amy). mother(amy,amelia). father(steve,amy). father(gavin,bob). father(amy2,gavin).\n"
                    "mother(linda,gavin).",
                    "head_pred(grandparent,2). body_pred(mother,2). body_pred(father,2).\n"
                    "max_vars(4). max_body(3). max_clauses(3). enable_pi.",
                    "pos(grandparent(ann,amelia)). pos(grandparent(steve,amelia)). pos(grandparent(linda,bob)).\n"
                    "pos(grandparent(amy2,bob)). neg(grandparent(amy,amelia)).")
    r = strata.learn(t, timeout=60)
    assert r.optimal and r.size == 7 and r.program[0] == "grandparent(A,B):-inv1(A,C),inv1(C,B)."
    assert sorted(r.program[1:]) == ["inv1(A,B):-father(A,B).", "inv1(A,B):-mother(A,B)."]
    cut = strata.learn(t, max_inventions=1)
    assert not cut.found and cut.limit == "max-inventions"
    assert cut.partial and cut.train["tp"] > 0 and cut.train["fp"] == 0
