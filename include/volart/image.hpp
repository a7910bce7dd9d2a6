// Image buffers (paper 2.2, 2.3, 5): the 2D float buffers the ray caster writes and image-space
// passes read, kept on the device until written or downloaded. Every buffer is one entry of the
// registry in host/render/image_buffers.cpp (name, EXR channels, what the ray caster writes).
//
// Buffers and their channels (all float, row 0 at the top of the image):
//   color    R, G, B (composited over the background) and A (coverage)
//   depth    Z: world distance from the ray's origin (the eye; the image plane for orthographic
//            views and rays along a curved plane's normal) to the first hit, or to where the
//            accumulated opacity crossed the depth threshold; +infinity where nothing was hit
//   normal   N.X, N.Y, N.Z: unit world-space normal there (after the normal filters), facing the
//            viewer; 0 where nothing was hit
//   shade    diffuse light intensity there (ambient + sum of lights' Lambert terms)
//   mask     1 where the ray hit (depth is finite), else 0
//   samples  volume samples taken along the march (the ray's cost; not requested by default)
//   id       the object at the depth point: 1 for a volume, 1 + the leaf's index for a CVG term
//            rendered deferred (the leaf whose fields the term took there); 0 where nothing was hit
//   curvature K1, K2, T1.X, T1.Y, T1.Z: the principal curvatures at the depth point (K1 >= K2, 1 /
//            world units, positive where the surface bends away from the viewer: a sphere of
//            radius r seen from outside gives K1 = K2 = 1/r) and the unit world direction of K1,
//            from the cubic B-spline Hessian of the normal channel (Kindlmann et al. 2003); 0
//            where nothing was hit (not rendered by default)
// Written by NPR shading (npr.hpp), with it only:
//   ink      ink: the strokes' coverage alone, 0 (paper) .. 1
//   tone     the diffuse intensity the strokes answered to, in [0, 1]; 0 where none were seeded
//   stroke   stroke.X, stroke.Y: the first stroke layer's unit direction on the image (x right, y
//            down); 0 where nothing was hit
// Written by the image pass depth_curvature (image_passes.hpp):
//   curv     curv_h, curv_v: the curvature of the depth buffer along the image's rows and columns
//            (1 / world units, positive where the surface bends away from the viewer)
// Written by the image pass sobel:
//   edge     edge: the Sobel gradient's length of a buffer
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "volart/context.hpp"

namespace volart {

enum class BufferKind {
    kColor,
    kDepth,
    kNormal,
    kShade,
    kMask,
    kSamples,
    kId,
    kCurvature,
    kInk,
    kTone,
    kStroke,
    kDepthCurvature,
    kEdge
};

// "color", "depth", "normal", "shade", "mask", "samples", "id", "curvature", "ink", "tone",
// "stroke", "curv", "edge".
const char* BufferName(BufferKind kind);
// What writes a buffer: the ray caster's march, NPR shading (npr.hpp) or an image pass
// (image_passes.hpp); and that in words ("NPR shading (set render.npr)", ...).
enum class BufferSource { kMarch, kNpr, kImagePass };
BufferSource SourceOf(BufferKind kind);
const char* WrittenBy(BufferKind kind);
inline bool MarchWrites(BufferKind kind) { return SourceOf(kind) == BufferSource::kMarch; }
// Channels per pixel of a buffer (4, 1, 3, 1, 1, 1, 1, 5, 1, 1, 2, 2, 1).
int BufferChannels(BufferKind kind);
// The EXR channel names of a buffer ("R" "G" "B" "A", "Z", ...).
const std::vector<std::string>& BufferChannelNames(BufferKind kind);
// Parses a buffer name; throws InvalidArgument listing the valid names.
BufferKind ParseBufferKind(const std::string& name);

// The view the buffers were rendered from, for passes that measure in world units (the image-space
// curvatures of depth): a pixel's world width at distance 1 from the eye (perspective) or
// everywhere (orthographic), and the camera's unit axes (x right, y up the image). Render sets it;
// WriteExr stores it and ReadExr reads it back.
struct ImageView {
    bool perspective = true;
    float pixel = 0.0f;  // 0: unknown
    glm::vec3 right{1.0f, 0.0f, 0.0f}, up{0.0f, 1.0f, 0.0f};
};

class ImageBuffers {
  public:
    ImageBuffers(Context& context, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    Context& context() const { return *context_; }
    const ImageView& view() const { return view_; }
    void set_view(const ImageView& view) { view_ = view; }

    bool Has(BufferKind kind) const { return buffers_.count(kind) != 0; }
    // Allocates buffer `kind` (uninitialised) if it is not there yet.
    Buffer& Add(BufferKind kind);
    void Remove(BufferKind kind);
    const Buffer& Get(BufferKind kind) const;
    std::vector<BufferKind> Kinds() const;

    // Downloads one buffer: width * height * BufferChannels(kind) floats, interleaved.
    std::vector<float> Download(BufferKind kind) const;

    // The strokes NPR shading drew (npr.hpp), 0 for a render without it: downloads one counter.
    std::uint32_t StrokeCount() const;
    // Internal: NPR shading's device counter of strokes (one cl_uint).
    void SetStrokeCount(Buffer counter) { stroke_count_ = std::move(counter); }

  private:
    Context* context_;
    int width_;
    int height_;
    std::map<BufferKind, Buffer> buffers_;
    Buffer stroke_count_;
    ImageView view_;
};

// Writes the colour buffer, or a one-channel buffer as grey, as an 8-bit RGB PNG (values clamped
// to [0, 1], NaN as 0).
void WritePng(const std::filesystem::path& path, const ImageBuffers& buffers,
              BufferKind kind = BufferKind::kColor);
// Writes every buffer present as named float channels of one EXR:
// R G B A Z N.X N.Y N.Z shade mask samples id K1 K2 T1.X T1.Y T1.Z ink tone stroke.X stroke.Y
// curv_h curv_v, and the view (ImageView).
void WriteExr(const std::filesystem::path& path, const ImageBuffers& buffers);
// Both write to a temporary name and rename; they throw IoError naming the file on failure.

// Reads an EXR that WriteExr wrote (or any whose channels carry the names above) back onto the
// device: every buffer whose channels are all there (colour's A may be missing: opaque), and the
// view. Other channels are left out.
// Throws IoError naming the file when it cannot be read, and InvalidArgument when it holds part of
// a buffer's channels (naming those missing), no buffer at all, NaN (naming the channel and the
// first pixel), or a data window other than its display window.
ImageBuffers ReadExr(Context& context, const std::filesystem::path& path);

}  // namespace volart
