// f_repaint (include/volart/image_passes.hpp, Repaint) in plain C++ from its documented
// definition: the candidates, their priorities (the blue-noise mask, an input the host makes), the
// streamlines or dots they draw and the ink on paper. In float, step for step as the definition
// reads, because a streamline is a sequence of pixel decisions: the test compares a fixed
// direction (exact positions) tightly and curved fields statistically.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "host/image/blue_noise.hpp"
#include "tests/reference/random_ref.hpp"
#include "volart/image_passes.hpp"

namespace volart::ref {

struct RepaintInputs {
    int width, height;
    const std::vector<float>&depth, &shade;
    const std::vector<float>* curvature = nullptr;  // K1 K2 T1.X T1.Y T1.Z per pixel
    ImageView view;
};

struct RepaintImage {
    std::vector<float> color, ink;  // color RGBA
};

inline RepaintImage Repaint(const RepaintInputs& in, const volart::Repaint& r) {
    const int W = in.width, H = in.height;
    auto shows = [&](int x, int y, float z0) {
        if (x < 0 || y < 0 || x >= W || y >= H) return false;
        const float z = in.depth[std::size_t(y) * W + x];
        return !std::isinf(z) && std::fabs(z - z0) <= r.max_jump * z0;
    };
    const float c = std::cos(glm::radians(r.angle)), s = std::sin(glm::radians(r.angle));
    auto field = [&](int x, int y) {
        const std::size_t i = std::size_t(y) * W + x;
        glm::vec2 d(1.0f, 0.0f);
        if (r.direction == volart::Repaint::Direction::kCurvature) {
            const glm::vec3 t((*in.curvature)[i * 5 + 2], (*in.curvature)[i * 5 + 3],
                              (*in.curvature)[i * 5 + 4]);
            d = {glm::dot(t, in.view.right), -glm::dot(t, in.view.up)};
        } else if (r.direction == volart::Repaint::Direction::kDepthIsolines) {
            const float z = in.depth[i];
            auto at = [&](int qx, int qy) {
                return shows(qx, qy, z) ? in.depth[std::size_t(qy) * W + qx] : z;
            };
            d = {-(at(x, y + 1) - at(x, y - 1)), at(x + 1, y) - at(x - 1, y)};
        }
        const float len = glm::length(d);
        if (!(len > 1e-12f)) return glm::vec2(0.0f);
        d /= len;
        return glm::vec2(c * d.x - s * d.y, s * d.x + c * d.y);
    };
    std::vector<std::uint32_t> sum(std::size_t(W) * H, 0u);
    // A segment's pixels: within half the width, projecting onto [0, 1) of it (a dot: a == b).
    auto segment = [&](glm::vec2 a, glm::vec2 b) {
        const float half_w = 0.5f * r.width;
        const glm::vec2 ab = b - a;
        const float len2 = glm::dot(ab, ab);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const glm::vec2 q = glm::vec2(float(x) + 0.5f, float(y) + 0.5f) - a;
                float dist;
                if (len2 > 0.0f) {
                    const float t = glm::dot(q, ab) / len2;
                    if (t < 0.0f || t >= 1.0f) continue;
                    dist = glm::length(q - t * ab);
                } else {
                    dist = glm::length(q);
                }
                const float cover = std::clamp(half_w + 0.5f - dist, 0.0f, 1.0f);
                if (!(cover > 0.0f)) continue;
                const float amount = std::fmin(r.darkness * cover, 0.98f);
                sum[std::size_t(y) * W + x] +=
                    std::uint32_t(-std::log(1.0f - amount) * 1024.0f + 0.5f);
            }
    };
    const int cells_x = int(std::ceil(float(W) / r.spacing));
    const int cells_y = int(std::ceil(float(H) / r.spacing));
    const std::vector<float>& mask = detail::BlueNoiseRanks();
    const glm::ivec2 offset = detail::BlueNoiseOffset(r.seed);
    const int M = detail::kBlueNoiseSize;
    for (int cy = 0; cy < cells_y; ++cy)
        for (int cx = 0; cx < cells_x; ++cx) {
            const std::uint32_t cell = std::uint32_t(cy * cells_x + cx);
            const glm::vec2 at = (glm::vec2(float(cx), float(cy)) +
                                  glm::vec2(Random3(cell, 1u, r.seed), Random3(cell, 2u, r.seed))) *
                                 r.spacing;
            const int px = int(at.x), py = int(at.y);
            if (px >= W || py >= H) continue;
            const float z0 = in.depth[std::size_t(py) * W + px];
            if (std::isinf(z0)) continue;
            const float tone = std::clamp(in.shade[std::size_t(py) * W + px], 0.0f, 1.0f);
            const float priority = mask[std::size_t((cy + offset.y) % M * M + (cx + offset.x) % M)];
            if (priority >= r.density * std::pow(1.0f - tone, r.gamma)) continue;
            if (r.style == volart::Repaint::Style::kStipple) {
                segment(at, at);
                continue;
            }
            const glm::vec2 start = field(px, py);
            if (!(glm::dot(start, start) > 0.0f)) continue;
            const int steps = int(0.5f * r.length + 0.5f);
            for (int way = 0; way < 2; ++way) {
                glm::vec2 p = at, d = way ? -start : start;
                for (int k = 0; k < steps; ++k) {
                    const glm::vec2 next = p + d;
                    const int nx = int(std::floor(next.x)), ny = int(std::floor(next.y));
                    if (!shows(nx, ny, z0)) break;
                    segment(p, next);
                    p = next;
                    const glm::vec2 f = field(nx, ny);
                    if (!(glm::dot(f, f) > 0.0f)) break;
                    d = glm::dot(f, d) < 0.0f ? -f : f;
                }
            }
        }
    RepaintImage out;
    out.color.resize(std::size_t(W) * H * 4);
    out.ink.resize(std::size_t(W) * H);
    for (std::size_t i = 0; i < sum.size(); ++i) {
        const float ink = 1.0f - std::exp(-float(sum[i]) * (1.0f / 1024.0f));
        const glm::vec3 rgb = r.paper + (r.ink - r.paper) * ink;
        out.color[i * 4 + 0] = rgb.x;
        out.color[i * 4 + 1] = rgb.y;
        out.color[i * 4 + 2] = rgb.z;
        out.color[i * 4 + 3] = 1.0f;
        out.ink[i] = ink;
    }
    return out;
}

}  // namespace volart::ref
