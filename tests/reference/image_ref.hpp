// The image passes (include/volart/image_passes.hpp) written from their documented definitions on
// host arrays: the reference tests/image compares the kernels against. The pixel tests compare in
// float, as the definitions are thresholds on the buffers' floats.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "volart/image_passes.hpp"

namespace volart::ref {

// Outline over colour (rgba per pixel) from depth, normal (xyz per pixel) and id.
inline void ApplyOutline(int w, int h, const std::vector<float>& depth,
                         const std::vector<float>& normal, const std::vector<float>& id,
                         const Outline& o, std::vector<float>& color) {
    const std::vector<float> before = color;
    const float cos_crease =
        o.crease_angle >= 180.0f ? -2.0f : float(std::cos(double(o.crease_angle) * M_PI / 180.0));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t p = std::size_t(y) * w + x;
            const float z = depth[p];
            if (!std::isfinite(z)) continue;
            const float t =
                o.far > o.near ? std::clamp((z - o.near) / (o.far - o.near), 0.0f, 1.0f) : 0.0f;
            const int r = int(std::round(float(o.width) + t * float(o.width_far - o.width)));
            const float darkness = o.darkness + t * (o.darkness_far - o.darkness);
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
                color[p * 4 + c] = before[p * 4 + c] + (o.color[c] - before[p * 4 + c]) * darkness;
            color[p * 4 + 3] = before[p * 4 + 3] + (1.0f - before[p * 4 + 3]) * darkness;
        }
}

// Gaussian blur of an image of `channels` channels, in double, with the documented weights.
inline std::vector<float> Blurred(int w, int h, int channels, const std::vector<float>& in,
                                  float sigma) {
    const int r = int(std::ceil(3.0f * sigma));
    std::vector<double> weight;
    double total = 0.0;
    for (int k = -r; k <= r; ++k) {
        weight.push_back(std::exp(-double(k * k) / (2.0 * double(sigma) * double(sigma))));
        total += weight.back();
    }
    auto at = [&](const std::vector<double>& v, int x, int y, int c) {
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
        return v[(std::size_t(y) * w + x) * channels + c];
    };
    std::vector<double> a(in.begin(), in.end()), b(a.size());
    for (int pass = 0; pass < 2; ++pass) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < channels; ++c) {
                    double sum = 0.0;
                    for (int k = -r; k <= r; ++k)
                        sum += weight[std::size_t(k + r)] / total *
                               (pass == 0 ? at(a, x + k, y, c) : at(a, x, y + k, c));
                    b[(std::size_t(y) * w + x) * channels + c] = sum;
                }
        std::swap(a, b);
    }
    return std::vector<float>(a.begin(), a.end());
}

// Posterised tones: the first `tones` of each pixel's `channels`.
inline void Posterized(std::vector<float>& v, int channels, int tones, int levels) {
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (int(i % std::size_t(channels)) >= tones || std::isnan(v[i])) continue;
        const double t = std::clamp(double(v[i]), 0.0, 1.0);
        const double band = std::min(std::floor(t * levels), double(levels - 1));
        v[i] = float(band / (levels - 1));
    }
}

// Multiply or screen of the first `tones` channels of target with source (one channel, or the
// matching one).
inline void Composited(std::vector<float>& target, int target_channels, int tones,
                       const std::vector<float>& source, int source_channels, Composite::Mode mode,
                       float amount, glm::vec3 color = glm::vec3(0.0f)) {
    const std::size_t pixels = target.size() / std::size_t(target_channels);
    for (std::size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < tones; ++c) {
            float& t = target[p * target_channels + c];
            const double s = source[p * source_channels + (source_channels == 1 ? 0 : c)];
            const double f = mode == Composite::Mode::kMultiply ? t * s
                             : mode == Composite::Mode::kScreen ? 1 - (1 - t) * (1 - s)
                                                                : t + s * (color[c] - t);
            t = float(t + amount * (f - t));
        }
}

// The Sobel gradient's length over the first `tones` channels, weights over 8, edges repeated.
inline std::vector<float> SobelEdges(int w, int h, int channels, int tones,
                                     const std::vector<float>& in) {
    std::vector<float> out(std::size_t(w) * h);
    auto at = [&](int x, int y, int c) {
        return double(
            in[(std::size_t(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)) * channels +
               c]);
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double sum = 0;
            for (int c = 0; c < tones; ++c) {
                const double gx =
                    (at(x + 1, y - 1, c) + 2 * at(x + 1, y, c) + at(x + 1, y + 1, c) -
                     at(x - 1, y - 1, c) - 2 * at(x - 1, y, c) - at(x - 1, y + 1, c)) /
                    8;
                const double gy =
                    (at(x - 1, y + 1, c) + 2 * at(x, y + 1, c) + at(x + 1, y + 1, c) -
                     at(x - 1, y - 1, c) - 2 * at(x, y - 1, c) - at(x + 1, y - 1, c)) /
                    8;
                sum += gx * gx + gy * gy;
            }
            out[std::size_t(y) * w + x] = float(std::sqrt(sum));
        }
    return out;
}

// Unsharp mask of the first `tones` channels against the reference blur.
inline void Unsharpened(int w, int h, int channels, int tones, std::vector<float>& v,
                        const Unsharp& u) {
    const std::vector<float> b = Blurred(w, h, channels, v, u.sigma);
    for (std::size_t i = 0; i < v.size(); ++i) {
        const double d = double(v[i]) - b[i];
        if (int(i % std::size_t(channels)) < tones && std::abs(d) > u.threshold)
            v[i] = float(v[i] + u.amount * d);
    }
}

// Contrast and brightness, saturation (colour), gamma on positives.
// `before_gamma`, when given, gets each float's value before the gamma (the value itself where
// no gamma applies), from which a test bounds the float rounding that the gamma magnifies.
inline void Adjusted(std::vector<float>& v, int channels, int tones, const Adjust& a,
                     std::vector<double>* before_gamma = nullptr) {
    if (before_gamma) before_gamma->assign(v.begin(), v.end());
    for (std::size_t p = 0; p < v.size() / std::size_t(channels); ++p) {
        std::vector<double> t(std::size_t(tones), 0.0);
        for (int c = 0; c < tones; ++c)
            t[c] = (v[p * channels + c] - 0.5) * a.contrast + 0.5 + a.brightness;
        if (channels == 4) {  // colour
            const double l = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
            for (int c = 0; c < 3; ++c) t[c] = l + a.saturation * (t[c] - l);
        }
        for (int c = 0; c < tones; ++c) {
            if (before_gamma) (*before_gamma)[p * channels + c] = t[c];
            v[p * channels + c] = float(t[c] > 0 ? std::pow(t[c], 1.0 / a.gamma) : t[c]);
        }
    }
}

// The curvatures of a depth image along rows and columns (curv_h, curv_v per pixel), in double.
inline std::vector<float> DepthCurvatures(int w, int h, const std::vector<float>& depth,
                                          bool perspective, double pixel, int k, double max_jump) {
    std::vector<float> out(std::size_t(w) * h * 2, 0.0f);
    auto kappa = [&](double z, double lo, double hi) {
        if (std::isinf(z) || std::isinf(lo) || std::isinf(hi) || std::abs(lo - z) > max_jump * z ||
            std::abs(hi - z) > max_jump * z)
            return 0.0;
        const double width = k * (perspective ? pixel * z : pixel);
        const double d1 = (hi - lo) / (2 * width), d2 = (hi - 2 * z + lo) / (width * width);
        return d2 / std::pow(1 + d1 * d1, 1.5);
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            if (x >= k && x + k < w)
                out[i * 2] = float(kappa(depth[i], depth[i - std::size_t(k)], depth[i + std::size_t(k)]));
            if (y >= k && y + k < h)
                out[i * 2 + 1] = float(kappa(depth[i], depth[i - std::size_t(k) * w], depth[i + std::size_t(k) * w]));
        }
    return out;
}

}  // namespace volart::ref
