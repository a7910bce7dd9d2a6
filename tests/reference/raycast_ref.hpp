// A CPU ray marcher written from the definitions in include/volart/render.hpp, in double precision:
// the reference the device ray caster is checked against. It shares no code with the kernel.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <limits>
#include <optional>
#include <vector>

#include "tests/reference/noise_ref.hpp"
#include "tests/reference/random_ref.hpp"
#include "tests/reference/render_filters_ref.hpp"
#include "tests/reference/volume_ref.hpp"
#include "volart/render.hpp"

namespace volart::ref {

struct RayImage {
    int width = 0, height = 0;
    std::vector<float> color;  // RGBA
    std::vector<float> depth;
    std::vector<float> normal;  // xyz
    std::vector<float> shade;
    // 1 where a shaded sample's normal was within 1e-3 of perpendicular to the ray (two-sided
    // lighting turns it to face the viewer, and which way it then faces is decided by rounding) or
    // its gradient nearly vanished (its direction is then rounding too).
    std::vector<unsigned char> ambiguous;
};

struct RayInputs {
    Grid geo;
    // Pre-classified channels (all four set) or none.
    const Grid* opacity = nullptr;
    const Grid *red = nullptr, *green = nullptr, *blue = nullptr;
    glm::dmat4 world_to_index{1.0};
    double voxel = 1.0;                    // smallest world spacing
    std::function<glm::dvec4(double)> tf;  // empty: surface colour, opacity 1
    const Grid* distance = nullptr;        // the hypertexture's signed distance volume
    ControlEval control;                   // the render filters' control volumes
    double value_range = 1.0;              // the transfer function's value range
    // Where each pixel's ray crosses the image (in pixels from the top-left corner), or none (the
    // pixel shows the background). Empty: through the pixel's centre. Rays from random points are
    // checked with it: each pixel takes the point of its nearest ray.
    std::function<std::optional<glm::dvec2>(int px, int py)> image_point;
};

inline RayImage RayMarch(const RayInputs& in, const Camera& cam, const RenderSettings& s) {
    RayImage out;
    out.width = s.width;
    out.height = s.height;
    const std::size_t n = std::size_t(s.width) * s.height;
    out.color.assign(n * 4, 0.0f);
    out.depth.assign(n, std::numeric_limits<float>::infinity());
    out.normal.assign(n * 3, 0.0f);
    out.shade.assign(n, 0.0f);
    out.ambiguous.assign(n, 0);
    std::size_t current_pixel = 0;

    const glm::dvec3 fwd = glm::normalize(glm::dvec3(cam.target) - glm::dvec3(cam.eye));
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(cam.up)));
    const glm::dvec3 up = glm::cross(right, fwd);
    const bool persp = cam.projection == Camera::Projection::kPerspective;
    const double half_h =
        persp ? std::tan(glm::radians(double(cam.fov_y)) / 2) : cam.ortho_height / 2;
    const double half_w = half_h * s.width / s.height;
    const glm::dmat3 lin(in.world_to_index);
    const glm::dvec3 size(in.geo.size);
    const double dt = s.step * in.voxel;
    // The box grown by the hypertextures' reach on every side and their sweep on its side
    // (render_filters.hpp), in index units per axis.
    glm::dvec3 grow_lo(0.0), grow_hi(0.0);
    bool hyper = false;
    for (const auto& f : s.filters) {
        const auto* h = std::get_if<Hypertexture>(&f);
        if (!h || s.mode != RenderMode::kDvr) continue;
        hyper = true;
        double turbulence = 0.0, amplitude = 1.05;
        for (int i = 0; i < h->octaves; ++i, amplitude *= h->noise_gain) turbulence += amplitude;
        const glm::dvec3 up = glm::normalize(glm::dvec3(h->up));
        const glm::dvec3 sweep =
            lin * (h->kind == Hypertexture::Kind::kMelt   ? -double(h->displacement) * up
                   : h->kind == Hypertexture::Kind::kFire ? h->displacement * turbulence * up
                                                          : glm::dvec3(0.0));
        for (int a = 0; a < 3; ++a) {
            const double m = double(h->reach) * (1.0 + h->amplitude) *
                             glm::length(glm::dvec3(lin[0][a], lin[1][a], lin[2][a]));
            grow_lo[a] = std::max(grow_lo[a], m + std::max(-sweep[a], 0.0));
            grow_hi[a] = std::max(grow_hi[a], m + std::max(sweep[a], 0.0));
        }
    }
    auto beyond_grid = [&](glm::dvec3 p) {
        for (int a = 0; a < 3; ++a)
            if (p[a] < -0.5 || p[a] > size[a] - 0.5) return true;
        return false;
    };

    auto world_gradient = [&](glm::dvec3 p) { return glm::transpose(lin) * Gradient(in.geo, p); };
    auto normal_at = [&](glm::dvec3 p, glm::dvec3 dir) {
        const glm::dvec3 g = world_gradient(p);
        if (glm::length(g) < 1e-2) out.ambiguous[current_pixel] = 1;  // direction left to rounding
        if (glm::length(g) <= 1e-20) return glm::dvec3(0.0);
        glm::dvec3 nn = -glm::normalize(g);
        if (std::abs(glm::dot(nn, dir)) < 1e-3) out.ambiguous[current_pixel] = 1;
        return glm::dot(nn, dir) > 0 ? -nn : nn;
    };
    auto shade = [&](glm::dvec3 base, glm::dvec3 nn, glm::dvec3 dir, glm::dvec3 x,
                     double* intensity) {
        if (!s.shading || glm::dot(nn, nn) == 0.0) {
            *intensity = 1.0;
            return base;
        }
        const Material& m = s.material;
        glm::dvec3 diffuse = glm::dvec3(s.ambient_light) * double(m.ambient), spec(0.0);
        *intensity = m.ambient * (s.ambient_light.x + s.ambient_light.y + s.ambient_light.z) / 3.0;
        for (const Light& l : s.lights) {
            const glm::dvec3 lv = l.type == Light::Type::kDirectional
                                      ? -glm::normalize(glm::dvec3(l.direction))
                                      : glm::normalize(glm::dvec3(l.position) - x);
            const glm::dvec3 c = glm::dvec3(l.color) * double(l.intensity);
            const double ndotl = std::max(glm::dot(nn, lv), 0.0);
            diffuse += c * (m.diffuse * ndotl);
            *intensity += m.diffuse * ndotl * (c.x + c.y + c.z) / 3.0;
            if (ndotl > 0 && m.specular > 0) {
                const glm::dvec3 h = glm::normalize(lv - dir);
                spec += c * (m.specular *
                             std::pow(std::max(glm::dot(nn, h), 0.0), double(m.shininess)));
            }
        }
        return base * diffuse + spec;
    };
    auto classify = [&](glm::dvec3 p) -> glm::dvec4 {
        if (in.opacity) {
            return {Trilinear(*in.red, p), Trilinear(*in.green, p), Trilinear(*in.blue, p),
                    Trilinear(*in.opacity, p)};
        }
        if (in.tf) return in.tf(Trilinear(in.geo, p));
        return {glm::dvec3(s.surface_color), 1.0};
    };

    for (int py = 0; py < s.height; ++py) {
        for (int px = 0; px < s.width; ++px) {
            const std::size_t pix = std::size_t(py) * s.width + px;
            current_pixel = pix;
            glm::dvec2 image(px + 0.5, py + 0.5);
            bool fired = true;
            if (in.image_point) {
                const auto at = in.image_point(px, py);
                fired = at.has_value();
                if (fired) image = *at;
            }
            const double u = image.x / s.width * 2 - 1;
            const double v = 1 - image.y / s.height * 2;
            glm::dvec3 origin = glm::dvec3(cam.eye), dir = fwd;
            if (s.image_plane.shape != ImagePlane::Shape::kFlat) {
                // f_ray: the plane point in the camera frame, from the eye or along the normal.
                glm::dvec3 pn;
                const glm::dvec3 q =
                    ImagePlanePoint(s.image_plane, {half_w, half_h}, persp, image.x / s.width,
                                    image.y / s.height, &pn);
                const double scale =
                    persp ? glm::length(glm::dvec3(cam.target) - glm::dvec3(cam.eye)) : 1.0;
                const glm::dvec3 qw =
                    glm::dvec3(cam.eye) + scale * (q.x * right + q.y * up + q.z * fwd);
                if (s.image_plane.rays == ImagePlane::Rays::kAlongNormal) {
                    const glm::dvec3 nw = glm::normalize(pn.x * right + pn.y * up + pn.z * fwd);
                    origin = qw;
                    dir = glm::dot(nw, fwd) < 0 ? -nw : nw;
                } else if (persp) {
                    dir = glm::normalize(qw - origin);
                } else {
                    origin = qw;
                }
            } else if (persp) {
                dir = glm::normalize(fwd + u * half_w * right + v * half_h * up);
            } else {
                origin += u * half_w * right + v * half_h * up;
            }
            const glm::dvec3 oi = glm::dvec3(in.world_to_index * glm::dvec4(origin, 1.0));
            const glm::dvec3 di = lin * dir;
            double t0 = -1e300, t1 = 1e300;
            for (int a = 0; a < 3; ++a) {
                const double lo = -0.5 - grow_lo[a], hi = size[a] - 0.5 + grow_hi[a];
                if (std::abs(di[a]) < 1e-30) {
                    if (oi[a] < lo || oi[a] > hi) t0 = 1e300;
                    continue;
                }
                double ta = (lo - oi[a]) / di[a], tb = (hi - oi[a]) / di[a];
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
            }
            t0 = std::max(t0, 0.0);
            glm::dvec4 acc(0.0);
            double depth = std::numeric_limits<double>::infinity(), sh = 0.0;
            glm::dvec3 nrm(0.0);
            if (fired && t0 < t1) {
                const double start = t0 + (s.jitter ? Random3(px, py, s.seed) * dt : 0.0);
                auto at = [&](double t) { return oi + t * di; };
                // The render filters' view of this ray.
                RefFilterContext fc;
                fc.dir = dir;
                fc.background = glm::dvec3(s.background);
                fc.step = dt;
                fc.voxel = in.voxel;
                fc.value_range = in.value_range;
                fc.control = in.control;
                fc.opacity_exponent = s.step;
                fc.intensity = [&](glm::dvec3 nn, glm::dvec3 x) {
                    const Material& m = s.material;
                    double i = m.ambient *
                               (s.ambient_light.x + s.ambient_light.y + s.ambient_light.z) / 3.0;
                    for (const Light& l : s.lights) {
                        const glm::dvec3 lv = l.type == Light::Type::kDirectional
                                                  ? -glm::normalize(glm::dvec3(l.direction))
                                                  : glm::normalize(glm::dvec3(l.position) - x);
                        const glm::dvec3 c = glm::dvec3(l.color) * double(l.intensity);
                        i += m.diffuse * std::max(glm::dot(nn, lv), 0.0) * (c.x + c.y + c.z) / 3.0;
                    }
                    return i;
                };
                if (in.distance) {
                    fc.distance = [&](glm::dvec3 x) {
                        const glm::dvec3 qi = glm::dvec3(in.world_to_index * glm::dvec4(x, 1.0));
                        glm::dvec3 inside = qi;
                        for (int a = 0; a < 3; ++a)
                            inside[a] = std::clamp(qi[a], 0.0, double(in.distance->size[a] - 1));
                        return Trilinear(*in.distance, qi) + glm::length(qi - inside) * in.voxel;
                    };
                    fc.distance_gradient = [&](glm::dvec3 x) {
                        const glm::dvec3 qi = glm::dvec3(in.world_to_index * glm::dvec4(x, 1.0));
                        return glm::transpose(lin) * Gradient(*in.distance, qi);
                    };
                }
                {
                    const glm::dmat4 i2w = glm::inverse(in.world_to_index);
                    const glm::dvec3 centre = glm::dvec3(i2w * glm::dvec4((size - 1.0) / 2.0, 1));
                    double radius = 0;
                    for (int k = 0; k < 8; ++k) {
                        const glm::dvec3 corner((k & 1) ? size.x - 0.5 : -0.5,
                                                (k & 2) ? size.y - 0.5 : -0.5,
                                                (k & 4) ? size.z - 0.5 : -0.5);
                        radius = std::max(
                            radius, glm::length(glm::dvec3(i2w * glm::dvec4(corner, 1)) - centre));
                    }
                    const double dist = persp ? glm::length(centre - glm::dvec3(cam.eye))
                                              : glm::dot(centre - glm::dvec3(cam.eye), fwd);
                    fc.near = std::max(dist - radius, 0.0);
                    fc.far = std::max(dist + radius, fc.near + 1e-6);
                }
                auto uvw_of = [&](glm::dvec3 xw) {
                    return (glm::dvec3(in.world_to_index * glm::dvec4(xw, 1)) + 0.5) / size;
                };
                // The sample at ray parameter t through the filters (its grid point in *p), and
                // the normal it is shaded with.
                auto filtered_sample = [&](double t, glm::dvec3* p) {
                    RefSample smp;
                    glm::dvec3 xw = origin + t * dir;
                    *p = at(t);
                    if (s.filters.empty()) {
                        smp.rgba = classify(*p);
                        return smp;
                    }
                    xw = GeometryFilters(s.filters, xw, uvw_of(xw), fc);
                    *p = glm::dvec3(in.world_to_index * glm::dvec4(xw, 1));
                    smp.x = xw;
                    smp.uvw = uvw_of(xw);
                    smp.t = t;
                    smp.value = Trilinear(in.geo, *p);
                    smp.gradient = world_gradient(*p);
                    smp.rgba = classify(*p);
                    if (hyper && beyond_grid(*p)) {  // no data beyond the grid
                        smp.value = std::numeric_limits<double>::quiet_NaN();
                        smp.rgba = glm::dvec4(0.0);
                    }
                    const Light& l0 = s.lights.empty() ? Light{} : s.lights[0];
                    fc.light = s.lights.empty() ? -dir
                               : l0.type == Light::Type::kDirectional
                                   ? -glm::normalize(glm::dvec3(l0.direction))
                                   : glm::normalize(glm::dvec3(l0.position) - xw);
                    const double classified = smp.rgba.w;
                    SampleFilters(s.filters, smp, fc);
                    if (smp.ambiguous && (classified > 0 || smp.rgba.w > 0 ||
                                          s.mode != RenderMode::kDvr))
                        out.ambiguous[pix] = 1;
                    return smp;
                };
                auto filtered_normal = [&](const RefSample& smp, glm::dvec3 p) {
                    glm::dvec3 nn = glm::length(smp.normal_override) > 0
                                        ? FacingNormal(smp.normal_override, dir)
                                        : normal_at(p, dir);
                    if (!s.filters.empty() && glm::length(nn) > 0) {
                        // A normal filter may turn the normal across the ray, where the side
                        // that faces the eye is again decided by rounding.
                        const glm::dvec3 filtered = NormalFilters(s.filters, nn, smp, fc, uvw_of);
                        if (std::abs(glm::dot(filtered, dir)) < 1e-3 * glm::length(filtered))
                            out.ambiguous[pix] = 1;
                        nn = FacingNormal(filtered, dir);
                    }
                    return nn;
                };
                if (s.mode == RenderMode::kDvr) {
                    for (double t = start; t <= t1; t += dt) {
                        glm::dvec3 p;
                        const RefSample smp = filtered_sample(t, &p);
                        const glm::dvec3 xw = s.filters.empty() ? origin + t * dir : smp.x;
                        const glm::dvec4 c = smp.rgba;
                        const double a =
                            c.w > 0 ? 1 - std::pow(1 - std::min(c.w, 1.0), double(s.step)) : 0.0;
                        if (!(a > 0)) continue;
                        glm::dvec3 rgb(c);
                        const bool crossing =
                            std::isinf(depth) && acc.w + (1 - acc.w) * a >= s.depth_threshold;
                        glm::dvec3 nn(0.0);
                        double intensity = 1.0;
                        const bool need_normal = s.shading || crossing;
                        if (need_normal) {
                            nn = filtered_normal(smp, p);
                            const glm::dvec3 shaded = shade(rgb, nn, dir, xw, &intensity);
                            if (s.shading) rgb = shaded;
                        }
                        if (crossing) {
                            nrm = nn;
                            sh = intensity;
                            depth = t;
                        }
                        acc += glm::dvec4(rgb * ((1 - acc.w) * a), (1 - acc.w) * a);
                        if (acc.w >= s.early_termination) break;
                    }
                } else if (s.mode == RenderMode::kIso) {
                    // First sign change of f - iso along the ray, then bisection to 1e-6 voxel.
                    auto f = [&](double t) { return Trilinear(in.geo, at(t)) - s.iso; };
                    double hit = f(t0) >= 0 ? t0 : std::numeric_limits<double>::infinity();
                    double tp = t0, fp = f(t0);
                    for (double t = start; std::isinf(hit); t += dt) {
                        const double tc = std::min(t, t1), fc = f(tc);
                        if ((fc >= 0) != (fp >= 0)) {
                            double a = tp, b = tc, fa = fp;
                            while (b - a > 1e-7 * in.voxel) {
                                const double m = 0.5 * (a + b), fm = f(m);
                                if ((fm >= 0) == (fa >= 0)) {
                                    a = m;
                                    fa = fm;
                                } else {
                                    b = m;
                                }
                            }
                            hit = 0.5 * (a + b);
                        }
                        tp = tc;
                        fp = fc;
                        if (tc >= t1) break;
                    }
                    if (!std::isinf(hit)) {
                        glm::dvec3 p;
                        const RefSample smp = filtered_sample(hit, &p);
                        nrm = filtered_normal(smp, p);
                        acc = glm::dvec4(
                            shade(glm::dvec3(smp.rgba), nrm, dir, origin + hit * dir, &sh), 1.0);
                        depth = hit;
                    }
                } else {
                    double best = -1e300, tb = std::numeric_limits<double>::infinity();
                    for (double t = start; t <= t1; t += dt) {
                        const double val = Trilinear(in.geo, at(t));
                        if (val > best) {
                            best = val;
                            tb = t;
                        }
                    }
                    if (!std::isinf(tb)) {
                        glm::dvec3 p;
                        const RefSample smp = filtered_sample(tb, &p);
                        const double a = std::min(smp.rgba.w, 1.0);
                        acc = glm::dvec4(glm::dvec3(smp.rgba) * a, a);
                        depth = tb;
                        nrm = filtered_normal(smp, p);
                        sh = 1.0;
                    }
                }
            }
            const glm::dvec3 rgb = glm::dvec3(acc) + (1 - acc.w) * glm::dvec3(s.background);
            for (int c = 0; c < 3; ++c) out.color[pix * 4 + c] = float(rgb[c]);
            out.color[pix * 4 + 3] = float(acc.w);
            out.depth[pix] = float(depth);
            for (int c = 0; c < 3; ++c) out.normal[pix * 3 + c] = float(nrm[c]);
            out.shade[pix] = float(sh);
        }
    }
    return out;
}

// Sets the colour of the pixels marked ambiguous to 0 in both images, so that a comparison skips
// them; returns how many there were (a test checks that they are rare).
inline std::size_t BlankAmbiguous(std::vector<float>& got_color, std::vector<float>& want_color,
                                  const RayImage& want) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < want.ambiguous.size(); ++i) {
        if (!want.ambiguous[i]) continue;
        ++count;
        for (int c = 0; c < 4; ++c) got_color[i * 4 + c] = want_color[i * 4 + c] = 0.0f;
    }
    return count;
}

}  // namespace volart::ref
