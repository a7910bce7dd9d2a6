// A chain of point-wise modelling filters fused into one kernel (include/volart/chain.hpp). The
// host generates the kernel, `chain`, from its steps and appends it here (host/model/chain.cpp):
// LANES voxels a work-item (common/lanes.clh), each channel of the chain in a register (rN)
// loaded from its buffer (bN) where a step first reads it, and each step in a block of its own,
// reading its control volume's value c as the filter's kernel reads it
// (common/control.clh: an appended control function, or the registers of the volume's own
// channels, NaN read as 0 unless the step is Classify) and writing registers with the filter's
// own arithmetic (model/cvg.cl, model/scale.cl, model/lookup.cl, model/materialise.cl), so that the
// fused chain computes what the filters compute one by one. The channels the chain keeps are stored
// last.
#include "common/control.clh"
#include "common/transfer.clh"
// The tree function of a CVG step is appended only to the programs of chains that have one.
#if CHAIN_CVG
#include "common/cvg.clh"
#endif
