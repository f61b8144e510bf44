// Temporary files of atomic writes (core/files.h): unpredictable, exclusive names within the
// name-length limit, committed by rename, and the stale ones of a killed render removed.
#include "core/error.h"
#include "core/files.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

#include <sys/wait.h>
#include <unistd.h>

using namespace kage;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

void put(int fd, const std::string& text) { ASSERT_EQ(::write(fd, text.data(), text.size()), ssize_t(text.size())); }

bool validUtf8(const std::string& s)
{
    for (size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        if (n == 0 || i + n > s.size()) return false;
        for (size_t k = 1; k < n; ++k)
            if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return false;
        i += n;
    }
    return true;
}

// A pid that ran and no longer runs.
pid_t deadPid()
{
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(0);
    ::waitpid(pid, nullptr, 0);
    return pid;
}

} // namespace

TEST(TempFile, NamesAreUnpredictableAndExclusiveAndCommitReplacesTheTargetWhole)
{
    kage::testing::TempDir tmp("kage_files");
    const std::string target = tmp.file("out.0001.png");
    std::ofstream(target) << "the old frame";
    std::set<std::string> names;
    {
        std::vector<std::unique_ptr<TempFile>> files;
        for (int i = 0; i < 50; ++i) {
            files.push_back(std::make_unique<TempFile>(target, "cannot write image"));
            const std::string name = fs::path(files.back()->path()).filename().string();
            EXPECT_TRUE(isTemporaryName(name)) << name;
            EXPECT_EQ(name.rfind(".out.0001.kage-tmp-", 0), 0u) << name;
            EXPECT_EQ(fs::path(name).extension(), ".png");
            names.insert(name);
        }
    }
    EXPECT_EQ(names.size(), 50u);  // one process, one target: 50 different names
    // Destroyed uncommitted: every one is gone, and the target untouched.
    EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);
    EXPECT_EQ(slurp(target), "the old frame");

    TempFile t(target, "cannot write image");
    put(t.fd(), "the new frame");
    // Read through the descriptor's name, as a library opening its output by name does.
    EXPECT_EQ(slurp(t.descriptorPath()), "the new frame");
    t.commit();
    EXPECT_EQ(slurp(target), "the new frame");
    EXPECT_FALSE(fs::exists(t.path()));
}

TEST(TempFile, ANameNearTheLimitKeepsItsTemporaryWithinItCutAtACharacter)
{
    kage::testing::TempDir tmp("kage_files_long");
    // 251 bytes of stem, "é" being two: a name of 255 bytes with its extension.
    std::string stem;
    while (stem.size() < 249) stem += "\xc3\xa9";
    stem += "ab";
    const std::string name = stem.substr(0, 251) + ".png";
    ASSERT_EQ(name.size(), 255u);
    const std::string target = tmp.file(name);
    TempFile t(target, "cannot write image");
    const std::string tmpName = fs::path(t.path()).filename().string();
    EXPECT_LE(tmpName.size(), 255u);
    EXPECT_TRUE(validUtf8(tmpName)) << tmpName;
    EXPECT_TRUE(isTemporaryName(tmpName));
    put(t.fd(), "x");
    t.commit();
    EXPECT_EQ(slurp(target), "x");
}

TEST(TempFile, AFolderWithoutRoomIsAnErrorNamingTheTarget)
{
    kage::testing::TempDir tmp("kage_files_missing");
    const std::string target = tmp.file("no/such/out.png");
    const std::string msg = kage::testing::errorMessage([&] { TempFile t(target, "cannot write image"); });
    EXPECT_NE(msg.find(target + ": cannot write image: cannot create a temporary file in"), std::string::npos) << msg;
}

// "Stale": a temporary of this kind whose pid no longer runs on this host, or older than
// staleTemporaryHours whatever its host. Nothing else is touched: a live process's, a young one
// of another host, a link of that name, a look-alike, the frames themselves.
TEST(TempFile, TheFirstInAFolderRemovesItsStaleTemporariesOnly)
{
    kage::testing::TempDir probe("kage_files_probe"), tmp("kage_files_stale");
    // This host's id, as the names carry it.
    std::string host;
    {
        TempFile t(probe.file("x.png"), "probe");
        const std::string n = fs::path(t.path()).filename().string();
        host = n.substr(n.find(".kage-tmp-") + 10, 8);
    }
    std::string otherHost = host;
    otherHost[0] = otherHost[0] == '0' ? '1' : '0';
    const auto name = [](const std::string& h, long pid) { return ".out.0001.kage-tmp-" + h + "-" + std::to_string(pid) + "-abcdefghijkl.png"; };
    const fs::path dir(tmp.path());
    const std::string dead = name(host, deadPid()), live = name(host, ::getppid()), young = name(otherHost, deadPid()),
                      old = name(otherHost, ::getppid());
    for (const std::string& n : {dead, live, young, old, std::string(".out.kage-tmp-1234.png"), std::string("out.0001.png")}) std::ofstream(dir / n) << "junk";
    ASSERT_TRUE(isTemporaryName(dead));
    ASSERT_FALSE(isTemporaryName(".out.kage-tmp-1234.png"));
    const auto dayAndMore = fs::file_time_type::clock::now() - std::chrono::hours(staleTemporaryHours + 1);
    fs::last_write_time(dir / old, dayAndMore);
    const std::string linkName = name(host, deadPid());
    fs::create_symlink(dir / "out.0001.png", dir / linkName);

    TempFile t((dir / "out.0002.png").string(), "cannot write image");
    EXPECT_FALSE(fs::exists(dir / dead)) << "a dead process's temporary stayed";
    EXPECT_FALSE(fs::exists(dir / old)) << "a temporary older than a day stayed";
    EXPECT_TRUE(fs::exists(dir / live)) << "a running process's temporary was removed";
    EXPECT_TRUE(fs::exists(dir / young)) << "another host's young temporary was removed";
    EXPECT_TRUE(fs::is_symlink(dir / linkName)) << "a link was removed";
    EXPECT_TRUE(fs::exists(dir / ".out.kage-tmp-1234.png"));
    EXPECT_EQ(slurp(dir / "out.0001.png"), "junk");
}
