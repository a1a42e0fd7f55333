import os

import pytest

import strata

APP = "app([],L,L).\napp([H|T],L,[H|R]) :- app(T,L,R).\n"


def test_query_yields_dicts_of_bindings():
    e = strata.Engine()
    e.consult_string(APP, "app.pl")
    answers = list(e.query("app(X, Y, [a,b])"))
    assert answers == [{"X": "[]", "Y": "[a,b]"}, {"X": "[a]", "Y": "[b]"}, {"X": "[a,b]", "Y": "[]"}]
    # Variables starting with _ are left out; an unbound variable is written _N.
    (a,) = list(e.query("app([x], _Rest, L)"))
    assert list(a) == ["L"] and a["L"].startswith("[x|_")
    assert e.prove("app(_, _, [a])")
    assert not e.prove("app([a], _, [])")
    assert e.answers("app(X, [b], [a,b])") == ["app([a],[b],[a,b])"]
    assert e.stats["clauses"] == 2
    assert repr(e) == "<strata.Engine 2 clauses>"


def test_terms_are_written_as_print_writes_them():
    e = strata.Engine()
    (a,) = list(e.query("X = f('A b', [1,2|T], 1+2*3, \"s\")"))
    assert a["X"].startswith("f('A b',[1,2|_") and a["X"].endswith("],1+2*3,[115])")


def test_answers_as_python_values():
    e = strata.Engine()
    (a,) = list(e.query("X = f(1, 2.5, abc, \"s\", [x, [], g(y)]), Y = [1|T]", terms=True))
    assert a["X"] == strata.Term("f", (1, 2.5, "abc", [115], ["x", [], strata.Term("g", ("y",))]))
    assert repr(a["X"]).startswith("Term('f', (1, 2.5, 'abc'")
    y = a["Y"]
    assert y.name == "[|]" and y.args[0] == [1] and isinstance(y.args[1], strata.Var)
    assert a["T"] == y.args[1] and hash(a["T"]) == hash(y.args[1])
    (b,) = list(e.query("X is 2 ** 40", terms=True))
    assert b == {"X": 1099511627776}


def test_consult_file_and_parse_error(tmp_path):
    good = tmp_path / "good.pl"
    good.write_text("p(1). p(2).\n")
    e = strata.Engine()
    e.consult_file(good)  # os.PathLike
    e.consult_file(str(good))
    assert [a["X"] for a in e.query("p(X)")] == ["1", "2", "1", "2"]
    bad = tmp_path / "bad.pl"
    bad.write_text("p(1).\nq(X :- r.\n")
    with pytest.raises(strata.ParseError) as ei:
        e.consult_file(bad)
    err = ei.value
    assert isinstance(err, strata.Error)
    assert err.file == str(bad) and err.line == 2 and err.column > 0
    assert err.reason and "q(X :- r." in err.source_line
    with pytest.raises(strata.ParseError) as ei:
        e.consult_string("ok.\n\n  foo(.", "mem.pl")
    assert (ei.value.file, ei.value.line) == ("mem.pl", 3)
    with pytest.raises(strata.ParseError):
        e.query("p(X")
    with pytest.raises(strata.IoError):
        e.consult_file(tmp_path / "missing.pl")
    with pytest.raises(TypeError):
        e.consult_file(42)


def test_limits_as_keyword_arguments():
    e = strata.Engine(max_steps=5000)
    e.consult_string("loop :- loop2. loop2 :- loop.\ncount(N) :- N > 0, M is N - 1, count(M).\ncount(0).\ndeep(0). deep(N) :- N > 0, M is N - 1, deep(M), N > -1.")
    with pytest.raises(strata.LimitExceeded) as ei:
        list(e.query("loop"))
    assert ei.value.limit == "steps" and "5000" in str(ei.value)
    assert e.limits["max_steps"] == 5000
    # A query's own limits hold for it alone.
    assert list(e.query("count(10000)", max_steps=10**7)) == [{}]
    assert e.limits["max_steps"] == 5000
    with pytest.raises(strata.LimitExceeded) as ei:
        list(e.query("deep(100000)", max_depth=100, max_steps=10**8))
    assert ei.value.limit == "depth"
    with pytest.raises(strata.LimitExceeded) as ei:
        list(strata.Engine(timeout=0.2).query("between(1, inf, _), fail"))
    assert ei.value.limit == "time"
    with pytest.raises(ValueError):
        strata.Engine(timeout=-1)


def test_prolog_errors_and_unknown_predicates():
    e = strata.Engine()
    with pytest.raises(strata.PrologError) as ei:
        list(e.query("undefined_pred(1)"))
    assert "existence_error" in ei.value.ball
    with pytest.raises(strata.PrologError) as ei:
        list(e.query("throw(my_ball(1))"))
    assert ei.value.ball == "my_ball(1)"
    with pytest.raises(strata.HaltRequest) as ei:
        list(e.query("halt(3)"))
    assert ei.value.code == 3
    assert list(strata.Engine(unknown_fails=True).query("undefined_pred(1)")) == []


def test_a_new_query_closes_the_open_one():
    e = strata.Engine()
    q1 = e.query("member(X, [1,2,3])")
    assert next(q1) == {"X": "1"}
    q2 = e.query("member(Y, [a,b])")
    assert not q1.is_open
    with pytest.raises(StopIteration):
        next(q1)
    assert [a["Y"] for a in q2] == ["a", "b"]
    assert not q2.is_open
    with e.query("between(1, inf, X)") as q:
        assert next(q) == {"X": "1"}
    assert not q.is_open
    assert "closed" in repr(q)


def test_help_shows_docstrings():
    assert "query" in strata.Engine.__doc__ and "LimitExceeded" in strata.Engine.__doc__
    assert "binding" in strata.Engine.query.__doc__
    assert issubclass(strata.LimitExceeded, strata.Error) and issubclass(strata.ParseError, strata.Error)
    assert strata.Error.__module__ == "strata"
