#pragma once
// `kage farm`: a shot rendered on a Slurm cluster as one job array, the way render farms run
// compositors. Slurm schedules; kage renders the frames. (docs/farm.md tells the whole story.)
//
// submit freezes the job into DIR/.kage-farm/<job>/ beside the outputs:
//   job.json        what was submitted (graph, --set values, frames, chunks, the Read files'
//                   fingerprints, each frame's files) and every submission's Slurm job ids
//   graph.kage      the graph as submitted, its paths made absolute
//   groups/         every group file it uses, frozen alike (graph.kage points at them)
//   render.sbatch   the array script: task N execs `kage render --frames <chunk N>
//                   --skip-existing` on graph.kage (--incremental for an incremental job)
//   check.sbatch    the check job, run after the array whatever its outcome (afterany): every
//                   frame's files must exist and decode; it writes report.json and report.txt
//   logs/           task-N.log for each task (appended to on resume), check.log
// The outputs and the job folder are the truth about a job, not Slurm's memory: without
// accounting Slurm forgets a finished job after MinJobAge (300 s).
#include "apps/kage/render.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace kage {

struct FarmSubmitOptions {
    RenderOptions render;  // graphPath, sets, frames, outputDir, incremental
    int chunk = 0;         // frames a task; 0: from `tasks`, else farmDefaultChunk
    int tasks = 0;         // tasks to split the frames into; 0: from `chunk`
    int maxRunning = 0;    // at most this many tasks at once (sbatch --array=...%K); 0: no limit
    std::string partition;
    std::vector<std::string> sbatchArgs;  // passed to both sbatch commands as they are
    bool dryRun = false;
};

inline constexpr int farmDefaultChunk = 8;

// Each returns the command's exit code and throws kage::Error (exit 2) on bad input; `job` is
// the job folder submit printed.
int farmSubmit(const FarmSubmitOptions& options, std::ostream& out);
int farmStatus(const std::string& job, bool json, std::ostream& out);
int farmResume(const std::string& job, bool dryRun, std::ostream& out);
int farmCancel(const std::string& job, std::ostream& out);
// The check job's work (`kage farm check JOB`, what check.sbatch runs): 0 when every frame's
// files decode, 1 when one does not.
int farmCheck(const std::string& job, std::ostream& out);

} // namespace kage
