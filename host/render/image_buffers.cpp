// Image buffers on the device, and writing them as PNG (colour) or one multi-channel EXR through
// the image module (host/image_io/image_file.hpp), always to a temporary name first.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <glm/gtc/type_ptr.hpp>
#include <limits>

#include "host/image_io/image_file.hpp"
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
    // The image passes index a buffer's floats in 32 bits.
    int channels = 1;
    for (const auto& b : detail::BufferRegistry())
        channels = std::max(channels, BufferChannels(b.kind));
    const std::int64_t most = std::numeric_limits<std::int32_t>::max() / channels;
    if (std::int64_t(width) * height > most) {
        throw InvalidArgument("image of " + std::to_string(width) + " x " + std::to_string(height) +
                              " pixels is too large: at most " + std::to_string(most) +
                              " pixels (a buffer of " + std::to_string(channels) +
                              " channels must have fewer than 2^31 floats)");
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
    detail::ImageFile image;
    image.width = buffers.width();
    image.height = buffers.height();
    image.channels = channels;
    image.pixels = buffers.Download(kind);
    detail::WriteImageFile(path, image, true);
}

void WriteExr(const std::filesystem::path& path, const ImageBuffers& buffers) {
    detail::ImageFile image;
    std::vector<std::vector<float>> planes;
    std::vector<int> widths;
    for (BufferKind k : buffers.Kinds()) {
        for (const auto& n : BufferChannelNames(k)) image.channel_names.push_back(n);
        planes.push_back(buffers.Download(k));
        widths.push_back(BufferChannels(k));
    }
    const std::size_t pixels = std::size_t(buffers.width()) * buffers.height();
    const std::size_t channels = image.channel_names.size();
    image.width = buffers.width();
    image.height = buffers.height();
    image.channels = int(channels);
    image.pixels.resize(pixels * channels);
    for (std::size_t i = 0; i < pixels; ++i) {
        std::size_t c = 0;
        for (std::size_t b = 0; b < planes.size(); ++b)
            for (int k = 0; k < widths[b]; ++k)
                image.pixels[i * channels + c++] = planes[b][i * widths[b] + k];
    }
    const auto& names = image.channel_names;
    image.alpha_channel = buffers.Has(BufferKind::kColor) ? 3 : -1;
    const auto z = std::find(names.begin(), names.end(), "Z");
    image.z_channel = z == names.end() ? -1 : int(z - names.begin());
    const ImageView& view = buffers.view();
    image.perspective = view.perspective ? 1 : 0;
    image.pixel = view.pixel;
    std::copy_n(&view.right.x, 3, image.right);
    std::copy_n(&view.up.x, 3, image.up);
    detail::WriteImageFile(path, image, false);
}

ImageBuffers ReadExr(Context& context, const std::filesystem::path& path) {
    const std::string file = path.string();
    const detail::ImageFile in = detail::ReadImageFile(path);
    const int w = in.width, h = in.height, n = in.channels;
    const std::vector<float>& pixels = in.pixels;
    ImageBuffers image(context, w, h);
    for (const detail::BufferInfo& b : detail::BufferRegistry()) {
        std::vector<int> at;
        std::string missing;
        for (const std::string& name : b.exr_channels) {
            const auto found = std::find(in.channel_names.begin(), in.channel_names.end(), name);
            at.push_back(found == in.channel_names.end() ? -1
                                                         : int(found - in.channel_names.begin()));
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
    view.perspective = in.perspective != 0;
    view.pixel = in.pixel;
    view.right = glm::make_vec3(in.right);
    view.up = glm::make_vec3(in.up);
    image.set_view(view);
    return image;
}

}  // namespace volart
