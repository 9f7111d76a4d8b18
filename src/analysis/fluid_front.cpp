#include "analysis/fluid_front.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

std::int32_t SaturatedCluster::find(std::int32_t d) {
    auto at = [](std::int32_t k) { return static_cast<std::size_t>(k); };
    while (parent_[at(d)] != d) {
        parent_[at(d)] = parent_[at(parent_[at(d)])]; // path halving
        d = parent_[at(d)];
    }
    return d;
}

bool SaturatedCluster::reaches_boundary(const FlowNetwork& network,
                                        const DomainInventory& inventory, std::int32_t source) {
    const std::int32_t n = network.domain_count();
    if (source < 0 || source >= n || !inventory.saturated(static_cast<std::size_t>(source)))
        return false;
    parent_.resize(static_cast<std::size_t>(n));
    for (std::int32_t d = 0; d < n; ++d)
        parent_[static_cast<std::size_t>(d)] = d;
    const auto saturated_domain = [&](std::int32_t side) {
        return is_domain(side) && inventory.saturated(static_cast<std::size_t>(side));
    };
    for (const FlowChannel& c : network.channels())
        if (c.plus_side != c.minus_side && saturated_domain(c.plus_side) &&
            saturated_domain(c.minus_side)) {
            const std::int32_t a = find(c.plus_side), b = find(c.minus_side);
            if (a != b)
                parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
    const std::int32_t root = find(source);
    for (const FlowChannel& c : network.channels()) {
        const bool plus_out = !is_domain(c.plus_side), minus_out = !is_domain(c.minus_side);
        if (plus_out == minus_out)
            continue; // an interior channel (or one with the outside on both sides)
        const std::int32_t inner = plus_out ? c.minus_side : c.plus_side;
        if (saturated_domain(inner) && find(inner) == root)
            return true;
    }
    return false;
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
