#pragma once
// The render manifest: beside the outputs, what made each file. Every folder a render writes into
// holds one, `.kage-manifest.json`, listing each file kage rendered there with the hash of its
// Write node at that frame (the graph that made it: parameters, keys at that frame, and the
// content fingerprints of the files its Reads read) and the file's size:
//
//   {"kage_manifest": 1, "files": {"shot.0030.png": {"hash": "<32 hex digits>", "size": 48213}}}
//
// `kage render --incremental` writes it (and so does any render into a folder that has one, so that
// it never lists a file that a later render replaced); it skips a frame when each of its files is listed with the hash the
// frame has now and still has the size listed: an edit re-renders only the frames it changes.
// Entries are by file, not by frame or graph, so several graphs and Write nodes share a folder and
// renders of parts of a shot (the farm's chunks, at the same time) each add theirs: a write locks
// the folder's manifest (flock(2) on `.kage-manifest.lock`), merges what is on disk with its own
// entries and replaces the file atomically (core/files.h).
#include "core/hash.h"

#include <cstdint>
#include <map>
#include <string>

namespace kage {

class Manifest {
public:
    // `create`: flush() makes a manifest in a folder that has none (--incremental); else it
    // only keeps up to date the ones that exist.
    explicit Manifest(bool create) : create_(create) {}
    static constexpr const char* fileName = ".kage-manifest.json";
    static constexpr int version = 1;

    // Whether `file` (a path as a Write writes it) is listed with `hash` and still has the size
    // listed. Reads the folder's manifest the first time a file of that folder is asked about;
    // throws kage::Error naming the manifest when it cannot be read or is not one kage wrote.
    bool current(const std::string& file, const Hash& hash) { return current(file, hash.hex()); }
    bool current(const std::string& file, const std::string& hashHex);
    // Lists `file`, just written, with `hash` and its size on disk now (until flush() writes it).
    void record(const std::string& file, const Hash& hash);
    // Writes the recorded entries into each folder's manifest (see `create`), merged with what another render
    // may have added since. Throws kage::Error naming the manifest when it cannot.
    void flush();
    bool pending() const { return !recorded_.empty(); }

    struct Entry {
        std::string hash;  // Hash::hex()
        uintmax_t size = 0;
    };
    // The manifest in `folder` ("" for the current one), by file name; empty when there is none.
    static std::map<std::string, Entry> read(const std::string& folder);

private:
    bool create_;
    std::map<std::string, std::map<std::string, Entry>> loaded_;    // by folder, then file name
    std::map<std::string, std::map<std::string, Entry>> recorded_;  // not yet flushed
};

} // namespace kage
