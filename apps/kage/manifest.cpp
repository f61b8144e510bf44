#include "apps/kage/manifest.h"

#include "core/error.h"
#include "core/files.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace kage {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string folderOf(const std::string& file)
{
    const fs::path p = fs::path(file).parent_path();
    return p.empty() ? std::string(".") : p.string();
}

std::string manifestPath(const std::string& folder) { return (fs::path(folder.empty() ? "." : folder) / Manifest::fileName).string(); }

// Holds flock(2) on the folder's lock file while a render merges its entries into the manifest:
// the read and the replace must not interleave with another render's (the farm's chunks write
// into one folder at once). A separate file, because the manifest itself is replaced by a rename.
class FolderLock {
public:
    explicit FolderLock(const std::string& folder)
    {
        const std::string path = (fs::path(folder) / ".kage-manifest.lock").string();
        fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (fd_ < 0) throw Error(path + ": cannot open the manifest's lock file: " + std::strerror(errno));
        while (::flock(fd_, LOCK_EX) != 0)
            if (errno != EINTR) {
                const int e = errno;
                ::close(fd_);
                throw Error(path + ": cannot lock the manifest: " + std::strerror(e));
            }
    }
    ~FolderLock() { ::close(fd_); }  // closing releases the lock
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;

private:
    int fd_ = -1;
};

void writeAll(int fd, const std::string& text, const std::string& path)
{
    size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error(path + ": cannot write the manifest: " + std::strerror(n < 0 ? errno : ENOSPC));
        done += size_t(n);
    }
}

} // namespace

std::map<std::string, Manifest::Entry> Manifest::read(const std::string& folder)
{
    std::map<std::string, Entry> out;
    const std::string path = manifestPath(folder);
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(path, ec))) return out;
    checkInputFile(path, "cannot read the render manifest");
    std::ifstream in(path, std::ios::binary);
    json j;
    try {
        j = json::parse(in);
    } catch (const json::exception& e) {
        throw Error(path + ": the render manifest is not JSON (" + e.what() + "): remove it to render every frame again");
    }
    if (!j.is_object() || !j.contains("kage_manifest") || !j["kage_manifest"].is_number_integer() || !j.contains("files") || !j["files"].is_object())
        throw Error(path + ": not a kage render manifest (no \"kage_manifest\" version and \"files\"): remove it to render every frame again");
    const int v = j["kage_manifest"].get<int>();
    if (v > version)
        throw Error(path + ": a render manifest of version " + std::to_string(v) + ", from a newer kage (this one reads version " + std::to_string(version) +
                    ")");
    for (const auto& [name, e] : j["files"].items()) {
        if (!e.is_object() || !e.contains("hash") || !e["hash"].is_string() || !e.contains("size") || !e["size"].is_number_unsigned())
            throw Error(path + ": file '" + name + "': an entry needs \"hash\" (text) and \"size\" (a count of bytes): remove the manifest to render every frame again");
        out[name] = {e["hash"].get<std::string>(), e["size"].get<uintmax_t>()};
    }
    return out;
}

bool Manifest::current(const std::string& file, const std::string& hashHex)
{
    const std::string folder = folderOf(file);
    auto it = loaded_.find(folder);
    if (it == loaded_.end()) it = loaded_.emplace(folder, read(folder)).first;
    const auto entry = it->second.find(fs::path(file).filename().string());
    if (entry == it->second.end() || entry->second.hash != hashHex) return false;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return false;
    const uintmax_t size = fs::file_size(file, ec);
    return !ec && size == entry->second.size;
}

void Manifest::record(const std::string& file, const Hash& hash)
{
    std::error_code ec;
    const uintmax_t size = fs::file_size(file, ec);
    if (ec) return;  // not there after all: left out, so an incremental render renders it again
    recorded_[folderOf(file)][fs::path(file).filename().string()] = {hash.hex(), size};
}

void Manifest::flush()
{
    for (auto& [folder, entries] : recorded_) {
        std::error_code ec;
        if (!create_ && !fs::exists(fs::symlink_status(manifestPath(folder), ec))) continue;
        const FolderLock lock(folder);
        std::map<std::string, Entry> merged = read(folder);
        for (const auto& [name, e] : entries) merged[name] = e;
        // One line a file, so that a diff of two manifests reads as the frames that changed.
        // Written as text, not built as a JSON document first: at 20,000 files that took most
        // of a flush's 0.3 s. The hash is hex digits; only the name needs JSON's quoting.
        std::string text = "{\"kage_manifest\": " + std::to_string(version) + ", \"files\": {";
        text.reserve(merged.size() * 80);
        bool first = true;
        for (const auto& [name, e] : merged) {
            text += first ? "\n  " : ",\n  ";
            text += json(name).dump();
            text += ": {\"hash\": \"" + e.hash + "\", \"size\": " + std::to_string(e.size) + "}";
            first = false;
        }
        text += "\n}}\n";
        const std::string path = manifestPath(folder);
        TempFile tmp(path, "writing the render manifest");
        writeAll(tmp.fd(), text, path);
        tmp.commit();
        loaded_[folder] = std::move(merged);
    }
    recorded_.clear();
}

} // namespace kage
