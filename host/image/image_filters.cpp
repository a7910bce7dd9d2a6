// The image filters of include/volart/image_passes.hpp (Blur, Posterize, Composite): each checks its
// parameters and buffers, then runs its kernel (kernels/image/<name>.cl) in place.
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

}  // namespace

void ApplyBlur(ImageBuffers& image, const Blur& b) {
    Require(std::isfinite(b.sigma) && b.sigma >= 0.3f && b.sigma <= 32.0f,
            "blur: sigma must be 0.3 to 32 pixels");
    RequireBuffer(image, b.buffer, "blur");
    const int radius = int(std::ceil(3.0f * b.sigma));
    std::vector<float> weights;
    double total = 0.0;
    for (int k = -radius; k <= radius; ++k) total += std::exp(-double(k * k) / (2.0 * b.sigma * b.sigma));
    for (int k = -radius; k <= radius; ++k)
        weights.push_back(float(std::exp(-double(k * k) / (2.0 * b.sigma * b.sigma)) / total));
    Context& ctx = image.context();
    const Buffer w = ctx.Upload(weights.data(), weights.size() * sizeof(float));
    Buffer& data = image.Add(b.buffer);
    const Buffer temp = ctx.Allocate(data.bytes());
    const int channels = BufferChannels(b.buffer);
    for (int axis = 0; axis < 2; ++axis) {
        const std::string options = " -DAXIS=" + std::to_string(axis) + " -DRADIUS=" +
                                    std::to_string(radius) + " -DCHANNELS=" +
                                    std::to_string(channels);
        detail::Kernel(ctx, "image/blur", "blur_pass", options)
            .Args(axis == 0 ? data : temp, cl_int(image.width()), cl_int(image.height()), w,
                  axis == 0 ? temp : data)
            .Launch2D(std::size_t(image.width() * channels), std::size_t(image.height()), 64, 1);
    }
}

void ApplyPosterize(ImageBuffers& image, const Posterize& p) {
    Require(p.levels >= 2 && p.levels <= 256, "posterize: levels must be 2 to 256");
    RequireBuffer(image, p.buffer, "posterize");
    const int count = image.width() * image.height() * BufferChannels(p.buffer);
    detail::Kernel(image.context(), "image/posterize", "posterize",
                   " -DCHANNELS=" + std::to_string(BufferChannels(p.buffer)))
        .Args(image.Add(p.buffer), cl_int(count), cl_int(ToneChannels(p.buffer)),
              cl_int(p.levels))
        .Launch1D(std::size_t(count), 64);
}

void ApplyComposite(ImageBuffers& image, const Composite& c) {
    Require(std::isfinite(c.amount) && c.amount >= 0.0f && c.amount <= 1.0f,
            "composite: amount must be in [0, 1]");
    RequireBuffer(image, c.source, "composite");
    RequireBuffer(image, c.target, "composite");
    const int source_channels = BufferChannels(c.source);
    Require(c.source != c.target, "composite: source and target are the same buffer");
    Require(source_channels == 1 || (c.source == BufferKind::kColor && ToneChannels(c.target) == 3),
            std::string("composite: the source '") + BufferName(c.source) +
                "' has " + std::to_string(source_channels) +
                " channels: it needs 1, or to be the colour going into a 3-channel target");
    const int pixels = image.width() * image.height();
    detail::Kernel(image.context(), "image/composite", "composite")
        .Args(image.Add(c.target), cl_int(BufferChannels(c.target)), cl_int(ToneChannels(c.target)),
              image.Get(c.source), cl_int(source_channels), cl_int(pixels),
              cl_int(c.mode == Composite::Mode::kMultiply ? 0 : 1), c.amount)
        .Launch1D(std::size_t(pixels), 64);
}

}  // namespace volart
