import ast
import pathlib

import strata

STUB = pathlib.Path(strata.__file__).with_name("strata.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    names.add(item.target.id)
            members[node.name] = names
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, members


def test_the_stub_names_everything_the_module_has():
    assert STUB.exists()
    top, members = stub_names()
    public = {n for n in dir(strata) if not n.startswith("_")} | {"__version__"}
    assert public - top == set(), "missing from strata.pyi"
    assert {n for n in top if not n.startswith("_")} - public == set(), "in strata.pyi but not in the module"
    for name, names in members.items():
        cls = getattr(strata, name)
        if issubclass(cls, BaseException):
            continue
        have = {n for n in vars(cls) if not n.startswith("_")}
        assert have - names == set(), "strata.%s: members missing from strata.pyi" % name
        assert names - have - {"__init__", "__iter__", "__next__", "__enter__", "__exit__"} == set(), name
