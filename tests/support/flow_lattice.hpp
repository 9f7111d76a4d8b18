#pragma once

// A hand-built flow network for the fluid-front tests: 4 x 4 particles at unit spacing,
// joined along the lattice, giving 9 unit-square domains in a 3 x 3 specimen. The 8 outer
// domains have channels to the specimen sides; the centre one is interior. Every domain
// starts unsaturated (S_0 = 0.1); saturate() fills one at zero pressure.

#include "fluid/domain_inventory.hpp"
#include "fluid/flow_network.hpp"

#include <cstdint>
#include <vector>

namespace hfdem::test {

struct FlowLattice {
    std::vector<Vec2> position;
    std::vector<double> radius;
    std::vector<ParticlePair> pairs;
    FlowNetwork network;
    DomainInventory inventory;
    FlowLattice() {
        for (int iy = 0; iy < 4; ++iy)
            for (int ix = 0; ix < 4; ++ix) {
                position.push_back({static_cast<double>(ix), static_cast<double>(iy)});
                radius.push_back(0.5);
            }
        const auto id = [](int ix, int iy) { return static_cast<std::int32_t>(4 * iy + ix); };
        for (int iy = 0; iy < 4; ++iy)
            for (int ix = 0; ix < 4; ++ix) {
                if (ix < 3)
                    pairs.emplace_back(id(ix, iy), id(ix + 1, iy));
                if (iy < 3)
                    pairs.emplace_back(id(ix, iy), id(ix, iy + 1));
            }
        network.rebuild({position, radius, pairs, {}, 3.0, 3.0});
        network.update_areas(position);
        std::vector<double> volume;
        for (const FlowDomain& d : network.domains())
            volume.push_back(d.area * 1.0); // t = 1 m
        InventoryParameters p;              // S_0 = 0.1: every domain unsaturated
        inventory.initialise(volume, p, 2e9);
    }
    std::int32_t domain_at(double x, double y) const { return network.locate({x, y}, position); }
    void saturate(double x, double y) { inventory.fill_to_pressure(domain_at(x, y), 0.0); }
};

} // namespace hfdem::test
