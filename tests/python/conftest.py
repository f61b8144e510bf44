# Shared set-up of the Python module's tests: the real module from the build (PYTHONPATH, set by
# CTest), the source tree, and the example character drawn once per session by make_character.
import os
import shutil
import subprocess
import sys
import threading
import time

import pytest

SOURCE = os.environ["KAGE_SOURCE_DIR"]


@pytest.fixture(scope="session")
def source():
    return SOURCE


@pytest.fixture(scope="session")
def shot(tmp_path_factory):
    """A copy of examples/shot.kage beside 24 frames of the character at 320 x 180 (a small shot)."""
    d = tmp_path_factory.mktemp("shot")
    subprocess.run([os.environ["KAGE_MAKE_CHARACTER"], str(d / "frames"), "--frames", "24", "--width", "320", "--height", "180"],
                   check=True, stdout=subprocess.DEVNULL)
    text = open(os.path.join(SOURCE, "examples", "shot.kage")).read()
    text = text.replace('"height": 540', '"height": 180').replace('"width": 960', '"width": 320')
    (d / "shot.kage").write_text(text)
    return d / "shot.kage"


def run_python(code, env=None, timeout=120, **kw):
    """Runs `code` in a fresh interpreter of the same Python, with the module's PYTHONPATH."""
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([sys.executable, "-c", code], env=e, timeout=timeout, capture_output=True, text=True, **kw)


def blur_chain(g, source, count=6):
    """Blurs `source` `count` times in a row (sigma 20 and up): some tenths of a second at 1024 x 1024."""
    prev = source
    for i in range(count):
        prev = g.add("Blur", f"b{i}", params={"sigma": 20 + i}, inputs={"in": prev})
    return prev


def ticks_while(call):
    """Runs `call` while another Python thread counts as fast as it can; returns the call's seconds
    and how far the thread counted meanwhile. Were the GIL held through the call, it could not count."""
    ticks = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.05)
    before = ticks[0]
    t0 = time.perf_counter()
    call()
    seconds = time.perf_counter() - t0
    during = ticks[0] - before
    stop.set()
    t.join()
    return seconds, during
