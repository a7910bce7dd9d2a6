// The image passes (include/volart/image_passes.hpp) written from their documented definitions on
// host arrays: the reference tests/image compares the kernels against. The pixel tests compare in
// float, as the definitions are thresholds on the buffers' floats.
#pragma once

#include <cmath>
#include <vector>

#include "volart/image_passes.hpp"

namespace volart::ref {

// Outline over colour (rgba per pixel) from depth, normal (xyz per pixel) and id.
inline void ApplyOutline(int w, int h, const std::vector<float>& depth,
                         const std::vector<float>& normal, const std::vector<float>& id,
                         const Outline& o, std::vector<float>& color) {
    const std::vector<float> before = color;
    const float cos_crease = o.crease_angle >= 180.0f
                                 ? -2.0f
                                 : float(std::cos(double(o.crease_angle) * M_PI / 180.0));
    const int r = o.width;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t p = std::size_t(y) * w + x;
            const float z = depth[p];
            if (!std::isfinite(z)) continue;
            bool line = false;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    if ((dx == 0 && dy == 0) || dx * dx + dy * dy > r * r) continue;
                    const int qx = x + dx, qy = y + dy;
                    if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                    const std::size_t q = std::size_t(qy) * w + qx;
                    const float zq = depth[q];
                    if (!std::isfinite(zq) || zq - z > o.depth_jump * z) {
                        line = true;
                    } else if (zq >= z) {
                        float d = 0.0f;
                        for (int c = 0; c < 3; ++c) d += normal[p * 3 + c] * normal[q * 3 + c];
                        line = line || d < cos_crease || (o.ids && id[q] != id[p]);
                    }
                }
            if (!line) continue;
            for (int c = 0; c < 3; ++c)
                color[p * 4 + c] = before[p * 4 + c] + (o.color[c] - before[p * 4 + c]) * o.darkness;
            color[p * 4 + 3] = before[p * 4 + 3] + (1.0f - before[p * 4 + 3]) * o.darkness;
        }
}

}  // namespace volart::ref
