#include "analysis/fluid_front.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

bool SaturatedCluster::reaches_boundary(const FlowNetwork& network,
                                        const DomainInventory& inventory, std::int32_t source) {
    const auto at = [](std::int32_t k) { return static_cast<std::size_t>(k); };
    const std::int32_t n = network.domain_count();
    if (source < 0 || source >= n || !inventory.saturated(at(source)))
        return false;
    if (visited_.size() < at(n))
        visited_.resize(at(n), 0);
    const auto channels = network.channels();
    queue_.clear();
    queue_.push_back(source);
    visited_[at(source)] = 1;
    bool reached = false;
    for (std::size_t head = 0; head < queue_.size() && !reached; ++head) {
        const std::int32_t d = queue_[head];
        for (const FlowCorner& corner : network.corners(d)) {
            const FlowChannel& c = channels[at(corner.channel)];
            const std::int32_t other = c.plus_side == d ? c.minus_side : c.plus_side;
            if (!is_domain(other)) { // a specimen side: d is saturated and in the cluster
                reached = true;
                break;
            }
            if (visited_[at(other)] == 0 && inventory.saturated(at(other))) {
                visited_[at(other)] = 1;
                queue_.push_back(other);
            }
        }
    }
    for (const std::int32_t d : queue_)
        visited_[at(d)] = 0;
    return reached;
}

double saturated_area(const DomainInventory& inventory, double thickness, std::int32_t excluded) {
    double area = 0.0;
    for (std::size_t d = 0; d < inventory.size(); ++d)
        if (static_cast<std::int32_t>(d) != excluded && inventory.saturated(d))
            area += inventory.apparent_volume[d];
    return area / thickness;
}

CrackOpening crack_opening(const Particles& particles, const Bonds& bonds,
                           const FluidCoupling* fluid) {
    CrackOpening out;
    double sum = 0.0;
    for (const Bond& b : bonds) {
        if (b.intact)
            continue;
        const auto i = static_cast<std::size_t>(b.i), j = static_cast<std::size_t>(b.j);
        const double d = norm(particles.position[j] - particles.position[i]);
        sum += std::max(0.0, d - (particles.radius[i] + particles.radius[j]));
        ++out.broken_pairs;
    }
    if (out.broken_pairs > 0)
        out.mean_opening = sum / static_cast<double>(out.broken_pairs);
    if (fluid == nullptr || !fluid->enabled())
        return out;
    const auto sources = fluid->channel_sources();
    const auto aperture = fluid->aperture();
    double w = 0.0;
    for (std::size_t k = 0; k < sources.size() && k < aperture.size(); ++k) {
        const ChannelSource& s = sources[k];
        if (s.contact || bonds[static_cast<std::size_t>(s.index)].intact)
            continue;
        w += aperture[k];
        ++out.channels;
    }
    if (out.channels > 0)
        out.mean_channel_aperture = w / static_cast<double>(out.channels);
    return out;
}

} // namespace hfdem
