// Image buffers on the device, and writing them as PNG (colour) or one multi-channel EXR through
// OpenImageIO, always to a temporary name first.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/type_ptr.hpp>

#include "host/io/atomic_file.hpp"
#include "host/io/file_util.hpp"
#include "host/render/buffer_registry.hpp"
#include "volart/error.hpp"
#include "volart/image.hpp"

namespace volart {
namespace detail {

std::span<const BufferInfo> BufferRegistry() {
    static constexpr const char* kNpr = "NPR shading (set render.npr)";
    static const std::vector<BufferInfo> kRegistry = {
        {BufferKind::kColor,
         "color",
         {"R", "G", "B", "A"},
         {"r->color.x + (1.0f - r->color.w) * P->background.x",
          "r->color.y + (1.0f - r->color.w) * P->background.y",
          "r->color.z + (1.0f - r->color.w) * P->background.z", "r->color.w"}},
        {BufferKind::kDepth, "depth", {"Z"}, {"r->depth"}},
        {BufferKind::kNormal,
         "normal",
         {"N.X", "N.Y", "N.Z"},
         {"r->normal.x", "r->normal.y", "r->normal.z"}},
        {BufferKind::kShade, "shade", {"shade"}, {"r->shade"}},
        {BufferKind::kMask, "mask", {"mask"}, {"isinf(r->depth) ? 0.0f : 1.0f"}},
        {BufferKind::kSamples, "samples", {"samples"}, {"r->samples"}},
        {BufferKind::kId, "id", {"id"}, {"r->id"}},
        {BufferKind::kCurvature,
         "curvature",
         {"K1", "K2", "T1.X", "T1.Y", "T1.Z"},
         {"r->k1", "r->k2", "r->t1.x", "r->t1.y", "r->t1.z"}},
        // not the march's: NPR shading's (host/render/npr.cpp) and an image pass's
        {BufferKind::kInk, "ink", {"ink"}, {}, BufferSource::kNpr, kNpr},
        {BufferKind::kTone, "tone", {"tone"}, {}, BufferSource::kNpr, kNpr},
        {BufferKind::kStroke, "stroke", {"stroke.X", "stroke.Y"}, {}, BufferSource::kNpr, kNpr},
        {BufferKind::kDepthCurvature,
         "curv",
         {"curv_h", "curv_v"},
         {},
         BufferSource::kImagePass,
         "the image pass depth_curvature"},
        {BufferKind::kEdge, "edge", {"edge"}, {}, BufferSource::kImagePass, "the image pass sobel"},
    };
    return kRegistry;
}

const BufferInfo& BufferInfoOf(BufferKind kind) {
    for (const BufferInfo& b : BufferRegistry())
        if (b.kind == kind) return b;
    throw Error("image buffer kind " + std::to_string(int(kind)) + " is not in the registry");
}

}  // namespace detail

namespace {

void WriteImage(const std::filesystem::path& path, const OIIO::ImageSpec& spec,
                OIIO::TypeDesc pixel_type, const void* pixels) {
    WriteFileAtomically(path, [&](const std::filesystem::path& temp) {
        auto out = OIIO::ImageOutput::create(temp.string());
        if (!out) {
            throw IoError(path.string() + ": cannot write this image format (" + OIIO::geterror() +
                          ")");
        }
        if (!out->open(temp.string(), spec)) {
            // OpenImageIO says only that it could not open the file: ask the system why.
            std::string reason = out->geterror();
            if (std::FILE* probe = std::fopen(temp.string().c_str(), "wb"))
                std::fclose(probe);  // (removed with the other temporaries)
            else
                reason = io_detail::ErrnoText();
            throw IoError(path.string() + ": cannot create the file: " + reason);
        }
        if (!out->write_image(pixel_type, pixels) || !out->close())
            throw IoError(path.string() + ": writing the image failed: " + out->geterror());
    });
}

}  // namespace

const char* BufferName(BufferKind kind) { return detail::BufferInfoOf(kind).name; }

BufferSource SourceOf(BufferKind kind) { return detail::BufferInfoOf(kind).source; }

const char* WrittenBy(BufferKind kind) { return detail::BufferInfoOf(kind).written_by; }

const std::vector<std::string>& BufferChannelNames(BufferKind kind) {
    return detail::BufferInfoOf(kind).exr_channels;
}

int BufferChannels(BufferKind kind) { return int(BufferChannelNames(kind).size()); }

BufferKind ParseBufferKind(const std::string& name) {
    std::string names;
    for (const auto& b : detail::BufferRegistry()) {
        if (name == b.name) return b.kind;
        names += (names.empty() ? "" : ", ") + std::string(b.name);
    }
    throw InvalidArgument("unknown image buffer '" + name + "' (expected one of: " + names + ")");
}

ImageBuffers::ImageBuffers(Context& context, int width, int height)
    : context_(&context), width_(width), height_(height) {
    if (width < 1 || height < 1 || width > 65536 || height > 65536) {
        throw InvalidArgument("image size must be 1 to 65536 pixels per side, got " +
                              std::to_string(width) + " x " + std::to_string(height));
    }
}

Buffer& ImageBuffers::Add(BufferKind kind) {
    auto it = buffers_.find(kind);
    if (it != buffers_.end()) return it->second;
    const std::size_t bytes =
        std::size_t(width_) * std::size_t(height_) * BufferChannels(kind) * sizeof(float);
    return buffers_.emplace(kind, context_->Allocate(bytes)).first->second;
}

void ImageBuffers::Remove(BufferKind kind) { buffers_.erase(kind); }

std::uint32_t ImageBuffers::StrokeCount() const {
    if (stroke_count_.empty()) return 0;
    std::uint32_t n = 0;
    context_->Download(stroke_count_, &n, sizeof n);
    return n;
}

const Buffer& ImageBuffers::Get(BufferKind kind) const {
    auto it = buffers_.find(kind);
    if (it == buffers_.end()) {
        throw InvalidArgument(std::string("image buffer '") + BufferName(kind) +
                              "' was not rendered (add it to the render settings' buffers)");
    }
    return it->second;
}

std::vector<BufferKind> ImageBuffers::Kinds() const {
    std::vector<BufferKind> kinds;
    for (const auto& b : detail::BufferRegistry())
        if (Has(b.kind)) kinds.push_back(b.kind);
    return kinds;
}

std::vector<float> ImageBuffers::Download(BufferKind kind) const {
    const Buffer& b = Get(kind);
    std::vector<float> out(b.bytes() / sizeof(float));
    context_->Download(b, out.data(), b.bytes());
    return out;
}

void WritePng(const std::filesystem::path& path, const ImageBuffers& buffers, BufferKind kind) {
    const int channels = BufferChannels(kind);
    if (kind != BufferKind::kColor && channels != 1)
        throw InvalidArgument(std::string("a PNG shows the colour or a one-channel buffer, not '") +
                              BufferName(kind) + "'");
    const std::vector<float> values = buffers.Download(kind);
    const std::size_t pixels = std::size_t(buffers.width()) * buffers.height();
    std::vector<unsigned char> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) {
            const float v =
                values[i * std::size_t(channels) + (channels == 1 ? 0 : std::size_t(c))];
            rgb[i * 3 + c] =
                (unsigned char)std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255);
        }
    }
    OIIO::ImageSpec spec(buffers.width(), buffers.height(), 3, OIIO::TypeDesc::UINT8);
    WriteImage(path, spec, OIIO::TypeDesc::UINT8, rgb.data());
}

void WriteExr(const std::filesystem::path& path, const ImageBuffers& buffers) {
    std::vector<std::string> names;
    std::vector<std::vector<float>> planes;
    std::vector<int> widths;
    for (BufferKind k : buffers.Kinds()) {
        for (const auto& n : BufferChannelNames(k)) names.push_back(n);
        planes.push_back(buffers.Download(k));
        widths.push_back(BufferChannels(k));
    }
    const std::size_t pixels = std::size_t(buffers.width()) * buffers.height();
    const std::size_t channels = names.size();
    std::vector<float> interleaved(pixels * channels);
    for (std::size_t i = 0; i < pixels; ++i) {
        std::size_t c = 0;
        for (std::size_t b = 0; b < planes.size(); ++b)
            for (int k = 0; k < widths[b]; ++k)
                interleaved[i * channels + c++] = planes[b][i * widths[b] + k];
    }
    OIIO::ImageSpec spec(buffers.width(), buffers.height(), int(channels), OIIO::TypeDesc::FLOAT);
    spec.channelnames = names;
    spec.alpha_channel = buffers.Has(BufferKind::kColor) ? 3 : -1;
    auto z = std::find(names.begin(), names.end(), "Z");
    spec.z_channel = z == names.end() ? -1 : int(z - names.begin());
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the time of writing (capDate) unless given one: left empty, the same
    // render gives the same bytes.
    spec.attribute("DateTime", "");
    const ImageView& view = buffers.view();
    spec.attribute("volart:perspective", view.perspective ? 1 : 0);
    spec.attribute("volart:pixel", view.pixel);
    spec.attribute("volart:right", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), &view.right.x);
    spec.attribute("volart:up", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 3), &view.up.x);
    WriteImage(path, spec, OIIO::TypeDesc::FLOAT, interleaved.data());
}

ImageBuffers ReadExr(Context& context, const std::filesystem::path& path) {
    const std::string file = path.string();
    auto in = OIIO::ImageInput::open(file);
    if (!in) throw IoError(file + ": cannot read it as an image (" + OIIO::geterror() + ")");
    const OIIO::ImageSpec spec = in->spec();
    if (spec.deep)
        throw InvalidArgument(file + ": a deep image; want the flat EXR of volart render");
    if (spec.x != spec.full_x || spec.y != spec.full_y || spec.width != spec.full_width ||
        spec.height != spec.full_height || spec.depth != 1)
        throw InvalidArgument(file + ": its data window (" + std::to_string(spec.width) + " x " +
                              std::to_string(spec.height) + " at " + std::to_string(spec.x) + ", " +
                              std::to_string(spec.y) + ") is not its display window (" +
                              std::to_string(spec.full_width) + " x " +
                              std::to_string(spec.full_height) + "): buffers must cover the image");
    const int w = spec.width, h = spec.height, n = spec.nchannels;
    std::vector<float> pixels(std::size_t(w) * std::size_t(h) * std::size_t(n));
    if (!in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, pixels.data()))
        throw IoError(file + ": reading its pixels failed: " + in->geterror());
    in->close();
    ImageBuffers image(context, w, h);
    for (const detail::BufferInfo& b : detail::BufferRegistry()) {
        std::vector<int> at;
        std::string missing;
        for (const std::string& name : b.exr_channels) {
            at.push_back(spec.channelindex(name));  // -1 where missing
            if (at.back() < 0) missing += (missing.empty() ? "" : ", ") + name;
        }
        const std::size_t k = b.exr_channels.size();
        if (std::count(at.begin(), at.end(), -1) == std::ptrdiff_t(k)) continue;  // not there
        // Colour without alpha (an RGB image from elsewhere) is opaque.
        const bool opaque = b.kind == BufferKind::kColor && missing == "A";
        if (!missing.empty() && !opaque)
            throw InvalidArgument(file + ": has part of the '" + b.name + "' buffer: no channel " +
                                  missing);
        std::vector<float> values(std::size_t(w) * std::size_t(h) * k);
        for (std::size_t i = 0; i < std::size_t(w) * std::size_t(h); ++i)
            for (std::size_t c = 0; c < k; ++c) {
                const float v = at[c] < 0 ? 1.0f : pixels[i * std::size_t(n) + std::size_t(at[c])];
                if (std::isnan(v))
                    throw InvalidArgument(file + ": channel " + b.exr_channels[c] +
                                          " is NaN at pixel (" +
                                          std::to_string(i % std::size_t(w)) + ", " +
                                          std::to_string(i / std::size_t(w)) + ")");
                values[i * k + c] = v;
            }
        context.Write(image.Add(b.kind), values.data(), values.size() * sizeof(float));
    }
    if (image.Kinds().empty())
        throw InvalidArgument(file +
                              ": holds none of volart's buffers (channels R G B A, Z, N.X "
                              "N.Y N.Z, shade, ...)");
    ImageView view;
    view.perspective = spec.get_int_attribute("volart:perspective", 1) != 0;
    view.pixel = spec.get_float_attribute("volart:pixel", 0.0f);
    const auto vec3 = [&](const char* name, glm::vec3& v) {
        // Written as float[3]; OpenEXR gives it back as a vector (v3f).
        const OIIO::ParamValue* p = spec.find_attribute(name);
        if (p && p->type().basetype == OIIO::TypeDesc::FLOAT && p->type().basevalues() == 3)
            v = glm::make_vec3(static_cast<const float*>(p->data()));
    };
    vec3("volart:right", view.right);
    vec3("volart:up", view.up);
    image.set_view(view);
    return image;
}

}  // namespace volart
