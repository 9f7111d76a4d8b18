#pragma once

// The apparent volumes V_r = area x t of the flow network's domains and the inventory
// update they drive (the floor, saturation without inflow, the pressures: E17, E18), as
// the fluid stage keeps them (docs/fluid-coupling.md, "Apparent volumes").
//
// An unsaturated domain is at 0 Pa whatever its V_r, and its V_r matters only once it
// can change state: when V_p = V_r - V_s falls to V_f (it saturates without inflow) or
// to the floor, or when fluid reaches it. So each step updates, in one pass per domain
// (area, V_r, inventory), only the EAGER set: the saturated domains, the cavity, the
// domains at their floor, those whose margin to an event a bound could have used up,
// and every domain the pressure update has touched since the bound was set (prepare()).
// The bound: for a domain whose corners moved by at most delta (after removing a common
// translation) since a FULL PASS at positions x_ref,
//
//     |A(x) - A(x_ref)| <= delta L + n delta^2 / 2,
//
// L the domain's perimeter and n its corner count at x_ref, so its update has no event
// while t (delta L + n delta^2 / 2) < V_p - max(V_f, floor) at x_ref. delta is the
// largest displacement of any particle since the full pass, less the translation of
// the displacements' bounding box. The other domains keep the V_r of their last update;
// every other field of the inventory is exact for every domain (P = 0, V_f, V_s and the
// saturation state cannot have changed), and synchronise() brings the V_r up to the
// last update's positions for a reader that needs them all. The results are those of
// the update of every domain every step (VolumeUpdate::every_step), bit for bit; the
// capacity change counter too, because it sums quantised capacities (domain_inventory.hpp).

#include "core/index_set.hpp"
#include "core/vec2.hpp"
#include "fluid/domain_inventory.hpp"
#include "fluid/flow_network.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

enum class VolumeUpdate : std::uint8_t {
    lazy,       // the eager set every step, the others when the bound says they may matter
    every_step, // every domain every step (the reference)
};

struct ApparentVolumeStatistics {
    std::int64_t full_passes = 0;    // updates of every domain (setting up the bound when lazy)
    std::int64_t domain_updates = 0; // single-domain updates, full passes included
    // Updates of a domain the bound had left behind that found it hitting the floor or
    // saturating: none while the bound holds (the tests check).
    std::int64_t bound_misses = 0;
};

class ApparentVolumes {
  public:
    // A new network or inventory (switch-on, topology change, restore), whose V_r are
    // those of `position`: the next update() is a full pass. Allocation-free when the
    // sizes do not grow.
    void reset(VolumeUpdate mode, std::size_t domains, std::span<const Vec2> position,
               std::int64_t parallel_min_items);
    // The next update() updates every domain (after the inventory changed outside the
    // pressure update, e.g. every domain filled).
    void require_full_pass() { full_pass_due_ = true; }

    // The step's update at `position` (the particles' current positions). Throws
    // SimulationError on a domain whose area is not positive (its particles crossed a
    // channel).
    void update(FlowNetwork& network, DomainInventory& inventory, std::span<const Vec2> position,
                double thickness);
    // Domain d is about to be read by the pressure update (it joins the touched set):
    // its entry is brought to this step's positions and it stays eager until the next
    // full pass (its V_f may change).
    void prepare(std::int32_t domain, FlowNetwork& network, DomainInventory& inventory,
                 double thickness);
    // Every entry brought up to date and a full pass at the next update (the pressure
    // update falls back to its full step, which may move fluid anywhere).
    void prepare_all(FlowNetwork& network, DomainInventory& inventory, double thickness);
    // Brings the V_r (and the areas) of the domains the last update left behind to that
    // update's positions. Changes no result: the entries then hold what the every-step
    // update would have written (tests/unit/test_apparent_volumes.cpp).
    void synchronise(FlowNetwork& network, DomainInventory& inventory, double thickness);
    bool synchronised() const { return fresh_.count() == domains_; }

    // Domains updated every step now (lazy mode).
    std::size_t eager_count() const { return eager_.count(); }
    const ApparentVolumeStatistics& statistics() const { return statistics_; }

  private:
    void full_pass(FlowNetwork& network, DomainInventory& inventory, std::span<const Vec2> position,
                   double thickness, bool set_bound);
    void eager_pass(FlowNetwork& network, DomainInventory& inventory,
                    std::span<const Vec2> position, double thickness);
    void set_up_bound(double smallest);
    void trigger(double displacement);
    void update_behind(std::size_t d, FlowNetwork& network, DomainInventory& inventory,
                       double thickness, InventoryCounters& events);
    void add_block_counters(DomainInventory& inventory, std::size_t blocks);

    VolumeUpdate mode_ = VolumeUpdate::lazy;
    std::size_t domains_ = 0;
    std::int64_t parallel_min_items_ = 1024;
    bool full_pass_due_ = true;
    std::vector<Vec2> stage_;       // the positions of the last update
    std::vector<Vec2> reference_;   // of the last full pass (x_ref)
    IndexSet fresh_;                // domains whose entry is at the last update's positions
    IndexSet eager_;                // domains updated every step until the next full pass
    std::vector<double> threshold_; // per domain: the displacement bound it allows, < 0 eager
    // The domains left behind at the full pass, grouped by threshold (16 groups per
    // octave): group g holds group_domain_[group_start_[g], group_start_[g + 1]), the
    // smallest threshold in it group_min_[g]; groups below next_group_ are eager.
    std::vector<std::int32_t> group_start_, group_domain_, group_cursor_;
    std::vector<double> group_min_;
    std::size_t group_count_ = 0;
    std::size_t next_group_ = 0;
    double displacement_bound_ = 0.0; // the largest delta since the full pass
    std::size_t base_eager_ = 0;      // eager domains after the full pass's step
    bool base_pending_ = false;       // base_eager_ is set at the step after the full pass
    std::size_t extra_updates_ = 0;   // the updates beyond the base since the full pass
    std::vector<InventoryCounters> block_counters_;
    ApparentVolumeStatistics statistics_;
};

} // namespace hfdem
