// Control volumes: the three kinds, checked when made, and the device function each one becomes
// (kernels/common/control.clh describes the calling convention).
#include <cmath>

#include "host/model/control_access.hpp"
#include "volart/error.hpp"

namespace volart {

struct ControlVolume::Impl {
    Kind kind = Kind::kStored;
    Context* context = nullptr;
    int components = 0;
    const Volume* volume = nullptr;     // kStored
    std::vector<std::string> channels;  // kStored
    Boundary boundary = Boundary::kClamp;
    std::vector<Expression> expressions;  // kExpression
    std::vector<Procedure> procedures;    // kProcedure
    Buffer params;  // kExpression: values (one float if none); kProcedure: ProcedureParams each
};

namespace {

std::string Join(const std::vector<std::string>& items) {
    std::string s;
    for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
    return s;
}

void CheckCount(std::size_t n, const char* what) {
    if (n < 1 || n > 4) {
        throw InvalidArgument(std::string("control volume: ") + std::to_string(n) + " " + what +
                              ", want 1 to 4 (one per component)");
    }
}

Buffer Dummy(Context& context) {
    const float zero = 0.0f;
    return context.Upload(&zero, sizeof zero);
}

// "VFLOAT4(a, b, (vfloat)0.0f, (vfloat)0.0f)" from up to four component expressions.
std::string Float4Of(const std::vector<std::string>& parts) {
    std::string s = "VFLOAT4(";
    for (int i = 0; i < 4; ++i)
        s += (i ? ", " : "") + (i < int(parts.size()) ? parts[i] : std::string("(vfloat)0.0f"));
    return s + ")";
}

}  // namespace

ControlVolume ControlVolume::Stored(const Volume& volume, std::vector<std::string> channels,
                                    Boundary boundary) {
    CheckCount(channels.size(), "channels");
    for (const auto& c : channels) volume.channel(c);  // throws, naming the channels there are
    auto impl = std::make_shared<Impl>();
    impl->kind = Kind::kStored;
    impl->context = &volume.context();
    impl->components = int(channels.size());
    impl->volume = &volume;
    impl->channels = std::move(channels);
    impl->boundary = boundary;  // no params buffer: channel 0 stands in (no upload)
    return ControlVolume(std::move(impl));
}

ControlVolume ControlVolume::Expressions(Context& context, std::vector<Expression> components,
                                         std::vector<float> params) {
    CheckCount(components.size(), "expressions");
    const auto& names = components[0].parameters();
    for (std::size_t i = 1; i < components.size(); ++i) {
        if (components[i].parameters() != names) {
            throw InvalidArgument("control volume: expression " + std::to_string(i + 1) +
                                  " has other parameters than expression 1");
        }
    }
    if (params.size() != names.size()) {
        throw InvalidArgument("control volume: the expression list takes " +
                              std::to_string(names.size()) + " parameter values" +
                              (names.empty() ? "" : " (" + Join(names) + ")") + ", got " +
                              std::to_string(params.size()));
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
        if (!std::isfinite(params[i]))
            throw InvalidArgument("control volume: parameter '" + names[i] + "' is not finite");
    }
    auto impl = std::make_shared<Impl>();
    impl->kind = Kind::kExpression;
    impl->context = &context;
    impl->components = int(components.size());
    impl->expressions = std::move(components);
    impl->params = params.empty() ? Dummy(context)
                                  : context.Upload(params.data(), params.size() * sizeof(float));
    return ControlVolume(std::move(impl));
}

ControlVolume ControlVolume::Procedures(Context& context, std::vector<Procedure> components) {
    CheckCount(components.size(), "procedures");
    std::vector<detail::ProcedureParams> packed;
    for (const auto& p : components) packed.push_back(detail::PackProcedure(p));
    auto impl = std::make_shared<Impl>();
    impl->kind = Kind::kProcedure;
    impl->context = &context;
    impl->components = int(components.size());
    impl->procedures = std::move(components);
    impl->params = context.Upload(packed.data(), packed.size() * sizeof(packed[0]));
    return ControlVolume(std::move(impl));
}

ControlVolume::Kind ControlVolume::kind() const { return impl_->kind; }
int ControlVolume::components() const { return impl_->components; }
Context& ControlVolume::context() const { return *impl_->context; }

std::string ControlVolume::Describe() const {
    std::vector<std::string> parts;
    switch (impl_->kind) {
        case Kind::kStored:
            return "stored volume channels (" + Join(impl_->channels) + ")";
        case Kind::kExpression:
            for (const auto& e : impl_->expressions) parts.push_back(e.text());
            return "expression [" + Join(parts) + "]";
        case Kind::kProcedure:
            for (const auto& p : impl_->procedures) parts.push_back(ProcedureKindName(p.kind));
            return "procedure (" + Join(parts) + ")";
    }
    return {};
}

namespace detail {

TargetGrid MakeTargetGrid(const Volume& volume) {
    return MakeTargetGrid(volume, volume.IndexToWorld());
}

TargetGrid MakeTargetGrid(const Volume& volume, const glm::mat4& index_to_point) {
    TargetGrid g{};
    const auto rows = AffineRows(index_to_point);
    for (int r = 0; r < 3; ++r) g.i2w[r] = rows[r];
    g.size = Int4(volume.geometry().size);
    return g;
}

// Must match ControlInfo in kernels/common/control.clh.
struct ControlInfo {
    cl_float4 w2i[3];
    cl_int4 size;
    cl_int zero_outside, pad0, pad1, pad2;
};

namespace {

// The opening of control function `name`'s definition, as CONTROL_DECLARE declares it.
std::string ControlHead(const std::string& name) { return "CONTROL_DECLARE(" + name + ") {\n"; }

}  // namespace

bool GathersInLanes(const Volume& volume) {
    const glm::ivec3 n = volume.geometry().size;
    return n.x >= 2 && double(n.x) * double(n.y) * double(n.z) < 2147483647.0;
}

bool ReadsVoxelByVoxel(const ControlVolume& control, const Volume* target) {
    const auto& c = control.impl();
    return c.kind == ControlVolume::Kind::kStored && target &&
           target->geometry().size == c.volume->geometry().size &&
           target->IndexToWorld() == c.volume->IndexToWorld();
}

std::string ControlCode(const ControlVolume& control, const std::string& name, const Volume* target,
                        const FilterShape& shape) {
    const auto& c = control.impl();
    std::string body;
    std::vector<std::string> parts;
    const auto no_nan = [](const std::string& v) { return "control_no_nan(" + v + ")"; };
    switch (c.kind) {
        case ControlVolume::Kind::kStored: {
            const bool direct = ReadsVoxelByVoxel(control, target);
            for (int k = 0; k < c.components; ++k) {
                const std::string buf = name + "_c" + std::to_string(k);
                parts.push_back(
                    no_nan(direct ? "row_load(" + buf + ", t->at, t->count)"
                                  : "control_stored_read(" + buf + ", &" + name + "_info, t->p)"));
            }
            break;
        }
        case ControlVolume::Kind::kExpression: {
            const std::string fn = name + "_expression";
            body = ExpressionComponentsCode(c.expressions, fn, shape.lanes, shape.yz_in_rows);
            const std::string at = shape.lanes > 1 ? "(t, " : "(t->p, t->uvw, ";
            for (int k = 0; k < c.components; ++k)
                parts.push_back(no_nan(fn + "_c" + std::to_string(k) + at + name + "_params)"));
            return body + ControlHead(name) + "    return " + Float4Of(parts) + ";\n}\n";
        }
        case ControlVolume::Kind::kProcedure: {
            body = "    __global const ProcedureParams* P = (__global const ProcedureParams*)" +
                   name + "_params;\n";
            for (int k = 0; k < c.components; ++k) {
                parts.push_back(no_nan(ProcedureFunction(c.procedures[k].kind) + "(P + " +
                                       std::to_string(k) + ", t->p)"));
            }
            break;
        }
    }
    return ControlHead(name) + body + "    return " + Float4Of(parts) + ";\n}\n";
}

namespace {

// The rows a work-item in lanes walks (FilterShape::rows), unrolled (FOR_TARGET_ROWS): 4 where
// `control` computes something from world x alone, a procedure or an expression that
// HasColumnParts, on a grid where world x is the same in every row of a column; else 1, since
// unrolled rows cost build time (tests/model/test_chain.cpp's random chains built in twice the
// time with 4 rows everywhere) and save nothing. Scale by 0.75 + 0.25 sin(z / 7) cos(x / 11) at
// 256^3 on the Zen 1 EPYC, 8 lanes: 1.7-2.2x the time of a stored factor at 1 row, 0.9-1.0x at 4
// (docs/performance.md, "Rows and runs of cells").
int RowsFor(const FilterShape& shape, const ControlVolume* control) {
    if (!control || shape.lanes == 1 || !shape.x_in_columns) return 1;
    const auto& c = control->impl();
    bool column_parts = c.kind == ControlVolume::Kind::kProcedure;
    for (const auto& e : c.expressions) column_parts = column_parts || HasColumnParts(e);
    return column_parts ? 4 : 1;
}

}  // namespace

FilterShape FilterShapeOf(const Volume& volume, const TargetGrid& grid,
                          const ControlVolume* control) {
    FilterShape shape;
    // Index x moves world y and z by the grid's i2w[1].x and i2w[2].x.
    shape.yz_in_rows = grid.i2w[1].s[0] == 0.0f && grid.i2w[2].s[0] == 0.0f;
    // Index y and z move world x by i2w[0].y and i2w[0].z.
    shape.x_in_columns = grid.i2w[0].s[1] == 0.0f && grid.i2w[0].s[2] == 0.0f;
    const int lanes = volume.context().filter_lanes();
    if (lanes == 1 || !GathersInLanes(volume)) return shape;
    if (control) {
        const auto& c = control->impl();
        if (c.kind == ControlVolume::Kind::kStored && !GathersInLanes(*c.volume)) return shape;
        for (const auto& e : c.expressions)
            if (!RunsInLanes(e)) return shape;
    }
    shape.lanes = lanes;
    shape.rows = RowsFor(shape, control);
    return shape;
}

bool ReadsAnywhereInLanes(const ControlVolume& control) {
    const auto& c = control.impl();
    switch (c.kind) {
        case ControlVolume::Kind::kStored:
            return GathersInLanes(*c.volume);
        case ControlVolume::Kind::kProcedure:
            return true;
        case ControlVolume::Kind::kExpression:
            return false;
    }
    return false;
}

const Volume* StoredVolume(const ControlVolume& control) {
    const auto& c = control.impl();
    return c.kind == ControlVolume::Kind::kStored ? c.volume : nullptr;
}

const std::vector<std::string>& StoredChannels(const ControlVolume& control) {
    return control.impl().channels;
}

std::string LanesOption(const FilterShape& shape) {
    return " -DLANES=" + std::to_string(shape.lanes) +
           " -DTARGET_ROWS=" + std::to_string(shape.rows) +
           " -DTARGET_X_IN_COLUMNS=" + std::to_string(int(shape.x_in_columns));
}

bool ReadsBuffer(const ControlVolume& control, const Buffer& buffer) {
    const auto& c = control.impl();
    if (c.kind != ControlVolume::Kind::kStored) return false;
    for (const auto& name : c.channels)
        if (c.volume->channel(name).impl() == buffer.impl()) return true;
    return false;
}

std::string UnitControlCode(const std::string& name) {
    return ControlHead(name) + "    return " + Float4Of({"(vfloat)1.0f"}) + ";\n}\n";
}

void BindUnitControl(Kernel& kernel, const Buffer& stand_in) {
    const ControlInfo info{};
    kernel.Args(stand_in, stand_in, stand_in, stand_in, stand_in, info);
}

void BindControl(Kernel& kernel, const ControlVolume& control) {
    const auto& c = control.impl();
    ControlInfo info{};
    if (c.kind != ControlVolume::Kind::kStored) {
        kernel.Args(c.params, c.params, c.params, c.params, c.params, info);
        return;
    }
    const Volume& v = *c.volume;
    const auto rows = AffineRows(v.WorldToIndex());
    for (int r = 0; r < 3; ++r) info.w2i[r] = rows[r];
    info.size = Int4(v.geometry().size);
    info.zero_outside = c.boundary == ControlVolume::Boundary::kZero;
    const Buffer* buffers[4];
    for (int k = 0; k < 4; ++k) buffers[k] = &v.channel(c.channels[k < c.components ? k : 0]);
    kernel.Args(*buffers[0], *buffers[1], *buffers[2], *buffers[3], *buffers[0], info);
}

void CheckControl(const ControlVolume& control, int want, const Volume& volume,
                  const std::string& filter) {
    if (control.components() != want) {
        throw InvalidArgument(filter + ": the control volume (" + control.Describe() + ") has " +
                              std::to_string(control.components()) + " component" +
                              (control.components() == 1 ? "" : "s") + ", " + filter + " needs " +
                              std::to_string(want));
    }
    if (&control.context() != &volume.context())
        throw InvalidArgument(filter + ": the control volume belongs to another context");
}

}  // namespace detail
}  // namespace volart
