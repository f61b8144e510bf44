# Plugins from Python: the example plugin (examples/custom_node, this build's copy) found on
# KAGE_PLUGIN_PATH at import, or loaded by kage.load_plugin; its type is then everywhere a built-in
# is. Each case runs in a fresh interpreter: a plugin is loaded once per process.
import os

from conftest import run_python

PLUGIN = os.environ["KAGE_EXPOSURE_PLUGIN"]

USE = """
import kage, numpy as np
assert "Exposure" in kage.node_types()
t = kage.node_type("Exposure")
print("origin", t["origin"])
g = kage.Graph()
g.add_array(np.full((4, 4, 4), 0.25, np.float32), "plate")
g.add("Exposure", "e", params={"stops": 1}, inputs={"in": "plate"})
print("value", float(np.asarray(kage.Evaluator(g).evaluate("e"))[0, 0, 0]))
h = kage.NodeHarness("Exposure").set("stops", 2).input("in", np.full((2, 2, 4), 0.25, np.float32))
print("harness", float(np.asarray(h.evaluate())[0, 0, 0]))
"""


def test_a_plugin_on_kage_plugin_path_is_a_node_type_like_a_builtin():
    r = run_python(USE, env={"KAGE_PLUGIN_PATH": os.path.dirname(PLUGIN)})
    assert r.returncode == 0, r.stderr
    assert "value 0.5" in r.stdout and "harness 1.0" in r.stdout
    assert os.path.basename(PLUGIN) in r.stdout


def test_load_plugin_and_its_errors(tmp_path):
    notso = tmp_path / "notes.so"
    notso.write_text("not a library")
    code = f"""
import kage
kage.load_plugin({PLUGIN!r})
kage.load_plugin({PLUGIN!r})  # once per process: the second is nothing
print(len(kage.loaded_plugins()))
try:
    kage.load_plugin({str(notso)!r})
except kage.Error as e:
    print("error", e.file, "|", e)
""" + USE
    r = run_python(code, env={"KAGE_PLUGIN_PATH": ""})
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "1"
    assert lines[1].startswith(f"error {notso} |") and "not a shared library" in lines[1]


def test_a_graph_naming_a_missing_plugin_type_says_so(tmp_path):
    (tmp_path / "g.kage").write_text('{"kage": 1, "nodes": {"e": {"type": "Exposure"}}}')
    r = run_python(f"""
import kage
try:
    kage.Graph.load({str(tmp_path / 'g.kage')!r})
except kage.Error as e:
    print(e.line, e)
""", env={"KAGE_PLUGIN_PATH": ""})
    assert r.returncode == 0, r.stderr
    assert "Exposure" in r.stdout and "KAGE_PLUGIN_PATH" in r.stdout


def test_a_bad_plugin_path_fails_the_import_naming_it(tmp_path):
    r = run_python("import kage", env={"KAGE_PLUGIN_PATH": str(tmp_path / "nosuch")})
    assert r.returncode == 1
    assert "ImportError: KAGE_PLUGIN_PATH: " + str(tmp_path / "nosuch") + ": no such file or folder" in r.stderr, r.stderr
