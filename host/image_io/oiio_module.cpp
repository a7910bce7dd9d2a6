// The image module (host/image_io/image_file.hpp): OpenImageIO's writers and readers behind its C
// entry points, built as libvolart_image_io.so and loaded by image_file.cpp on first use.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>  // memcpy
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include "host/image_io/image_file.hpp"
#include "host/io/file_util.hpp"

// The entry points have C linkage for their unmangled names (dlsym) only: both sides are this
// build's, so their C++ types cross the edge as they are (image_file.hpp).
#ifdef __clang__
#pragma clang diagnostic ignored "-Wreturn-type-c-linkage"
#endif

using volart::VoxelType;
using volart::detail::ImageFile;
using volart::detail::SliceInfo;

namespace {

// Why the `value` of an OpenEXR attribute of type `type` does not fill its size in the layout
// OpenEXR 3.1 reads that type by (Header::readFrom calls the type's readValueFrom, which reads its
// own layout whatever the size the file gives: where the two disagree, the next attribute is read
// from inside this value); empty where it does. Types OpenEXR does not know are read by the size.
std::string ExrValueProblem(const std::string& type, const std::string& value) {
    static const std::pair<const char*, std::size_t> kFixed[] = {{"box2i", 16},
                                                                 {"box2f", 16},
                                                                 {"chromaticities", 32},
                                                                 {"compression", 1},
                                                                 {"deepImageState", 1},
                                                                 {"double", 8},
                                                                 {"envmap", 1},
                                                                 {"float", 4},
                                                                 {"int", 4},
                                                                 {"keycode", 28},
                                                                 {"lineOrder", 1},
                                                                 {"m33f", 36},
                                                                 {"m33d", 72},
                                                                 {"m44f", 64},
                                                                 {"m44d", 128},
                                                                 {"rational", 8},
                                                                 {"tiledesc", 9},
                                                                 {"timecode", 8},
                                                                 {"v2i", 8},
                                                                 {"v2f", 8},
                                                                 {"v2d", 16},
                                                                 {"v3i", 12},
                                                                 {"v3f", 12},
                                                                 {"v3d", 24}};
    const std::size_t size = value.size();
    const auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        std::memcpy(&v, value.data() + at, 4);
        return v;
    };
    for (const auto& [name, bytes] : kFixed)
        if (type == name)
            return size == bytes ? std::string()
                                 : "its type has " + std::to_string(bytes) + " bytes";
    if (type == "chlist") {  // channels (a name, then 16 bytes) to an empty name
        std::size_t at = 0;
        for (;;) {
            const std::size_t end = value.find('\0', at);
            if (end == std::string::npos || end - at > 255) return "a channel name runs on";
            if (end == at) return end + 1 == size ? std::string() : "data after its last channel";
            at = end + 1 + 16;
            if (at > size) return "a channel's fields run past it";
        }
    }
    if (type == "preview") {  // width, height, then 4 bytes a pixel
        if (size < 8) return "no width and height";
        const std::uint64_t pixels = std::uint64_t(u32(0)) * u32(4);
        return pixels == (size - 8) / 4 && (size - 8) % 4 == 0
                   ? std::string()
                   : "a preview of " + std::to_string(u32(0)) + " x " + std::to_string(u32(4)) +
                         " pixels does not fill it";
    }
    if (type == "stringvector") {  // strings, each its length then its characters
        for (std::size_t at = 0; at < size;) {
            if (size - at < 4) return "a string's length runs past it";
            const std::uint32_t length = u32(at);
            at += 4;
            if (length > size - at)
                return "a string of " + std::to_string(length) + " bytes runs past it";
            at += length;
        }
        return {};
    }
    if (type == "floatvector")
        return size % 4 == 0 ? std::string() : "not a whole number of floats";
    if (type == "idmanifest") {  // its data's size uncompressed, then zlib's stream
        if (size < 4) return "no uncompressed size";
        return u32(0) <= 1032 * (size - 4) + 1024 ? std::string()
                                                  : "it claims " + std::to_string(u32(0)) +
                                                        " bytes uncompressed, beyond zlib's ratio";
    }
    return {};  // string, bytes and types OpenEXR does not know: read by the size
}

// OpenEXR 3.1 allocates each header attribute at the size the file gives, unchecked: an 822-byte
// file whose "Software" string said 2 GB took 2.4 GB and 7.6 s to refuse (fuzz_image). So an
// OpenEXR file has its headers walked first, after its magic number and `version` (each attribute
// a name, a type name, a size and a value, to an empty name; a multi-part file's headers to an
// empty one), and is refused where an attribute does not fit in the file's `size`, or its value
// not in its size as OpenEXR reads the type (ExrValueProblem).
std::string CheckExrHeaders(std::istream& in, std::int64_t size, std::uint32_t version) {
    const bool multipart = version & 0x1000;
    // A null-terminated name of at most 255 characters (OpenEXR's long names).
    const auto name = [&](std::string& out) {
        out.clear();
        for (char c; in.get(c);) {
            if (c == '\0') return true;
            if (out.size() == 255) return false;
            out += c;
        }
        return false;
    };
    const std::string corrupt = "a corrupt OpenEXR header: ";
    for (;;) {
        std::string attribute, type;
        bool empty = true;
        for (;;) {
            if (!name(attribute))
                return corrupt + "it ends inside an attribute's name, or a name is over 255 bytes";
            if (attribute.empty()) break;
            empty = false;
            const std::string what = "attribute '" + volart::io_detail::Printable(attribute) + "'";
            if (!name(type)) return corrupt + "it ends inside " + what + "'s type name";
            std::int32_t bytes = -1;
            in.read(reinterpret_cast<char*>(&bytes), 4);
            const std::int64_t left = in ? size - std::int64_t(in.tellg()) : 0;
            if (!in || bytes < 0 || bytes > left)
                return corrupt + what + " of type " + volart::io_detail::Printable(type) +
                       " says " + std::to_string(bytes) + " bytes, more than the " +
                       std::to_string(left) + " left of the file's " + std::to_string(size);
            std::string value(std::size_t(bytes), '\0');
            in.read(value.data(), bytes);
            const std::string problem = ExrValueProblem(type, value);
            if (!problem.empty())
                return corrupt + what + " of type " + volart::io_detail::Printable(type) +
                       " says " + std::to_string(bytes) + " bytes, and " + problem;
        }
        if (!multipart || empty) return {};
    }
}

// libpng 1.6 as Debian builds it allocates each chunk at the length the file gives: a 300-byte
// PNG whose tEXt chunk said 2 GB took 2.1 GB and 7.6 s to refuse (fuzz_image). So a PNG has its
// chunks walked first, after its signature (a big-endian length, a type, the data and a CRC each,
// to IEND), and is refused where a chunk does not fit in the file's `size`.
std::string CheckPngChunks(std::istream& in, std::int64_t size) {
    for (;;) {
        unsigned char head[8];
        in.read(reinterpret_cast<char*>(head), 8);
        if (!in) return {};  // a truncated file: libpng says so
        const std::uint32_t length = std::uint32_t(head[0]) << 24 | std::uint32_t(head[1]) << 16 |
                                     std::uint32_t(head[2]) << 8 | head[3];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        const std::int64_t left = size - std::int64_t(in.tellg());
        if (std::int64_t(length) + 4 > left)
            return "a corrupt PNG: chunk '" + volart::io_detail::Printable(type) + "' says " +
                   std::to_string(length) + " bytes, more than the " + std::to_string(left) +
                   " left of the file's " + std::to_string(size);
        if (type == "IEND") return {};
        in.seekg(std::int64_t(length) + 4, std::ios::cur);  // the data and the CRC
    }
}

// The file's lengths checked by its first bytes, whatever its name (OpenImageIO tries every
// reader on a file its extension's refuses): empty for good files and other formats.
std::string CheckHeaders(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};  // OpenImageIO says why
    in.seekg(0, std::ios::end);
    const std::int64_t size = in.tellg();
    in.seekg(0);
    unsigned char start[8] = {};
    in.read(reinterpret_cast<char*>(start), 8);
    if (!in) return {};
    std::uint32_t magic = 0, version = 0;
    std::memcpy(&magic, start, 4);
    std::memcpy(&version, start + 4, 4);
    if (magic == 20000630u) return CheckExrHeaders(in, size, version);
    if (std::memcmp(start, "\x89PNG\r\n\x1a\n", 8) == 0) return CheckPngChunks(in, size);
    return {};
}

// OpenImageIO's reader of the file, after CheckHeaders; null with the reason otherwise.
std::unique_ptr<OIIO::ImageInput> Open(const std::string& path, std::string& reason,
                                       bool& invalid) {
    reason = CheckHeaders(path);
    invalid = !reason.empty();
    if (invalid) return nullptr;
    auto in = OIIO::ImageInput::open(path);
    if (!in) reason = "cannot read it as an image (" + OIIO::geterror() + ")";
    return in;
}

// Reads channels [begin, end) of `subimage` (the one sought) into `out` as `want`. OpenImageIO
// 2.4 reads a type conversion or a subset of the channels through a buffer of at least 256
// scanlines whatever the image's height (ImageInput::read_scanlines): 3.5 GB for a 4-row TIFF of
// 129 32-bit channels 26483 wide, 2.1 GB for one channel of a 1-row EXR 2097408 wide
// (fuzz_image). So every channel is read in the file's own types, which go straight to the buffer
// given, and the channels wanted are taken and converted here.
bool ReadPixels(OIIO::ImageInput& in, int subimage, int begin, int end, OIIO::TypeDesc want,
                std::byte* out) {
    const OIIO::ImageSpec& spec = in.spec();
    const bool uniform = spec.channelformats.empty();
    if (uniform && spec.format == want && begin == 0 && end == spec.nchannels)
        return in.read_image(subimage, 0, 0, spec.nchannels, want, out);
    const std::size_t pixel = spec.pixel_bytes(true);
    // Not zero-filled: every byte is read into.
    const std::unique_ptr<std::byte[]> native(
        new std::byte[pixel * std::size_t(spec.width) * std::size_t(spec.height)]);
    if (!in.read_image(subimage, 0, 0, spec.nchannels, OIIO::TypeDesc::UNKNOWN, native.get()))
        return false;
    const OIIO::stride_t out_pixel = OIIO::stride_t(want.size()) * (end - begin);
    std::size_t offset = spec.pixel_bytes(0, begin, true);  // of channel c in a native pixel
    for (int c = begin; c < end; ++c) {
        const OIIO::TypeDesc from = uniform ? spec.format : spec.channelformats[std::size_t(c)];
        if (!OIIO::convert_image(1, spec.width, spec.height, 1, native.get() + offset, from,
                                 OIIO::stride_t(pixel), OIIO::AutoStride, OIIO::AutoStride,
                                 out + std::size_t(c - begin) * want.size(), want, out_pixel,
                                 OIIO::AutoStride, OIIO::AutoStride))
            return false;
        offset += from.size();
    }
    return true;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) std::string volart_write_image(
    const std::string& path, const ImageFile& image, bool png) try {
    OIIO::ImageSpec spec;
    std::vector<unsigned char> rgb;
    if (png) {
        spec = OIIO::ImageSpec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
        const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
        rgb.resize(pixels * 3);
        for (std::size_t i = 0; i < pixels; ++i)
            for (std::size_t c = 0; c < 3; ++c) {
                const float v =
                    image.pixels[i * std::size_t(image.channels) + (image.channels == 1 ? 0 : c)];
                rgb[i * 3 + c] = (unsigned char)std::lround(
                    std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255);
            }
    } else {
        spec = OIIO::ImageSpec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
        spec.channelnames = image.channel_names;
        spec.alpha_channel = image.alpha_channel;
        spec.z_channel = image.z_channel;
        spec.attribute("compression", "zip");
        // OpenImageIO stamps the time of writing (capDate) unless given one: left empty, the
        // same render gives the same bytes.
        spec.attribute("DateTime", "");
        spec.attribute("volart:perspective", image.perspective);
        spec.attribute("volart:pixel", image.pixel);
        spec.attribute("volart:right", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), image.right);
        spec.attribute("volart:up", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), image.up);
    }
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return "cannot write this image format (" + OIIO::geterror() + ")";
    if (!out->open(path, spec)) {
        // OpenImageIO says only that it could not open the file: ask the system why.
        std::string reason = out->geterror();
        if (std::FILE* probe = std::fopen(path.c_str(), "wb"))
            std::fclose(probe);  // (removed with the other temporaries)
        else
            reason = volart::io_detail::ErrnoText();
        return "cannot create the file: " + reason;
    }
    // OpenImageIO says only that the write failed: the system's reason (a full disk) is the
    // last failed call's errno.
    errno = 0;
    const bool written = png ? out->write_image(OIIO::TypeDesc::UINT8, rgb.data())
                             : out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
    if (!written || !out->close()) {
        const std::string system = errno != 0 ? " (" + volart::io_detail::ErrnoText() + ")" : "";
        return "writing the image failed" + system + ": " + out->geterror();
    }
    return {};
} catch (const std::exception& e) {
    return e.what();
}

extern "C" __attribute__((visibility("default"))) std::string volart_read_image(
    const std::string& path, ImageFile& image, bool& invalid) try {
    invalid = false;
    std::string reason;
    auto in = Open(path, reason, invalid);
    if (!in) return reason;
    const OIIO::ImageSpec spec = in->spec();
    invalid = true;
    if (spec.deep) return "a deep image; want the flat EXR of volart render";
    if (spec.x != spec.full_x || spec.y != spec.full_y || spec.width != spec.full_width ||
        spec.height != spec.full_height || spec.depth != 1)
        return "its data window (" + std::to_string(spec.width) + " x " +
               std::to_string(spec.height) + " at " + std::to_string(spec.x) + ", " +
               std::to_string(spec.y) + ") is not its display window (" +
               std::to_string(spec.full_width) + " x " + std::to_string(spec.full_height) +
               "): buffers must cover the image";
    std::error_code error;
    const std::uint64_t file_bytes = std::filesystem::file_size(path, error);
    const std::uint64_t bytes = std::uint64_t(std::max(spec.width, 0)) *
                                std::uint64_t(std::max(spec.height, 0)) *
                                std::uint64_t(std::max(spec.nchannels, 0)) * sizeof(float);
    if (bytes == 0 || (!error && !volart::detail::PlausibleImageBytes(bytes, file_bytes)))
        return "a corrupt header: it claims " + std::to_string(spec.width) + " x " +
               std::to_string(spec.height) + " pixels of " + std::to_string(spec.nchannels) +
               " channels (" + std::to_string(bytes) + " bytes as floats) in a file of " +
               std::to_string(file_bytes) + " bytes";
    invalid = false;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.pixels.resize(std::size_t(spec.width) * std::size_t(spec.height) *
                        std::size_t(spec.nchannels));
    if (!ReadPixels(*in, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT,
                    reinterpret_cast<std::byte*>(image.pixels.data())))
        return "reading its pixels failed: " + in->geterror();
    in->close();
    image.channel_names = spec.channelnames;
    image.alpha_channel = spec.alpha_channel;
    image.z_channel = spec.z_channel;
    image.perspective = spec.get_int_attribute("volart:perspective", 1);
    image.pixel = spec.get_float_attribute("volart:pixel", 0.0f);
    const auto vec3 = [&](const char* name, float* v) {
        // Written as float[3]; OpenEXR gives it back as a vector (v3f).
        const OIIO::ParamValue* p = spec.find_attribute(name);
        if (p && p->type().basetype == OIIO::TypeDesc::FLOAT && p->type().basevalues() == 3)
            std::memcpy(v, p->data(), 3 * sizeof(float));
    };
    vec3("volart:right", image.right);
    vec3("volart:up", image.up);
    return {};
} catch (const std::exception& e) {
    return e.what();
}

namespace {

// The VoxelType that holds a pixel type exactly (half as float), if there is one.
std::optional<VoxelType> SliceType(OIIO::TypeDesc format) {
    switch (format.basetype) {
        case OIIO::TypeDesc::UINT8:
            return VoxelType::kUInt8;
        case OIIO::TypeDesc::INT8:
            return VoxelType::kInt8;
        case OIIO::TypeDesc::UINT16:
            return VoxelType::kUInt16;
        case OIIO::TypeDesc::INT16:
            return VoxelType::kInt16;
        case OIIO::TypeDesc::UINT32:
            return VoxelType::kUInt32;
        case OIIO::TypeDesc::INT32:
            return VoxelType::kInt32;
        case OIIO::TypeDesc::HALF:
        case OIIO::TypeDesc::FLOAT:
            return VoxelType::kFloat;
        case OIIO::TypeDesc::DOUBLE:
            return VoxelType::kDouble;
        default:
            return std::nullopt;
    }
}

std::string SizeText(int width, int height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) std::string volart_slice_info(
    const std::string& path, SliceInfo& info, bool& invalid) try {
    invalid = false;
    std::string reason;
    auto in = Open(path, reason, invalid);
    if (!in) return reason;
    const OIIO::ImageSpec spec = in->spec();
    invalid = true;
    if (spec.depth != 1) return "a volume image (depth " + std::to_string(spec.depth) + ")";
    const std::optional<VoxelType> type = SliceType(spec.format);
    if (!type)
        return std::string("pixels of type ") + spec.format.c_str() +
               ", which no volume type holds";
    invalid = false;
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.type = *type;
    info.pages = 1;
    while (in->seek_subimage(info.pages, 0)) ++info.pages;
    return {};
} catch (const std::exception& e) {
    return e.what();
}

extern "C" __attribute__((visibility("default"))) std::string volart_read_pages(
    const std::string& path, const SliceInfo& info, int channel, std::byte* pixels,
    bool& invalid) try {
    invalid = false;
    std::string reason;
    auto in = Open(path, reason, invalid);
    if (!in) return reason;
    const std::size_t page_bytes =
        std::size_t(info.width) * std::size_t(info.height) * VoxelTypeSize(info.type);
    for (int page = 0; page < info.pages; ++page) {
        if (!in->seek_subimage(page, 0)) return "cannot go to page " + std::to_string(page);
        const OIIO::ImageSpec& spec = in->spec();
        const std::string which = info.pages > 1 ? "page " + std::to_string(page) + " " : "";
        invalid = true;
        if (spec.width != info.width || spec.height != info.height || spec.depth != 1)
            return which + "is " + SizeText(spec.width, spec.height) + ", the first slice " +
                   SizeText(info.width, info.height) + ": every slice must have one size";
        if (SliceType(spec.format) != info.type)
            return which + "has pixels of type " + spec.format.c_str() +
                   ", the first slice of type " + VoxelTypeName(info.type) +
                   ": every slice must have one type";
        if (channel >= spec.nchannels)
            return which + "has " + std::to_string(spec.nchannels) + " channels, not channel " +
                   std::to_string(channel) + " (counting from 0)";
        invalid = false;
        const OIIO::TypeDesc format =
            info.type == VoxelType::kFloat ? OIIO::TypeDesc(OIIO::TypeDesc::FLOAT) : spec.format;
        if (!ReadPixels(*in, page, channel, channel + 1, format,
                        pixels + std::size_t(page) * page_bytes))
            return which + "reading its pixels failed: " + in->geterror();
    }
    in->close();
    return {};
} catch (const std::exception& e) {
    return e.what();
}
