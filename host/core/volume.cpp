// Volume objects: geometry checks, channels and downloads.
#include "volart/volume.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "volart/error.hpp"

namespace volart {

Volume::Volume(Context& context, const VolumeGeometry& geometry)
    : context_(&context), geometry_(geometry) {
    CheckGeometry(geometry);
}

void Volume::CheckGeometry(const VolumeGeometry& g) {
    if (g.size.x < 1 || g.size.y < 1 || g.size.z < 1) {
        throw InvalidArgument("volume size must be at least 1 on every axis, got " +
                              std::to_string(g.size.x) + " x " + std::to_string(g.size.y) + " x " +
                              std::to_string(g.size.z));
    }
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(g.spacing[a]) || g.spacing[a] <= 0.0f) {
            throw InvalidArgument("volume spacing must be finite and positive, got " +
                                  std::to_string(g.spacing[a]) + " on axis " + std::to_string(a));
        }
        if (!std::isfinite(g.origin[a])) throw InvalidArgument("volume origin is not finite");
    }
    if (!std::isfinite(glm::determinant(g.axes)) || std::abs(glm::determinant(g.axes)) < 1e-6f) {
        throw InvalidArgument("volume axes are degenerate (determinant ~ 0)");
    }
}

void Volume::set_transform(const glm::mat4& transform) {
    const float det = glm::determinant(transform);
    if (!std::isfinite(det) || std::abs(det) < 1e-12f) {
        throw InvalidArgument("object transform is singular or not finite");
    }
    transform_ = transform;
}

Bounds Volume::WorldBounds() const {
    const glm::mat4 m = IndexToWorld();
    Bounds b{glm::vec3(std::numeric_limits<float>::max()),
             glm::vec3(std::numeric_limits<float>::lowest())};
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner((c & 1) ? geometry_.size.x - 0.5f : -0.5f,
                               (c & 2) ? geometry_.size.y - 0.5f : -0.5f,
                               (c & 4) ? geometry_.size.z - 0.5f : -0.5f);
        const glm::vec3 w = glm::vec3(m * glm::vec4(corner, 1.0f));
        b.min = glm::min(b.min, w);
        b.max = glm::max(b.max, w);
    }
    return b;
}

float Volume::MinWorldSpacing() const {
    const glm::mat4 m = IndexToWorld();
    return std::min(
        {glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])), glm::length(glm::vec3(m[2]))});
}

bool Volume::HasChannel(const std::string& name) const { return channels_.count(name) != 0; }

const Buffer& Volume::channel(const std::string& name) const {
    auto it = channels_.find(name);
    if (it == channels_.end()) {
        std::string have;
        for (const auto& [n, b] : channels_) have += (have.empty() ? "" : ", ") + n;
        throw InvalidArgument("volume has no channel '" + name +
                              "' (channels: " + (have.empty() ? "none" : have) + ")");
    }
    return it->second;
}

Buffer& Volume::channel(const std::string& name) {
    Buffer& b = const_cast<Buffer&>(static_cast<const Volume*>(this)->channel(name));
    DropDerived(name);
    return b;
}

void Volume::set_holds_nan(const std::string& name, bool holds) {
    std::as_const(*this).channel(name);  // throws, naming the channels there are
    if (holds)
        nan_channels_.insert(name);
    else
        nan_channels_.erase(name);
}

void Volume::DropDerived(const std::string& channel) {
    nan_channels_.erase(channel);
    const std::string prefix = channel + '\n';
    for (auto it = derived_.lower_bound(prefix);
         it != derived_.end() && it->first.compare(0, prefix.size(), prefix) == 0;) {
        it = derived_.erase(it);
    }
}

const Buffer* Volume::FindDerived(const std::string& channel, const std::string& key,
                                  const std::string& tag) const {
    auto it = derived_.find(channel + '\n' + key);
    return it == derived_.end() || it->second.tag != tag ? nullptr : &it->second.buffer;
}

const Buffer& Volume::StoreDerived(const std::string& channel, const std::string& key,
                                   Buffer buffer, std::string tag) const {
    return derived_
        .insert_or_assign(channel + '\n' + key, Derived{std::move(buffer), std::move(tag)})
        .first->second.buffer;
}

Buffer& Volume::AddChannel(const std::string& name) {
    if (name.empty()) throw InvalidArgument("a channel needs a name");
    Buffer b = context_->Allocate(voxel_count() * sizeof(float));
    DropDerived(name);
    return channels_.insert_or_assign(name, std::move(b)).first->second;
}

void Volume::RemoveChannel(const std::string& name) {
    std::as_const(*this).channel(name);  // throws, naming the channels there are
    DropDerived(name);
    channels_.erase(name);
}

std::vector<std::string> Volume::ChannelNames() const {
    std::vector<std::string> names;
    for (const auto& [n, b] : channels_) names.push_back(n);
    return names;
}

std::vector<float> Volume::Download(const std::string& name) const {
    const Buffer& source = channel(name);
    context_->Finish();  // before the host memory is touched (DownloadHost says why)
    std::vector<float> out(voxel_count());
    context_->Download(source, out.data(), out.size() * sizeof(float));
    return out;
}

HostVolume Volume::DownloadHost(const std::string& name) const {
    // Straight into the host volume's bytes: through a float vector, a large volume would be
    // held twice for a moment (1 GiB more at the peak of a 512^3 download). The queue is finished
    // before the host memory is touched, so that device buffers released while their commands
    // ran are gone by then (on a CPU device they are host memory too).
    const Buffer& source = channel(name);
    context_->Finish();
    HostVolume host;
    host.geometry = geometry_;
    host.type = VoxelType::kFloat;
    host.data.resize(voxel_count() * sizeof(float));
    context_->Download(source, host.data.data(), host.data.size());
    return host;
}

}  // namespace volart
