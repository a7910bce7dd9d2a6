// The image filters of include/volart/image_passes.hpp (Blur, Posterize, Composite, Sobel, Unsharp,
// Adjust): each checks its parameters and buffers, then runs its kernel (kernels/image/<name>.cl).
#include <cmath>
#include <vector>

#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/image_passes.hpp"

namespace volart {
namespace {

void Require(bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument(what);
}

void RequireBuffer(const ImageBuffers& image, BufferKind kind, const char* pass) {
    Require(image.Has(kind), std::string(pass) + ": the image has no '" + BufferName(kind) +
                                 "' buffer (render it)");
}

// Colour's alpha is coverage, not a tone: the filters that change tones leave it.
int ToneChannels(BufferKind kind) { return kind == BufferKind::kColor ? 3 : BufferChannels(kind); }

std::string ChannelOptions(BufferKind kind) {
    return " -DCHANNELS=" + std::to_string(BufferChannels(kind)) +
           " -DTONES=" + std::to_string(ToneChannels(kind));
}

void RequireSigma(float sigma, const char* pass) {
    Require(std::isfinite(sigma) && sigma >= 0.3f && sigma <= 32.0f,
            std::string(pass) + ": sigma must be 0.3 to 32 pixels");
}

// The Gaussian blur of `kind` (Blur's definition) into `out`, which may be the buffer itself.
void BlurInto(ImageBuffers& image, BufferKind kind, float sigma, const Buffer& out) {
    const int radius = int(std::ceil(3.0f * sigma));
    std::vector<float> weights;
    double total = 0.0;
    for (int k = -radius; k <= radius; ++k)
        total += std::exp(-double(k * k) / (2.0 * sigma * sigma));
    for (int k = -radius; k <= radius; ++k)
        weights.push_back(float(std::exp(-double(k * k) / (2.0 * sigma * sigma)) / total));
    Context& ctx = image.context();
    const Buffer w = ctx.Upload(weights.data(), weights.size() * sizeof(float));
    const Buffer& data = image.Get(kind);
    const Buffer temp = ctx.Scratch(data.bytes());
    const int channels = BufferChannels(kind);
    const int lanes = ctx.filter_lanes();
    for (int axis = 0; axis < 2; ++axis) {
        const std::string options =
            " -DAXIS=" + std::to_string(axis) + " -DRADIUS=" + std::to_string(radius) +
            " -DCHANNELS=" + std::to_string(channels) + " -DLANES=" + std::to_string(lanes);
        detail::Kernel(ctx, "image/blur", "blur_pass", options)
            .Args(axis == 0 ? data : temp, cl_int(image.width()), cl_int(image.height()), w,
                  axis == 0 ? temp : out)
            .LaunchRows({image.width() * channels, image.height(), 1}, lanes);
    }
}

}  // namespace

void ApplyBlur(ImageBuffers& image, const Blur& b) {
    RequireSigma(b.sigma, "blur");
    RequireBuffer(image, b.buffer, "blur");
    BlurInto(image, b.buffer, b.sigma, image.Get(b.buffer));
}

void ApplySobel(ImageBuffers& image, const Sobel& s) {
    RequireBuffer(image, s.buffer, "sobel");
    Require(s.buffer != BufferKind::kEdge, "sobel: the edge buffer is what it writes");
    Require(BufferChannels(s.buffer) <= 4, std::string("sobel: '") + BufferName(s.buffer) +
                                               "' has " + std::to_string(BufferChannels(s.buffer)) +
                                               " channels; sobel takes buffers of 1 to 4");
    image.Add(BufferKind::kEdge);
    const int lanes = image.context().filter_lanes();
    detail::Kernel(image.context(), "image/sobel", "sobel",
                   ChannelOptions(s.buffer) + " -DLANES=" + std::to_string(lanes))
        .Args(image.Get(s.buffer), cl_int(image.width()), cl_int(image.height()),
              image.Get(BufferKind::kEdge))
        .LaunchRows({image.width(), image.height(), 1}, lanes);
}

void ApplyUnsharp(ImageBuffers& image, const Unsharp& u) {
    RequireSigma(u.sigma, "unsharp");
    Require(std::isfinite(u.amount) && u.amount >= 0.0f && u.amount <= 10.0f,
            "unsharp: amount must be 0 to 10");
    Require(std::isfinite(u.threshold) && u.threshold >= 0.0f,
            "unsharp: threshold must be 0 or more");
    RequireBuffer(image, u.buffer, "unsharp");
    const Buffer blurred = image.context().Scratch(image.Get(u.buffer).bytes());
    BlurInto(image, u.buffer, u.sigma, blurred);
    const int count = image.width() * image.height() * BufferChannels(u.buffer);
    detail::Kernel(image.context(), "image/unsharp", "unsharp", ChannelOptions(u.buffer))
        .Args(image.Get(u.buffer), blurred, cl_int(count), u.amount, u.threshold)
        .Launch1D(std::size_t(count), 64);
}

void ApplyAdjust(ImageBuffers& image, const Adjust& a) {
    auto in = [](float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    Require(in(a.brightness, -1, 1), "adjust: brightness must be -1 to 1");
    Require(in(a.contrast, 0, 10), "adjust: contrast must be 0 to 10");
    Require(in(a.saturation, 0, 10), "adjust: saturation must be 0 to 10");
    Require(in(a.gamma, 0.1f, 10), "adjust: gamma must be 0.1 to 10");
    RequireBuffer(image, a.buffer, "adjust");
    // Colour as pixels (saturation mixes R, G and B; A is left); any other buffer's floats are
    // all tones, adjusted alike: one float a "pixel".
    const bool colour = a.buffer == BufferKind::kColor;
    const int pixels = image.width() * image.height() * (colour ? 1 : BufferChannels(a.buffer));
    const int lanes = image.context().filter_lanes();
    detail::Kernel(image.context(), "image/adjust", "adjust",
                   std::string(colour ? " -DCHANNELS=4" : " -DCHANNELS=1") +
                       " -DLANES=" + std::to_string(lanes))
        .Args(image.Get(a.buffer), cl_int(pixels), a.brightness, a.contrast, a.saturation,
              1.0f / a.gamma)
        .LaunchRows({pixels, 1, 1}, lanes);
}

void ApplyPosterize(ImageBuffers& image, const Posterize& p) {
    Require(p.levels >= 2 && p.levels <= 256, "posterize: levels must be 2 to 256");
    RequireBuffer(image, p.buffer, "posterize");
    const int count = image.width() * image.height() * BufferChannels(p.buffer);
    const int lanes = image.context().filter_lanes();
    detail::Kernel(image.context(), "image/posterize", "posterize",
                   ChannelOptions(p.buffer) + " -DLANES=" + std::to_string(lanes))
        .Args(image.Add(p.buffer), cl_int(count), cl_int(p.levels))
        .LaunchRows({count, 1, 1}, lanes);
}

void ApplyComposite(ImageBuffers& image, const Composite& c) {
    Require(std::isfinite(c.amount) && c.amount >= 0.0f && c.amount <= 1.0f,
            "composite: amount must be in [0, 1]");
    RequireBuffer(image, c.source, "composite");
    RequireBuffer(image, c.target, "composite");
    const int source_channels = BufferChannels(c.source);
    Require(c.source != c.target, "composite: source and target are the same buffer");
    Require(c.mode != Composite::Mode::kOver || source_channels == 1,
            std::string("composite: over lays a one-channel coverage, and '") +
                BufferName(c.source) + "' has " + std::to_string(source_channels) + " channels");
    const auto colour = [](float v) { return std::isfinite(v) && v >= 0.0f && v <= 1.0f; };
    Require(colour(c.color.x) && colour(c.color.y) && colour(c.color.z),
            "composite: color must be a colour in [0, 1]");
    Require(c.mode != Composite::Mode::kOver || ToneChannels(c.target) <= 3,
            std::string("composite: over lays a colour (3 channels), and '") +
                BufferName(c.target) + "' has " + std::to_string(ToneChannels(c.target)));
    Require(source_channels == 1 || (c.source == BufferKind::kColor && ToneChannels(c.target) == 3),
            std::string("composite: the source '") + BufferName(c.source) +
                "' has " + std::to_string(source_channels) +
                " channels: it needs 1, or to be the colour going into a 3-channel target");
    const int pixels = image.width() * image.height();
    const int lanes = image.context().filter_lanes();
    const int mode = c.mode == Composite::Mode::kMultiply ? 0
                     : c.mode == Composite::Mode::kScreen ? 1
                                                          : 2;
    detail::Kernel(image.context(), "image/composite", "composite",
                   " -DCHANNELS=" + std::to_string(BufferChannels(c.target)) +
                       " -DMIXED=" + std::to_string(ToneChannels(c.target)) +
                       " -DSOURCE_CHANNELS=" + std::to_string(source_channels) +
                       " -DMODE=" + std::to_string(mode) + " -DLANES=" + std::to_string(lanes))
        .Args(image.Add(c.target), image.Get(c.source), cl_int(pixels), c.amount,
              detail::Float4(c.color, 0.0f))
        .LaunchRows({pixels, 1, 1}, lanes);
}

}  // namespace volart
