#include "core/image.h"

#include "core/error.h"
#include "core/file_util.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

namespace homotex {

namespace {
// libpng prints its own "libpng error: ..." lines to stderr before OpenImageIO reports the same
// error; silence fd 2 while a file is decoded so the user sees homotex's one line only.
class QuietStderr {
public:
    QuietStderr()
    {
        std::fflush(stderr);
        saved_ = ::dup(2);
        const int null = ::open("/dev/null", O_WRONLY);
        if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
        if (null >= 0) ::close(null);
    }
    ~QuietStderr()
    {
        std::fflush(stderr);
        if (saved_ >= 0) ::dup2(saved_, 2), ::close(saved_);
    }
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    int saved_ = -1;
};
}  // namespace

Image read_image(const std::string& path, PixelDepth* stored_depth)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    QuietStderr quiet;
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path, "cannot read image: " + one_line(OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw InputError(path, "image has no pixels");
    if (spec.depth > 1) throw InputError(path, "is a volume image; a pattern must be 2-D");
    Image img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = std::min(spec.nchannels, 4);   // extra channels (depth, masks) are not colour
    img.pixels.resize(std::size_t(img.width) * img.height * img.channels);
    if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw InputError(path, "cannot read image data: " + one_line(in->geterror()));
    in->close();
    if (stored_depth) {
        const OIIO::TypeDesc f = spec.format;
        *stored_depth = f.is_floating_point() ? PixelDepth::f32 : f.size() <= 1 ? PixelDepth::u8 : PixelDepth::u16;
    }
    return img;
}

void write_image(const std::string& path, const Image& img, PixelDepth depth, int png_level)
{
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0) throw InputError(path, "refusing to write an empty image");
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);   // format from the real name, not the temp one
        if (!out) throw InputError(path, "cannot write this image format: " + one_line(OIIO::geterror()));
        OIIO::TypeDesc t = depth == PixelDepth::u8 ? OIIO::TypeDesc::UINT8 : depth == PixelDepth::u16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
        OIIO::ImageSpec spec(img.width, img.height, img.channels, t);
        if (png_level >= 0) {
            spec.attribute("png:compressionLevel", png_level);
            // One filter (Sub, libpng's PNG_FILTER_SUB) instead of libpng's adaptive choice among
            // all five per row: on the head's 4096x4000 page 1.21 s against 1.60, and 1% smaller.
            spec.attribute("png:filter", 0x10);
        }
        if (!out->open(tmp, spec)) throw InputError(path, "cannot write image: " + one_line(out->geterror()));
        if (!out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data()))
            throw InputError(path, "cannot write image data: " + one_line(out->geterror()));
        if (!out->close()) throw InputError(path, "cannot finish image: " + one_line(out->geterror()));
    });
}

}  // namespace homotex
