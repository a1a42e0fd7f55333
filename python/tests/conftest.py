# Shared fixtures of the Python package's tests. Run by ctest (test python.pytest), which sets
# PYTHONPATH to build/python, STRATA_CLI to the strata executable and STRATA_SOURCE_DIR; by hand:
#   PYTHONPATH=build/python python3 -m pytest python/tests
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("STRATA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
DATA = SOURCE / "datasets"


def cli_path():
    cli = os.environ.get("STRATA_CLI")
    if cli:
        return cli
    return str(SOURCE / "build" / "bin" / "strata")


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE


@pytest.fixture(scope="session")
def cli():
    path = cli_path()
    if not os.path.exists(path):
        pytest.skip("the strata CLI is not built (set STRATA_CLI)")
    return path


@pytest.fixture(scope="session")
def rendered(tmp_path_factory, cli):
    """Two rendered scenes (strata render --seed 1 --count 2): a folder of PNG images."""
    out = tmp_path_factory.mktemp("rendered")
    subprocess.run([cli, "render", "--seed", "1", "--count", "2", "--out", str(out)], check=True,
                   capture_output=True)
    images = sorted(out.glob("*.png"))
    assert len(images) == 2
    return out


@pytest.fixture(scope="session")
def image_path(rendered):
    return sorted(rendered.glob("*.png"))[0]


@pytest.fixture(scope="session")
def bgr(image_path):
    cv2 = pytest.importorskip("cv2")
    img = cv2.imread(str(image_path), cv2.IMREAD_COLOR)
    assert img is not None
    return img


@pytest.fixture(scope="session")
def perceiver():
    import strata
    return strata.Perceiver(str(DATA))


@pytest.fixture(scope="session")
def h_gt():
    return DATA / "block_assembly" / "h_gt.pl"
