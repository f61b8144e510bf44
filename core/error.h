#pragma once
// Public (SDK), installed as <kage/core/error.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// One exception type for every user-facing failure. The message already names what is wrong and
// where (file:line:column, node, parameter, frame); callers add context as it unwinds.
#include <stdexcept>
#include <string>

namespace kage {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Thrown by an evaluation whose caller asked it to stop (Evaluator::setCancel): not a failure.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

// Prefixes `context: ` to an error's message; used where a caller knows more about where it happened.
[[noreturn]] inline void rethrowWithContext(const std::string& context, const std::exception& e)
{
    throw Error(context + ": " + e.what());
}

} // namespace kage
