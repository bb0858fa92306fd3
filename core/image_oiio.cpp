// The OpenImageIO module (core/image_oiio.h): built as libhomotex_oiio.so, loaded on demand.
#include "core/image_oiio.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>

namespace {

std::string first_line(const std::string& s) { return s.substr(0, s.find_first_of("\r\n")); }

bool read(const char* path, const homotex::ImageAdmit* admit, homotex::Image* img, homotex::PixelDepth* stored_depth, std::string* error)
{
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);   // colour as stored, not premultiplied
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return *error = "cannot read image: " + first_line(OIIO::geterror()), false;
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) return *error = "image has no pixels", false;
    if (spec.depth > 1) return *error = "is a volume image; a pattern must be 2-D", false;
    (*admit)(std::size_t(spec.width), std::size_t(spec.height), spec.nchannels, int(spec.format.size()));   // throws to refuse
    img->width = spec.width;
    img->height = spec.height;
    img->channels = std::min(spec.nchannels, 4);   // extra channels (depth, masks) are not colour
    img->pixels.resize(std::size_t(img->width) * std::size_t(img->height) * std::size_t(img->channels));
    if (!in->read_image(0, 0, 0, img->channels, OIIO::TypeDesc::FLOAT, img->pixels.data()))
        return *error = "cannot read image: " + first_line(in->geterror()), false;
    in->close();
    const OIIO::TypeDesc f = spec.format;
    *stored_depth = f.is_floating_point() ? homotex::PixelDepth::f32 : f.size() <= 1 ? homotex::PixelDepth::u8 : homotex::PixelDepth::u16;
    return true;
}

bool write(const char* format_name, const char* file, const homotex::Image* img, homotex::PixelDepth depth, std::string* error)
{
    auto out = OIIO::ImageOutput::create(format_name);
    if (!out) return *error = "cannot write this image format: " + first_line(OIIO::geterror()), false;
    const OIIO::TypeDesc t = depth == homotex::PixelDepth::u8 ? OIIO::TypeDesc::UINT8
        : depth == homotex::PixelDepth::u16                   ? OIIO::TypeDesc::UINT16
                                                              : OIIO::TypeDesc::FLOAT;
    OIIO::ImageSpec spec(img->width, img->height, img->channels, t);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!out->open(file, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, img->pixels.data()) || !out->close())
        return *error = "cannot write image: " + first_line(out->geterror()), false;
    return true;
}

const homotex::OiioModule module{homotex::oiio_module_abi, read, write};

}   // namespace

extern "C" __attribute__((visibility("default"))) const homotex::OiioModule* homotex_oiio_api() { return &module; }
