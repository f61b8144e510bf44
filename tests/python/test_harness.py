# kage.NodeHarness: a node type tested from pytest on the real engine, as graph/testing.h tests it
# from C++: parameters, fed arrays, evaluation, hashes, computation counts, comparison.
import numpy as np
import pytest

import kage


def plate(value=0.5, w=32, h=24):
    a = np.zeros((h, w, 4), np.float32)
    a[...] = value
    return a


def test_a_node_evaluates_on_fed_arrays_and_counts_its_computations():
    h = kage.NodeHarness("Grade")
    h.set("gain", [2, 2, 2]).input("in", plate(0.25))
    out = np.asarray(h.evaluate())
    np.testing.assert_allclose(out[5, 5], [0.5, 0.5, 0.5, 0.25], rtol=1e-6)
    h.evaluate()
    assert h.compute_count == 1  # the second evaluation came from the cache
    first = h.hash()
    h.set("gain", [3, 3, 3])
    assert h.hash() != first
    h.evaluate()
    assert h.compute_count == 2


def test_pass_through_at_identity_returns_the_inputs_hash():
    h = kage.NodeHarness("Grade").input("in", plate())
    assert h.hash() == h.input_hash("in")
    assert h.compute_count == 0


def test_compare_and_image_hash():
    a = kage.NodeHarness("Blur").set("sigma", 1).input("in", plate(0.5)).evaluate()
    b = kage.NodeHarness("Blur").set("sigma", 1).input("in", plate(0.5)).evaluate()
    assert kage.compare(a, b) == {"max_abs": 0.0, "mean_abs": 0.0, "frames_differ": False}
    assert kage.image_hash(a) == kage.image_hash(b)
    c = kage.NodeHarness("Blur").set("sigma", 1).input("in", plate(0.6)).evaluate()
    d = kage.compare(a, c)
    assert d["max_abs"] == pytest.approx(0.1, abs=1e-6) and not d["frames_differ"]
    assert kage.compare(a, plate(0.5, 10, 10))["frames_differ"]


def test_keys_proxy_region_and_outputs():
    h = kage.NodeHarness("Grade").input("in", plate(1.0, 64, 48))
    h.set("gain", '{"keys": [[1, [1, 1, 1], "linear"], [11, [3, 3, 3], "linear"]]}')
    assert np.asarray(h.evaluate(6))[0, 0, 0] == pytest.approx(2.0)
    h.proxy(2)
    assert h.evaluate(1).frame == (0, 0, 32, 24)
    h.proxy(1)
    part = h.evaluate(1, region=(0, 0, 8, 8))
    assert part.data_window[2] >= 8
    s = kage.NodeHarness("Shadow") if "Shadow" in kage.node_types() else None
    assert s is None or s.hash()


def test_bad_harness_calls_raise_kage_errors():
    with pytest.raises(kage.Error, match="unknown node type 'Nope'"):
        kage.NodeHarness("Nope")
    h = kage.NodeHarness("Blur")
    with pytest.raises(kage.Error, match="no parameter 'nosuch'"):
        h.set("nosuch", 1)
    with pytest.raises(kage.Error, match="no input 'nosuch'"):
        h.input("nosuch", plate())
    with pytest.raises(kage.Error, match="proxy factor 3"):
        h.proxy(3)
    with pytest.raises(kage.Error):
        h.evaluate()  # its input is not fed


def test_a_write_node_executes_into_a_folder(tmp_path):
    h = kage.NodeHarness("Write").set("file", "x.####.exr").input("in", plate(0.5))
    h.execute(3, str(tmp_path))
    back = kage.read_image(str(tmp_path / "x.0003.exr"))
    np.testing.assert_allclose(back[0, 0], [0.5, 0.5, 0.5, 0.5], atol=1e-3)
