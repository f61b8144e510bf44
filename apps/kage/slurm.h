#pragma once
// Slurm's commands as kage farm uses them: each run through runProcess (apps/kage/process.h)
// with a time limit, and its own message made kage's error when it fails (Slurm's clients say
// well what went wrong: "Invalid partition name specified", "Unable to contact slurm controller").
#include "apps/kage/process.h"

#include <map>
#include <string>
#include <vector>

namespace kage::slurm {

// Slurm's commands answer in well under a second; a controller that is down makes each retry for
// about 10 s (MessageTimeout) before it gives up.
inline constexpr double timeoutSeconds = 60;

// Throws kage::Error unless sbatch, scontrol and scancel are on PATH.
void requireTools();
// Runs a Slurm command; throws kage::Error when it does not answer in time.
ProcessResult run(const std::vector<std::string>& argv);
// The same for a command that must succeed: its stdout, else kage::Error "<doing>: <its message>".
std::string runOk(const std::vector<std::string>& argv, const std::string& doing);
// `scontrol show config` as key -> value ("MaxArraySize" -> "1001"): also the proof that the
// controller answers (else "Slurm does not answer: ...").
std::map<std::string, std::string> config();
// Throws kage::Error naming the partition and listing the cluster's when it has no such one.
void checkPartition(const std::string& partition);
// The job id `sbatch --parsable` printed ("123" or "123;cluster").
std::string parsableId(const std::string& out);

struct TaskState {
    std::string state;     // Slurm's JobState (PENDING, RUNNING, COMPLETED, FAILED, ...)
    std::string exitCode;  // "1:0": the exit code and the signal
};
// Each task of an array job as `scontrol show job -o` knows it now, by task id; empty once Slurm
// has forgotten the job (MinJobAge after it ended, without accounting).
std::map<int, TaskState> arrayTasks(const std::string& arrayJob);
// The state of one (non-array) job, or "" when Slurm does not know it.
std::string jobState(const std::string& job);

} // namespace kage::slurm
