// Volume objects (paper section 2.1): a device-resident regular grid with named float channels
// ("geo" for the data, "opacity", "red", "green", "blue" from classification, and any other a
// filter adds), placed in the world by a transform. Move-only: a Volume owns its device memory.
#pragma once

#include <glm/glm.hpp>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "volart/context.hpp"
#include "volart/host_volume.hpp"

namespace volart {

// World-space axis-aligned bounds.
struct Bounds {
    glm::vec3 min{0.0f};
    glm::vec3 max{0.0f};
    glm::vec3 Center() const { return 0.5f * (min + max); }
    glm::vec3 Extent() const { return max - min; }
};

class Volume {
  public:
    // An empty grid (no channels yet). Throws InvalidArgument for a size below 1 on any axis or a
    // spacing that is not finite and positive.
    Volume(Context& context, const VolumeGeometry& geometry);
    // The constructor's checks of a geometry, for passes that march a grid with no Volume.
    static void CheckGeometry(const VolumeGeometry& geometry);

    // Uploads `host` and converts it to float on the device into channel `channel`.
    // Signed types keep their sign (CT in Hounsfield units from -1024 works as is).
    static Volume FromHost(Context& context, const HostVolume& host,
                           const std::string& channel = "geo");

    Volume(Volume&&) noexcept = default;
    Volume& operator=(Volume&&) noexcept = default;

    Context& context() const { return *context_; }
    const VolumeGeometry& geometry() const { return geometry_; }
    std::size_t voxel_count() const { return geometry_.VoxelCount(); }

    // Object-to-world transform (identity by default), applied after the grid geometry.
    const glm::mat4& transform() const { return transform_; }
    void set_transform(const glm::mat4& transform);
    // Voxel index -> world, and its inverse.
    glm::mat4 IndexToWorld() const { return transform_ * geometry_.IndexToSpace(); }
    glm::mat4 WorldToIndex() const { return glm::inverse(IndexToWorld()); }
    // World bounds of the grid's box: voxel centres +-0.5 voxel on every axis.
    Bounds WorldBounds() const;
    // The smallest voxel edge in world units (the unit of step sizes and opacity).
    float MinWorldSpacing() const;

    bool HasChannel(const std::string& name) const;
    // Throws InvalidArgument naming the channel and the channels there are. The non-const overload
    // is how passes write a channel: it drops data derived from that channel (see FindDerived), so
    // take the reference anew for each write.
    const Buffer& channel(const std::string& name) const;
    Buffer& channel(const std::string& name);
    // Allocates (or reallocates) channel `name`, uninitialised, and returns it.
    Buffer& AddChannel(const std::string& name);
    // Frees channel `name` and the data derived from it; InvalidArgument if there is none.
    void RemoveChannel(const std::string& name);
    std::vector<std::string> ChannelNames() const;

    // Device data derived from channel `channel` and cached with the volume (for example the
    // renderer's brick min/max for empty-space skipping), under `key`, with `tag` naming what
    // else it was derived from (the renderer's skip map: a transfer function, an iso-value). Null
    // when absent, stored with another tag, or dropped because the channel may have been written
    // since. A store replaces the key's buffer whatever its tag, so a key holds one buffer.
    const Buffer* FindDerived(const std::string& channel, const std::string& key,
                              const std::string& tag = {}) const;
    const Buffer& StoreDerived(const std::string& channel, const std::string& key, Buffer buffer,
                               std::string tag = {}) const;

    // Whether channel `name` is known to hold NaN voxels, which the renderer then fills
    // (docs/reliability.md): FromHost records it from the host data, and a write of the channel
    // forgets it. Data made NaN on the device renders as its samples come unless marked here (the
    // renderer reads nothing back to find out).
    bool holds_nan(const std::string& name) const { return nan_channels_.count(name) > 0; }
    void set_holds_nan(const std::string& name, bool holds);

    // Downloads one channel (counted by the context's TransferStats).
    std::vector<float> Download(const std::string& name) const;
    HostVolume DownloadHost(const std::string& name) const;

  private:
    Context* context_;
    VolumeGeometry geometry_;
    glm::mat4 transform_{1.0f};
    std::map<std::string, Buffer> channels_;
    struct Derived {
        Buffer buffer;
        std::string tag;
    };
    mutable std::map<std::string, Derived> derived_;  // key: channel + '\n' + key
    std::set<std::string> nan_channels_;              // holds_nan
    void DropDerived(const std::string& channel);
};

}  // namespace volart
