// CVG terms: building and printing them, their bounds, the OpenCL C of their shape, and the
// materialising and probing passes of kernels/model/cvg.cl.
#include "host/model/cvg.hpp"

#include <algorithm>
#include <cmath>

#include "host/model/control_access.hpp"
#include "volart/error.hpp"

namespace volart {
namespace {

// By CvgOp, in the enum's order.
constexpr const char* kOpNames[] = {"union", "intersection", "difference", "blend"};
constexpr const char* kOpSymbols[] = {"|", "&", "-", "+"};

}  // namespace

const char* CvgOpName(CvgOp op) { return kOpNames[int(op)]; }

CvgOp ParseCvgOp(const std::string& name) {
    for (int i = 0; i < 4; ++i)
        if (name == kOpNames[i]) return CvgOp(i);
    throw InvalidArgument("unknown CVG operator '" + name +
                          "' (expected union, intersection, difference or blend)");
}

CvgTree CvgTree::Leaf(const Volume& object, std::string name) {
    if (name.empty()) throw InvalidArgument("a CVG leaf needs a name");
    for (const char* c : {"geo", "opacity", "red", "green", "blue"}) {
        if (!object.HasChannel(c)) {
            throw InvalidArgument("CVG object '" + name + "' has no channel '" + c +
                                  "' (a CVG object needs geo, opacity, red, green and blue: run "
                                  "Classify on it first)");
        }
    }
    CvgTree t;
    t.nodes_.push_back(Node{});
    t.leaves_.push_back(&object);
    t.names_.push_back(std::move(name));
    return t;
}

CvgTree CvgTree::Apply(CvgOp op, CvgTree a, CvgTree b) {
    const int leaves = a.leaf_count() + b.leaf_count();
    if (leaves > kMaxLeaves) {
        throw InvalidArgument(std::string("CVG ") + CvgOpName(op) + " of " + a.ToString() +
                              " and " + b.ToString() + " would have " + std::to_string(leaves) +
                              " leaves; one term takes at most " + std::to_string(kMaxLeaves));
    }
    if (&a.leaves_[0]->context() != &b.leaves_[0]->context()) {
        throw InvalidArgument(std::string("CVG ") + CvgOpName(op) + " of " + a.ToString() +
                              " and " + b.ToString() + ": the objects live in different Contexts");
    }
    CvgTree t = std::move(a);
    const int node_offset = int(t.nodes_.size());
    const int leaf_offset = t.leaf_count();
    for (Node n : b.nodes_) {
        if (n.leaf) {
            n.index += leaf_offset;
        } else {
            n.a += node_offset;
            n.b += node_offset;
        }
        t.nodes_.push_back(n);
    }
    t.leaves_.insert(t.leaves_.end(), b.leaves_.begin(), b.leaves_.end());
    t.names_.insert(t.names_.end(), b.names_.begin(), b.names_.end());
    Node root;
    root.leaf = false;
    root.op = op;
    root.a = node_offset - 1;
    root.b = int(t.nodes_.size()) - 1;
    t.nodes_.push_back(root);
    if (op == CvgOp::kIntersection) t.WorldBounds();  // an empty overlap throws now
    return t;
}

std::string CvgTree::NodeString(int node) const {
    const Node& n = nodes_[node];
    if (n.leaf) return names_[n.index];
    return "(" + NodeString(n.a) + " " + kOpSymbols[int(n.op)] + " " + NodeString(n.b) + ")";
}

std::string CvgTree::ToString() const { return NodeString(int(nodes_.size()) - 1); }

std::string CvgTree::ToOpenCL() const { return detail::CvgCode(*this, {}); }

Bounds CvgTree::NodeBounds(int node) const {
    const Node& n = nodes_[node];
    if (n.leaf) return leaves_[n.index]->WorldBounds();
    const Bounds a = NodeBounds(n.a), b = NodeBounds(n.b);
    switch (n.op) {
        case CvgOp::kUnion:
        case CvgOp::kBlend:
            return Bounds{glm::min(a.min, b.min), glm::max(a.max, b.max)};
        case CvgOp::kDifference:
            return a;
        case CvgOp::kIntersection:
            break;
    }
    const Bounds overlap{glm::max(a.min, b.min), glm::min(a.max, b.max)};
    if (glm::any(glm::greaterThanEqual(overlap.min, overlap.max))) {
        throw InvalidArgument("CVG intersection " + NodeString(node) +
                              ": the operands' boxes do not overlap");
    }
    return overlap;
}

Bounds CvgTree::WorldBounds() const { return NodeBounds(int(nodes_.size()) - 1); }

VolumeGeometry CvgTree::DefaultGrid() const {
    const Bounds b = WorldBounds();
    float spacing = leaves_[0]->MinWorldSpacing();
    for (const Volume* v : leaves_) spacing = std::min(spacing, v->MinWorldSpacing());
    VolumeGeometry g;
    g.spacing = glm::vec3(spacing);
    // A voxel's box is its centre +-0.5 voxel, so n voxels cover n * spacing; the slack absorbs
    // rounding of extents that are whole multiples of the spacing.
    const glm::vec3 voxels = glm::ceil(b.Extent() / spacing - 1e-3f);
    g.size = glm::max(glm::ivec3(voxels), glm::ivec3(1));
    g.origin = b.Center() - 0.5f * spacing * glm::vec3(g.size - 1);
    return g;
}

namespace detail {

std::string CvgCode(const CvgTree& tree, const std::vector<bool>& voxel_leaves) {
    std::string code =
        "VOLART_INLINE CvgValue cvg_sample(VPoint x, size_t at, int count,\n"
        "                                  __global const float4* table, CVG_LEAF_PARAM(0),\n"
        "                                  CVG_MORE_LEAF_PARAMS) {\n";
    const auto& nodes = tree.nodes();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const CvgTree::Node& n = nodes[i];
        const std::string v = "v" + std::to_string(i);
        if (n.leaf) {
            const std::string leaf = std::to_string(n.index);
            const bool voxel = std::size_t(n.index) < voxel_leaves.size() && voxel_leaves[n.index];
            code += "    const CvgValue " + v + " = cvg_with_id(" +
                    (voxel ? "cvg_leaf_voxel(at, count, " : "cvg_leaf(x, table, " + leaf + ", ") +
                    "CVG_LEAF_ARG(" + leaf + ")), " + leaf + ");\n";
        } else {
            code += "    const CvgValue " + v + " = cvg_" + CvgOpName(n.op) + "(v" +
                    std::to_string(n.a) + ", v" + std::to_string(n.b) + ");\n";
        }
    }
    return code + "    return v" + std::to_string(nodes.size() - 1) + ";\n}\n";
}

Context& CheckCvg(const CvgTree& tree, const VolumeGeometry& grid, const Context* context) {
    Volume::CheckGeometry(grid);
    tree.WorldBounds();
    Context& leaves = tree.objects()[0]->context();
    if (context && context != &leaves) {
        throw InvalidArgument("CVG term " + tree.ToString() +
                              ": the context given is not the objects' context");
    }
    return leaves;
}

Buffer CvgTable(Context& context, const CvgTree& tree, const glm::mat4& index_to_world) {
    std::vector<cl_float4> table;
    for (const cl_float4& row : AffineRows(index_to_world)) table.push_back(row);
    for (const Volume* v : tree.objects()) {
        for (const cl_float4& row : AffineRows(v->WorldToIndex())) table.push_back(row);
        table.push_back(Float4(glm::vec3(v->geometry().size)));
    }
    return context.Upload(table.data(), table.size() * sizeof(cl_float4));
}

void BindCvgLeaves(Kernel& kernel, const CvgTree& tree, int first) {
    const auto& objects = tree.objects();
    const Buffer& unused = objects[0]->channel("geo");
    for (int i = first; i < CvgTree::kMaxLeaves; ++i) {
        if (i < int(objects.size())) {
            const Volume& v = *objects[i];
            kernel.Args(v.channel("geo"), v.channel("opacity"), v.channel("red"),
                        v.channel("green"), v.channel("blue"));
        } else {
            kernel.Args(unused, unused, unused, unused, unused);
        }
    }
}

}  // namespace detail

Volume MaterialiseCvg(Context& context, const CvgTree& tree, const VolumeGeometry& grid) {
    detail::CheckCvg(tree, grid, &context);
    Volume out(context, grid);
    MaterialiseCvg(tree, out);
    return out;
}

void MaterialiseCvg(const CvgTree& tree, Volume& out) {
    Context& context = out.context();
    detail::CheckCvg(tree, out.geometry(), &context);
    const glm::mat4 i2w = out.IndexToWorld();
    std::vector<bool> voxel_leaves;
    for (const Volume* leaf : tree.objects()) {
        if (leaf == &out) {
            throw InvalidArgument("CVG term " + tree.ToString() +
                                  ": the output volume is one of its leaves");
        }
        voxel_leaves.push_back(leaf->geometry().size == out.geometry().size &&
                               leaf->IndexToWorld() == i2w);
    }
    for (const char* c : {"geo", "opacity", "red", "green", "blue"})
        if (!out.HasChannel(c)) out.AddChannel(c);
    const Buffer table = detail::CvgTable(context, tree, i2w);
    // Lanes where every grid it gathers from allows them (common/lanes.clh).
    int lanes = detail::GathersInLanes(out) ? context.filter_lanes() : 1;
    for (const Volume* leaf : tree.objects())
        if (!detail::GathersInLanes(*leaf)) lanes = 1;
    detail::Kernel kernel(context, "model/cvg", "cvg_materialise",
                          detail::LanesOption({lanes, false}), detail::CvgCode(tree, voxel_leaves));
    kernel.Args(table);
    detail::BindCvgLeaves(kernel, tree, 0);
    kernel.Args(detail::Int4(out.geometry().size), out.channel("geo"), out.channel("opacity"),
                out.channel("red"), out.channel("green"), out.channel("blue"));
    kernel.LaunchRows(out.geometry().size, lanes);
    // `table` is released while the kernel may still run: OpenCL keeps it until the kernel ends.
}

std::vector<CvgSample> ProbeCvg(const CvgTree& tree, const VolumeGeometry& grid,
                                const std::vector<glm::vec3>& index_points) {
    Context& context = detail::CheckCvg(tree, grid);
    if (index_points.empty()) return {};
    std::vector<cl_float4> points;
    for (const glm::vec3& p : index_points) points.push_back(detail::Float4(p));
    const Buffer table = detail::CvgTable(context, tree, grid.IndexToSpace());
    const Buffer device_points = context.Upload(points.data(), points.size() * sizeof(cl_float4));
    Buffer out = context.Allocate(points.size() * sizeof(CvgSample));
    detail::Kernel kernel(context, "model/cvg", "cvg_probe", {}, tree.ToOpenCL());
    kernel.Args(table);
    detail::BindCvgLeaves(kernel, tree, 0);
    kernel.Args(device_points, cl_int(points.size()), out);
    kernel.Launch1D(points.size());
    std::vector<CvgSample> samples(points.size());
    static_assert(sizeof(CvgSample) == 5 * sizeof(float), "CvgSample is the kernel's 5 floats");
    context.Download(out, samples.data(), samples.size() * sizeof(CvgSample));
    return samples;
}

}  // namespace volart
