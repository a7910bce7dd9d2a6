// Image buffers (paper 2.2, 2.3, 5): the 2D float buffers the ray caster writes and image-space
// passes read, kept on the device until written or downloaded.
//
// Buffers and their channels (all float, row 0 at the top of the image):
//   color  4  R, G, B (composited over the background) and A (coverage)
//   depth  1  Z: world distance from the eye (the image plane for orthographic views) along the ray
//             to the first hit, or to where accumulated opacity crossed the depth threshold;
//             +infinity where nothing was hit
//   normal 3  N.X, N.Y, N.Z: unit world-space normal there, facing the viewer; 0 where nothing was
//   hit shade  1  diffuse light intensity there (ambient + sum of lights' Lambert terms) mask   1
//   1 where the ray hit (depth is finite), else 0 samples 1 volume samples taken along the march
//   (the ray's cost; not requested by default)
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "volart/context.hpp"

namespace volart {

enum class BufferKind { kColor, kDepth, kNormal, kShade, kMask, kSamples };

// "color", "depth", "normal", "shade", "mask", "samples".
const char* BufferName(BufferKind kind);
// Channels per pixel of a buffer (4, 1, 3, 1, 1, 1).
int BufferChannels(BufferKind kind);
// Parses a buffer name; throws InvalidArgument listing the valid names.
BufferKind ParseBufferKind(const std::string& name);

class ImageBuffers {
  public:
    ImageBuffers(Context& context, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    Context& context() const { return *context_; }

    bool Has(BufferKind kind) const { return buffers_.count(kind) != 0; }
    // Allocates buffer `kind` (uninitialised) if it is not there yet.
    Buffer& Add(BufferKind kind);
    const Buffer& Get(BufferKind kind) const;
    std::vector<BufferKind> Kinds() const;

    // Downloads one buffer: width * height * BufferChannels(kind) floats, interleaved.
    std::vector<float> Download(BufferKind kind) const;

  private:
    Context* context_;
    int width_;
    int height_;
    std::map<BufferKind, Buffer> buffers_;
};

// Writes the colour buffer as an 8-bit RGB PNG (values clamped to [0, 1]).
void WritePng(const std::filesystem::path& path, const ImageBuffers& buffers);
// Writes every buffer present as named float channels of one EXR:
// R G B A Z N.X N.Y N.Z shade mask samples.
void WriteExr(const std::filesystem::path& path, const ImageBuffers& buffers);
// Both write to a temporary name and rename; they throw IoError naming the file on failure.

}  // namespace volart
