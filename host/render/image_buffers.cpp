// Image buffers on the device, and writing them as PNG (colour) or one multi-channel EXR through
// OpenImageIO, always to a temporary name first.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "host/io/atomic_file.hpp"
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
        {BufferKind::kDepthCurvature, "curv", {"curv_h", "curv_v"}, {}, BufferSource::kImagePass,
         "the image pass depth_curvature"},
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
        if (!out->open(temp.string(), spec) || !out->write_image(pixel_type, pixels) ||
            !out->close()) {
            throw IoError(path.string() + ": writing the image failed: " + out->geterror());
        }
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

void WritePng(const std::filesystem::path& path, const ImageBuffers& buffers) {
    const std::vector<float> rgba = buffers.Download(BufferKind::kColor);
    const std::size_t pixels = std::size_t(buffers.width()) * buffers.height();
    std::vector<unsigned char> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) {
            const float v = rgba[i * 4 + c];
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

}  // namespace volart
