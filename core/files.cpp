#include "core/files.h"

#include "core/error.h"

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <ctime>
#include <dirent.h>
#include <fcntl.h>
#include <filesystem>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace kage {

namespace fs = std::filesystem;

void checkInputFile(const std::string& path, const std::string& doing)
{
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) throw Error(path + ": " + doing + ": no such file");
    if (fs::is_directory(status)) throw Error(path + ": " + doing + ": it is a folder");
    // A FIFO or a device would block the reader or never end.
    if (!fs::is_regular_file(status)) throw Error(path + ": " + doing + ": not a regular file");
    if (::access(path.c_str(), R_OK) != 0) throw Error(path + ": " + doing + ": " + std::strerror(errno));
}

namespace {

constexpr const char* marker = ".kage-tmp-";
constexpr size_t randomLetters = 12;

// The temporary files of the writes in progress, where a signal handler can reach them: fixed
// slots, no allocation, so that removeTemporaryFiles() needs only unlink(2).
struct TempSlot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a path
    char path[4096];
};
TempSlot tempSlots[64];

int registerSlot(const std::string& path)
{
    if (path.size() >= sizeof(TempSlot::path)) return -1;
    for (int i = 0; i < int(std::size(tempSlots)); ++i) {
        int expected = 0;
        if (tempSlots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(tempSlots[i].path, path.c_str(), path.size() + 1);
            tempSlots[i].state.store(2);
            return i;
        }
    }
    return -1;
}

void releaseSlot(int slot)
{
    if (slot >= 0) tempSlots[slot].state.store(0);
}

// This host, as 8 hex digits of its name (FNV-1a): the pid in a temporary's name means
// something only on the host that made it, and shot folders are shared over the network.
const std::string& hostId()
{
    static const std::string id = [] {
        char name[256] = {};
        if (::gethostname(name, sizeof name - 1) != 0) std::strcpy(name, "unknown");
        uint32_t h = 2166136261u;
        for (const char* p = name; *p; ++p) h = (h ^ uint8_t(*p)) * 16777619u;
        char hex[9];
        std::snprintf(hex, sizeof hex, "%08x", h);
        return std::string(hex);
    }();
    return id;
}

std::string randomName()
{
    static const char letters[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    unsigned char bytes[randomLetters];
    if (::getrandom(bytes, sizeof bytes, 0) != ssize_t(sizeof bytes)) {
        std::random_device rd;
        for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
    }
    std::string s;
    for (unsigned char b : bytes) s += letters[b % 36];
    return s;
}

bool allOf(const std::string& s, size_t from, size_t n, int (*pred)(int))
{
    if (from + n > s.size()) return false;
    for (size_t i = from; i < from + n; ++i)
        if (!pred(static_cast<unsigned char>(s[i]))) return false;
    return true;
}
int isLowerHex(int c) { return std::isdigit(c) || (c >= 'a' && c <= 'f'); }
int isLowerAlnum(int c) { return std::isdigit(c) || (c >= 'a' && c <= 'z'); }

// The host id and pid of a temporary's name, if it is one.
bool parseTemporaryName(const std::string& name, std::string& host, long& pid)
{
    if (name.empty() || name[0] != '.') return false;
    const size_t m = name.rfind(marker);
    if (m == std::string::npos || m == 0) return false;
    size_t at = m + std::strlen(marker);
    if (!allOf(name, at, 8, isLowerHex) || at + 8 >= name.size() || name[at + 8] != '-') return false;
    host = name.substr(at, 8);
    at += 9;
    size_t digits = 0;
    while (at + digits < name.size() && std::isdigit(static_cast<unsigned char>(name[at + digits]))) ++digits;
    if (digits == 0 || digits > 10 || at + digits >= name.size() || name[at + digits] != '-') return false;
    pid = std::stol(name.substr(at, digits));
    at += digits + 1;
    if (!allOf(name, at, randomLetters, isLowerAlnum)) return false;
    at += randomLetters;
    return at == name.size() || name[at] == '.';
}

// Removes the folder's stale temporaries (see TempFile), once a process for each folder.
void removeStaleTemporaries(const fs::path& dir)
{
    static std::mutex m;
    static std::set<std::string> done;
    {
        std::error_code ec;
        const fs::path key = fs::weakly_canonical(dir, ec);
        const std::lock_guard lock(m);
        if (!done.insert(ec ? dir.string() : key.string()).second) return;
    }
    DIR* d = ::opendir(dir.c_str());
    if (!d) return;  // the write reports an unreadable folder
    const int dfd = ::dirfd(d);
    const time_t now = std::time(nullptr);
    while (const dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        std::string host;
        long pid = 0;
        if (!parseTemporaryName(name, host, pid)) continue;
        struct stat st {};
        // Only a regular file, and never through a link: a link of this name is left alone.
        if (::fstatat(dfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode)) continue;
        const bool ownHostDead = host == hostId() && pid > 0 && pid <= std::numeric_limits<pid_t>::max() && pid != ::getpid() &&
                                 ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
        const bool old = now - st.st_mtime > time_t(staleTemporaryHours) * 3600;
        if (ownHostDead || old) ::unlinkat(dfd, name.c_str(), 0);
    }
    ::closedir(d);
}

size_t nameLimit(const fs::path& dir)
{
    const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
    return n > 0 ? size_t(n) : 255;
}

} // namespace

bool isTemporaryName(const std::string& name)
{
    std::string host;
    long pid;
    return parseTemporaryName(name, host, pid);
}

TempFile::TempFile(const std::string& target, const std::string& doing) : target_(target), doing_(doing)
{
    const fs::path t(target);
    const fs::path dir = t.parent_path().empty() ? fs::path(".") : t.parent_path();
    removeStaleTemporaries(dir);
    const std::string tail = std::string(marker) + hostId() + "-" + std::to_string(::getpid()) + "-";
    std::string ext = t.extension().string(), stem = t.stem().string();
    const size_t limit = nameLimit(dir);
    if (1 + tail.size() + randomLetters + ext.size() > limit) ext.clear();
    const size_t room = limit - (1 + tail.size() + randomLetters + ext.size());
    if (stem.size() > room) {
        size_t n = room;
        while (n > 0 && (static_cast<unsigned char>(stem[n]) & 0xc0) == 0x80) --n;  // not inside a UTF-8 character
        stem.resize(n);
    }
    int err = EEXIST;
    for (int attempt = 0; attempt < 100 && fd_ < 0 && err == EEXIST; ++attempt) {
        path_ = (dir / ("." + stem + tail + randomName() + ext)).string();
        // O_EXCL: a name someone made first (a planted link among them) is never opened;
        // O_NOFOLLOW says so twice.
        fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        err = fd_ < 0 ? errno : 0;
    }
    if (fd_ < 0) throw Error(target + ": " + doing + ": cannot create a temporary file in " + dir.string() + ": " + std::strerror(err));
    slot_ = registerSlot(path_);
}

TempFile::~TempFile()
{
    if (fd_ >= 0) {
        ::close(fd_);
        ::unlink(path_.c_str());
    }
    releaseSlot(slot_);
}

std::string TempFile::descriptorPath() const { return "/proc/self/fd/" + std::to_string(fd_); }

void TempFile::commit()
{
    // In a folder others can write to, the name could have been pointed at another file since:
    // that file is not kage's to move or remove.
    struct stat mine {}, named {};
    const bool same = ::fstat(fd_, &mine) == 0 && ::lstat(path_.c_str(), &named) == 0 && mine.st_dev == named.st_dev && mine.st_ino == named.st_ino;
    const int closed = ::close(fd_), closeErrno = errno;
    fd_ = -1;
    std::string why;
    if (!same) why = "its temporary file " + path_ + " was replaced by another while kage wrote it";
    else if (closed != 0) why = std::strerror(closeErrno);
    else if (::rename(path_.c_str(), target_.c_str()) != 0) why = std::string("cannot move the finished file into place: ") + std::strerror(errno);
    if (!why.empty() && same) ::unlink(path_.c_str());
    releaseSlot(slot_);
    slot_ = -1;
    if (!why.empty()) throw Error(target_ + ": " + doing_ + ": " + why);
}

void removeTemporaryFiles() noexcept
{
    for (TempSlot& s : tempSlots)
        if (s.state.load() == 2) ::unlink(s.path);
}

} // namespace kage
