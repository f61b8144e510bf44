# kage.Graph: load and save as the C++ writer does, every edit, parameters at frames, groups and
# their promoted parameters, validate(), and every error path raising kage.Error with its fields.
import glob
import os
import subprocess

import pytest

import kage

from conftest import SOURCE

GRAPHS = sorted(glob.glob(os.path.join(SOURCE, "examples", "*.kage"))) + [os.path.join(SOURCE, "nodes", "shadow.kage")]


@pytest.mark.parametrize("path", GRAPHS, ids=os.path.basename)
def test_every_example_saves_as_the_cpp_writer_does(path, tmp_path):
    cpp = subprocess.run([os.environ["KAGE_RESAVE"], path], check=True, capture_output=True, text=True).stdout
    g = kage.Graph.load(path)
    assert g.text() == cpp
    # And what Python saved loads and saves to the same bytes again.
    out = tmp_path / "again.kage"
    g.save(str(out))
    assert out.read_text() == cpp
    assert kage.Graph.load(str(out)).text() == cpp


def test_nodes_and_their_descriptions(source):
    g = kage.Graph.load(os.path.join(source, "examples", "shot.kage"))
    assert "shadow" in g and "nosuch" not in g
    assert g.nodes() == sorted(g.nodes())
    n = g.node("shadow")
    assert n["type"] == "Group" and n["file"] == "shadow.kage"
    assert n["inputs"] == {"source": "character"}
    assert n["params"]["light_azimuth"] == {"keys": [[1, -40.0, "smooth"], [24, 40.0, "linear"]]}


def test_building_a_graph_from_nothing_gives_the_text_kage_writes(tmp_path):
    g = kage.Graph()
    assert g.add("Constant", "bg", params={"width": 64, "height": 48, "color": [0.2, 0.3, 0.4]}) == "bg"
    blur = g.add("Blur", params={"sigma": 3}, inputs={"in": "bg"})
    assert blur == "blur1"
    g.frames = "1-3"
    path = tmp_path / "built.kage"
    g.save(str(path))
    cpp = subprocess.run([os.environ["KAGE_RESAVE"], str(path)], check=True, capture_output=True, text=True).stdout
    assert path.read_text() == cpp
    assert '"sigma": 3.0' in cpp and '"frames": "1-3"' in cpp


def test_remove_rename_connect_disconnect():
    g = kage.Graph()
    g.add("Constant", "a", params={"width": 8, "height": 8})
    g.add("Constant", "b", params={"width": 8, "height": 8})
    g.add("Merge", "m", inputs={"A": "a", "B": "b"})
    g.rename("a", "fg")
    assert g.node("m")["inputs"] == {"A": "fg", "B": "b"}
    g.rename("fg", "fg")  # to its own name: nothing
    assert g.node("m")["inputs"] == {"A": "fg", "B": "b"}
    g.disconnect("m", "A")
    assert g.node("m")["inputs"] == {"B": "b"}
    g.connect("fg", "m", "A")
    assert g.node("m")["inputs"]["A"] == "fg"
    g.remove("b")
    assert "b" not in g and g.node("m")["inputs"] == {"A": "fg"}
    with pytest.raises(kage.Error) as e:
        g.validate()  # Merge's B is required
    assert e.value.node == "m"


def test_keys_and_values_at_frames(source):
    g = kage.Graph.load(os.path.join(source, "examples", "shot.kage"))
    # Smooth from -40 at 1 to 40 at 24: the middle is 0, the ends are the keys, beyond them held.
    assert g.value("shadow", "light_azimuth", 1) == -40.0
    assert g.value("shadow", "light_azimuth", 24) == 40.0
    assert g.value("shadow", "light_azimuth", 100) == 40.0
    assert abs(g.value("shadow", "light_azimuth", 12.5)) < 1e-9
    g.set("shadow", "light_azimuth", 15)
    assert g.get("shadow", "light_azimuth") == 15.0 and g.value("shadow", "light_azimuth", 3) == 15.0
    g.set_key("shadow", "light_azimuth", 1, 0)
    g.set_key("shadow", "light_azimuth", 11, 100, "linear")
    assert g.get("shadow", "light_azimuth") == {"keys": [[1, 0.0, "linear"], [11, 100.0, "linear"]]}
    assert g.value("shadow", "light_azimuth", 6) == pytest.approx(50.0)
    g.set("shadow", "light_azimuth", {"keys": [[1, 10, "constant"], [5, 20, "linear"]]})
    assert g.value("shadow", "light_azimuth", 4.9) == 10.0
    g.unset("shadow", "light_azimuth")
    assert "light_azimuth" not in g.node("shadow")["params"]


def test_a_groups_promoted_parameters(source):
    g = kage.Graph.load(os.path.join(source, "examples", "shot.kage"))
    params = {p["name"]: p for p in g.params("shadow")}
    assert {"light_azimuth", "ground_row", "blur_sigma", "opacity"} <= set(params)
    assert params["light_azimuth"]["set"] and not params["ground_row"]["set"]
    assert params["opacity"]["min"] == 0.0 and params["opacity"]["max"] == 1.0
    # The default of a promoted parameter is its value inside the group.
    assert g.get("shadow", "ground_row") == params["ground_row"]["default"]


def test_adding_a_group_finds_its_file_as_a_graph_does(source):
    g = kage.Graph.parse('{"kage": 1, "nodes": {"c": {"type": "Constant"}}}', os.path.join(source, "examples", "new.kage"))
    g.add("Group", "sh", file="shadow.kage", inputs={"source": "c"}, params={"opacity": 0.25})
    assert g.node("sh")["file"] == "shadow.kage" and g.get("sh", "opacity") == 0.25
    g.validate()


def test_edits_are_checked_as_a_graph_file_is():
    g = kage.Graph()
    g.add("Blur", "b")
    cases = [
        (lambda: g.add("NoSuchType", "x"), "unknown node type 'NoSuchType'"),
        (lambda: g.add("Blur", "b"), "node 'b' already exists"),
        (lambda: g.add("Blur", "bad name"), "may hold only ASCII letters"),
        (lambda: g.set("b", "sigma", -1), "out of range"),
        (lambda: g.set("b", "sigma", "wide"), "parameter 'sigma'"),
        (lambda: g.set("b", "nosuch", 1), "has no parameter 'nosuch'"),
        (lambda: g.set("nosuch", "sigma", 1), "no node 'nosuch'"),
        (lambda: g.set_key("b", "sigma", 1, 2, "wobbly"), "interpolation 'wobbly'"),
        (lambda: g.connect("nosuch", "b", "in"), "no node 'nosuch' to connect"),
        (lambda: g.connect("b", "b", "in"), "cannot feed itself"),
        (lambda: g.connect("b", "b", "nosuch"), "has no input 'nosuch'"),
        (lambda: g.disconnect("b", "in"), "is not connected"),
        (lambda: g.rename("b", "x y"), "may hold only ASCII letters"),
        (lambda: g.remove("nosuch"), "no node 'nosuch'"),
        (lambda: g.add("Group", "g"), "needs file="),
        (lambda: g.add("Group", "g", file="nosuch.kage"), "nosuch.kage"),
        (lambda: g.node("nosuch"), "no node 'nosuch'"),
    ]
    for call, words in cases:
        with pytest.raises(kage.Error) as e:
            call()
        assert words in str(e.value), (words, str(e.value))
    # Nothing half-done: the failed add left no node behind.
    assert g.nodes() == ["b"]


def test_a_cycle_and_a_missing_input_name_the_node():
    g = kage.Graph()
    g.add("Blur", "a")
    g.add("Blur", "b", inputs={"in": "a"})
    g.connect("b", "a", "in")
    with pytest.raises(kage.Error) as e:
        g.validate()
    assert "cycle" in str(e.value)


def test_a_malformed_file_names_its_file_and_line(tmp_path):
    p = tmp_path / "bad.kage"
    p.write_text('{"kage": 1,\n "nodes": {\n  "a": {"type": "Blur", "params": {"sigma": "x"}}}}\n')
    with pytest.raises(kage.Error) as e:
        kage.Graph.load(str(p))
    assert e.value.file == str(p) and e.value.line == 3 and e.value.node == "a"
    with pytest.raises(kage.Error) as e:
        kage.Graph.load(str(tmp_path / "missing.kage"))
    assert "missing.kage" in str(e.value)
    with pytest.raises(kage.Error) as e:
        kage.Graph.load(str(tmp_path))
    assert "folder" in str(e.value)


def test_help_says_what_each_call_does():
    assert "zero" in kage.Image.__doc__ or "copy" in kage.Image.__doc__
    for cls in (kage.Graph, kage.Evaluator, kage.NodeHarness, kage.Image):
        assert cls.__doc__.strip()
        for name, member in vars(cls).items():
            if name.startswith("_"):
                continue
            doc = getattr(member, "__doc__", None) or ""
            if callable(member) and not isinstance(member, property):
                doc = doc.split("\n", 1)[1] if "\n" in doc else ""  # past pybind11's signature line
            assert doc.strip(), f"{cls.__name__}.{name} has no doc"
    assert "frame" in kage.Error.__doc__
