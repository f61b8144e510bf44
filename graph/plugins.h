#pragma once
// Public (SDK), installed as <kage/graph/plugins.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Loading node types from plugins (shared libraries built with <kage/plugin.h>), as kage and
// kage-view do at start-up and when a graph's `settings.plugins` names them.
//
// It promises that a plugin is either loaded whole or not at all: its types are registered into a
// scratch registry and merged only when its registration succeeded and none of its names is taken
// (by a built-in or another plugin). Every refusal is a kage::Error whose message begins with the
// plugin's file: not a shared library, no registration function, another plugin API version, a
// registration that throws, a type name already registered. A file is loaded once per process
// however often it is named. Loading runs a plugin's code: do it only for files the user chose.
#include "graph/registry.h"

#include <string>
#include <vector>

namespace kage {

// Loads the plugin at `path` into `registry` (once: a file already loaded, by its canonical path,
// is not loaded again). Throws kage::Error naming the file.
void loadPlugin(const std::string& path, Registry& registry = Registry::global());

// The plugins $KAGE_PLUGIN_PATH names: colon-separated entries, each a plugin file or a folder
// whose every *.so is one (in name order). Throws kage::Error naming the file, or the entry that
// does not exist.
void loadPluginsFromEnvironment(Registry& registry = Registry::global());

// The files loaded so far, canonical, in load order.
std::vector<std::string> loadedPlugins();

} // namespace kage
