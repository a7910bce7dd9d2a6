// FilterChain (include/volart/chain.hpp): the steps checked, then run one by one as their filters,
// or fused: each run of steps whose kernel arguments fit the device becomes one kernel, generated
// here from the steps' code and appended to kernels/model/chain.cl. A channel lives in a register
// of the kernel from its first read or write to its last; it is loaded where a step first reads
// it and stored at the end unless it is a temporary no later kernel reads.
#include "volart/chain.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "host/model/control_access.hpp"
#include "host/model/cvg.hpp"
#include "volart/error.hpp"
#include "volart/model.hpp"

namespace volart {

struct ChainControl::Impl {
    std::optional<ControlVolume> control;  // else `own`
    std::vector<std::string> own;          // channels of the chain's volume
    int components() const { return control ? control->components() : int(own.size()); }
};

ChainControl::ChainControl(ControlVolume control)
    : impl_(std::make_shared<Impl>(Impl{std::move(control), {}})) {}

ChainControl ChainControl::Own(std::vector<std::string> channels) {
    if (channels.empty() || channels.size() > 4) {
        throw InvalidArgument("chain control: " + std::to_string(channels.size()) +
                              " channels, want 1 to 4 (one per component)");
    }
    return ChainControl(std::make_shared<Impl>(Impl{std::nullopt, std::move(channels)}));
}

namespace {

const char* const kComponent[4] = {"x", "y", "z", "w"};

// The register of a channel in a kernel's code.
using RegisterOf = std::function<std::string(const std::string&)>;

// One step: the filter it stands for, as code on registers and as that filter run alone.
struct Step {
    virtual ~Step() = default;
    std::string name;          // "step 2 (lookup)", for messages and the kernel's comments
    ChainControl::Impl input;  // its control volume, or channels of the chain's volume
    bool keep_nan = false;     // the control's NaN reaches the step (Classify)

    // The channels it writes, and those it reads besides its control.
    virtual std::vector<std::string> Writes() const = 0;
    virtual std::vector<std::string> Reads() const { return {}; }
    // Whether it runs in lanes (common/lanes.clh), the OpenCL C its code calls and the build
    // options of a kernel holding it.
    virtual bool InLanes() const { return true; }
    virtual std::string Definitions() const { return {}; }
    virtual std::string Options() const { return {}; }
    // Statements applying the step to the registers, its control's value being the VFloat4 `c`
    // and its own kernel parameters named with prefix `p`.
    virtual std::string Code(const std::string& p, const RegisterOf& reg) const = 0;
    virtual std::string Params(const std::string& /*p*/) const { return {}; }
    virtual std::size_t ParamBytes() const { return 0; }
    virtual void Bind(detail::Kernel& /*kernel*/) const {}
    // The filter alone; `control` is null for a step that reads none.
    virtual void RunAlone(Volume& volume, const ControlVolume* control) const = 0;
};

struct ScaleStep : Step {
    std::string channel;
    std::vector<std::string> Writes() const override { return {channel}; }
    std::vector<std::string> Reads() const override { return {channel}; }
    std::string Code(const std::string&, const RegisterOf& reg) const override {
        return reg(channel) + " = " + reg(channel) + " * c.x;\n";  // as kernels/model/scale.cl
    }
    void RunAlone(Volume& volume, const ControlVolume* control) const override {
        volart::Scale(volume, channel, *control);
    }
};

struct LookupStep : Step {
    const DeviceTransferFunction* lut = nullptr;
    std::vector<LookupTarget> targets;
    std::vector<std::string> Writes() const override {
        std::vector<std::string> w;
        for (const auto& t : targets) w.push_back(t.channel);
        return w;
    }
    std::string Code(const std::string& p, const RegisterOf& reg) const override {
        std::string s = "const TableEntry e = tf_entry(" + p + "size, " + p + "lo, " + p +
                        "inv_range, c.x, " + (keep_nan ? "true" : "false") + ");\n";
        for (const auto& t : targets) {
            s += reg(t.channel) + " = tf_component(" + p + "table, " + p + "pairs, " + p +
                 "size, e, " + std::to_string(int(t.component)) + ");\n";
        }
        return s;
    }
    std::string Params(const std::string& p) const override {
        return ", __global const float* " + p + "table, __global const float* " + p +
               "pairs, const int " + p + "size, const float " + p + "lo, const float " + p +
               "inv_range";
    }
    std::size_t ParamBytes() const override { return 2 * 8 + 3 * 4; }
    void Bind(detail::Kernel& kernel) const override {
        kernel.Args(lut->table(), lut->entry_pairs(), cl_int(DeviceTransferFunction::kTableSize),
                    lut->lo(), lut->inv_range());
    }
    void RunAlone(Volume& volume, const ControlVolume* control) const override {
        if (keep_nan)
            volart::Classify(volume, *lut, input.own[0]);
        else
            volart::Lookup(volume, *control, *lut, targets);
    }
};

struct MaterialiseStep : Step {
    std::vector<std::string> channels;
    std::vector<std::string> Writes() const override { return channels; }
    std::string Code(const std::string&, const RegisterOf& reg) const override {
        std::string s;
        for (std::size_t k = 0; k < channels.size(); ++k)
            s += reg(channels[k]) + " = c." + kComponent[k] + ";\n";
        return s;
    }
    void RunAlone(Volume& volume, const ControlVolume* control) const override {
        volart::Materialise(volume, *control, channels);
    }
};

// f_CVG: the five channels from the tree at the voxel centres, as kernels/model/cvg.cl computes
// them (the same index points, through cvg_at_index).
struct CvgStep : Step {
    explicit CvgStep(const CvgTree& t) : tree(t) {}
    CvgTree tree;
    Buffer table;                    // detail::CvgTable for the chain's volume
    std::vector<bool> voxel_leaves;  // leaves on the volume's grid
    std::vector<std::string> Writes() const override {
        return {"geo", "opacity", "red", "green", "blue"};
    }
    bool InLanes() const override {
        for (const Volume* leaf : tree.objects())
            if (!detail::GathersInLanes(*leaf)) return false;
        return true;
    }
    std::string Definitions() const override { return detail::CvgCode(tree, voxel_leaves); }
    std::string Options() const override { return " -DCHAIN_CVG=1"; }
    std::string Code(const std::string& p, const RegisterOf& reg) const override {
        std::string s =
            "const VPoint index = VPOINT((float)((int)get_global_id(0) * LANES) + VLANE, "
            "(vfloat)(float)y, (vfloat)(float)z);\n"
            "const CvgValue v = cvg_at_index(index, t.at, t.count, " +
            p + "table, CVG_LEAF_ARG(0), CVG_MORE_LEAF_ARGS);\n";
        for (const auto& c : Writes()) s += reg(c) + " = v." + c + ";\n";
        return s;
    }
    std::string Params(const std::string& p) const override {
        return ", __global const float4* " + p + "table, CVG_LEAF_PARAM(0), CVG_MORE_LEAF_PARAMS";
    }
    std::size_t ParamBytes() const override { return 8 + 5 * 8 * CvgTree::kMaxLeaves; }
    void Bind(detail::Kernel& kernel) const override {
        kernel.Args(table);
        detail::BindCvgLeaves(kernel, tree, 0);
    }
    void RunAlone(Volume& volume, const ControlVolume*) const override {
        MaterialiseCvg(tree, volume);
    }
};

// The bytes of a control volume's kernel parameters (CONTROL_ARGS: five pointers and a
// ControlInfo of 80 bytes), and of a channel's pointer.
constexpr std::size_t kControlParamBytes = 5 * 8 + 80;
constexpr std::size_t kPointerBytes = 8;

std::string Join(const std::set<std::string>& items) {
    std::string s;
    for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
    return s;
}

}  // namespace

struct FilterChain::Impl {
    Volume* volume;
    std::vector<std::unique_ptr<Step>> steps;
    std::set<std::string> temporary;

    // Takes `step`, checking its control volume (null: it reads none) as the filter `filter`
    // checks it.
    void Add(std::unique_ptr<Step> step, const ChainControl* control, int arity,
             const std::string& filter) {
        step->name = "step " + std::to_string(steps.size() + 1) + " (" + filter + ")";
        if (control && control->impl().control) {
            const ControlVolume& c = *control->impl().control;
            detail::CheckControl(c, arity, *volume, step->name);
            // The volume's own channels are read as the earlier steps leave them.
            step->input = detail::StoredVolume(c) == volume
                              ? ChainControl::Own(detail::StoredChannels(c)).impl()
                              : control->impl();
        } else if (control) {
            step->input = control->impl();
            if (int(step->input.own.size()) != arity) {
                throw InvalidArgument(step->name + ": the control (own channels) has " +
                                      std::to_string(step->input.own.size()) + " components, " +
                                      filter + " needs " + std::to_string(arity));
            }
        }
        steps.push_back(std::move(step));
    }

    // InvalidArgument unless every channel a step reads is there when it runs, and every temporary
    // channel is new and written.
    void Check() const {
        std::set<std::string> have;
        for (const auto& c : volume->ChannelNames()) have.insert(c);
        for (const auto& t : temporary) {
            if (have.count(t))
                throw InvalidArgument("filter chain: temporary channel '" + t +
                                      "' is a channel of the volume already");
        }
        std::set<std::string> written;
        for (const auto& s : steps) {
            std::vector<std::string> reads = s->input.own;
            for (const auto& r : s->Reads()) reads.push_back(r);
            for (const auto& r : reads) {
                if (!have.count(r)) {
                    throw InvalidArgument(
                        "filter chain: " + s->name + " reads channel '" + r + "', which " +
                        (temporary.count(r) ? "is temporary and no earlier step writes"
                                            : "the volume does not have and no earlier step "
                                              "makes (channels then: " +
                                                  Join(have) + ")"));
                }
            }
            for (const auto& w : s->Writes()) {
                have.insert(w);
                written.insert(w);
            }
        }
        for (const auto& t : temporary) {
            if (!written.count(t))
                throw InvalidArgument("filter chain: no step writes temporary channel '" + t + "'");
        }
    }

    void RunUnfused() {
        for (const auto& s : steps) {
            if (s->input.control || s->input.own.empty()) {
                s->RunAlone(*volume, s->input.control ? &*s->input.control : nullptr);
            } else {
                const ControlVolume own = ControlVolume::Stored(*volume, s->input.own);
                s->RunAlone(*volume, &own);
            }
        }
        for (const auto& t : temporary) volume->RemoveChannel(t);
    }

    // A run of steps [begin, end) fused into one kernel, and the channels of each kind there.
    struct Kernel {
        std::size_t begin = 0, end = 0;
        std::vector<std::string> channels;  // in the order of their registers
        std::set<std::string> loaded, stored;
    };

    // The channels kernel steps [begin, end) touch, and those it reads before writing.
    Kernel Plan(std::size_t begin, std::size_t end) const {
        Kernel k{begin, end, {}, {}, {}};
        std::set<std::string> seen, written;
        const auto touch = [&](const std::string& c, bool write) {
            if (seen.insert(c).second) k.channels.push_back(c);
            if (write)
                written.insert(c);
            else if (!written.count(c))
                k.loaded.insert(c);
        };
        for (std::size_t i = begin; i < end; ++i) {
            for (const auto& c : steps[i]->input.own) touch(c, false);
            for (const auto& c : steps[i]->Reads()) touch(c, false);
            for (const auto& c : steps[i]->Writes()) touch(c, true);
        }
        for (const auto& c : written) k.stored.insert(c);
        return k;
    }

    std::size_t ParamBytes(const Kernel& k) const {
        std::size_t bytes = sizeof(detail::TargetGrid) + kPointerBytes * k.channels.size();
        for (std::size_t i = k.begin; i < k.end; ++i)
            bytes += (steps[i]->input.control ? kControlParamBytes : 0) + steps[i]->ParamBytes();
        return bytes;
    }

    // The kernel's OpenCL C: the control functions of its steps, then the kernel.
    std::string Code(const Kernel& k, const detail::FilterShape& shape) const {
        std::map<std::string, std::string> reg;
        for (std::size_t r = 0; r < k.channels.size(); ++r)
            reg[k.channels[r]] = "r" + std::to_string(r);
        std::set<std::string> ready;  // registers holding their channel's value
        std::string controls, params, body;
        for (std::size_t i = k.begin; i < k.end; ++i) {
            const Step& s = *steps[i];
            const std::string p = "s" + std::to_string(i) + "_";
            std::vector<std::string> reads = s.input.own;
            for (const auto& r : s.Reads()) reads.push_back(r);
            for (const auto& r : reads) {
                if (ready.insert(r).second)
                    body += "    " + reg[r] + " = row_load(b" + reg[r].substr(1) +
                            ", t.at, t.count);\n";
            }
            controls += s.Definitions();
            std::string value;
            if (s.input.control) {
                const std::string name = p + "control";
                controls += detail::ControlCode(*s.input.control, name, volume, shape);
                params += ", CONTROL_ARGS(" + name + ")";
                value = name + "(&t, CONTROL_PASS(" + name + "))";
            } else if (!s.input.own.empty()) {
                value = "VFLOAT4(";
                for (int c = 0; c < 4; ++c) {
                    const bool has = c < int(s.input.own.size());
                    const std::string v = has ? reg[s.input.own[c]] : "(vfloat)0.0f";
                    value +=
                        (c ? ", " : "") + (has && !s.keep_nan ? "control_no_nan(" + v + ")" : v);
                }
                value += ")";
            }
            params += s.Params(p);
            body += "    {  // " + s.name + "\n";
            if (!value.empty()) body += "        const VFloat4 c = " + value + ";\n";
            std::istringstream code(s.Code(p, [&](const std::string& c) { return reg.at(c); }));
            for (std::string line; std::getline(code, line);) body += "        " + line + "\n";
            body += "    }\n";
            for (const auto& w : s.Writes()) ready.insert(w);
        }
        std::string buffers, registers, stores;
        for (std::size_t r = 0; r < k.channels.size(); ++r) {
            const std::string& c = k.channels[r];
            const bool store = k.stored.count(c) > 0;
            registers += (r ? ", r" : "r") + std::to_string(r);
            if (!store && !k.loaded.count(c)) continue;  // a temporary of this kernel alone
            buffers += std::string(", __global ") + (store ? "" : "const ") + "float* b" +
                       std::to_string(r);
            if (store) {
                stores += "    row_store(r" + std::to_string(r) + ", b" + std::to_string(r) +
                          ", t.at, t.count);\n";
            }
        }
        return controls + "__kernel void chain(const TargetGrid grid" + params + buffers +
               ") {\n"
               "    FOR_TARGET_ROWS(&grid, y, z) {\n"
               "    const TargetVoxel t = target_voxel(&grid, y, z);\n"
               "    vfloat " +
               registers + ";\n" + body + stores + "    }\n}\n";
    }

    void RunFused() {
        Context& context = volume->context();
        const detail::TargetGrid grid = detail::MakeTargetGrid(*volume);
        detail::FilterShape shape = detail::FilterShapeOf(*volume, grid, nullptr);
        for (const auto& s : steps) {
            if (s->input.control) {
                const auto step = detail::FilterShapeOf(*volume, grid, &*s->input.control);
                shape.lanes = std::min(shape.lanes, step.lanes);
                shape.rows = std::max(shape.rows, step.rows);
            }
            if (!s->InLanes()) shape.lanes = 1;
        }
        if (shape.lanes == 1) shape.rows = 1;
        // Kernels as long as the device's parameter space allows (1024 bytes at least).
        const std::size_t limit = context.impl().device.getInfo<CL_DEVICE_MAX_PARAMETER_SIZE>();
        std::vector<Kernel> kernels;
        for (std::size_t begin = 0; begin < steps.size();) {
            std::size_t end = begin + 1;
            while (end < steps.size() && ParamBytes(Plan(begin, end + 1)) <= limit) ++end;
            kernels.push_back(Plan(begin, end));
            begin = end;
        }
        // A temporary is stored only where a later kernel reads it, into a scratch buffer.
        std::map<std::string, Buffer> scratch;
        for (std::size_t i = 0; i < kernels.size(); ++i) {
            for (const auto& t : temporary) {
                bool later = false;
                for (std::size_t j = i + 1; j < kernels.size(); ++j)
                    later = later || kernels[j].loaded.count(t);
                if (!later)
                    kernels[i].stored.erase(t);
                else if (kernels[i].stored.count(t) && !scratch.count(t))
                    scratch.emplace(t, context.Scratch(volume->voxel_count() * sizeof(float)));
            }
        }
        // Every buffer is allocated before the first kernel runs.
        for (const Kernel& k : kernels) {
            for (const auto& c : k.stored)
                if (!temporary.count(c) && !volume->HasChannel(c)) volume->AddChannel(c);
        }
        for (const Kernel& k : kernels) {
            std::string options = detail::LanesOption(shape);
            for (std::size_t i = k.begin; i < k.end; ++i) options += steps[i]->Options();
            detail::Kernel kernel(context, "model/chain", "chain", options, Code(k, shape));
            kernel.Args(grid);
            for (std::size_t i = k.begin; i < k.end; ++i) {
                if (steps[i]->input.control) detail::BindControl(kernel, *steps[i]->input.control);
                steps[i]->Bind(kernel);
            }
            for (const auto& c : k.channels) {
                if (!k.stored.count(c) && !k.loaded.count(c)) continue;  // as in Code
                if (temporary.count(c))
                    kernel.Args(scratch.at(c));
                else if (k.stored.count(c))
                    kernel.Args(volume->channel(c));  // a write: drops what derives from it
                else
                    kernel.Args(std::as_const(*volume).channel(c));
            }
            kernel.LaunchRows(volume->geometry().size, shape.lanes, shape.rows);
        }
    }
};

FilterChain::FilterChain(Volume& volume) : impl_(std::make_unique<Impl>()) {
    impl_->volume = &volume;
}
FilterChain::~FilterChain() = default;
FilterChain::FilterChain(FilterChain&&) noexcept = default;
FilterChain& FilterChain::operator=(FilterChain&&) noexcept = default;

FilterChain& FilterChain::Scale(const std::string& channel, const ChainControl& factor) {
    auto s = std::make_unique<ScaleStep>();
    s->channel = channel;
    impl_->Add(std::move(s), &factor, 1, "scale");
    return *this;
}

FilterChain& FilterChain::Lookup(const ChainControl& source, const DeviceTransferFunction& lut,
                                 const std::vector<LookupTarget>& targets) {
    auto s = std::make_unique<LookupStep>();
    if (targets.empty() || targets.size() > 4) {
        throw InvalidArgument("lookup: " + std::to_string(targets.size()) +
                              " target channels, want 1 to 4");
    }
    std::set<std::string> seen;
    for (const auto& t : targets) {
        if (!seen.insert(t.channel).second)
            throw InvalidArgument("lookup: channel '" + t.channel + "' is named twice");
    }
    s->lut = &lut;
    s->targets = targets;
    impl_->Add(std::move(s), &source, 1, "lookup");
    return *this;
}

FilterChain& FilterChain::Classify(const DeviceTransferFunction& tf, const std::string& source) {
    using C = LookupComponent;
    Lookup(ChainControl::Own({source}), tf,
           {{"opacity", C::kOpacity}, {"red", C::kRed}, {"green", C::kGreen}, {"blue", C::kBlue}});
    impl_->steps.back()->keep_nan = true;
    impl_->steps.back()->name = "step " + std::to_string(impl_->steps.size()) + " (classify)";
    return *this;
}

FilterChain& FilterChain::Materialise(const ChainControl& control,
                                      const std::vector<std::string>& channels) {
    auto s = std::make_unique<MaterialiseStep>();
    const int n = control.impl().components();
    if (int(channels.size()) != n) {
        throw InvalidArgument("materialise: " + std::to_string(channels.size()) +
                              " channels for a control of " + std::to_string(n) + " components");
    }
    s->channels = channels;
    impl_->Add(std::move(s), &control, n, "materialise");
    return *this;
}

FilterChain& FilterChain::Cvg(const CvgTree& tree) {
    Volume& volume = *impl_->volume;
    if (!impl_->steps.empty())
        throw InvalidArgument("filter chain: the CVG step must be the first (" +
                              std::to_string(impl_->steps.size()) + " steps come before it)");
    detail::CheckCvg(tree, volume.geometry(), &volume.context());
    auto s = std::make_unique<CvgStep>(tree);
    const glm::mat4 i2w = volume.IndexToWorld();
    for (const Volume* leaf : tree.objects()) {
        if (leaf == &volume) {
            throw InvalidArgument("CVG term " + tree.ToString() +
                                  ": the output volume is one of its leaves");
        }
        s->voxel_leaves.push_back(leaf->geometry().size == volume.geometry().size &&
                                  leaf->IndexToWorld() == i2w);
    }
    s->table = detail::CvgTable(volume.context(), tree, i2w);
    impl_->Add(std::move(s), nullptr, 0, "cvg");
    return *this;
}

FilterChain& FilterChain::Temporary(const std::string& channel) {
    if (channel.empty()) throw InvalidArgument("filter chain: a temporary channel needs a name");
    impl_->temporary.insert(channel);
    return *this;
}

std::size_t FilterChain::size() const { return impl_->steps.size(); }

std::vector<std::string> FilterChain::Writes() const {
    std::vector<std::string> out;
    for (const auto& s : impl_->steps)
        for (const auto& w : s->Writes())
            if (std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
    return out;
}

void FilterChain::Run() {
    impl_->Check();
    if (!impl_->steps.empty()) {
        if (impl_->volume->context().fuse_filters())
            impl_->RunFused();
        else
            impl_->RunUnfused();
    }
    impl_->steps.clear();
    impl_->temporary.clear();
}

}  // namespace volart
