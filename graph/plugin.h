#pragma once
// Public (SDK), installed as <kage/plugin.h>: what a plugin, a shared library of node types, is
// built with. It promises that a plugin defining its registration with KAGE_PLUGIN is loaded by
// kage, kage-view and any program on libkage (graph/plugins.h) when built against the same
// plugin API version, and refused with a message naming its file otherwise.
//
//   #include <kage/plugin.h>
//   KAGE_PLUGIN(registry)
//   {
//       registry.add(std::make_unique<Exposure>());
//   }
//
// The registration runs once, into a registry of its own: if it throws, or names a type that is
// already registered, none of its types is registered. The types then live as long as the
// process (a loaded plugin is never unloaded), everywhere a built-in type is.
#include "graph/registry.h"

// Bumped whenever the public headers change in a way that breaks a plugin built against the old
// ones (a class's layout, a virtual function): kage loads plugins of exactly its own version.
#define KAGE_PLUGIN_API_VERSION 1

// The one symbol a plugin exports. The host passes its own plugin API version and the registry;
// the function returns the version the plugin was built against and registers its types only
// when the two are equal (otherwise the registry's layout may not be the one it was built for).
#define KAGE_PLUGIN_REGISTER_SYMBOL "kage_plugin_register"
extern "C" {
typedef int (*KagePluginRegisterFn)(int hostApiVersion, kage::Registry* registry);
}

#define KAGE_PLUGIN(registry)                                                                           \
    static void kagePluginRegisterTypes(::kage::Registry& registry);                                    \
    extern "C" __attribute__((visibility("default"))) int kage_plugin_register(int hostApiVersion,      \
                                                                               ::kage::Registry* r)     \
    {                                                                                                   \
        if (hostApiVersion == KAGE_PLUGIN_API_VERSION) kagePluginRegisterTypes(*r);                     \
        return KAGE_PLUGIN_API_VERSION;                                                                 \
    }                                                                                                   \
    static void kagePluginRegisterTypes(::kage::Registry& registry)
