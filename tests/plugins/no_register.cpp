// A shared library that is no kage plugin: it exports a function, but not kage_plugin_register.
extern "C" __attribute__((visibility("default"))) int some_other_library_function() { return 42; }
