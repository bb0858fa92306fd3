#include "core/jpeg.h"

#include "core/error.h"

#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <new>
#include <string>

namespace homotex {

namespace {
struct TjFree {
    void operator()(void* h) const { tjDestroy(h); }
};
using Handle = std::unique_ptr<void, TjFree>;
}   // namespace

Image decode_jpeg(const unsigned char* bytes, std::size_t size, const std::string& source, std::size_t max_pixels)
{
    Handle tj(tjInitDecompress());
    if (!tj) throw std::bad_alloc();
    auto fail = [&]() { return InputError(source, std::string("cannot read image: JPEG: ") + one_line(tjGetErrorStr2(tj.get()))); };
    if (size > 0xffffffffUL) throw InputError(source, "cannot read image: JPEG of more than 4 GB");
    int width = 0, height = 0, subsampling = 0, colourspace = 0;
    if (tjDecompressHeader3(tj.get(), bytes, static_cast<unsigned long>(size), &width, &height, &subsampling, &colourspace) != 0) throw fail();
    if (width <= 0 || height <= 0) throw InputError(source, "image has no pixels");
    if (colourspace == TJCS_CMYK || colourspace == TJCS_YCCK) throw InputError(source, "cannot read image: a CMYK JPEG; save it as RGB");
    const bool grey = colourspace == TJCS_GRAY;
    const int channels = grey ? 1 : 3;
    check_image_size(source, std::size_t(width), std::size_t(height), channels, 1, max_pixels);
    std::vector<unsigned char> raw(std::size_t(width) * std::size_t(height) * std::size_t(channels));
    if (tjDecompress2(tj.get(), bytes, static_cast<unsigned long>(size), raw.data(), width, 0, height, grey ? TJPF_GRAY : TJPF_RGB, 0) != 0) {
        // A warning (e.g. extraneous bytes between markers) leaves a whole image; an error does
        // not, nor does the data's early end, which libjpeg warns of and fills in grey.
        if (tjGetErrorCode(tj.get()) != TJERR_WARNING) throw fail();
        if (std::string(tjGetErrorStr2(tj.get())).find("Premature end") != std::string::npos)
            throw InputError(source, "cannot read image: JPEG: truncated (" + one_line(tjGetErrorStr2(tj.get())) + ")");
    }
    Image img;
    img.width = width;
    img.height = height;
    img.channels = channels;
    img.pixels.resize(raw.size());
    std::transform(raw.begin(), raw.end(), img.pixels.begin(), [](unsigned char v) { return float(v) * (1.f / 255.f); });
    return img;
}

std::vector<unsigned char> encode_jpeg(const Image& img, int quality)
{
    HOMOTEX_CHECK(img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4 && quality >= 1 && quality <= 100, "encode_jpeg: image / quality");
    const int out_channels = img.channels <= 2 ? 1 : 3;
    std::vector<unsigned char> raw(std::size_t(img.width) * std::size_t(img.height) * std::size_t(out_channels));
    for (std::size_t i = 0; i < std::size_t(img.width) * std::size_t(img.height); ++i)
        for (int c = 0; c < out_channels; ++c)
            raw[i * std::size_t(out_channels) + std::size_t(c)] = static_cast<unsigned char>(
                std::lround(std::clamp(img.pixels[i * std::size_t(img.channels) + std::size_t(c)], 0.f, 1.f) * 255.f));
    Handle tj(tjInitCompress());
    if (!tj) throw std::bad_alloc();
    unsigned char* out = nullptr;
    unsigned long out_size = 0;
    const int rc = tjCompress2(tj.get(), raw.data(), img.width, 0, img.height, out_channels == 1 ? TJPF_GRAY : TJPF_RGB, &out, &out_size,
                               out_channels == 1 ? TJSAMP_GRAY : TJSAMP_420, quality, 0);
    std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(out, [](unsigned char* p) { tjFree(p); });
    HOMOTEX_CHECK(rc == 0, std::string("encode_jpeg: ") + tjGetErrorStr2(tj.get()));
    return {out, out + out_size};
}

}   // namespace homotex
