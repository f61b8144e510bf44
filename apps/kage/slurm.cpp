#include "apps/kage/slurm.h"

#include "core/error.h"
#include "graph/frames.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <unistd.h>

namespace kage::slurm {

namespace {

std::string trim(std::string s)
{
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    size_t i = 0;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    return s.substr(i);
}

} // namespace

void requireTools()
{
    for (const char* tool : {"sbatch", "scontrol", "scancel"}) {
        bool found = false;
        const char* path = std::getenv("PATH");
        std::istringstream dirs(path ? path : "");
        std::string d;
        while (!found && std::getline(dirs, d, ':')) found = !d.empty() && ::access((std::filesystem::path(d) / tool).c_str(), X_OK) == 0;
        if (!found) throw Error(std::string(tool) + ": not found on PATH: kage farm needs Slurm's commands (or use --dry-run to write the job and print them)");
    }
}

ProcessResult run(const std::vector<std::string>& argv)
{
    ProcessResult r = runProcess(argv, timeoutSeconds);
    if (r.timedOut) throw Error(argv[0] + " did not answer within " + std::to_string(int(timeoutSeconds)) + " s: is the Slurm controller up (SLURM_CONF)?");
    return r;
}

std::string runOk(const std::vector<std::string>& argv, const std::string& doing)
{
    const ProcessResult r = run(argv);
    if (r.code != 0) {
        const std::string why = trim(r.err.empty() ? r.out : r.err);
        throw Error(doing + ": " + argv[0] + " failed" + (why.empty() ? " (exit " + std::to_string(r.code) + ")" : ": " + why));
    }
    return r.out;
}

std::map<std::string, std::string> config()
{
    const std::string text = runOk({"scontrol", "show", "config"}, "Slurm does not answer");
    std::map<std::string, std::string> config;
    std::istringstream is(text);
    std::string line;
    while (std::getline(is, line)) {
        const size_t eq = line.find(" = ");
        if (eq != std::string::npos) config[trim(line.substr(0, eq))] = trim(line.substr(eq + 3));
    }
    return config;
}

void checkPartition(const std::string& partition)
{
    const std::string text = runOk({"scontrol", "show", "partition", "-o"}, "listing the cluster's partitions");
    std::vector<std::string> names;
    std::istringstream is(text);
    std::string line;
    while (std::getline(is, line)) {
        const size_t at = line.find("PartitionName=");
        if (at == std::string::npos) continue;
        const size_t end = line.find(' ', at);
        names.push_back(line.substr(at + 14, end == std::string::npos ? std::string::npos : end - at - 14));
    }
    if (std::find(names.begin(), names.end(), partition) != names.end()) return;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error("--partition " + partition + ": the cluster has no such partition (it has: " + (list.empty() ? "none" : list) + ")");
}

// The job id `sbatch --parsable` prints ("123" or "123;cluster").
std::string parsableId(const std::string& out)
{
    const std::string id = trim(out.substr(0, out.find(';')));
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) throw Error("sbatch printed no job id: '" + trim(out) + "'");
    return id;
}



// Each task of an array job as Slurm knows it now (`scontrol show job -o`): pending tasks come as
// one record whose ArrayTaskId is a list ("3-8%2", "4,6").
std::map<int, TaskState> arrayTasks(const std::string& arrayJob)
{
    std::map<int, TaskState> tasks;
    const ProcessResult r = run({"scontrol", "show", "job", "-o", arrayJob});
    if (r.code != 0) return tasks;  // "Invalid job id specified": forgotten (MinJobAge)
    std::istringstream is(r.out);
    std::string line;
    while (std::getline(is, line)) {
        std::map<std::string, std::string> f;
        std::istringstream words(line);
        std::string w;
        while (words >> w)
            if (const size_t eq = w.find('='); eq != std::string::npos) f[w.substr(0, eq)] = w.substr(eq + 1);
        if (!f.count("ArrayTaskId")) continue;
        const TaskState s{f["JobState"], f["ExitCode"]};
        std::string ids = f["ArrayTaskId"];
        ids = ids.substr(0, ids.find('%'));
        try {
            for (int t : parseFrames(ids)) tasks[t] = s;
        } catch (const Error&) {
        }
    }
    return tasks;
}

std::string jobState(const std::string& job)
{
    const ProcessResult c = run({"scontrol", "show", "job", "-o", job});
    const size_t at = c.out.find("JobState=");
    if (c.code != 0 || at == std::string::npos) return "";
    return c.out.substr(at + 9, c.out.find(' ', at) - at - 9);
}

} // namespace kage::slurm
