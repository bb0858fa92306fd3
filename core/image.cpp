#include "core/image.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/image_oiio.h"
#include "core/jpeg.h"
#include "core/memory.h"
#include "core/module.h"
#include "core/png.h"

#include <cstring>
#include <filesystem>
#include <fstream>

namespace homotex {

namespace {
enum class Kind { png, jpeg, other };

Kind kind_of(const unsigned char* b, std::size_t n)
{
    static constexpr unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n >= 8 && std::memcmp(b, png, 8) == 0) return Kind::png;
    if (n >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return Kind::jpeg;
    return Kind::other;
}

const OiioModule& oiio_module(const std::string& path)
{
    return module_table<OiioModule>(path, "libhomotex_oiio.so", "homotex_oiio_api", oiio_module_abi, "this image format needs OpenImageIO");
}

std::vector<unsigned char> read_bytes(const std::string& path)
{
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) throw InputError(path, "cannot open");
    const std::streamoff n = f.tellg();
    if (n < 0) throw InputError(path, "cannot read");
    std::vector<unsigned char> bytes(static_cast<std::size_t>(n));
    f.seekg(0);
    if (!f.read(reinterpret_cast<char*>(bytes.data()), n)) throw InputError(path, "cannot read");
    return bytes;
}

Kind kind_of_file(const std::string& path)
{
    unsigned char head[8] = {};
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path, "cannot open");
    f.read(reinterpret_cast<char*>(head), sizeof head);
    return kind_of(head, std::size_t(f.gcount()));
}

// A PNG or JPEG in memory (kind as kind_of tells), as read_image and decode_image read it.
Image decode(const unsigned char* bytes, std::size_t size, Kind kind, const std::string& source, PixelDepth* stored_depth, std::size_t max_pixels)
{
    switch (kind) {
    case Kind::png: return decode_png(bytes, size, source, stored_depth, max_pixels);
    case Kind::jpeg:
        if (stored_depth) *stored_depth = PixelDepth::u8;
        return decode_jpeg(bytes, size, source, max_pixels);
    default: throw InputError(source, "cannot read image: neither PNG nor JPEG");
    }
}
}   // namespace

Image oiio_read_image(const std::string& path, PixelDepth* stored_depth)
{
    const OiioModule& m = oiio_module(path);
    Image img;
    PixelDepth depth = PixelDepth::u8;
    std::string error;
    QuietStderr quiet;   // (libtiff, libwebp ... print their own lines before OpenImageIO reports them)
    const ImageAdmit admit = [&](std::size_t width, std::size_t height, int channels, int stored_bytes) {
        check_image_size(path, width, height, channels, stored_bytes, max_image_pixels);
    };
    if (!m.read(path.c_str(), &admit, &img, &depth, &error)) throw InputError(path, error);
    if (stored_depth) *stored_depth = depth;
    return img;
}

void oiio_write_image(const std::string& path, const Image& img, PixelDepth depth)
{
    const OiioModule& m = oiio_module(path);
    write_atomically(path, [&](const std::string& tmp) {
        std::string error;
        QuietStderr quiet;
        if (!m.write(path.c_str(), tmp.c_str(), &img, depth, &error)) throw InputError(path, error);
    });
}

Image read_image(const std::string& path, PixelDepth* stored_depth)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a folder, not an image");
    const Kind kind = kind_of_file(path);
    if (kind == Kind::other) return oiio_read_image(path, stored_depth);
    const std::vector<unsigned char> bytes = read_bytes(path);
    return decode(bytes.data(), bytes.size(), kind, path, stored_depth, max_image_pixels);
}

Image decode_image(const unsigned char* bytes, std::size_t size, const std::string& source, std::size_t max_pixels)
{
    return decode(bytes, size, kind_of(bytes, size), source, nullptr, max_pixels);
}

void check_image_size(const std::string& source, std::size_t width, std::size_t height, int channels, int stored_bytes, std::size_t max_pixels)
{
    if (width * height > max_pixels)
        throw InputError(source,
                         "image of " + std::to_string(width) + " x " + std::to_string(height) + " pixels, more than the " + std::to_string(max_pixels) +
                             " homotex reads");
    check_memory(source, std::uint64_t(width) * height * std::uint64_t(channels) * std::uint64_t(stored_bytes + 4), "the image's pixels");
}

void write_image(const std::string& path, const Image& img, PixelDepth depth, int png_level)
{
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0) throw InputError(path, "refusing to write an empty image");
    const bool png = ends_with_ci(path, ".png");
    const bool jpeg = ends_with_ci(path, ".jpg") || ends_with_ci(path, ".jpeg");
    if (!png && !jpeg) return oiio_write_image(path, img, depth);
    const std::vector<unsigned char> bytes = png ? encode_png(img, png_level >= 0 ? png_level : 6, 64, depth == PixelDepth::u8 ? 8 : 16) : encode_jpeg(img);
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        if (!f.flush()) throw InputError(path, "cannot write");
    });
}

}   // namespace homotex
