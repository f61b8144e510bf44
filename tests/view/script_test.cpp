// The scripted mode's action list: what parses, and the errors that name the line.
#include "apps/kage-view/model/script.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

using namespace kage;
using namespace kage::view;

TEST(Script, ParsesActionsCommentsAndNumbers)
{
    const auto a = parseScript("# set up\nselect shadow\n\nframe 12  # the jump\ndrag light-handle 0.4 -0.3 20\n"
                               "set character.file \"frames/walk.####.png\"\nmouse-drag 1 2 3 4\nsave out.kage\n",
                               "s.txt");
    ASSERT_EQ(a.size(), 6u);
    EXPECT_EQ(a[0].verb, "select");
    EXPECT_EQ(a[0].args[0], "shadow");
    EXPECT_EQ(a[1].numbers[0], 12);
    EXPECT_EQ(a[1].line, 4);
    EXPECT_EQ(a[2].args[0], "light-handle");
    EXPECT_EQ(a[2].numbers, (std::vector<double>{0.4, -0.3, 20}));
    EXPECT_EQ(a[3].args[1], "\"frames/walk.####.png\"") << "a '#' inside quotes is not a comment";
    EXPECT_EQ(a[4].numbers.size(), 4u);
    EXPECT_EQ(a[5].args[0], "out.kage");
}

TEST(Script, ErrorsNameFileAndLine)
{
    const auto msg = [](const std::string& text) { return kage::testing::errorMessage([&] { parseScript(text, "s.txt"); }); };
    EXPECT_NE(msg("select a\nslect b\n").find("s.txt:2: unknown action 'slect'"), std::string::npos);
    EXPECT_NE(msg("frame twelve\n").find("s.txt:1: 'frame': 'twelve' is not a number"), std::string::npos);
    EXPECT_NE(msg("drag light 1 2\n").find("unknown control 'light'"), std::string::npos);
    EXPECT_NE(msg("drag ground-line\n").find("takes"), std::string::npos);
    EXPECT_NE(msg("drag shadow-tip 1\n").find("takes 2 coordinates"), std::string::npos);
    EXPECT_NE(msg("select\n").find("s.txt:1: 'select' takes: select NODE"), std::string::npos);
    EXPECT_NE(msg("set shadow 3\n").find("NODE.PARAM"), std::string::npos);
    EXPECT_NE(msg("drag-link a b\n").find("s.txt:1: drag-link: 'b' is NODE.INPUT"), std::string::npos);
    EXPECT_EQ(parseScript("drag-link a b.in 5\n", "s.txt")[0].numbers, std::vector<double>{5});
    EXPECT_NE(kage::testing::errorMessage([] { loadScript("/nonexistent/script.txt"); }).find("cannot open script"), std::string::npos);
    // A FIFO would block the viewer forever, a device never end: refused as images and graphs are.
    kage::testing::TempDir tmp("kage_script");
    const std::string fifo = tmp.file("pipe.txt");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
    EXPECT_NE(kage::testing::errorMessage([&] { loadScript(fifo); }).find("pipe.txt: cannot open script: not a regular file"), std::string::npos);
    EXPECT_NE(kage::testing::errorMessage([] { loadScript("/dev/zero"); }).find("/dev/zero: cannot open script: not a regular file"), std::string::npos);
}

TEST(Script, KeysTextDialogsAndProxy)
{
    const auto a = parseScript("press ctrl+shift+z\ntype soft edges  \nexpect-dialog Unsaved changes\npress-button Quit without saving\n"
                               "proxy 4\nclose\npress f12\n",
                               "s.txt");
    ASSERT_EQ(a.size(), 7u);
    const KeyChord k = parseKeyChord(a[0].args[0]);
    EXPECT_TRUE(k.ctrl && k.shift && !k.alt);
    EXPECT_EQ(k.key, "z");
    EXPECT_EQ(a[1].args[0], "soft edges") << "the rest of the line, trimmed";
    EXPECT_EQ(a[2].args[0], "Unsaved changes");
    EXPECT_EQ(a[3].args[0], "Quit without saving");
    EXPECT_EQ(a[4].numbers[0], 4);
    EXPECT_EQ(parseKeyChord("f12").key, "f12");
    EXPECT_EQ(parseKeyChord("tab").key, "tab");
    EXPECT_EQ(parseKeyChord("ctrl+").key, "");
    EXPECT_EQ(parseKeyChord("hyper+z").key, "");
    EXPECT_EQ(parseKeyChord("f13").key, "");
    const auto msg = [](const std::string& text) { return kage::testing::errorMessage([&] { parseScript(text, "s.txt"); }); };
    EXPECT_NE(msg("press ctrl+zz\n").find("s.txt:1: press: 'ctrl+zz' is not a key"), std::string::npos);
    EXPECT_NE(msg("frame 1\nproxy 3\n").find("s.txt:2: proxy: 0 (auto), 1, 2 or 4, not 3"), std::string::npos);
    EXPECT_NE(msg("type\n").find("s.txt:1: 'type' takes: type TEXT"), std::string::npos);
    EXPECT_EQ(parseScript("drag-node background 60 -40\n", "s.txt")[0].numbers, (std::vector<double>{60, -40}));
    EXPECT_NE(msg("drag-node background left 40\n").find("s.txt:1: 'drag-node': 'left' is not a number"), std::string::npos);
}
