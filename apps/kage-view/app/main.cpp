// kage-view: the node viewer. `kage-view GRAPH` opens a graph for editing;
// `kage-view GRAPH --script ACTIONS --screenshot OUT.png [--save OUT.kage]` runs a list of UI
// actions in a real window (under Xvfb in the tests) and writes the window and the graph.
// Exit codes: 0 done, 1 a render or the screenshot failed, 2 a usage, graph or script error.
#include "apps/kage-view/app/view_app.h"
#include "core/colour.h"
#include "core/error.h"
#include "graph/plugins.h"
#include "graph/registry.h"

#include <CLI/CLI.hpp>
#include <GLFW/glfw3.h>
#include <OpenImageIO/imageio.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <GL/gl.h>

#ifdef KAGE_SANITIZE
#include <dlfcn.h>
#include <link.h>
#endif

#include <cfloat>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

using namespace kage;
using namespace kage::view;

namespace {

// The window as drawn: the back buffer, bottom row first in GL, written top row first.
void writeScreenshot(GLFWwindow* window, const std::string& path)
{
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    std::vector<unsigned char> pixels(size_t(w) * size_t(h) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path + ": cannot write a screenshot: " + OIIO::geterror());
    const OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
    if (!out->open(path, spec)) throw Error(path + ": cannot write a screenshot: " + out->geterror());
    const OIIO::stride_t row = OIIO::stride_t(w) * 3;
    const bool ok = out->write_image(OIIO::TypeDesc::UINT8, pixels.data() + size_t(h - 1) * size_t(row), OIIO::AutoStride, -row);
    if (!ok || !out->close()) throw Error(path + ": cannot write a screenshot: " + out->geterror());
}

#ifdef KAGE_SANITIZE
// Mesa unloads its driver (dri/*_dri.so, and LLVM with it) when the window goes, and
// LeakSanitizer, which checks at exit, can then name neither the driver's frames nor its module
// (it reports them as kage-view's). Held loaded, its allocations are attributed to it and
// tests/lsan.supp can name it.
void pinGlDriver()
{
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void*) {
            const std::string name = info->dlpi_name ? info->dlpi_name : "";
            if (name.find("/dri/") != std::string::npos) dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
            return 0;
        },
        nullptr);
}
#endif

// The GLFW key a script's key name (KeyChord) stands for.
int glfwKey(const std::string& name)
{
    static const std::map<std::string, int> named{
        {"ctrl", GLFW_KEY_LEFT_CONTROL}, {"shift", GLFW_KEY_LEFT_SHIFT}, {"alt", GLFW_KEY_LEFT_ALT},  {"tab", GLFW_KEY_TAB},
        {"enter", GLFW_KEY_ENTER},       {"escape", GLFW_KEY_ESCAPE},    {"delete", GLFW_KEY_DELETE}, {"backspace", GLFW_KEY_BACKSPACE},
        {"space", GLFW_KEY_SPACE}};
    if (const auto it = named.find(name); it != named.end()) return it->second;
    if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z') return GLFW_KEY_A + (name[0] - 'a');
    if (name.size() == 1 && name[0] >= '0' && name[0] <= '9') return GLFW_KEY_0 + (name[0] - '0');
    if (name.size() >= 2 && name[0] == 'f') return GLFW_KEY_F1 + std::stoi(name.substr(1)) - 1;  // f1-f12, checked by the parser
    return GLFW_KEY_UNKNOWN;
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App cli{"kage-view: the node viewer for kage graphs, with the paper's shadow controls"};
    std::string graphPath, scriptPath, screenshotPath, savePath, size = "1600x1000";
    cli.add_option("graph", graphPath, "the graph file (.kage)")->required();
    cli.add_option("--script", scriptPath, "run the actions in this file (see README: kage-view), then exit");
    cli.add_option("--screenshot", screenshotPath, "after the script, write the window to this PNG");
    cli.add_option("--save", savePath, "after the script, save the graph to this file");
    cli.add_option("--size", size, "window size, WIDTHxHEIGHT");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return cli.exit(e) == 0 ? 0 : 2;
    }
    if ((!screenshotPath.empty() || !savePath.empty()) && scriptPath.empty()) {
        std::cerr << "kage-view: --screenshot and --save go with --script\n";
        return 2;
    }
    int width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 320 || height < 240 || width > 16384 || height > 16384) {
        std::cerr << "kage-view: --size " << size << ": WIDTHxHEIGHT, at least 320x240\n";
        return 2;
    }

    std::vector<ScriptAction> script;
    try {
        // Before the graph opens: a plugin's types are then in the add-node list and panels.
        loadPluginsFromEnvironment();
        if (!scriptPath.empty()) script = loadScript(scriptPath);
        if (!std::filesystem::is_regular_file(graphPath)) throw Error(graphPath + ": cannot open graph file: no such file");
    } catch (const Error& e) {
        std::cerr << "kage-view: " << e.what() << "\n";
        return 2;
    }

    glfwSetErrorCallback([](int code, const char* what) { std::cerr << "kage-view: GLFW error " << code << ": " << what << "\n"; });
    if (!glfwInit()) {
        std::cerr << "kage-view: cannot open a window (no display? under a test, run it with xvfb-run)\n";
        return 2;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
    glfwWindowHint(GLFW_RESIZABLE, script.empty() ? GLFW_TRUE : GLFW_FALSE);
    GLFWwindow* window = glfwCreateWindow(width, height, "kage-view", nullptr, nullptr);
    if (!window) {
        std::cerr << "kage-view: cannot create an OpenGL 3 window\n";
        glfwTerminate();
        return 2;
    }
    glfwMakeContextCurrent(window);
#ifdef KAGE_SANITIZE
    pinGlDriver();
#endif
    glfwSwapInterval(script.empty() ? 1 : 0);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is fixed; write nothing into the user's folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 130");

    int code = 0;
    {
        std::unique_ptr<ViewApp> app;
        try {
            app = std::make_unique<ViewApp>(Registry::global(), graphPath);
            const std::string ocio = app->doc().graph().settings.ocioConfig;
            if (!ocio.empty()) {
                const std::filesystem::path p(ocio);
                colour::useConfig(p.is_absolute() ? p.string() : (std::filesystem::path(app->doc().graph().directory()) / p).string());
            }
        } catch (const Error& e) {
            std::cerr << "kage-view: " << e.what() << "\n";
            code = 2;
        }
        if (app) app->setScript(std::move(script));
        bool finished = false;
        std::string shownTitle;
        while (app) {
            glfwPollEvents();
            // The script's keys and text go through the backend's own callbacks, as a real
            // keyboard's would; its close, through the window's close flag.
            for (const ViewApp::ScriptKey& k : app->takeScriptKeys()) {
                if (k.close) glfwSetWindowShouldClose(window, GLFW_TRUE);
                else if (k.ch) ImGui_ImplGlfw_CharCallback(window, k.ch);
                else ImGui_ImplGlfw_KeyCallback(window, glfwKey(k.key), 0, k.down ? GLFW_PRESS : GLFW_RELEASE, 0);
            }
            if (glfwWindowShouldClose(window)) {
                if (app->requestClose()) break;
                glfwSetWindowShouldClose(window, GLFW_FALSE);
            }
            if (app->quitConfirmed()) break;
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            if (app->scripted()) {
                io.MousePos = {-FLT_MAX, -FLT_MAX};
                app->feedScriptInput(io);
            }
            ImGui::NewFrame();
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(window, &fw, &fh);
            app->draw(io.DisplaySize.x, io.DisplaySize.y);
            ImGui::Render();
            glViewport(0, 0, fw, fh);
            glClearColor(0.06f, 0.06f, 0.07f, 1);
            glClear(GL_COLOR_BUFFER_BIT);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            try {
                if (const std::string shot = app->takeScreenshotRequest(); !shot.empty()) writeScreenshot(window, shot);
                if (finished) {
                    if (!screenshotPath.empty()) writeScreenshot(window, screenshotPath);
                    if (!savePath.empty()) app->doc().saveAs(savePath);
                    break;
                }
            } catch (const Error& e) {
                std::cerr << "kage-view: " << e.what() << "\n";
                code = 1;
                break;
            }
            glfwSwapBuffers(window);
            if (const std::string t = app->title(); t != shownTitle) {
                glfwSetWindowTitle(window, t.c_str());
                shownTitle = t;
            }
            if (app->scripted()) {
                try {
                    finished = app->advanceScript();
                } catch (const Error& e) {
                    std::cerr << "kage-view: " << e.what() << "\n";
                    code = std::string(e.what()).find("the render failed") != std::string::npos ? 1 : 2;
                    break;
                }
            }
        }
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return code;
}
