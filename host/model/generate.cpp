// GenerateExpression: an expression materialised into a channel by kernels/model/generate.cl, with
// the expression's device function appended to the program (one build per expression).
#include <cmath>

#include "host/core/cl.hpp"
#include "volart/error.hpp"
#include "volart/expression.hpp"

namespace volart {

void GenerateExpression(Volume& volume, const Expression& e, const std::vector<float>& params,
                        const std::string& channel) {
    const auto& names = e.parameters();
    if (params.size() != names.size()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        throw InvalidArgument("expression '" + e.text() + "' takes " +
                              std::to_string(names.size()) + " parameter values" +
                              (list.empty() ? "" : " (" + list + ")") + ", got " +
                              std::to_string(params.size()));
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
        if (!std::isfinite(params[i]))
            throw InvalidArgument("expression parameter '" + names[i] + "' is not finite");
    }
    const std::string code = e.ToOpenCL("volart_expression");
    Context& context = volume.context();
    const float dummy = 0.0f;
    Buffer values = params.empty() ? context.Upload(&dummy, sizeof dummy)
                                   : context.Upload(params.data(), params.size() * sizeof(float));
    const auto rows = detail::AffineRows(volume.geometry().IndexToSpace());
    if (!volume.HasChannel(channel)) volume.AddChannel(channel);
    detail::Kernel(context, "model/generate", "generate_expression", {}, code)
        .Args(volume.channel(channel), detail::Int4(volume.geometry().size), rows[0], rows[1],
              rows[2], values)
        .Launch3D(volume.geometry().size);
    // `values` is released while the kernel may still run: OpenCL keeps it until the kernel ends.
}

}  // namespace volart
