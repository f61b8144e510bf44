# The README's Python example and docs/python.md's, run as a user runs them: every ```python block
# that is a whole program (it starts with an import) runs from a folder laid out as the repository
# root after scripts/render-example.sh (examples/shot.kage beside the drawn frames); a block of
# pytest tests runs under pytest.
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import SOURCE


def blocks(doc):
    text = open(os.path.join(SOURCE, doc)).read()
    return [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if b.startswith("import ")]


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    d = tmp_path_factory.mktemp("root")
    (d / "examples").mkdir()
    shutil.copy(os.path.join(SOURCE, "examples", "shot.kage"), d / "examples")
    subprocess.run([os.environ["KAGE_MAKE_CHARACTER"], str(d / "examples" / "frames")], check=True, stdout=subprocess.DEVNULL)
    return d


CASES = [(doc, i) for doc in ("README.md", "docs/python.md") for i in range(len(blocks(doc)))]


def test_each_doc_has_its_example():
    assert len(blocks("README.md")) == 1 and len(blocks("docs/python.md")) == 2


@pytest.mark.parametrize("doc,index", CASES)
def test_a_documented_example_runs(doc, index, root, tmp_path):
    code = blocks(doc)[index]
    if "def test_" in code:
        f = tmp_path / "test_documented.py"
        f.write_text(code)
        r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(f)], cwd=root, capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        assert "1 passed" in r.stdout
        return
    sheet = root / "render" / "light_sweep.png"
    if sheet.exists():
        sheet.unlink()
    r = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["1", "5"]
    import kage
    a = kage.read_image(str(sheet))
    assert a.shape == (270, 5 * 480, 4)
    # Five different shadows: no two tiles alike.
    tiles = [a[:, i * 480:(i + 1) * 480] for i in range(5)]
    for i in range(4):
        assert abs(tiles[i] - tiles[i + 1]).max() > 0.05
