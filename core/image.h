#pragma once
// Public (SDK), installed as <kage/core/image.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// The image every node passes on.
//
// Conventions, once for the whole engine:
// - Pixels are scene-linear, premultiplied (associated alpha) float RGBA. Colour conversion happens
//   only at the edges (Read, Write, the viewer), with OpenColorIO.
// - The *frame* (format) is the layer's W x H grid, origin top-left, rows downward, as the shadow
//   model counts pixels. The *data window* is the region that can be non-zero; it may be smaller
//   than the frame (a character covering a fifth of it) or reach beyond it (overscan for a blur).
//   Pixels outside the data window are zero, and only the data window is stored, so work follows it.
#include "core/box.h"

#include "core/pixel_memory.h"

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace kage {

// Pixel storage comes from core/pixel_memory.h (large blocks are pooled and reused, see there).
// Construction without a value leaves a float uninitialised, so a kernel that writes every pixel
// does not pay for zeroing first (Image::uninitialized).
template <class T>
struct PixelAllocator {
    using value_type = T;
    PixelAllocator() = default;
    template <class U>
    PixelAllocator(const PixelAllocator<U>&) noexcept
    {
    }
    T* allocate(size_t n)
    {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(pixel_memory::allocate(n * sizeof(T)));
    }
    void deallocate(T* p, size_t n) noexcept { pixel_memory::deallocate(p, n * sizeof(T)); }
    template <class U>
    void construct(U* p) noexcept
    {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... A>
    void construct(U* p, A&&... a)
    {
        ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
    template <class U>
    bool operator==(const PixelAllocator<U>&) const noexcept
    {
        return true;
    }
};

// A float buffer from the same storage, for a kernel's large intermediates.
using PixelVector = std::vector<float, PixelAllocator<float>>;
// And bytes (pixels in a file's own type, on their way to or from a codec).
using ByteVector = std::vector<unsigned char, PixelAllocator<unsigned char>>;
// And any per-pixel intermediate (distances, indices, flags). Its elements are left unset by
// resize and by the size constructor, as PixelVector's: give a value where zeros are wanted.
template <class T>
using PooledVector = std::vector<T, PixelAllocator<T>>;

class Image {
public:
    static constexpr int channels = 4;

    Image() = default;
    // Zero-filled image with the given frame and data window.
    Image(Box2i frame, Box2i dataWindow);
    // The same with its pixels left unset, for a kernel that writes every one of them.
    static Image uninitialized(Box2i frame, Box2i dataWindow);

    const Box2i& frame() const { return frame_; }
    const Box2i& dataWindow() const { return window_; }
    int frameWidth() const { return frame_.width(); }
    int frameHeight() const { return frame_.height(); }

    // Row y of the data window: 4 floats per pixel, starting at dataWindow().x0.
    float* row(int y) { return pixels_.data() + size_t(y - window_.y0) * rowFloats(); }
    const float* row(int y) const { return pixels_.data() + size_t(y - window_.y0) * rowFloats(); }
    float* pixel(int x, int y) { return row(y) + size_t(x - window_.x0) * channels; }
    const float* pixel(int x, int y) const { return row(y) + size_t(x - window_.x0) * channels; }

    // Channel c at (x, y), 0 outside the data window.
    float at(int x, int y, int c) const { return window_.contains(x, y) ? pixel(x, y)[c] : 0.0f; }

    size_t rowFloats() const { return size_t(window_.width()) * channels; }
    size_t bytes() const { return pixels_.size() * sizeof(float) + sizeof(*this); }
    float* data() { return pixels_.data(); }
    const float* data() const { return pixels_.data(); }

    // Columns [x0, x1) of row y, 4 floats a pixel, into `out`: zero outside the data window.
    void copyRow(int y, int x0, int x1, float* out) const;
    // A copy restricted (or zero-extended) to `window`.
    Image windowed(Box2i window) const;
    // The smallest box holding every pixel with a non-zero channel.
    Box2i nonZeroBounds() const;

private:
    Box2i frame_;
    Box2i window_;
    PixelVector pixels_;
};

using ImagePtr = std::shared_ptr<const Image>;

// The image `factor` times smaller (a proxy): each output pixel is the mean of the factor x factor
// input pixels it covers, premultiplied values averaged as coverage is. The frame becomes
// ceil(W / factor) x ceil(H / factor); the data window shrinks to the proxy pixels it touches.
Image downsample(const Image& in, int factor);

} // namespace kage
