// libFuzzer target: the Read path on malformed image files. The first byte picks the file's
// extension (.png, .tif, .exr, .jpg) and the proxy factor (1 to 4), the rest is its content,
// written to a temporary file and read with kage::readImage as Read does. A file may be refused with a kage::Error; nothing may
// crash, leak, hang or allocate far more than the file could hold.
#include "core/error.h"
#include "core/image_io.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size < 1) return 0;
    static const std::string dir = [] {
        const std::string d = std::filesystem::temp_directory_path() / ("kage_fuzz_read_" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    static const char* const extensions[] = {".png", ".tif", ".exr", ".jpg"};
    const std::string path = dir + "/in" + extensions[data[0] % 4];
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        kage::ReadRequest request;
        request.proxy = 1 + data[0] / 4 % 4;
        const kage::Image img = kage::readImage(path, request);
        if (img.frameWidth() <= 0 || img.frameHeight() <= 0) {
            std::fprintf(stderr, "readImage returned an image of zero size\n");
            std::abort();
        }
    } catch (const kage::Error&) {
    }
    return 0;
}
