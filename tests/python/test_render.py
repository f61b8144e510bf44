# kage.render: the same frames as `kage render`, byte for byte; progress; a failing frame raising
# kage.Error with its frame; Ctrl-C stopping the engine within a node and raising KeyboardInterrupt.
import os
import signal
import subprocess
import sys
import time

import pytest

import kage

from conftest import blur_chain, run_python, ticks_while


def test_render_writes_what_the_cli_writes(shot, tmp_path):
    calls = []
    summary = kage.render(str(shot), frames="1-3", output_dir=str(tmp_path / "py"),
                          progress=lambda frame, done, total: calls.append((frame, done, total)))
    assert calls == [(1, 1, 3), (2, 2, 3), (3, 3, 3)]
    assert summary["failed"] == 0 and [f["frame"] for f in summary["frames"]] == [1, 2, 3]
    subprocess.run([os.environ["KAGE_BINARY"], "render", str(shot), "--frames", "1-3", "--output-dir", str(tmp_path / "cli")],
                   check=True, capture_output=True)
    four = kage.render(str(shot), frames="1-3", output_dir=str(tmp_path / "py4"), frames_in_flight=4)
    # The first frame renders alone (it measures what a frame takes), the other two then at once.
    assert four["most_frames_in_flight"] == 2
    names = sorted(os.listdir(tmp_path / "cli"))
    assert names == sorted(os.listdir(tmp_path / "py")) == sorted(os.listdir(tmp_path / "py4")) and len(names) == 12
    # Byte for byte, the OpenEXR files too (kage writes no time of writing into a header), with
    # any number of frames in flight.
    for n in names:
        assert (tmp_path / "py" / n).read_bytes() == (tmp_path / "cli" / n).read_bytes(), n
        assert (tmp_path / "py4" / n).read_bytes() == (tmp_path / "cli" / n).read_bytes(), n


def test_sets_proxy_and_skip_existing(shot, tmp_path):
    out = tmp_path / "out"
    kage.render(str(shot), frames="2", output_dir=str(out), proxy=2, sets=["shadow.opacity=0.3"])
    assert kage.read_image(str(out / "preview.0002.png")).shape == (90, 160, 4)
    again = kage.render(str(shot), frames="2", output_dir=str(out), proxy=2, skip_existing=True)
    assert again["skipped"] == 1


def test_a_failing_frame_raises_with_its_frame_and_node(tmp_path):
    d = tmp_path
    import numpy as np
    kage.write_image(str(d / "in.0001.png"), np.ones((8, 8, 4), np.float32))
    (d / "in.0002.png").write_bytes(b"not a png")
    (d / "g.kage").write_text('{"kage": 1, "nodes": {"r": {"type": "Read", "params": {"file": "in.####.png"}},'
                              ' "w": {"type": "Write", "inputs": {"in": "r"}, "params": {"file": "out.####.png"}}}}')
    with pytest.raises(kage.Error) as e:
        kage.render(str(d / "g.kage"), frames="1-2", output_dir=str(d / "out"))
    assert e.value.frame == 2 and e.value.node == "r" and e.value.file == str(d / "in.0002.png")
    assert os.listdir(d / "out") == ["out.0001.png"]
    summary = kage.render(str(d / "g.kage"), frames="1-2", output_dir=str(d / "out2"), skip_bad_frames=True)
    assert summary["failed"] == 1 and summary["frames"][1]["error"]


def test_bad_calls_raise_kage_errors(shot, tmp_path):
    for call, words in [
        (lambda: kage.render(str(tmp_path / "nosuch.kage")), "nosuch.kage"),
        (lambda: kage.render(str(shot), frames="3-1x0"), "frame list"),
        (lambda: kage.render(str(shot), sets=["shadow.opacity=7"]), "out of range"),
        (lambda: kage.render(str(shot), proxy=5), "proxy 5"),
        (lambda: kage.render(str(shot), threads=5000), "threads"),
        (lambda: kage.render(str(shot), frames_in_flight=0), "frames_in_flight 0"),
        (lambda: kage.render(str(shot), frames_in_flight=9), "frames_in_flight 9"),
    ]:
        with pytest.raises(kage.Error) as e:
            call()
        assert words in str(e.value), (words, str(e.value))


def test_a_progress_callback_that_raises_stops_the_render(shot, tmp_path):
    def stop(frame, done, total):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        kage.render(str(shot), frames="1-5", output_dir=str(tmp_path / "out"), progress=stop)
    # Frame 1's callback raised; frame 2 was already being written beside it (overlapped encoding
    # lets the writes in flight finish), and nothing after it was rendered.
    written = sorted(n for n in os.listdir(tmp_path / "out") if n.startswith("preview"))
    assert written in (["preview.0001.png"], ["preview.0001.png", "preview.0002.png"]), written


# A graph that computes for many seconds: a 1024 x 1024 plate blurred 300 times, each blur one
# node's compute of some tens of milliseconds.
HEAVY = """
import kage, sys, time
g = kage.Graph()
g.add("Constant", "bg", params={"width": 1024, "height": 1024, "color": [1, 1, 1]})
prev = "bg"
for i in range(300):
    prev = g.add("Blur", "b%d" % i, params={"sigma": 8 + i % 5}, inputs={"in": prev})
"""


def interrupt(code, tmp_path):
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    assert p.stdout.readline().strip() == "started"
    # The call starts right after the line; a second later it is deep in the engine.
    time.sleep(1.0)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    return time.monotonic() - t0, out, err, p.returncode


def test_ctrl_c_interrupts_an_evaluation_within_a_node(tmp_path):
    code = HEAVY + """
ev = kage.Evaluator(g)
print("started", flush=True)
t0 = time.monotonic()
try:
    ev.evaluate(prev)
    print("finished")
except KeyboardInterrupt:
    print("interrupted after %.2f s" % (time.monotonic() - t0))
# The evaluator still works, and kept what it had computed.
done = ev.compute_counts()["b0"]
ev.evaluate("b0")
print("after", done, ev.compute_counts()["b0"])
"""
    seconds, out, err, rc = interrupt(code, tmp_path)
    assert rc == 0, err
    assert "interrupted after" in out, out + err
    assert seconds < 1.5, seconds
    assert "after 1 1" in out, out
    print(out)


def test_ctrl_c_interrupts_a_render_and_leaves_no_file(tmp_path):
    code = HEAVY + """
g.add("Write", "w", params={"file": "out.####.exr"}, inputs={"in": prev})
g.save("heavy.kage")
print("started", flush=True)
kage.render("heavy.kage", frames="1-3", output_dir="out")
"""
    seconds, out, err, rc = interrupt(code, tmp_path)
    # Python ends on an uncaught KeyboardInterrupt by SIGINT's default action.
    assert rc == -signal.SIGINT and "KeyboardInterrupt" in err, (rc, err)
    assert seconds < 1.5, seconds
    assert not (tmp_path / "out").exists() or os.listdir(tmp_path / "out") == []


def test_the_gil_is_released_while_a_frame_renders(tmp_path):
    g = kage.Graph()
    g.add("Constant", "bg", params={"width": 1024, "height": 1024, "color": [1, 1, 1]})
    g.add("Write", "w", params={"file": "out.####.exr"}, inputs={"in": blur_chain(g, "bg")})
    g.save(str(tmp_path / "g.kage"))
    seconds, during = ticks_while(lambda: kage.render(str(tmp_path / "g.kage"), frames="1", output_dir=str(tmp_path / "out")))
    assert seconds > 0.2, f"the render took {seconds:.3f} s: too short to tell"
    assert during > 10000 * seconds, (during, seconds)
