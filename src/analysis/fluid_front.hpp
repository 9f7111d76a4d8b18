#pragma once

// Where the injected fluid has got to, and how wide the cracks are (spec section 10's
// "average crack aperture when the fluid first reaches the outer boundary"). Analysis
// only: reads the flow network, the inventory and the records, changes nothing.

#include "fluid/domain_inventory.hpp"
#include "fluid/flow_network.hpp"
#include "fluid/fluid_coupling.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace hfdem {

// The saturated cluster of a source domain (the borehole): the domains reachable from
// it through channels whose two sides are saturated domains (S = 1), the source
// included when it is saturated. It REACHES THE BOUNDARY when one of its domains has a
// channel to a specimen side (any side, drained or sealed). A search from the source
// through the domains' own channels (their corners): it costs the size of the cluster,
// not of the network, which matters because the hydrofrac loop asks every step and
// the cluster is small until breakdown. Allocation-free once the scratch has grown.
class SaturatedCluster {
  public:
    bool reaches_boundary(const FlowNetwork& network, const DomainInventory& inventory,
                          std::int32_t source);

  private:
    std::vector<std::uint8_t> visited_; // by domain; cleared through queue_ after a search
    std::vector<std::int32_t> queue_;   // the domains reached, in the order found
};

// The fluid front's detector (docs/long-runs.md): the first step at which the
// borehole's saturated cluster reaches the boundary, with the time and the borehole
// pressure then. Its state is the three plain fields; the cluster is scratch.
struct FluidAtBoundary {
    std::optional<std::int64_t> step;
    double time = 0.0;
    double borehole_pressure = 0.0;

    // True once: at the first call at which the cluster of `source` reaches the boundary.
    bool observe(const FlowNetwork& network, const DomainInventory& inventory, std::int32_t source,
                 std::int64_t at_step, double at_time, double pressure) {
        if (step || !cluster_.reaches_boundary(network, inventory, source))
            return false;
        step = at_step;
        time = at_time;
        borehole_pressure = pressure;
        return true;
    }

  private:
    SaturatedCluster cluster_;
};

// The total apparent area V_r / t of the saturated domains (S = 1), m^2, leaving out
// `excluded` (the borehole domain; -1: none).
double saturated_area(const DomainInventory& inventory, double thickness, std::int32_t excluded);

// The opening of the broken bonds (cracks) at the current positions.
struct CrackOpening {
    std::size_t broken_pairs = 0;
    // Spec section 10: the mean of max(0, d - d0) over the broken pairs, d the centre
    // distance and d0 = r_i + r_j (a broken bond is a contact); 0 with none. m.
    double mean_opening = 0.0;
    // The channels of the flow network that are broken bonds, and the mean of their
    // E15/E16 aperture w (w0 included: what the cubic law sees); 0 with none. m. The
    // caller makes the apertures current (FluidCoupling::evaluate_all_apertures).
    std::size_t channels = 0;
    double mean_channel_aperture = 0.0;
};

// `fluid` may be null or off: then only the geometric opening is computed.
CrackOpening crack_opening(const Particles& particles, const Bonds& bonds,
                           const FluidCoupling* fluid);

} // namespace hfdem
