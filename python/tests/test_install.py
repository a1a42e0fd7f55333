import os
import pathlib
import subprocess
import sys

import pytest


def test_cmake_install_puts_the_module_in_site_packages(tmp_path):
    build = os.environ.get("STRATA_BUILD_DIR")
    site = os.environ.get("STRATA_PYTHON_INSTALL_DIR")
    if not build or not site:
        pytest.skip("run by ctest (STRATA_BUILD_DIR and STRATA_PYTHON_INSTALL_DIR)")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site_dir = prefix / site
    assert list(site_dir.glob("strata*.so")) and (site_dir / "strata.pyi").exists()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site_dir)
    code = ("import strata, sys; e = strata.Engine(); e.consult_string('p(1).');"
            "assert [a['X'] for a in e.query('p(X)')] == ['1']; print(strata.__file__)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert pathlib.Path(r.stdout.strip()).parent == site_dir
