#include "core/image.h"

#include "core/error.h"
#include "core/file_util.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>

namespace homotex {

namespace {
std::string one_line(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}
}  // namespace

Image read_image(const std::string& path, PixelDepth* stored_depth)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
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

void write_image(const std::string& path, const Image& img, PixelDepth depth)
{
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0) throw InputError(path, "refusing to write an empty image");
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);   // format from the real name, not the temp one
        if (!out) throw InputError(path, "cannot write this image format: " + one_line(OIIO::geterror()));
        OIIO::TypeDesc t = depth == PixelDepth::u8 ? OIIO::TypeDesc::UINT8 : depth == PixelDepth::u16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
        OIIO::ImageSpec spec(img.width, img.height, img.channels, t);
        if (!out->open(tmp, spec)) throw InputError(path, "cannot write image: " + one_line(out->geterror()));
        if (!out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data()))
            throw InputError(path, "cannot write image data: " + one_line(out->geterror()));
        if (!out->close()) throw InputError(path, "cannot finish image: " + one_line(out->geterror()));
    });
}

}  // namespace homotex
