// Chains of point-wise modelling filters (the paper's future work: "hierarchical specification of
// filters ... less storage ... faster computation"). The steps of a FilterChain (f_CVG of objects
// onto the volume's grid, then f_scale, f_lookup, Classify and Materialise, each driven by a
// control volume of any kind) change one volume object voxel by voxel, so when the context fuses
// filters (Context::fuse_filters, on by default) they run as one kernel: each voxel's channels stay
// in registers from step to step, every channel the chain reads is loaded once and every channel it
// keeps is stored once, and its temporary channels are never stored. Unfused, the steps run one
// after another as the filters of filters.hpp, model.hpp and control.hpp, with the same results
// (tests/model/test_chain.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "volart/control.hpp"
#include "volart/cvg.hpp"
#include "volart/filters.hpp"
#include "volart/transfer_function.hpp"

namespace volart {

// What drives a chain step: any control volume, or channels of the chain's own volume as the
// earlier steps leave them, which may be channels the chain makes (temporary ones included). A
// stored control volume of the chain's own volume reads its channels that way too, as it would
// when the steps run one by one.
class ChainControl {
  public:
    ChainControl(ControlVolume control);  // NOLINT: implicit, so any control volume is one
    // 1 to 4 channels, one per component.
    static ChainControl Own(std::vector<std::string> channels);

    struct Impl;
    const Impl& impl() const { return *impl_; }

  private:
    explicit ChainControl(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
    std::shared_ptr<const Impl> impl_;
};

class FilterChain {
  public:
    // `volume` must outlive the chain, and each transfer function a step names must outlive Run.
    explicit FilterChain(Volume& volume);
    ~FilterChain();
    FilterChain(FilterChain&&) noexcept;
    FilterChain& operator=(FilterChain&&) noexcept;

    // The steps, with the checks of the filters they stand for (InvalidArgument naming the step):
    // a step's control volume must have the filter's arity and live in the volume's context.
    // f_scale: channel *= factor.
    FilterChain& Scale(const std::string& channel, const ChainControl& factor);
    // f_lookup: the targets (made if missing) from the table at the source's value.
    FilterChain& Lookup(const ChainControl& source, const DeviceTransferFunction& lut,
                        const std::vector<LookupTarget>& targets);
    // Classify (model.hpp): opacity, red, green and blue from channel `source`, NaN transparent.
    FilterChain& Classify(const DeviceTransferFunction& tf, const std::string& source = "geo");
    // Materialise (control.hpp): one channel per component of `control` (made if missing).
    FilterChain& Materialise(const ChainControl& control, const std::vector<std::string>& channels);
    // f_CVG (cvg.hpp): geo, opacity, red, green and blue (made if missing) from `tree` at the
    // voxel centres, as MaterialiseCvg(tree, volume), with its checks; the first step only (a
    // chain evaluates one tree). The leaves must outlive Run, and the volume's placement stay.
    FilterChain& Cvg(const CvgTree& tree);
    // A channel that lives only while the chain runs: a step writes it before any step reads it,
    // and the volume has no channel of that name before or after. Fused, it is never stored.
    FilterChain& Temporary(const std::string& channel);

    std::size_t size() const;                 // the steps
    std::vector<std::string> Writes() const;  // the channels they write, in the order of steps
    // Runs the steps (fused or not, as the context says) and clears them; the kernels are enqueued
    // and Run returns without waiting, as the filters do. Throws InvalidArgument, before any device
    // work, when a step reads a channel that neither the volume nor an earlier step has, or a
    // temporary channel is read before a step writes it, never written, or a channel already.
    void Run();

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace volart
