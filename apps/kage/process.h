#pragma once
// Running another program and reading what it prints: `kage farm` runs Slurm's commands (sbatch,
// squeue, scontrol, scancel) this way. kage had no such helper (the engine never starts a
// process); this one spawns with posix_spawnp, so the program is looked up on PATH as a shell
// would, with no shell between (no quoting of arguments to get wrong), and gives up on a program
// that does not answer in time: a Slurm controller that is down makes its clients retry for
// minutes.
#include <string>
#include <vector>

namespace kage {

struct ProcessResult {
    int code = -1;       // its exit code; -1 when it died of a signal or was stopped at the timeout
    bool timedOut = false;
    std::string out, err;
};

// Runs argv[0] (looked up on PATH) with argv, its stdin /dev/null. Throws kage::Error when it
// cannot be started ("<program>: not found on PATH" when it is not there).
ProcessResult runProcess(const std::vector<std::string>& argv, double timeoutSeconds);

// `text` quoted for a POSIX shell: as is when it holds only characters no shell gives a meaning
// to, else in single quotes.
std::string shellQuote(const std::string& text);

} // namespace kage
