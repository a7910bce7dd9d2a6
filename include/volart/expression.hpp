// Expressions (paper section 2.4): control volumes defined by a formula over the coordinates
// x, y, z (the point's position), u, v, w (normalised in the object's box) and named parameters.
// The text is parsed on the host into a tree and checked (names, arity, constant arguments); the
// device code is emitted from the tree alone, so the user's text never reaches a kernel. The
// language is described in docs/expressions.md.
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <vector>

#include "volart/volume.hpp"

namespace volart {

class Expression;

namespace detail {
// Internal (host/model/control_access.hpp): the control-volume code of expression components.
bool RunsInLanes(const Expression& e);
// Whether `e` calls a function on values of world x or u alone (FilterShape::rows).
bool HasColumnParts(const Expression& e);
std::string ExpressionComponentsCode(const std::vector<Expression>& components,
                                     const std::string& name, int lanes, bool yz_in_rows);
// Internal (host/render/render_filters.cpp): `float name(float3 p, float3 uvw, const float*
// params)` with the parameters in private memory (a render expression's per-sample variables).
std::string RenderExpressionCode(const Expression& e, const std::string& function_name);
}  // namespace detail

class Expression {
  public:
    // Parses `text`. `parameters` names the parameters the text may use, in the order of the
    // values given later (params[i] is `parameters[i]`). Throws InvalidArgument:
    //   - for a bad parameter list (not an identifier, a reserved name, a duplicate);
    //   - for a bad text, with the 1-based column of the problem: "col 14: unknown function
    //     'sine'" (syntax errors say what was expected and what was found; unknown names and
    //     functions, wrong argument counts, numbers out of float range, octaves that are not a
    //     constant integer from 1 to 16, an empty text, nesting deeper than 200 levels).
    static Expression Parse(const std::string& text,
                            const std::vector<std::string>& parameters = {});

    // Each text of `texts` parsed with the same `parameters` (a multi-variate control volume);
    // errors are prefixed with the 1-based component: "component 2: col 5: ...".
    static std::vector<Expression> ParseList(const std::vector<std::string>& texts,
                                             const std::vector<std::string>& parameters = {});

    // The host reference: the value at world point `xyz` and normalised point `uvw`, in double,
    // with the device's semantics (literals are rounded to float first, and jumps such as floor,
    // step, the comparisons and conditions are decided on float values, as on the device). Throws
    // InvalidArgument if `params` does not have one value per parameter.
    double Evaluate(glm::dvec3 xyz, glm::dvec3 uvw, const std::vector<double>& params = {}) const;

    // OpenCL C defining `float function_name(float3 p, float3 uvw, __global const float* params)`
    // (p: x y z, uvw: u v w, params[i]: parameter i), preceded by guarded helper functions (so
    // several expressions can be emitted into one program). Only generated names appear in it.
    // A kernel that reads it declares the prototype; if the expression uses noise functions, the
    // kernel must include "common/noise.clh" (the code stops the build with #error otherwise).
    // Throws InvalidArgument if `function_name` is not a plain identifier.
    std::string ToOpenCL(const std::string& function_name) const;

    const std::string& text() const;
    const std::vector<std::string>& parameters() const;
    // True when the value depends on none of x y z u v w and no parameter.
    bool IsConstant() const;
    // True when it calls noise, fbm, turbulence, bias or gain (see ToOpenCL).
    bool UsesNoise() const;

    struct Impl;

  private:
    friend std::string ToOpenCL(const std::vector<Expression>& components,
                                const std::string& function_name);
    friend bool detail::RunsInLanes(const Expression& e);
    friend bool detail::HasColumnParts(const Expression& e);
    friend std::string detail::RenderExpressionCode(const Expression& e,
                                                    const std::string& function_name);
    friend std::string detail::ExpressionComponentsCode(const std::vector<Expression>& components,
                                                        const std::string& name, int lanes,
                                                        bool yz_in_rows);
    explicit Expression(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
    std::shared_ptr<const Impl> impl_;  // immutable, so copies share it
};

// A multi-variate control volume's device function: OpenCL C defining
// `floatN function_name(float3 p, float3 uvw, __global const float* params)` with N = 2, 3 or 4
// (plain `float` for one component), component i being components[i] (emitted as
// `function_name_c<i>`). All components share one params array, so they must have been parsed with
// the same parameter list. Throws InvalidArgument for 0 or more than 4 components, differing
// parameter lists, or a bad name.
std::string ToOpenCL(const std::vector<Expression>& components, const std::string& function_name);

// Materialises `e` into channel `channel` of `volume` (created if missing): each voxel gets the
// value at its centre, x y z = origin + axes * index * spacing in the grid's own space (before the
// object transform, like Generate) and u v w = (index + 0.5) / size. `params` holds one value per
// parameter of `e`. NaN values (sqrt(-1)) are stored as they are: this is the expression itself,
// unlike an expression control volume (control.hpp), where NaN reads as 0. Throws
// InvalidArgument (before any device work) for the wrong number of values or a value that is not
// finite. The expression's program is built once per context.
void GenerateExpression(Volume& volume, const Expression& e, const std::vector<float>& params = {},
                        const std::string& channel = "geo");

}  // namespace volart
