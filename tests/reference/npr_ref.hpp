// NPR shading's strokes (include/volart/npr.hpp) in plain C++, in double precision: from a render's
// depth, normal, shade and id buffers, the strokes its lattice of candidates draws, and each
// pixel's ink gathered from every stroke (the kernel scatters them in fixed point). The candidates'
// random numbers are the kernel's hash (random_ref.hpp): they are part of the definition.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <vector>

#include "tests/reference/random_ref.hpp"
#include "volart/render.hpp"

namespace volart::ref {

struct NprStroke {
    glm::dvec2 centre, axis;
    double length, width, darkness, bend, t_hide;
};

struct NprImage {
    std::vector<NprStroke> strokes;
    std::vector<float> ink, color;  // color RGBA
};

struct NprInputs {
    int width, height;
    const std::vector<float>&depth, &normal, &shade, &id, &march_color;
    glm::dmat4 index_to_world;
    glm::ivec3 size;
    const std::vector<float>* curvature = nullptr;  // for Direction::kCurvature
};

inline NprImage NprStrokes(const NprInputs& in, const Camera& cam, const NprShading& npr,
                           std::uint32_t seed) {
    const int W = in.width, H = in.height;
    const glm::dvec3 eye(cam.eye), fwd = glm::normalize(glm::dvec3(cam.target) - eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(cam.up)));
    const glm::dvec3 up = glm::cross(right, fwd);
    const bool persp = cam.projection == Camera::Projection::kPerspective;
    const double half_h =
        persp ? std::tan(glm::radians(double(cam.fov_y)) / 2) : cam.ortho_height / 2.0;
    const double half_w = half_h * W / H;
    const double dist = glm::length(glm::dvec3(cam.target) - eye);
    const double wpp = 2.0 * half_h / H * (persp ? dist : 1.0);
    const double h = npr.spacing * wpp;
    const double hide = (npr.length + 2.0 * npr.spacing) * wpp;
    const bool hatching = npr.style == NprShading::Style::kHatching;
    const int layers = hatching ? npr.layers : 1;
    const double turn_c = std::cos(glm::radians(double(npr.angle)));
    const double turn_s = std::sin(glm::radians(double(npr.angle)));
    auto turn = [](glm::dvec2 v, double c, double s) {
        return glm::dvec2(c * v.x - s * v.y, s * v.x + c * v.y);
    };
    auto drawn = [&](float id) {
        const int i = int(id);
        if (i < 0 || i >= 32) return false;
        return npr.ids.empty() || std::count(npr.ids.begin(), npr.ids.end(), i) > 0;
    };
    auto project = [&](glm::dvec3 x, glm::dvec2* image, double* t) {
        const glm::dvec3 v = x - eye;
        const double z = glm::dot(v, fwd);
        glm::dvec2 q(glm::dot(v, right), glm::dot(v, up));
        if (persp) {
            if (!(z > 1e-6 * dist)) return false;
            q /= z;
            *t = glm::length(v);
        } else {
            *t = z;
        }
        *image = {(q.x / half_w + 1.0) * 0.5 * W, (1.0 - q.y / half_h) * 0.5 * H};
        return true;
    };
    auto ray_through = [&](int px, int py, glm::dvec3* origin) {
        const double qx = (2.0 * (px + 0.5) / W - 1.0) * half_w;
        const double qy = (1.0 - 2.0 * (py + 0.5) / H) * half_h;
        if (persp) {
            *origin = eye;
            return glm::normalize(dist * (qx * right + qy * up + fwd));
        }
        *origin = eye + qx * right + qy * up;
        return fwd;
    };
    auto normal_at = [&](std::size_t q) {
        return glm::dvec3(in.normal[q * 3], in.normal[q * 3 + 1], in.normal[q * 3 + 2]);
    };
    auto first_direction = [&](glm::dvec3 x, glm::dvec3 n, std::size_t pixel) {
        glm::dvec2 d;
        if (npr.direction == NprShading::Direction::kCurvature) {
            const float* t1 = in.curvature->data() + pixel * 5 + 2;
            const glm::dvec3 t(t1[0], t1[1], t1[2]);
            d = {glm::dot(t, right), -glm::dot(t, up)};
        } else if (npr.direction == NprShading::Direction::kWorld) {
            glm::dvec2 a, b;
            double ta, tb;
            if (!project(x, &a, &ta) ||
                !project(x + h * glm::normalize(glm::dvec3(npr.world_direction)), &b, &tb))
                return glm::dvec2(0.0);
            d = b - a;
        } else {
            d = {glm::dot(n, right), -glm::dot(n, up)};
        }
        const double len = glm::length(d);
        return len > 1e-6 ? turn(d / len, turn_c, turn_s) : glm::dvec2(0.0);
    };

    NprImage out;
    glm::dvec3 cell;
    glm::ivec3 cells;
    for (int a = 0; a < 3; ++a) {
        cell[a] = h / glm::length(glm::dvec3(in.index_to_world[a]));
        cells[a] = int(std::ceil(in.size[a] / cell[a]));
    }
    const std::uint32_t total = std::uint32_t(cells.x) * cells.y * cells.z;
    for (std::uint32_t c = 0; c < total; ++c) {
        const glm::ivec3 ci(int(c % cells.x), int(c / cells.x % cells.y),
                            int(c / (std::uint32_t(cells.x) * cells.y)));
        const glm::dvec3 jitter(Random3(c, 1, seed), Random3(c, 2, seed), Random3(c, 3, seed));
        const glm::dvec3 p = (glm::dvec3(ci) + jitter) * cell - 0.5;
        const glm::dvec3 x(in.index_to_world * glm::dvec4(p, 1.0));
        glm::dvec2 at;
        double t;
        if (!project(x, &at, &t) || !(at.x >= 0 && at.y >= 0 && at.x < W && at.y < H)) continue;
        const int px = int(at.x), py = int(at.y);
        const std::size_t pixel = std::size_t(py) * W + px;
        const double d = in.depth[pixel];
        if (std::isinf(d) || !drawn(in.id[pixel])) continue;
        glm::dvec3 origin;
        const glm::dvec3 dir = ray_through(px, py, &origin);
        if (!(std::abs(glm::dot(x - (origin + d * dir), normal_at(pixel))) <= 0.5 * h)) continue;
        // Normal and tone bilinear over the pixels around `at` on the same surface.
        const glm::dvec2 f = at - 0.5;
        const int x0 = int(std::floor(f.x)), y0 = int(std::floor(f.y));
        glm::dvec3 n(0.0);
        double tone = 0, w_sum = 0;
        for (int k = 0; k < 4; ++k) {
            const int qx = std::clamp(x0 + (k & 1), 0, W - 1), qy = std::clamp(y0 + (k >> 1), 0, H - 1);
            const std::size_t q = std::size_t(qy) * W + qx;
            const double w = ((k & 1) ? f.x - x0 : 1 - (f.x - x0)) * ((k >> 1) ? f.y - y0 : 1 - (f.y - y0));
            if (!(std::abs(in.depth[q] - d) <= hide) || !(w > 0)) continue;
            n += w * normal_at(q);
            tone += w * in.shade[q];
            w_sum += w;
        }
        tone = std::clamp(tone / w_sum, 0.0, 1.0);
        if (glm::length(n) > 1e-12) n = glm::normalize(n);
        if (Random3(c, 4, seed) >= std::max(std::abs(glm::dot(n, dir)), 0.15)) continue;
        glm::dvec2 along = first_direction(x, n, pixel);
        if (glm::dot(along, along) == 0.0) {
            const double a = 6.2831853 * Random3(c, 5, seed);
            along = {std::cos(a), std::sin(a)};
        }
        const double slant = std::min(glm::length(glm::dvec2(glm::dot(n, right), glm::dot(n, up))), 1.0);
        for (int k = 0; k < layers; ++k) {
            const std::uint32_t stream = 16 + 4 * k;
            const double r0 = Random3(c, stream, seed), r1 = Random3(c, stream + 1, seed),
                         r2 = Random3(c, stream + 2, seed);
            NprStroke st;
            st.centre = at;
            st.t_hide = t - hide;
            if (hatching) {
                const double dark = npr.density * (1 - tone);
                if (r0 >= std::clamp(dark * layers - k, 0.0, 1.0)) continue;
                const double turns[4] = {0, 90, 45, -45};
                st.axis = turn(along, std::cos(glm::radians(turns[k])), std::sin(glm::radians(turns[k])));
                st.length = npr.length * (0.8 + 0.4 * r1);
                st.width = npr.width;
                st.darkness = npr.darkness;
            } else {
                const double shadow = 1 - tone;
                if (r0 >= npr.density * (1 - npr.light * tone)) continue;
                st.axis = along;
                st.length = npr.length * (0.35 + 0.65 * slant) * (0.75 + 0.5 * r1);
                st.width = npr.width * (0.75 + 0.5 * shadow);
                st.darkness = npr.darkness * (0.4 + 0.6 * shadow);
            }
            st.bend = npr.wobble * st.length * (2 * r2 - 1);
            out.strokes.push_back(st);
        }
    }

    // Each pixel gathers the ink of every stroke that covers it.
    const std::size_t pixels = std::size_t(W) * H;
    out.ink.assign(pixels, 0.0f);
    out.color = in.march_color;
    for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
            const std::size_t pixel = std::size_t(y) * W + x;
            const double dz = in.depth[pixel];
            const bool on_drawn = !std::isinf(dz) && drawn(in.id[pixel]);
            double sum = 0;
            for (const NprStroke& st : out.strokes) {
                if (dz < st.t_hide || (hatching && !on_drawn)) continue;
                const glm::dvec2 rel = glm::dvec2(x + 0.5, y + 0.5) - st.centre;
                const double half_len = st.length / 2;
                const double u = glm::dot(rel, st.axis) / half_len;
                const double along = std::max(std::abs(u) - 1, 0.0) * half_len;
                const double side = glm::dot(rel, glm::dvec2(-st.axis.y, st.axis.x)) -
                                    st.bend * std::max(1 - u * u, 0.0);
                const double cover =
                    std::clamp(0.5 * (st.width + 1) - std::hypot(along, side), 0.0, 1.0);
                if (!(cover > 0)) continue;
                const double grain =
                    0.5 * (Random3(x, y, 0x9a9e5u) + Random3(x >> 1, y >> 1, 0x71b3u));
                const double amount = std::min(
                    st.darkness * cover * (0.55 + 0.45 * std::max(1 - u * u, 0.0)) *
                        (1 - npr.grain * grain),
                    0.98);
                sum += -std::log(1 - amount);
            }
            const double ink = 1 - std::exp(-sum);
            if (std::isinf(dz) || drawn(in.id[pixel])) {
                out.ink[pixel] = float(ink);
                const glm::dvec3 c = glm::mix(glm::dvec3(npr.paper), glm::dvec3(npr.ink), ink);
                for (int k = 0; k < 3; ++k) out.color[pixel * 4 + k] = float(c[k]);
                out.color[pixel * 4 + 3] = 1.0f;
            }
        }
    }
    return out;
}

}  // namespace volart::ref
