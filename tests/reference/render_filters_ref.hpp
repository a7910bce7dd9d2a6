// The render-time filters (include/volart/render_filters.hpp) and the curved image plane
// (render.hpp, ImagePlane) written from their documented definitions, in double precision: the
// reference tests/reference/raycast_ref.hpp applies at each sample. It shares no code with the
// kernels (the Catmull-Rom curve is evaluated through its basis matrix, not the kernel's
// polynomial form).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <variant>
#include <vector>

#include "tests/reference/noise_ref.hpp"
#include "volart/render.hpp"

namespace volart::ref {

// A control volume's components at a world point and its normalised grid position, given by the
// test that made the control (e.g. from the expressions it parsed).
using ControlEval =
    std::function<glm::dvec4(const ControlVolume&, glm::dvec3 x, glm::dvec3 uvw)>;

// What a sample filter sees.
struct RefSample {
    glm::dvec3 x, uvw;
    double t = 0, value = 0;
    glm::dvec3 gradient{0.0};  // world
    glm::dvec4 rgba{0.0};      // opacity per voxel
    glm::dvec3 normal_override{0.0};  // a cut face's normal, or a hypertexture's blend
    double att[kAttributes] = {};       // C_att
    bool cut = false;
    // A cutaway's test at this sample is decided by rounding (it lies within 1e-4 of a plane, of
    // the end of a cut face, or between two box faces), or a hypertexture's normal is nearly
    // perpendicular to the ray: float and double may disagree there.
    bool ambiguous = false;
};

struct RefFilterContext {
    glm::dvec3 dir{0, 0, 1};  // the ray's unit direction
    glm::dvec3 light{0, 0, 1};  // unit vector towards the first light at the sample
    double near = 0, far = 1;   // the render's depth range
    glm::dvec3 background{0.0};
    double step = 1, voxel = 1, value_range = 1;
    double opacity_exponent = 1;  // the step in voxels: a step's opacity is 1 - (1 - a)^this
    ControlEval control;
    // The hypertexture's signed distance at a world point (continued beyond the grid), and the
    // world-space gradient of its channel there.
    std::function<double(glm::dvec3)> distance;
    std::function<glm::dvec3(glm::dvec3)> distance_gradient;
    // Ambient + diffuse light intensity at world point x with unit normal n (the shade buffer's).
    std::function<double(glm::dvec3 n, glm::dvec3 x)> intensity;
};

// A solid texture's value (render_filters.hpp, SolidTexture) at world point x; `expression` is the
// expression pattern's value.
inline double SolidTextureValue(const SolidTexture& f, glm::dvec3 x, double expression) {
    using Pattern = SolidTexture::Pattern;
    const glm::dvec3 axis = glm::normalize(glm::dvec3(f.axis)), p = x - glm::dvec3(f.center);
    const double s = glm::dot(axis, p) / f.period;
    const glm::dvec3 q = p / double(f.period);
    switch (f.pattern) {
        case Pattern::kStripes:
            return 0.5 + 0.5 * std::sin(2 * M_PI * s);
        case Pattern::kRings:
            return 0.5 + 0.5 * std::sin(2 * M_PI * glm::length(p - axis * glm::dot(axis, p)) /
                                        f.period);
        case Pattern::kChecker: {
            const double sum = std::floor(q.x) + std::floor(q.y) + std::floor(q.z);
            return std::abs(std::fmod(sum, 2.0));
        }
        case Pattern::kNoise:
            return std::clamp(0.5 + 0.5 * Fbm(float(q.x), float(q.y), float(q.z), f.octaves, 2, 0.5f),
                              0.0, 1.0);
        case Pattern::kMarble:
            return 0.5 + 0.5 * std::sin(2 * M_PI *
                                        (s + f.turbulence * Turbulence(float(q.x), float(q.y),
                                                                       float(q.z), f.octaves, 2,
                                                                       0.5f)));
        case Pattern::kExpression:
            return std::clamp(std::isnan(expression) ? 0.0 : expression, 0.0, 1.0);
    }
    return 0;
}

inline double Pow(double x, double e) { return x > 0 ? std::pow(x, e) : (e == 0 ? 1.0 : 0.0); }

inline glm::dvec3 FacingNormal(glm::dvec3 g, glm::dvec3 dir) {
    if (!(glm::length(g) > 1e-20)) return glm::dvec3(0.0);
    const glm::dvec3 n = glm::normalize(g);
    return glm::dot(n, dir) > 0 ? -n : n;
}

inline double Depth01(double t, float near, float far, const RefFilterContext& c) {
    const bool given = near != 0.0f || far != 0.0f;
    const double n = given ? near : c.near, f = given ? far : c.far;
    return std::clamp((t - n) / (f - n), 0.0, 1.0);
}

// The hypertexture's density at world point x as include/volart/render_filters.hpp defines it,
// and its ramp position d(x') / reach.
inline double HypertextureDensity(const Hypertexture& h, const RefFilterContext& c, glm::dvec3 x,
                                  double* ramp) {
    const double d0 = c.distance(x), disp = h.displacement;
    *ramp = 1.0;
    if (d0 - disp > h.reach * (1.0 + h.amplitude)) return 0.0;
    *ramp = 0.0;
    if (d0 + disp < -h.reach * double(h.amplitude)) return 1.0;
    const glm::dvec3 up = glm::normalize(glm::dvec3(h.up));
    auto fbm = [&](glm::dvec3 q) {
        q *= double(h.frequency);
        return Fbm(q.x, q.y, q.z, h.octaves, h.lacunarity, h.noise_gain);
    };
    const glm::dvec3 xn = x - up * double(h.phase);  // where the noise is read
    glm::dvec3 xs = x;
    if (h.kind == Hypertexture::Kind::kMelt) {
        const double drip = 0.5 + 0.5 * fbm(xn - glm::dot(xn, up) * up);
        xs = x + up * (disp * drip * drip);
    } else if (h.kind == Hypertexture::Kind::kFire) {
        const glm::dvec3 q = xn * double(h.frequency);
        xs = x - up * (disp * Turbulence(q.x, q.y, q.z, h.octaves, h.lacunarity, h.noise_gain));
    }
    const double s = c.distance(xs) / h.reach;
    *ramp = s;
    if (s > 1.0 + h.amplitude) return 0.0;
    return Gain(h.gain, Bias(h.bias, std::clamp(1.0 - s + h.amplitude * fbm(xn), 0.0, 1.0)));
}

// The geometry filters: the point where the volume is read.
inline glm::dvec3 GeometryFilters(const std::vector<RenderFilter>& filters, glm::dvec3 x,
                                  glm::dvec3 uvw, const RefFilterContext& c) {
    for (const auto& f : filters)
        if (const auto* d = std::get_if<Displace>(&f))
            x += double(d->amount) * glm::dvec3(c.control(d->control, x, uvw));
    return x;
}

// The cutaways, then the sample filters, in the order given.
inline void SampleFilters(const std::vector<RenderFilter>& filters, RefSample& s,
                          const RefFilterContext& c) {
    const double thickness_default = c.step;
    for (const auto& f : filters) {
        if (const auto* p = std::get_if<ClipPlane>(&f)) {
            const glm::dvec3 n = glm::normalize(glm::dvec3(p->normal));
            const double h = glm::dot(n, s.x - glm::dvec3(p->point));
            const double th = p->thickness > 0 ? p->thickness : thickness_default;
            s.ambiguous = s.ambiguous || std::abs(h) < 1e-4 || std::abs(h - th) < 1e-4;
            if (h < 0) {
                s.cut = true;
                s.rgba.w = 0;
                s.normal_override = n;
            } else if (h < th && !s.cut) {
                s.normal_override = n;
            }
        } else if (const auto* b = std::get_if<CropBox>(&f)) {
            const glm::dvec3 out =
                glm::max(glm::dvec3(b->min) - s.x, s.x - glm::dvec3(b->max));
            const double m = std::max({out.x, out.y, out.z});
            const int axis = out.x == m ? 0 : out.y == m ? 1 : 2;
            glm::dvec3 n(0.0);
            n[axis] = 1;
            const double th = b->thickness > 0 ? b->thickness : thickness_default;
            const double second = out.x + out.y + out.z - m -
                                  std::min({out.x, out.y, out.z});  // the middle one
            s.ambiguous = s.ambiguous || std::abs(m) < 1e-4 || std::abs(m + th) < 1e-4 ||
                          m - second < 1e-4;
            if (m > 0) {
                s.cut = true;
                s.rgba.w = 0;
                s.normal_override = n;
            } else if (m > -th && !s.cut) {
                s.normal_override = n;
            }
        }
    }
    const glm::dvec3 n = FacingNormal(s.gradient, c.dir);
    const double gmag = glm::length(s.gradient);
    // A render expression's variables: the sample's, its parameters, then attributes.
    auto variables = [&](const std::vector<float>& parameters, const std::vector<int>& attributes) {
        std::vector<double> vars = {s.t,     s.value, gmag,    -c.dir.x,
                                    -c.dir.y, -c.dir.z, c.light.x, c.light.y,
                                    c.light.z, glm::dot(n, c.light), -glm::dot(n, c.dir)};
        for (float p : parameters) vars.push_back(p);
        for (int k : attributes) vars.push_back(s.att[k]);
        return vars;
    };
    for (const auto& f : filters) {
        glm::dvec3 rgb(s.rgba);
        double& a = s.rgba.w;
        if (const auto* d = std::get_if<DepthCue>(&f)) {
            const double k = Pow(Depth01(s.t, d->near, d->far, c), d->exponent);
            const double grey = 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;
            rgb = rgb + (glm::dvec3(grey) - rgb) * (d->desaturation * k);
            const glm::dvec3 to = d->color ? glm::dvec3(*d->color) : c.background;
            rgb = rgb + (to - rgb) * (d->amount * k);
        } else if (const auto* b = std::get_if<BoundaryEnhance>(&f)) {
            const double scale =
                b->gradient_scale > 0 ? b->gradient_scale : c.voxel / c.value_range;
            a *= b->constant + b->scale * Pow(gmag * scale, b->exponent);
        } else if (const auto* e = std::get_if<SilhouetteEnhance>(&f)) {
            const double nv = glm::length(n) > 0 ? std::abs(glm::dot(n, c.dir)) : 1.0;
            a *= e->constant + e->scale * Pow(1 - nv, e->exponent);
        } else if (const auto* o = std::get_if<OrientedFade>(&f)) {
            const glm::dvec3 d = o->direction ? glm::normalize(glm::dvec3(*o->direction)) : -c.dir;
            a *= 1 - o->amount * Pow(std::max(glm::dot(n, d), 0.0), o->exponent);
        } else if (const auto* dc = std::get_if<DistanceColor>(&f)) {
            const double w = dc->scale * Pow(Depth01(s.t, dc->near, dc->far, c), dc->exponent);
            rgb = (1 - w) * rgb + w * glm::dvec3(dc->color);
        } else if (const auto* t = std::get_if<ToneShading>(&f)) {
            const double w = 0.5 * (1 + glm::dot(n, c.light));
            rgb = w * (glm::dvec3(t->warm) + double(t->beta) * rgb) +
                  (1 - w) * (glm::dvec3(t->cool) + double(t->alpha) * rgb);
        } else if (const auto* cs = std::get_if<ControlScale>(&f)) {
            const glm::dvec4 v = glm::max(c.control(cs->control, s.x, s.uvw), glm::dvec4(0.0));
            if (cs->target == ScaleTarget::kAttribute) {
                s.att[cs->into] = v.x;
            } else if (cs->target == ScaleTarget::kOpacity) {
                a *= 1 + (v.x - 1) * cs->amount;
            } else {
                const glm::dvec3 k = cs->control.components() == 3 ? glm::dvec3(v) : glm::dvec3(v.x);
                rgb *= glm::dvec3(1.0) + (k - glm::dvec3(1.0)) * double(cs->amount);
            }
        } else if (const auto* es = std::get_if<ExpressionScale>(&f)) {
            const std::vector<double> vars = variables(es->parameters, es->attribute_inputs);
            glm::dvec3 v(0.0);
            for (std::size_t k = 0; k < es->expressions.size(); ++k)
                v[int(k)] = std::max(0.0, es->expressions[k].Evaluate(s.x, s.uvw, vars));
            if (es->target == ScaleTarget::kAttribute) {
                s.att[es->into] = v.x;
            } else if (es->target == ScaleTarget::kOpacity) {
                a *= 1 + (v.x - 1) * es->amount;
            } else {
                const glm::dvec3 k = es->expressions.size() == 3 ? v : glm::dvec3(v.x);
                rgb *= glm::dvec3(1.0) + (k - glm::dvec3(1.0)) * double(es->amount);
            }
        } else if (const auto* h = std::get_if<Hypertexture>(&f)) {
            // Two materials in one step: opacities combine, colours and normals are weighed by
            // the opacity of a step of each.
            double ramp = 0;
            const double a_h = std::min(HypertextureDensity(*h, c, s.x, &ramp) * h->density, 0.999);
            if (a_h > 0) {
                const double a0 = std::min(a, 1.0);
                auto step = [&](double x) {
                    return x > 0 ? 1 - std::pow(1 - x, c.opacity_exponent) : 0.0;
                };
                const double k = step(a_h) / (step(a0) + step(a_h));
                const glm::dvec3 rgb_h = glm::mix(glm::dvec3(h->color_inner),
                                                  glm::dvec3(h->color_outer),
                                                  std::clamp(ramp, 0.0, 1.0));
                rgb += (rgb_h - rgb) * k;
                a = 1 - (1 - a0) * (1 - a_h);
                const glm::dvec3 own = glm::length(s.normal_override) > 0
                                           ? FacingNormal(s.normal_override, c.dir)
                                           : n;
                const glm::dvec3 g = c.distance_gradient(s.x);
                if (glm::length(g) > 0 && std::abs(glm::dot(glm::normalize(g), c.dir)) < 1e-3)
                    s.ambiguous = true;
                s.normal_override = own * (1 - k) + FacingNormal(g, c.dir) * k;
            }
        } else if (const auto* ni = std::get_if<NprIntensity>(&f)) {
            s.att[ni->into] = c.intensity(n, s.x);
        } else if (const auto* st = std::get_if<SolidTexture>(&f)) {
            if (st->value_range && !(s.value >= st->value_range->x && s.value <= st->value_range->y))
                continue;
            const double e =
                st->expression
                    ? st->expression->Evaluate(s.x, s.uvw,
                                               variables(st->parameters, st->attribute_inputs))
                    : 0.0;
            const double v = SolidTextureValue(*st, s.x, e);
            if (st->target == SolidTexture::Target::kOpacity) {
                a *= v;
            } else {
                double w = v;
                if (st->target == SolidTexture::Target::kInk) {
                    const double d =
                        st->density * (st->density_attribute >= 0 ? s.att[st->density_attribute] : 1.0);
                    w = st->softness > 0 ? std::clamp((d - v) / (2 * st->softness) + 0.5, 0.0, 1.0)
                                         : (v < d ? 1.0 : 0.0);
                }
                rgb = glm::mix(glm::dvec3(st->color_a), glm::dvec3(st->color_b), w);
            }
        } else if (const auto* tf = std::get_if<TransferFunction2D>(&f)) {
            // The widgets evaluated directly (the kernel reads a rasterised table).
            const double vv = std::clamp(s.value, double(tf->value_min), double(tf->value_max));
            const double gv = std::clamp(gmag, 0.0, double(tf->gradient_max));
            double opacity = 0, best = 0;
            glm::dvec3 color(0.0);
            for (const auto& w : tf->widgets) {
                auto weight = [&](double x, double lo, double hi) {
                    const double h = 0.5 * (hi - lo), d = std::abs(x - 0.5 * (lo + hi));
                    if (d > h) return 0.0;
                    return w.softness > 0 ? std::min(1.0, (h - d) / (h * w.softness)) : 1.0;
                };
                const double wa = w.opacity * weight(vv, w.value_min, w.value_max) *
                                  weight(gv, w.gradient_min, w.gradient_max);
                if (wa > best) {
                    best = wa;
                    color = glm::dvec3(w.color);
                }
                opacity += wa;
            }
            rgb = color;
            a = std::min(opacity, 1.0);
        }
        s.rgba = glm::dvec4(rgb, a);
    }
}

// The normal filters on the unit normal n at the sample.
inline glm::dvec3 NormalFilters(const std::vector<RenderFilter>& filters, glm::dvec3 n,
                                const RefSample& s, const RefFilterContext& c,
                                const std::function<glm::dvec3(glm::dvec3)>& uvw_of) {
    auto unit = [](glm::dvec3 v) { return glm::length(v) > 1e-20 ? glm::normalize(v) : v; };
    for (const auto& f : filters) {
        if (const auto* d = std::get_if<NormalDistort>(&f)) {
            n = unit(n + double(d->amount) * glm::dvec3(c.control(d->control, s.x, s.uvw)));
        } else if (const auto* b = std::get_if<Bump>(&f)) {
            const double e = b->step > 0 ? b->step : c.voxel;
            glm::dvec3 g;
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 d(0.0);
                d[a] = e;
                g[a] = (c.control(b->control, s.x + d, uvw_of(s.x + d)).x -
                        c.control(b->control, s.x - d, uvw_of(s.x - d)).x) /
                       (2 * e);
            }
            n = unit(n - double(b->amount) * (g - glm::dot(g, n) * n));
        }
    }
    return n;
}

// Catmull-Rom through its basis matrix: p(f) = [1 f f^2 f^3] M [p0 p1 p2 p3]^T.
inline glm::dvec3 CatmullRomMatrix(const glm::dvec3 p[4], double f, glm::dvec3* d) {
    static const double M[4][4] = {{0, 1, 0, 0}, {-0.5, 0, 0.5, 0}, {1, -2.5, 2, -0.5},
                                   {-0.5, 1.5, -1.5, 0.5}};
    const double pw[4] = {1, f, f * f, f * f * f};
    const double dw[4] = {0, 1, 2 * f, 3 * f * f};
    glm::dvec3 r(0.0), dr(0.0);
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 4; ++k) {
            r += pw[i] * M[i][k] * p[k];
            dr += dw[i] * M[i][k] * p[k];
        }
    *d = dr;
    return r;
}

// Control point i of a row, extended linearly beyond the ends.
inline glm::dvec3 RowAt(const std::vector<glm::dvec3>& row, int i) {
    const int n = int(row.size());
    if (i < 0) return 2.0 * row[0] - row[1];
    if (i >= n) return 2.0 * row[std::size_t(n - 1)] - row[std::size_t(n - 2)];
    return row[std::size_t(i)];
}

// The curve or patch at parameter s along a row of points.
inline glm::dvec3 AlongRow(const std::vector<glm::dvec3>& row, double s, glm::dvec3* d) {
    const int n = int(row.size());
    const double x = std::clamp(s, 0.0, 1.0) * (n - 1);
    const int i = std::min(int(x), n - 2);
    const glm::dvec3 q[4] = {RowAt(row, i - 1), RowAt(row, i), RowAt(row, i + 1),
                             RowAt(row, i + 2)};
    return CatmullRomMatrix(q, x - i, d);
}

// The image plane point (camera frame) at image point (s, t) and its normal.
inline glm::dvec3 ImagePlanePoint(const ImagePlane& plane, glm::dvec2 half, bool perspective,
                                  double s, double t, glm::dvec3* normal) {
    if (plane.shape == ImagePlane::Shape::kFlat) {
        *normal = {0, 0, 1};
        return {(2 * s - 1) * half.x, (1 - 2 * t) * half.y, perspective ? 1.0 : 0.0};
    }
    std::vector<glm::dvec3> pts(plane.points.begin(), plane.points.end());
    if (plane.shape == ImagePlane::Shape::kCurve) {
        glm::dvec3 d;
        const glm::dvec3 c = AlongRow(pts, plane.vertical ? t : s, &d);
        if (plane.vertical) {
            *normal = {0, -d.y, d.x};
            return {(2 * s - 1) * half.x, c.x, c.y};
        }
        *normal = {-d.y, 0, d.x};
        return {c.x, (1 - 2 * t) * half.y, c.y};
    }
    // The patch: along each row at s (rows extended beyond the first and last), then along t.
    const int nu = plane.columns, nv = int(pts.size()) / nu;
    std::vector<glm::dvec3> column, dcolumn;
    for (int r = 0; r < nv; ++r) {
        std::vector<glm::dvec3> row(pts.begin() + r * nu, pts.begin() + (r + 1) * nu);
        glm::dvec3 d;
        column.push_back(AlongRow(row, s, &d));
        dcolumn.push_back(d);
    }
    glm::dvec3 dt, unused;
    const glm::dvec3 q = AlongRow(column, t, &dt);
    const glm::dvec3 ds = AlongRow(dcolumn, t, &unused);
    *normal = glm::cross(ds, dt);
    return q;
}

}  // namespace volart::ref
