// Render-time filters: each kind is one Traits entry below (its name, family, whether it reads
// the gradient, and how it checks and packs its parameters into the filter block and calls its
// device function in kernels/render/sample_filters.clh). CompileFilters visits the render's list
// and generates the four hooks of kernels/render/sample.clh.
#include "host/render/render_filters.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "host/model/control_access.hpp"
#include "volart/error.hpp"

namespace volart {
namespace detail {
namespace {

enum class Family { kGeometry, kCutaway, kSample, kNormal };

bool Finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Collects one filter's parameters and code while CompileFilters visits the list.
class Packer {
  public:
    Packer(FilterProgram& program, const FilterContext& ctx, std::size_t index)
        : program_(program), ctx_(ctx), index_(index), offset_(int(program.block.size())) {}

    const FilterContext& ctx() const { return ctx_; }
    void set_name(const char* name) { name_ = name; }

    [[noreturn]] void Fail(const std::string& message) const {
        throw InvalidArgument("render settings: filters[" + std::to_string(index_) + "] (" +
                              name_ + "): " + message);
    }
    void Require(bool ok, const std::string& message) const {
        if (!ok) Fail(message);
    }
    float Finite(float v, const char* what) const {
        Require(std::isfinite(v), std::string(what) + " is not finite");
        return v;
    }

    void Put(float a, float b = 0.0f, float c = 0.0f, float d = 0.0f) {
        program_.block.push_back(cl_float4{{a, b, c, d}});
    }
    void Put(glm::vec3 v, float w) { Put(v.x, v.y, v.z, w); }
    // "filter_block + <this filter's offset>"
    std::string Block() const { return "filter_block + " + std::to_string(offset_); }
    // Device functions the filter's statement calls (placed before the hooks), and a name for
    // one that is unique in the program.
    void AddFunctions(const std::string& code) { program_.functions += code; }
    std::string UniqueName(const std::string& base, int k) const {
        return base + std::to_string(index_) + "_" + std::to_string(k);
    }

    // The slot name ("rc0" ..) of control volume `c`, which must have one of `arities`.
    std::string Control(const ControlVolume& c, std::initializer_list<int> arities) {
        bool ok = false;
        std::string want;
        for (int a : arities) {
            ok = ok || c.components() == a;
            want += (want.empty() ? "" : " or ") + std::to_string(a);
        }
        Require(ok, "the control volume (" + c.Describe() + ") has " +
                        std::to_string(c.components()) + " components, this filter reads " + want);
        Require(&c.context() == ctx_.context, "the control volume belongs to another context");
        const int slot = int(program_.controls.size());
        Require(slot < FilterProgram::kControlSlots,
                "a render reads at most " + std::to_string(FilterProgram::kControlSlots) +
                    " control volumes");
        program_.controls.push_back(&c);
        program_.lane_form = program_.lane_form && ReadsAnywhereInLanes(c);
        return "rc" + std::to_string(slot);
    }

    // A slot for a control volume the filter makes itself (the program keeps it).
    std::string OwnControl(ControlVolume c, std::initializer_list<int> arities) {
        program_.owned.push_back(std::make_shared<const ControlVolume>(std::move(c)));
        return Control(*program_.owned.back(), arities);
    }
    // The filter gives transparent samples opacity in the region `near` (MarchedNear).
    void MakesOpacity(MarchedNear near) {
        program_.makes_opacity = true;
        program_.near.push_back(std::move(near));
    }

    // Depth range: the filter's if given (near < far), else the render's.
    void PutDepth(float near, float far, float a, float b) {
        Finite(near, "near");
        Finite(far, "far");
        const bool given = near != 0.0f || far != 0.0f;
        Require(!given || far > near, "far must be beyond near");
        const float n = given ? near : ctx_.near, f = given ? far : ctx_.far;
        Put(n, 1.0f / std::max(f - n, 1e-30f), a, b);
    }

  private:
    FilterProgram& program_;
    const FilterContext& ctx_;
    std::size_t index_;
    int offset_;
    const char* name_ = "";
};

void NonNegative(const Packer& p, float v, const char* what) {
    p.Require(std::isfinite(v) && v >= 0.0f, std::string(what) + " must be finite and >= 0");
}

// One entry per filter kind: kName, kFamily, kGradient, kLaneForm (its device function has a
// lane form: the packets can run it), and Pack, which checks the filter, puts its parameters
// and returns the statement the hook runs (`s`, `dir`, `n` in scope).
template <class T>
struct Traits;

template <>
struct Traits<DepthCue> {
    static constexpr const char* kName = "depth_cue";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const DepthCue& f, Packer& p) {
        NonNegative(p, f.amount, "amount");
        p.Require(f.amount <= 1.0f && f.desaturation >= 0.0f && f.desaturation <= 1.0f,
                  "amount and desaturation must be in [0, 1]");
        NonNegative(p, f.exponent, "exponent");
        const glm::vec3 color = f.color.value_or(p.ctx().background);
        p.Require(Finite(color), "color is not finite");
        p.PutDepth(f.near, f.far, f.amount, f.exponent);
        p.Put(color, f.desaturation);
        return "sf_depth_cue(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<BoundaryEnhance> {
    static constexpr const char* kName = "boundary";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const BoundaryEnhance& f, Packer& p) {
        NonNegative(p, f.constant, "constant");
        NonNegative(p, f.scale, "scale");
        NonNegative(p, f.exponent, "exponent");
        NonNegative(p, f.gradient_scale, "gradient_scale");
        const float scale = f.gradient_scale > 0.0f ? f.gradient_scale
                                                    : p.ctx().voxel / p.ctx().value_range;
        p.Put(f.constant, f.scale, f.exponent, scale);
        return "sf_boundary(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<SilhouetteEnhance> {
    static constexpr const char* kName = "silhouette";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const SilhouetteEnhance& f, Packer& p) {
        NonNegative(p, f.constant, "constant");
        NonNegative(p, f.scale, "scale");
        NonNegative(p, f.exponent, "exponent");
        p.Put(f.constant, f.scale, f.exponent);
        return "sf_silhouette(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<OrientedFade> {
    static constexpr const char* kName = "oriented_fade";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const OrientedFade& f, Packer& p) {
        p.Require(f.amount >= 0.0f && f.amount <= 1.0f, "amount must be in [0, 1]");
        NonNegative(p, f.exponent, "exponent");
        glm::vec3 d(0.0f);
        if (f.direction) {
            p.Require(Finite(*f.direction) && glm::length(*f.direction) > 1e-12f,
                      "direction must be a non-zero vector");
            d = glm::normalize(*f.direction);
        }
        p.Put(d, f.amount);
        p.Put(f.exponent, f.direction ? 0.0f : 1.0f);
        return "sf_oriented_fade(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<DistanceColor> {
    static constexpr const char* kName = "distance_color";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const DistanceColor& f, Packer& p) {
        p.Require(f.scale >= 0.0f && f.scale <= 1.0f, "scale must be in [0, 1]");
        NonNegative(p, f.exponent, "exponent");
        p.Require(Finite(f.color), "color is not finite");
        p.PutDepth(f.near, f.far, f.scale, f.exponent);
        p.Put(f.color, 0.0f);
        return "sf_distance_color(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<ToneShading> {
    static constexpr const char* kName = "tone";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const ToneShading& f, Packer& p) {
        p.Require(Finite(f.warm) && Finite(f.cool), "warm and cool must be finite");
        NonNegative(p, f.alpha, "alpha");
        NonNegative(p, f.beta, "beta");
        p.Put(f.warm, f.beta);
        p.Put(f.cool, f.alpha);
        return "sf_tone(P, s, dir, " + p.Block() + ");";
    }
};

void RequireAttribute(const Packer& p, int slot, const char* what) {
    p.Require(slot >= 0 && slot < kAttributes,
              std::string(what) + " must be an attribute slot 0 to " +
                  std::to_string(kAttributes - 1));
}

// ControlScale and ExpressionScale share the device side: sf_scale with the value.
void PutScale(Packer& p, ScaleTarget target, float amount, int components, int into) {
    p.Require(std::isfinite(amount) && amount >= 0.0f && amount <= 1.0f,
              "amount must be in [0, 1]");
    p.Require(target != ScaleTarget::kOpacity || components == 1,
              "opacity is scaled by one component, got " + std::to_string(components));
    p.Require(target != ScaleTarget::kAttribute || components == 1,
              "an attribute takes one component, got " + std::to_string(components));
    if (target == ScaleTarget::kAttribute) RequireAttribute(p, into, "into");
    const float code = target == ScaleTarget::kOpacity ? 0.0f
                       : target == ScaleTarget::kColor ? 1.0f
                                                       : 2.0f;
    p.Put(code, amount, float(components), float(into));
}

// The statements that fill `float vars[]` for render expressions parsed with the sample
// variables, then `parameters.size()` parameters (their values put in the block here, one row
// each, from row `row` of the filter's), then the attributes of slots `attributes`; checks that
// the expressions were parsed so.
std::string RenderExpressionVariables(Packer& p, const std::vector<Expression>& expressions,
                                      const std::vector<float>& parameters,
                                      const std::vector<int>& attributes, int row) {
    const auto& vars = SampleVariableNames();
    const auto& names = expressions[0].parameters();
    for (const Expression& e : expressions) {
        p.Require(e.parameters() == names, "the expressions have different parameters");
        p.Require(names.size() >= vars.size() && std::equal(vars.begin(), vars.end(), names.begin()),
                  "'" + e.text() + "' was not parsed as a render expression " +
                      "(ParseRenderExpression)");
    }
    const std::size_t own = names.size() - vars.size();
    p.Require(parameters.size() + attributes.size() == own,
              "the expressions take " + std::to_string(own) + " parameter values and attributes, got " +
                  std::to_string(parameters.size() + attributes.size()));
    for (int slot : attributes) RequireAttribute(p, slot, "an attribute input");
    for (float v : parameters) p.Put(p.Finite(v, "a parameter"));
    std::string code = "        float vars[" + std::to_string(names.size()) + "];\n" +
                       "        sample_variables(P, s, dir, vars);\n";
    for (std::size_t i = 0; i < parameters.size(); ++i) {
        code += "        vars[" + std::to_string(vars.size() + i) + "] = (" + p.Block() + ")[" +
                std::to_string(row + int(i)) + "].x;\n";
    }
    for (std::size_t i = 0; i < attributes.size(); ++i) {
        code += "        vars[" + std::to_string(vars.size() + parameters.size() + i) +
                "] = s->att[" + std::to_string(attributes[i]) + "];\n";
    }
    return code;
}

template <>
struct Traits<ControlScale> {
    static constexpr const char* kName = "control";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const ControlScale& f, Packer& p) {
        const std::string slot = f.target == ScaleTarget::kOpacity ? p.Control(f.control, {1})
                                                                   : p.Control(f.control, {1, 3});
        PutScale(p, f.target, f.amount,
                 f.target == ScaleTarget::kAttribute ? 1 : f.control.components(), f.into);
        return "sf_scale(s, " + p.Block() + ", RENDER_CONTROL(" + slot + ", s));";
    }
};

template <>
struct Traits<ExpressionScale> {
    static constexpr const char* kName = "expression";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;  // for `gradient`, ndotl and ndotv
    static constexpr bool kLaneForm = false;
    static std::string Pack(const ExpressionScale& f, Packer& p) {
        const int n = int(f.expressions.size());
        p.Require(n == 1 || (n == 3 && f.target == ScaleTarget::kColor),
                  "takes 1 expression (or 3 for colour), got " + std::to_string(n));
        PutScale(p, f.target, f.amount, n, f.into);
        // The expression functions, and a call with the sample's variables, the parameters and
        // the attributes.
        std::string code = "{\n" + RenderExpressionVariables(p, f.expressions, f.parameters,
                                                              f.attribute_inputs, 1);
        std::string values;
        for (int k = 0; k < 4; ++k) {
            std::string v = "0.0f";
            if (k < n) {
                const std::string fn = p.UniqueName("render_expression", k);
                p.AddFunctions(RenderExpressionCode(f.expressions[std::size_t(k)], fn));
                v = fn + "(s->x, s->uvw, vars)";
            }
            values += (k ? ", " : "") + v;
        }
        code += "        sf_scale(s, " + p.Block() + ", (float4)(" + values + "));\n    }";
        return code;
    }
};

// Rasterises the widgets (documented at TransferFunction2D).
std::vector<cl_float4> Rasterise(const TransferFunction2D& f) {
    std::vector<cl_float4> table(std::size_t(f.value_bins) * std::size_t(f.gradient_bins));
    for (int g = 0; g < f.gradient_bins; ++g) {
        const float gv = f.gradient_max * float(g) / float(f.gradient_bins - 1);
        for (int v = 0; v < f.value_bins; ++v) {
            const float vv =
                f.value_min + (f.value_max - f.value_min) * float(v) / float(f.value_bins - 1);
            glm::vec3 color(0.0f);
            float opacity = 0.0f, best = 0.0f;
            for (const auto& w : f.widgets) {
                // Tent-shaped falloff over `softness` of each half-size, per axis.
                auto weight = [&](float x, float lo, float hi) {
                    const float c = 0.5f * (lo + hi), h = 0.5f * (hi - lo);
                    const float d = std::abs(x - c);
                    if (d > h) return 0.0f;
                    const float edge = h * w.softness;
                    return edge > 0.0f ? std::min(1.0f, (h - d) / edge) : 1.0f;
                };
                const float a = w.opacity * weight(vv, w.value_min, w.value_max) *
                                weight(gv, w.gradient_min, w.gradient_max);
                if (a > best) {
                    best = a;
                    color = w.color;
                }
                opacity += a;
            }
            const float a = std::min(opacity, 1.0f);  // colour premultiplied (sf_tf2d)
            table[std::size_t(g) * f.value_bins + v] =
                cl_float4{{color.x * a, color.y * a, color.z * a, a}};
        }
    }
    return table;
}

template <>
struct Traits<TransferFunction2D> {
    static constexpr const char* kName = "tf2d";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = false;
    static std::string Pack(const TransferFunction2D& f, Packer& p) {
        p.Require(!f.widgets.empty(), "needs at least one widget");
        p.Require(std::isfinite(f.value_min) && std::isfinite(f.value_max) &&
                      f.value_max > f.value_min,
                  "value_max must be above value_min");
        p.Require(std::isfinite(f.gradient_max) && f.gradient_max > 0.0f,
                  "gradient_max must be positive");
        p.Require(f.value_bins >= 2 && f.value_bins <= 4096 && f.gradient_bins >= 2 &&
                      f.gradient_bins <= 1024,
                  "value_bins must be 2 to 4096 and gradient_bins 2 to 1024");
        for (std::size_t i = 0; i < f.widgets.size(); ++i) {
            const auto& w = f.widgets[i];
            const std::string at = "widgets[" + std::to_string(i) + "]: ";
            p.Require(std::isfinite(w.value_min) && std::isfinite(w.value_max) &&
                          w.value_max > w.value_min && std::isfinite(w.gradient_min) &&
                          std::isfinite(w.gradient_max) && w.gradient_max > w.gradient_min,
                      at + "each range needs max above min");
            p.Require(Finite(w.color) && w.color.x >= 0 && w.color.y >= 0 && w.color.z >= 0,
                      at + "color must be finite and >= 0");
            p.Require(w.opacity >= 0.0f && w.opacity <= 1.0f && w.softness >= 0.0f &&
                          w.softness <= 1.0f,
                      at + "opacity and softness must be in [0, 1]");
        }
        p.Put(f.value_min, 1.0f / (f.value_max - f.value_min), 1.0f / f.gradient_max,
              float(f.value_bins));
        p.Put(float(f.gradient_bins));
        for (const cl_float4& e : Rasterise(f)) p.Put(e.s[0], e.s[1], e.s[2], e.s[3]);
        return "sf_tf2d(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<Hypertexture> {
    static constexpr const char* kName = "hypertexture";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;  // the sample's own normal, blended with the effect's
    static constexpr bool kLaneForm = true;
    static std::string Pack(const Hypertexture& h, Packer& p) {
        const Volume* volume = p.ctx().volume;
        p.Require(p.ctx().mode == RenderMode::kDvr, "hypertexture needs mode DVR");
        p.Require(volume != nullptr, "needs the rendered volume's distance channel (deferred CVG "
                                     "has none: materialise the term first)");
        p.Require(double(volume->geometry().VoxelCount()) < 2147483647.0,
                  "the volume has 2^31 voxels or more (its indices are 32-bit)");
        p.Require(volume->HasChannel(h.distance_channel),
                  "needs the distance channel '" + h.distance_channel +
                      "' (make it with DistanceVolume, signed, surface mode)");
        p.Require(std::isfinite(h.reach) && h.reach > 0, "reach must be positive");
        p.Require(std::isfinite(h.frequency) && h.frequency > 0, "frequency must be positive");
        p.Require(h.octaves >= 1 && h.octaves <= 16, "octaves must be 1 to 16");
        p.Require(std::isfinite(h.lacunarity) && h.lacunarity > 0 && std::isfinite(h.noise_gain) &&
                      h.noise_gain > 0,
                  "lacunarity and noise_gain must be positive");
        p.Require(std::isfinite(h.amplitude) && h.amplitude >= 0,
                  "amplitude must be finite and >= 0");
        p.Require(h.bias > 0 && h.bias < 1 && h.gain > 0 && h.gain < 1,
                  "bias and gain must be in (0, 1)");
        p.Require(h.density >= 0 && h.density <= 1, "density must be in [0, 1]");
        p.Require(std::isfinite(h.displacement) && h.displacement >= 0,
                  "displacement must be finite and >= 0");
        p.Require(Finite(h.up) && glm::length(h.up) > 1e-12f, "up must be non-zero");
        p.Require(std::isfinite(h.phase), "phase must be finite");
        p.Require(Finite(h.color_inner) && Finite(h.color_outer), "colours must be finite");
        // The grown box is marched sample by sample beyond the grid: keep it bounded.
        const float margin = h.reach * (1 + h.amplitude) + h.displacement;
        p.Require(margin <= 4.0f * glm::length(volume->WorldBounds().Extent()),
                  "reach plus displacement exceeds four times the volume's size");
        const std::string slot = p.OwnControl(
            ControlVolume::Stored(*volume, {h.distance_channel}), {1});
        // Where the density can be non-zero: within the ramp's reach of the surface, swept down by
        // the drips or up by the flames (turbulence reaches the sum of its octaves' gains).
        const glm::vec3 up = glm::normalize(h.up);
        float turbulence = 0.0f, amplitude = 1.05f;  // noise stays within about 1.04
        for (int i = 0; i < h.octaves; ++i, amplitude *= h.noise_gain) turbulence += amplitude;
        const glm::vec3 sweep = h.kind == Hypertexture::Kind::kMelt   ? -h.displacement * up
                                : h.kind == Hypertexture::Kind::kFire ? h.displacement * turbulence * up
                                                                      : glm::vec3(0.0f);
        p.MakesOpacity({h.distance_channel, h.reach * (1 + h.amplitude), sweep});
        const float kind = h.kind == Hypertexture::Kind::kShell  ? 1.0f
                           : h.kind == Hypertexture::Kind::kMelt ? 2.0f
                                                                 : 3.0f;
        p.Put(h.reach, h.frequency, h.amplitude, h.density);
        p.Put(h.bias, h.gain, h.displacement, h.lacunarity);
        p.Put(glm::normalize(h.up), kind);
        p.Put(h.color_inner, h.noise_gain);
        p.Put(h.color_outer, float(h.octaves));
        p.Put(p.ctx().voxel, h.phase);
        return "sf_hypertexture(P, s, dir, " + p.Block() + ", " + slot + "_c0);";
    }
};

float Thickness(const Packer& p, float thickness) {
    NonNegative(p, thickness, "thickness");
    return thickness > 0.0f ? thickness : p.ctx().step;
}

template <>
struct Traits<NprIntensity> {
    static constexpr const char* kName = "npr_shade";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;
    static constexpr bool kLaneForm = false;
    static std::string Pack(const NprIntensity& f, Packer& p) {
        RequireAttribute(p, f.into, "into");
        p.Put(float(f.into));
        return "sf_npr_intensity(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<SolidTexture> {
    static constexpr const char* kName = "texture";
    static constexpr Family kFamily = Family::kSample;
    static constexpr bool kGradient = true;  // an expression may read ndotl
    static constexpr bool kLaneForm = false;
    static std::string Pack(const SolidTexture& f, Packer& p) {
        using Pattern = SolidTexture::Pattern;
        p.Require(Finite(f.axis) && glm::length(f.axis) > 1e-12f, "axis must be a non-zero vector");
        p.Require(Finite(f.center), "center is not finite");
        p.Require(std::isfinite(f.period) && f.period > 0.0f, "period must be positive");
        NonNegative(p, f.turbulence, "turbulence");
        p.Require(f.octaves >= 1 && f.octaves <= 16, "octaves must be 1 to 16");
        p.Require(Finite(f.color_a) && Finite(f.color_b), "colours must be finite");
        p.Require(std::isfinite(f.density) && f.density >= 0.0f && f.density <= 4.0f,
                  "density must be 0 to 4");
        p.Require(f.density_attribute >= -1 && f.density_attribute < kAttributes,
                  "density_attribute must be -1 (none) or an attribute slot 0 to " +
                      std::to_string(kAttributes - 1));
        p.Require(std::isfinite(f.softness) && f.softness >= 0.0f && f.softness <= 1.0f,
                  "softness must be 0 to 1");
        if (f.value_range) {
            p.Require(std::isfinite(f.value_range->x) && std::isfinite(f.value_range->y) &&
                          f.value_range->x <= f.value_range->y,
                      "value_range must be finite, low to high");
        }
        p.Require((f.pattern == Pattern::kExpression) == f.expression.has_value(),
                  "the expression pattern, and only it, takes an expression");
        const float pattern = f.pattern == Pattern::kStripes   ? 0.0f
                              : f.pattern == Pattern::kRings   ? 1.0f
                              : f.pattern == Pattern::kChecker ? 2.0f
                              : f.pattern == Pattern::kNoise   ? 3.0f
                              : f.pattern == Pattern::kMarble  ? 4.0f
                                                               : 5.0f;
        const float target = f.target == SolidTexture::Target::kColor     ? 0.0f
                             : f.target == SolidTexture::Target::kOpacity ? 1.0f
                                                                          : 2.0f;
        p.Put(glm::normalize(f.axis), 1.0f / f.period);
        p.Put(f.center, f.turbulence);
        p.Put(f.color_a, pattern);
        p.Put(f.color_b, target);
        p.Put(f.density, float(f.density_attribute), f.softness, float(f.octaves));
        p.Put(f.value_range ? f.value_range->x : 0.0f, f.value_range ? f.value_range->y : 0.0f,
              f.value_range ? 1.0f : 0.0f);
        if (!f.expression) return "sf_texture(P, s, dir, " + p.Block() + ", 0.0f);";
        const std::string fn = p.UniqueName("texture_expression", 0);
        p.AddFunctions(RenderExpressionCode(*f.expression, fn));
        return "{\n" +
               RenderExpressionVariables(p, {*f.expression}, f.parameters, f.attribute_inputs, 6) +
               "        sf_texture(P, s, dir, " + p.Block() + ", " + fn +
               "(s->x, s->uvw, vars));\n    }";
    }
};

template <>
struct Traits<ClipPlane> {
    static constexpr const char* kName = "clip_plane";
    static constexpr Family kFamily = Family::kCutaway;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const ClipPlane& f, Packer& p) {
        p.Require(Finite(f.point), "point is not finite");
        p.Require(Finite(f.normal) && glm::length(f.normal) > 1e-12f,
                  "normal must be a non-zero vector");
        const glm::vec3 n = glm::normalize(f.normal);
        p.Put(n, glm::dot(n, f.point));
        p.Put(Thickness(p, f.thickness));
        return "cf_plane(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<CropBox> {
    static constexpr const char* kName = "crop_box";
    static constexpr Family kFamily = Family::kCutaway;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const CropBox& f, Packer& p) {
        p.Require(Finite(f.min) && Finite(f.max) && glm::all(glm::lessThan(f.min, f.max)),
                  "min must be below max on every axis");
        p.Put(f.min, Thickness(p, f.thickness));
        p.Put(f.max, 0.0f);
        return "cf_box(P, s, dir, " + p.Block() + ");";
    }
};

template <>
struct Traits<Displace> {
    static constexpr const char* kName = "displace";
    static constexpr Family kFamily = Family::kGeometry;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = false;
    static std::string Pack(const Displace& f, Packer& p) {
        const std::string slot = p.Control(f.control, {3});
        p.Put(p.Finite(f.amount, "amount"));
        return "gf_displace(s, " + p.Block() + ", RENDER_CONTROL(" + slot + ", s));";
    }
};

template <>
struct Traits<NormalDistort> {
    static constexpr const char* kName = "normal_distort";
    static constexpr Family kFamily = Family::kNormal;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const NormalDistort& f, Packer& p) {
        const std::string slot = p.Control(f.control, {3});
        p.Put(p.Finite(f.amount, "amount"));
        return "n = nf_distort(n, " + p.Block() + ", RENDER_CONTROL(" + slot + ", s));";
    }
};

template <>
struct Traits<Bump> {
    static constexpr const char* kName = "bump";
    static constexpr Family kFamily = Family::kNormal;
    static constexpr bool kGradient = false;
    static constexpr bool kLaneForm = true;
    static std::string Pack(const Bump& f, Packer& p) {
        const std::string slot = p.Control(f.control, {1});
        NonNegative(p, f.step, "step");
        const float step = f.step > 0.0f ? f.step : p.ctx().voxel;
        p.Put(p.Finite(f.amount, "amount"), step);
        // the step read from the block, so that a new step reuses the program
        return "n = nf_bump(n, " + p.Block() + ", RENDER_CONTROL_GRADIENT(" + slot + ", s, (" +
               p.Block() + ")[0].y));";
    }
};

}  // namespace

FilterProgram CompileFilters(const std::vector<RenderFilter>& filters, const FilterContext& ctx) {
    FilterProgram program;
    std::string bodies[4];
    for (std::size_t i = 0; i < filters.size(); ++i) {
        std::visit(
            [&](const auto& f) {
                using T = Traits<std::decay_t<decltype(f)>>;
                Packer packer(program, ctx, i);
                packer.set_name(T::kName);
                bodies[int(T::kFamily)] += "    " + T::Pack(f, packer) + "\n";
                program.gradient = program.gradient || T::kGradient;
                program.lane_form = program.lane_form && T::kLaneForm;
                switch (T::kFamily) {
                    case Family::kGeometry:
                        program.geometry = program.no_skip = true;
                        break;
                    case Family::kCutaway:
                        program.cutaway = true;
                        break;
                    case Family::kSample:
                        program.sample = true;
                        break;
                    case Family::kNormal:
                        program.normal = true;
                        break;
                }
                if constexpr (std::is_same_v<std::decay_t<decltype(f)>, TransferFunction2D>)
                    program.classifies = program.no_skip = true;
            },
            filters[i]);
    }
    std::string& code = program.code;
    // The control slots: the filters' control volumes, then unit controls.
    for (int k = 0; k < FilterProgram::kControlSlots; ++k) {
        const std::string name = "rc" + std::to_string(k);
        code += k < int(program.controls.size())
                    ? ControlCode(*program.controls[std::size_t(k)], name, nullptr,
                                  FilterShape{ctx.lanes, false})
                    : UnitControlCode(name);
    }
    code += program.functions;
    code += "VOLART_INLINE void geometry_filters(Sample* s, VPoint dir, FILTER_PARAMS) {\n" +
            bodies[0] + "}\n";
    code += "VOLART_INLINE void cutaway_filters(Sample* s, VPoint dir, FILTER_PARAMS) {\n" +
            bodies[1] + "}\n";
    code += "VOLART_INLINE void sample_filters(Sample* s, VPoint dir, FILTER_PARAMS) {\n" +
            bodies[2] + "}\n";
    code += "VOLART_INLINE VPoint normal_filters(const Sample* s, VPoint dir, VPoint n, "
            "FILTER_PARAMS) {\n" + bodies[3] + "    return n;\n}\n";
    if (program.block.empty()) program.block.push_back(cl_float4{});  // no empty buffers
    return program;
}

void BindFilterControls(Kernel& kernel, const FilterProgram& program, const Buffer& stand_in) {
    for (int k = 0; k < FilterProgram::kControlSlots; ++k) {
        if (k < int(program.controls.size()))
            BindControl(kernel, *program.controls[std::size_t(k)]);
        else
            BindUnitControl(kernel, stand_in);
    }
}

}  // namespace detail

const std::vector<std::string>& SampleVariableNames() {
    static const std::vector<std::string> kNames = {"t",  "value", "gradient", "vx",
                                                    "vy", "vz",    "lx",       "ly",
                                                    "lz", "ndotl", "ndotv"};
    return kNames;
}

Expression ParseRenderExpression(const std::string& text,
                                 const std::vector<std::string>& parameters) {
    std::vector<std::string> names = SampleVariableNames();
    for (const auto& p : parameters) {
        if (std::find(names.begin(), names.end(), p) != names.end())
            throw InvalidArgument("parameter '" + p + "' is the name of a sample variable");
        names.push_back(p);
    }
    return Expression::Parse(text, names);
}

const char* RenderFilterName(const RenderFilter& filter) {
    return std::visit([](const auto& f) { return detail::Traits<std::decay_t<decltype(f)>>::kName; },
                      filter);
}

}  // namespace volart
