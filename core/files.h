#pragma once
// The files kage opens and writes, outside the pixels. Every file it reads (an image, a graph, an
// OpenColorIO config) is checked first, as checkInputFile does: a FIFO would block the reader
// forever and a device would never end. Every file it writes goes to a temporary file beside its
// final name, renamed over it once complete, so that no reader ever sees half a file; shot folders
// are often writable by a whole group, so the temporary is created as mkstemp(3) does (an
// unpredictable name, exclusively, never through a link someone planted at the name).
#include <string>

namespace kage {

// Throws kage::Error "<path>: <doing>: no such file" (or "it is a folder", "not a regular file",
// or why it cannot be read) unless `path` is a regular file kage may read.
void checkInputFile(const std::string& path, const std::string& doing);

// A temporary file for replacing `target` atomically, created in target's folder as
//   .<stem>.kage-tmp-<host>-<pid>-<random><extension>
// where <host> is 8 hex digits of this host's name, <pid> this process and <random> 12 letters
// and digits; <stem> is cut (at a character) so that the name stays within the folder's limit on
// a name (255 bytes), whatever the target's. Creating the first one in a folder removes that
// folder's stale temporaries of this kind: those whose process no longer runs on this host (a
// render killed by SIGKILL), and any older than staleTemporaryHours.
class TempFile {
public:
    // Throws kage::Error "<target>: <doing>: cannot create a temporary file: ..." on failure.
    TempFile(const std::string& target, const std::string& doing);
    ~TempFile();  // removes the file unless committed
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;

    int fd() const { return fd_; }
    const std::string& path() const { return path_; }
    // A name that reaches this very file through its descriptor (/proc/self/fd/N), whatever is
    // later done to its name: for libraries that open their output by name.
    std::string descriptorPath() const;
    // Closes the file and renames it over the target, after checking that its name still holds
    // this file. Throws kage::Error (and removes the file) on failure.
    void commit();

private:
    std::string target_, doing_, path_;
    int fd_ = -1;
    int slot_ = -1;  // its place in the table removeTemporaryFiles reads
};

// A temporary of TempFile's kind untouched for this long is stale whatever host made it: no
// frame takes a day to write.
inline constexpr int staleTemporaryHours = 24;

// Whether `name` (a file name, no folder) is a TempFile's temporary file.
bool isTemporaryName(const std::string& name);

// Deletes the temporary files of the writes in progress. Async-signal-safe (it only calls
// unlink(2)): for a handler about to end the process on a second SIGINT.
void removeTemporaryFiles() noexcept;

} // namespace kage
