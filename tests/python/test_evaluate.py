# kage.Evaluator and kage.Image: results as NumPy arrays without copying, kept alive by the array;
# edits seen by the next call; arrays fed in; the GIL released while the engine computes.
import gc

import numpy as np
import pytest

import kage

from conftest import blur_chain, ticks_while


def small_graph():
    g = kage.Graph()
    g.add("Constant", "bg", params={"width": 64, "height": 48, "color": [0.25, 0.5, 1.0]})
    return g


def test_an_array_is_kages_memory_and_outlives_the_evaluator_and_graph():
    g = small_graph()
    ev = kage.Evaluator(g)
    img = ev.evaluate("bg", 1)
    assert img.frame == (0, 0, 64, 48) and img.data_window == (0, 0, 64, 48)
    a = np.asarray(img)
    assert a.shape == (48, 64, 4) and a.dtype == np.float32
    # No copy: the array's first pixel is where kage holds the image, and NumPy does not own it.
    assert a.__array_interface__["data"][0] == img.address
    assert not a.flags.owndata and not a.flags.writeable
    assert img.array.__array_interface__["data"][0] == img.address
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1  # results are shared in the cache: read-only
    del img, ev, g
    gc.collect()
    # The evaluator, its cache and the graph are gone; the pixels are still there, still right.
    np.testing.assert_array_equal(a[10, 10], np.array([0.25, 0.5, 1.0, 1.0], np.float32))
    assert float(a[..., 3].min()) == 1.0


def test_a_cached_result_is_the_same_memory_and_computed_once():
    g = small_graph()
    g.add("Blur", "blur", params={"sigma": 2}, inputs={"in": "bg"})
    ev = kage.Evaluator(g)
    first = ev.evaluate("blur", 1)
    second = ev.evaluate("blur", 1)
    assert first.address == second.address
    assert ev.compute_counts()["blur"] == 1


def test_data_window_and_full_frame():
    g = kage.Graph()
    g.add("Shape", "box", params={"width": 100, "height": 80, "center": [30, 20], "size": [20, 10]})
    ev = kage.Evaluator(g)
    img = ev.evaluate("box")
    x0, y0, x1, y1 = img.data_window
    assert (x1 - x0, y1 - y0) != (100, 80)  # tight to the shape, not the frame
    a = np.asarray(img)
    full = img.full()
    assert full.shape == (80, 100, 4)
    np.testing.assert_array_equal(full[y0:y1, x0:x1], a)
    assert full[..., 3].sum() == pytest.approx(a[..., 3].sum())
    assert full[0:y0].sum() == 0 if y0 > 0 else True


def test_an_edit_is_seen_by_the_next_call_and_only_what_depends_on_it_computes_again():
    g = small_graph()
    g.add("Blur", "blur", params={"sigma": 2}, inputs={"in": "bg"})
    g.add("Grade", "grade", inputs={"in": "blur"})
    ev = kage.Evaluator(g)
    h1 = ev.hash("grade")
    before = np.asarray(ev.evaluate("grade")).copy()
    g.set("grade", "gain", [2, 2, 2])  # a new parameter: compiled again
    after = np.asarray(ev.evaluate("grade"))
    assert ev.hash("grade") != h1
    np.testing.assert_allclose(after[20, 30, :3], 2 * before[20, 30, :3], rtol=1e-6)
    g.set("grade", "gain", [3, 3, 3])  # in place
    np.asarray(ev.evaluate("grade"))
    counts = ev.compute_counts()
    # Grade at its defaults passes its input through: it computed for gains 2 and 3 only.
    assert counts["blur"] == 1 and counts["bg"] == 1 and counts["grade"] == 2


def test_proxy_region_and_format():
    g = small_graph()
    full = kage.Evaluator(g).evaluate("bg")
    half = kage.Evaluator(g, proxy=2).evaluate("bg")
    assert half.frame == (0, 0, 32, 24)
    assert kage.Evaluator(g).format("bg") == (0, 0, 64, 48)
    part = kage.Evaluator(g).evaluate("bg", region=(8, 8, 16, 12))
    x0, y0, x1, y1 = part.data_window
    assert x0 <= 8 and y0 <= 8 and x1 >= 16 and y1 >= 12
    assert full.frame == part.frame


def test_arrays_fed_in_a_matte_and_frames():
    g = kage.Graph()
    matte = np.zeros((48, 64), np.float32)
    matte[10:20, 5:25] = 0.5
    g.add_array(matte, "matte")
    g.add("Blur", "blur", params={"sigma": 1}, inputs={"in": "matte"})
    ev = kage.Evaluator(g)
    a = ev.evaluate("matte").full()
    np.testing.assert_array_equal(a[15, 10], [0.5, 0.5, 0.5, 0.5])  # premultiplied white at 0.5
    assert a[0, 0, 3] == 0
    h = ev.hash("blur")
    matte[10:20, 5:25] = 1.0
    g.set_array("matte", matte)
    assert ev.hash("blur") != h
    assert ev.evaluate("matte").full()[15, 10, 3] == 1.0

    rgb = np.full((4, 6, 3), 0.75, np.float64)
    g.add_array(rgb, "plate", origin=(2, 3), frame=(16, 16))
    p = ev.evaluate("plate")
    assert p.frame == (0, 0, 16, 16) and p.data_window == (2, 3, 8, 7)
    assert np.asarray(p)[0, 0].tolist() == [0.75, 0.75, 0.75, 1.0]

    seq = {f: np.full((8, 8, 4), f / 10, np.float32) for f in (1, 2, 3)}
    g.add_array(seq, "seq")
    assert ev.frame_range("seq") == (1, 3)
    assert np.asarray(ev.evaluate("seq", 2))[0, 0, 0] == pytest.approx(0.2)
    with pytest.raises(kage.Error) as e:
        ev.evaluate("seq", 7)
    assert e.value.node == "seq" and e.value.frame == 7


def test_bad_arrays_and_calls_raise_kage_errors():
    g = small_graph()
    cases = [
        (lambda: g.add_array(np.zeros((4, 4), np.uint8)), "expected a float array"),
        (lambda: g.add_array(np.zeros((4, 4, 2), np.float32)), "expected an array of shape"),
        (lambda: g.add_array(np.zeros(4, np.float32)), "expected an array of shape"),
        (lambda: g.add_array([1, 2, 3]), "expected a NumPy array"),
        (lambda: g.add_array({}), "holds no frame"),
        (lambda: g.add_array(np.zeros((4, 4), np.float32), frame=(0, 5)), "positive size"),
        (lambda: g.set_array("bg", np.zeros((4, 4), np.float32)), "not a PythonArray"),
        (lambda: kage.Evaluator(g, proxy=3), "proxy 3"),
        (lambda: kage.Evaluator(g, cache_mb=0), "cache_mb"),
        (lambda: kage.Evaluator(g, threads=-1), "threads"),
        (lambda: kage.Evaluator(g).evaluate("nosuch"), "no node 'nosuch'"),
        (lambda: kage.Evaluator(g).evaluate("bg", float("nan")), "finite frame"),
        (lambda: kage.Evaluator(g).evaluate("bg", output="nosuch"), "no output 'nosuch'"),
        (lambda: kage.Evaluator(g).execute("bg"), "not an output node"),
    ]
    for call, words in cases:
        with pytest.raises(kage.Error) as e:
            call()
        assert words in str(e.value), (words, str(e.value))


def test_an_invalid_graph_fails_when_evaluated_naming_the_node():
    g = kage.Graph()
    g.add("Blur", "blur")
    with pytest.raises(kage.Error) as e:
        kage.Evaluator(g)
    assert e.value.node == "blur"


def test_the_gil_is_released_while_kage_computes():
    g = kage.Graph()
    g.add("Constant", "bg", params={"width": 1024, "height": 1024, "color": [1, 1, 1]})
    last = blur_chain(g, "bg")
    ev = kage.Evaluator(g)
    seconds, during = ticks_while(lambda: ev.evaluate(last))
    assert seconds > 0.2, f"the evaluation took {seconds:.3f} s: too short to tell"
    # Held, the thread could not run at all while kage computed; released, it counts throughout.
    assert during > 10000 * seconds, (during, seconds)


def test_a_removed_array_node_takes_its_array_with_it():
    g = kage.Graph()
    g.add_array(np.ones((4, 4), np.float32), "matte")
    key = g.node("matte")["params"]["key"]
    kage.Evaluator(g).evaluate("matte")
    g.remove("matte")
    # A graph naming that array's key no longer finds it, and says so, naming the node.
    g2 = kage.Graph()
    g2.add("PythonArray", "m", params={"key": key})
    with pytest.raises(kage.Error) as e:
        kage.Evaluator(g2).evaluate("m")
    assert e.value.node == "m" and "no array is fed under key" in str(e.value)
