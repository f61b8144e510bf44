#pragma once
// Running the kage binary from end-to-end tests: a command line through /bin/sh with its exit
// status and its stdout and stderr kept apart, or a render spawned with its stdout as a pipe so a
// test can read its progress line by line and signal it part-way.
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace kage_test {

namespace fs = std::filesystem;

struct Outcome {
    int code = -1;        // the exit code, or -1 when it died of a signal
    int signal = 0;       // the signal it died of, or 0
    std::string out, err;
};

inline std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A folder for one test's files: $KAGE_TEST_TMP (set by CTest) or the system's.
inline fs::path scratch(const std::string& name)
{
    const char* env = std::getenv("KAGE_TEST_TMP");
    const fs::path base = env && *env ? fs::path(env) : fs::temp_directory_path();
    const fs::path dir = base / (name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

inline Outcome decode(int status, Outcome r)
{
    if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    return r;
}

// Runs `prefix exec kage args` in /bin/sh (prefix: "ulimit -f 8;", say), or `prefix launcher kage
// args` when a launcher replaces the exec.
inline Outcome runKage(const std::string& args, const fs::path& tmp, const std::string& prefix = "", const std::string& launcher = "exec")
{
    const fs::path out = tmp / ".stdout", err = tmp / ".stderr";
    const std::string cmd = prefix + " " + launcher + " " + std::string(KAGE_BINARY) + " " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    // std::system's status is the shell's, which exec made kage's own.
    Outcome r;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return decode(status, r);
}

// kage spawned with its stdout a pipe: read it a line at a time, signal it, wait for it.
class Spawned {
public:
    Spawned(const std::vector<std::string>& args, const fs::path& errFile)
    {
        int fds[2];
        if (::pipe(fds) != 0) return;
        pid_ = ::fork();
        if (pid_ == 0) {
            ::dup2(fds[1], 1);
            const int e = ::open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (e >= 0) ::dup2(e, 2);
            ::close(fds[0]);
            ::close(fds[1]);
            std::vector<char*> argv;
            static std::string bin = KAGE_BINARY;
            argv.push_back(bin.data());
            std::vector<std::string> copy = args;
            for (std::string& a : copy) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(bin.c_str(), argv.data());
            ::_exit(127);
        }
        ::close(fds[1]);
        in_ = ::fdopen(fds[0], "r");
    }
    ~Spawned()
    {
        if (pid_ > 0 && !waited_) {
            ::kill(pid_, SIGKILL);
            wait();
        }
        if (in_) std::fclose(in_);
    }
    bool started() const { return pid_ > 0 && in_; }
    pid_t pid() const { return pid_; }
    // The next line of stdout without its newline; false at the end.
    bool line(std::string& s)
    {
        s.clear();
        if (!in_) return false;
        int c;
        while ((c = std::fgetc(in_)) != EOF && c != '\n') s += char(c);
        return c != EOF || !s.empty();
    }
    void signal(int sig) { ::kill(pid_, sig); }
    Outcome wait()
    {
        int status = 0;
        while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
        waited_ = true;
        return decode(status, {});
    }

private:
    pid_t pid_ = -1;
    FILE* in_ = nullptr;
    bool waited_ = false;
};

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

#ifdef OPENIMAGEIO_IMAGEIO_H
// Whether two image files hold the same images: byte for byte, or, for formats that stamp the
// time of writing (OpenEXR's and TIFF's DateTime), the same parts, channels, sizes, pixel types
// and pixels, bit for bit. `why` says what differs.
inline bool sameImages(const fs::path& a, const fs::path& b, std::string& why)
{
    if (slurp(a) == slurp(b)) return true;
    auto ia = OIIO::ImageInput::open(a.string()), ib = OIIO::ImageInput::open(b.string());
    if (!ia || !ib) {
        why = "cannot open";
        return false;
    }
    for (int part = 0;; ++part) {
        const bool ha = ia->seek_subimage(part, 0), hb = ib->seek_subimage(part, 0);
        if (ha != hb) {
            why = "different part counts";
            return false;
        }
        if (!ha) break;
        OIIO::ImageSpec sa = ia->spec(), sb = ib->spec();
        sa.erase_attribute("DateTime");
        sb.erase_attribute("DateTime");
        if (sa.serialize(OIIO::ImageSpec::SerialText) != sb.serialize(OIIO::ImageSpec::SerialText)) {
            why = "headers differ in part " + std::to_string(part);
            return false;
        }
        std::vector<unsigned char> pa(sa.image_bytes()), pb(sb.image_bytes());
        if (!ia->read_image(part, 0, 0, sa.nchannels, sa.format, pa.data()) || !ib->read_image(part, 0, 0, sb.nchannels, sb.format, pb.data()) ||
            pa != pb) {
            why = "pixels differ in part " + std::to_string(part);
            return false;
        }
    }
    why = "only the DateTime stamp differs";
    return true;
}
#endif

} // namespace kage_test
