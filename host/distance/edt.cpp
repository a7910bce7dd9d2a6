// DistanceVolume: the separable exact EDT of kernels/distance/edt.cl, one pass per axis (y, then
// x, then z). The voxel mode needs three passes over the volume (six when signed: the mask, then
// its complement); the surface mode seeds the voxels next to the surface, runs the three passes
// twice on the seeds' foot points and finishes with the distance to the seeds' surface discs,
// with two scratch buffers (the nearest seed per voxel, and each seed's plane).
#include <algorithm>
#include <cmath>
#include <utility>

#include "host/core/cl.hpp"
#include "volart/distance.hpp"

namespace volart {
namespace {

// Radius of each seed's surface disc as a fraction of the voxel's diagonal projected on the disc:
// smaller leaves dents between seeds, larger cuts corners of curved surfaces (tuned on spheres of
// radius 5 to 12 voxels, isotropic and anisotropic; docs/distance.md).
constexpr float kDiscRadius = 0.35f;
// Rounds of the three nearest-foot passes (a third changes the error by under 0.01 voxel).
constexpr int kFeatureRounds = 2;
// Within this many of the largest voxel edges from the surface, the last pass also tries the
// neighbours' seeds (beyond, they change the result by under 0.02 voxel and cost 4x the time).
constexpr float kNearVoxels = 4.0f;

// World length of one voxel step along each grid axis. The transform is separable per axis only
// when the axes stay orthogonal in the world.
glm::vec3 WorldSpacing(const Volume& volume) {
    const glm::mat4 m = volume.IndexToWorld();
    const glm::vec3 a[3] = {glm::vec3(m[0]), glm::vec3(m[1]), glm::vec3(m[2])};
    glm::vec3 h;
    for (int i = 0; i < 3; ++i) h[i] = glm::length(a[i]);
    for (int i = 0; i < 3; ++i) {
        for (int j = i + 1; j < 3; ++j) {
            if (std::abs(glm::dot(a[i], a[j])) > 1e-4f * h[i] * h[j]) {
                throw Unsupported("distance volumes need orthogonal grid axes in the world (axes " +
                                  std::to_string(i) + " and " + std::to_string(j) +
                                  " are not orthogonal)");
            }
        }
    }
    return h;
}

// Private scratch of a line is sized at build time: the next power of two, so few variants build.
int LineCap(int n) {
    int cap = 8;
    while (cap < n) cap *= 2;
    return cap;
}

struct Grid {
    cl_int4 size;
    glm::ivec3 n;
    glm::vec3 h;
};

// Bits of a voxel index along an axis of n voxels.
int IndexBits(int n) {
    int bits = 0;
    while ((1ll << bits) < n) ++bits;
    return bits;
}

// Surface-mode features pack a voxel's coordinates into 32 bits (kernels/distance/edt.cl), all
// ones meaning none: at most 31 bits in all keeps that pattern free.
cl_int2 FeatureBits(const Grid& g) {
    const cl_int2 bits{{IndexBits(g.n.x), IndexBits(g.n.y)}};
    const int total = bits.s[0] + bits.s[1] + IndexBits(g.n.z);
    if (total > 31) {
        throw Unsupported("surface distance volumes need grids whose index bits total at most 31 "
                          "(" + std::to_string(total) + " for " + std::to_string(g.n.x) + " x " +
                          std::to_string(g.n.y) + " x " + std::to_string(g.n.z) +
                          "); use the voxel mode");
    }
    return bits;
}

// The lines of one pass (see the top of kernels/distance/edt.cl): `tile` lines side by side per
// work-item along the tile axis, the work-items' second index along the other axis.
struct Lines {
    int n, tile_extent, n_other;
    cl_ulong line_stride, tile_stride, other_stride;
    float h;
    int tile;
};

// Lines per work-item on a CPU: 16, fewer when a private tile of `bytes_per_element` per element
// would pass 32 KiB.
int CpuTile(int n, int bytes_per_element) {
    int tile = 16;
    while (tile > 1 && std::size_t(LineCap(n)) * tile * bytes_per_element > 32 * 1024) tile /= 2;
    return tile;
}

// Lines along y (the first pass) or z, tiled along x: on a CPU a work-item runs its lines one
// after the other, so it takes 16 adjacent columns (one cache line per element); on a GPU
// neighbouring work-items take neighbouring columns, which coalesces.
Lines TiledLines(const Context& ctx, const Grid& g, int axis, int bytes_per_element) {
    const cl_ulong sxy = cl_ulong(g.n.x) * cl_ulong(g.n.y);
    Lines l{g.n[axis], g.n.x, axis == 2 ? g.n.y : g.n.z, axis == 2 ? sxy : cl_ulong(g.n.x), 1,
            axis == 2 ? cl_ulong(g.n.x) : sxy, g.h[axis], 1};
    if (ctx.device().type == "cpu") l.tile = CpuTile(l.n, bytes_per_element);
    return l;
}

// Lines along x: contiguous; on a CPU 16 rows per work-item (which shares its setup), on a GPU
// one.
Lines RowLines(const Context& ctx, const Grid& g, int bytes_per_element) {
    Lines l{g.n.x, g.n.y, g.n.z, 1, cl_ulong(g.n.x), cl_ulong(g.n.x) * cl_ulong(g.n.y), g.h.x, 1};
    if (ctx.device().type == "cpu") l.tile = CpuTile(l.n, bytes_per_element);
    return l;
}

std::string Options(const Lines& l, int final_kind) {
    return "-DTILE=" + std::to_string(l.tile) + " -DLINE_CAP=" + std::to_string(LineCap(l.n)) +
           " -DFINAL=" + std::to_string(final_kind);
}

void Launch(detail::Kernel& k, const Lines& l) {
    const std::size_t groups = (std::size_t(l.tile_extent) + l.tile - 1) / l.tile;
    if (l.tile == 1) {
        k.Launch2D(groups, std::size_t(l.n_other), 64, 1);
    } else {
        k.Launch2D(groups, std::size_t(l.n_other), 1, 4);
    }
}

// Voxel mode, the first pass (along y): from the mask X >= iso, or its complement, into f.
void Scan(Context& ctx, const Grid& g, const Buffer& geo, float iso, int invert, Buffer& f) {
    const Lines l = TiledLines(ctx, g, 1, 0);
    detail::Kernel k(ctx, "distance/edt", "edt_scan", Options(l, 0));
    k.Args(geo, f, iso, cl_int(invert), l.n, l.tile_extent, l.n_other, l.line_stride,
           l.tile_stride, l.other_stride, l.h);
    Launch(k, l);
}

// Voxel mode, one lower-envelope pass over `l`, in place on `f`.
void Envelope(Context& ctx, const Lines& l, Buffer& f, int final_kind, const Buffer* other) {
    detail::Kernel k(ctx, "distance/edt", "edt_envelope", Options(l, final_kind));
    if (other) {
        k.Args(f, *other, l.n, l.tile_extent, l.n_other, l.line_stride, l.tile_stride,
               l.other_stride, l.h);
    } else {
        k.Args(f, l.n, l.tile_extent, l.n_other, l.line_stride, l.tile_stride, l.other_stride,
               l.h);
    }
    Launch(k, l);
}

// Surface mode, one nearest-foot pass along `axis` over `l`, in place on `feature`.
void FeatureEnvelope(Context& ctx, const Grid& g, int axis, const Lines& l, Buffer& feature,
                     const Buffer& plane) {
    detail::Kernel k(ctx, "distance/edt", "edt_feature_envelope", Options(l, 0));
    k.Args(feature, plane, g.size, FeatureBits(g), detail::Float4(g.h), cl_int(axis), l.n,
           l.tile_extent, l.n_other, l.line_stride, l.tile_stride, l.other_stride);
    Launch(k, l);
}

void VoxelMode(Context& ctx, const Grid& g, const Buffer& in, Buffer& out, float iso,
               bool signed_distance) {
    // Final kinds of edt_envelope: 0 squared distance, 1 distance, 2 sqrt(other) - distance.
    auto transform = [&](Buffer& f, int invert, int final_kind, const Buffer* other) {
        Scan(ctx, g, in, iso, invert, f);
        Envelope(ctx, RowLines(ctx, g, 4), f, 0, nullptr);
        Envelope(ctx, TiledLines(ctx, g, 2, 4), f, final_kind, other);
    };
    if (!signed_distance) {
        transform(out, 0, 1, nullptr);
        return;
    }
    // Outside voxels' squared distance to the inside (0 inside), then inside voxels' distance to
    // the outside (0 outside): exactly one of the two is 0 at every voxel, so their difference
    // of square roots is the signed distance.
    Buffer outside = ctx.Scratch(out.bytes());
    transform(outside, 0, 0, nullptr);
    transform(out, 1, 2, &outside);
}

void SurfaceMode(Context& ctx, const Grid& g, const Buffer& in, Buffer& out, float iso,
                 bool signed_distance, std::size_t voxels) {
    Buffer feature = ctx.Scratch(voxels * sizeof(cl_uint));
    Buffer plane = ctx.Scratch(voxels * 4 * sizeof(cl_half));
    const cl_float4 spacing = detail::Float4(g.h);
    const float near = kNearVoxels * std::max({g.h.x, g.h.y, g.h.z});
    const int lanes = ctx.filter_lanes();
    detail::Kernel(ctx, "distance/edt", "edt_seed_surface", "-DLANES=" + std::to_string(lanes))
        .Args(in, feature, plane, g.size, FeatureBits(g), iso, spacing)
        .LaunchRows(g.n, lanes);
    // The second round starts from every voxel's nearest foot of the first: whole lines of
    // candidates, measured exactly along each line, correct the first round's winners.
    for (int round = 0; round < kFeatureRounds; ++round) {
        FeatureEnvelope(ctx, g, 1, TiledLines(ctx, g, 1, 4), feature, plane);
        FeatureEnvelope(ctx, g, 0, RowLines(ctx, g, 4), feature, plane);
        FeatureEnvelope(ctx, g, 2, TiledLines(ctx, g, 2, 4), feature, plane);
    }
    detail::Kernel(ctx, "distance/edt", "edt_surface_finish", "-DLANES=" + std::to_string(lanes))
        .Args(in, feature, plane, out, g.size, FeatureBits(g), iso, spacing, kDiscRadius,
              cl_int(signed_distance ? 1 : 0), near * near)
        .LaunchRows(g.n, lanes);
}

}  // namespace

DistanceMode ParseDistanceMode(const std::string& name) {
    if (name == "voxel") return DistanceMode::kVoxel;
    if (name == "surface") return DistanceMode::kSurface;
    throw InvalidArgument("unknown distance mode '" + name + "' (use 'voxel' or 'surface')");
}

const char* DistanceModeName(DistanceMode mode) {
    return mode == DistanceMode::kVoxel ? "voxel" : "surface";
}

void DistanceVolume(Volume& volume, const DistanceOptions& options, const std::string& input,
                    const std::string& output) {
    if (std::isnan(options.iso)) {
        throw InvalidArgument("distance volume: iso is NaN (set DistanceOptions::iso)");
    }
    if (!std::isfinite(options.iso)) {
        throw InvalidArgument("distance volume: iso must be finite, got " +
                              std::to_string(options.iso));
    }
    if (options.mode != DistanceMode::kVoxel && options.mode != DistanceMode::kSurface) {
        throw InvalidArgument("distance volume: unknown mode " +
                              std::to_string(static_cast<int>(options.mode)));
    }
    if (output.empty()) throw InvalidArgument("distance volume: the output channel needs a name");
    const Buffer* in = &std::as_const(volume).channel(input);  // throws naming the channels
    const std::size_t voxels = volume.voxel_count();
    Grid g;
    g.n = volume.geometry().size;
    g.size = detail::Int4(g.n);
    g.h = WorldSpacing(volume);
    if (options.mode == DistanceMode::kSurface) FeatureBits(g);  // before any device work

    Context& ctx = volume.context();
    Buffer input_copy;
    if (input == output) {
        input_copy = ctx.Clone(*in);
        in = &input_copy;
    }
    if (!volume.HasChannel(output)) volume.AddChannel(output);
    Buffer& out = volume.channel(output);
    if (options.mode == DistanceMode::kVoxel) {
        VoxelMode(ctx, g, *in, out, options.iso, options.signed_distance);
    } else {
        SurfaceMode(ctx, g, *in, out, options.iso, options.signed_distance, voxels);
    }
}

}  // namespace volart
