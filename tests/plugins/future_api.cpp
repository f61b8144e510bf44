// A plugin built against a plugin API version this kage does not speak. Written out by hand (not
// with KAGE_PLUGIN) to be what a plugin of a later kage is: it returns its version and, the host's
// being another, registers nothing.
#include <kage/plugin.h>

extern "C" __attribute__((visibility("default"))) int kage_plugin_register(int hostApiVersion, kage::Registry*)
{
    (void)hostApiVersion;
    return KAGE_PLUGIN_API_VERSION + 1;
}
