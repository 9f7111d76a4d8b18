#include "fluid/apparent_volumes.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace hfdem {

namespace {

constexpr std::size_t block = inventory_update_block;
constexpr double infinity = std::numeric_limits<double>::infinity();

// The safety margins of the bound (docs/fluid-coupling.md): the computed perimeter is
// scaled up, the margin reduced by far more than the rounding of the areas at both
// positions can reach (n eps t L^2 + eps V_r each), the threshold and the displacement
// scaled by 1 -+ 1e-9, so that no rounding of the areas, the perimeter, the square root
// or the displacements can turn the exact bound into a missed event.
constexpr double perimeter_scale = 1.0 + 1e-12;
constexpr double round_off_allowance = 1e-12;
constexpr double threshold_scale = 1.0 - 1e-9;
constexpr double displacement_scale = 1.0 + 1e-9;
// The thresholds are grouped by the top 16 bits of their doubles (sign, exponent and 4
// bits of the mantissa: 16 groups per octave, so a group is triggered at most 6 %
// early); the groups past max_groups octave steps are one.
constexpr std::uint64_t max_groups = 2048;

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

// V_r of domain d (area x t; the area is stored in the network) and the inventory rule,
// its events added to `events`; false, the inventory untouched, when V_r is not a
// positive finite volume.
inline bool update_inventory(DomainInventory& inventory, std::size_t d, double area,
                             double thickness, InventoryCounters& events) {
    const double v = area * thickness;
    if (!(v > 0.0) || !std::isfinite(v))
        return false;
    inventory.update_apparent_volume(d, v, events);
    return true;
}

inline bool update_domain(FlowNetwork& network, DomainInventory& inventory, std::size_t d,
                          std::span<const Vec2> x, double thickness, InventoryCounters& events) {
    return update_inventory(inventory, d, network.update_area(static_cast<std::int32_t>(d), x),
                            thickness, events);
}

[[noreturn]] void throw_bad_area(const FlowNetwork& network, std::size_t d) {
    throw SimulationError(fmt::format("fluid: domain {} has a non-positive area {:.6g} m^2 "
                                      "(particles crossed a channel: the mechanics went unstable)",
                                      d, network.domains()[d].area));
}

// The largest displacement delta (of every corner, after a common translation) that
// leaves domain d's next update without an event, from its entry just updated, L a bound
// on its perimeter: t (delta L + n delta^2 / 2) < V_p - max(V_f, floor) = margin. The
// root of the quadratic, 2 m / (L + sqrt(L^2 + 2 n m)), is at least 2 m L / (2 L^2 + n m)
// (sqrt(1 + z) <= 1 + z / 2), which is taken. -1 for a domain that is updated every step
// (the cavity, saturated, at its floor, or a margin within the round-off).
double bound_threshold(const FlowNetwork& network, const DomainInventory& inventory, std::size_t d,
                       double length_bound, double thickness) {
    if (inventory.kind[d] == DomainKind::cavity)
        return -1.0;
    const double margin = inventory.event_margin(d); // <= 0: saturated or at the floor
    if (!(margin > 0.0))
        return -1.0;
    const FlowDomain& domain = network.domains()[d];
    const auto corners = static_cast<double>(domain.corner_end - domain.corner_begin);
    const double length = length_bound * perimeter_scale;
    const double round_off = round_off_allowance *
                             (inventory.apparent_volume[d] + thickness * corners * length * length);
    const double m = (margin - round_off) / thickness; // m^2 of area it may lose
    if (!(m > 0.0))
        return -1.0;
    const double delta = threshold_scale * 2.0 * m * length / (2.0 * length * length + corners * m);
    return delta > 0.0 ? delta : -1.0;
}

void add_counters(InventoryCounters& into, const InventoryCounters& e) {
    into.floor_hits += e.floor_hits;
    into.floor_domains += e.floor_domains;
    into.saturated_without_inflow += e.saturated_without_inflow;
    into.capacity_change += e.capacity_change;
    into.floor_capacity += e.floor_capacity;
}

} // namespace

void ApparentVolumes::reset(VolumeUpdate mode, std::size_t domains, std::span<const Vec2> position,
                            std::int64_t parallel_min_items) {
    mode_ = mode;
    domains_ = domains;
    parallel_min_items_ = parallel_min_items;
    stage_.assign(position.begin(), position.end());
    fresh_.resize(domains);
    fresh_.insert_all(domains);
    eager_.resize(domains);
    threshold_.resize(domains);
    block_counters_.resize((domains + block - 1) / block);
    // The bound's buffers at their largest, so that no full pass allocates, whatever the
    // eager set (docs/performance.md, "No heap allocation in the step loop").
    reference_.reserve(position.size());
    group_start_.reserve(max_groups + 1);
    group_min_.reserve(max_groups);
    group_cursor_.reserve(max_groups);
    group_domain_.reserve(domains);
    group_count_ = 0;
    next_group_ = 0;
    displacement_bound_ = 0.0;
    base_eager_ = 0;
    extra_updates_ = 0;
    full_pass_due_ = true;
}

void ApparentVolumes::update(FlowNetwork& network, DomainInventory& inventory,
                             std::span<const Vec2> position, double thickness) {
    if (mode_ == VolumeUpdate::every_step) {
        full_pass(network, inventory, position, thickness, false);
        return;
    }
    const std::size_t particles = position.size();
    stage_.resize(particles);
    if (full_pass_due_ || reference_.size() != particles) {
        std::copy(position.begin(), position.end(), stage_.begin());
        full_pass(network, inventory, stage_, thickness, true);
        return;
    }
    // The positions kept for later updates of this step's domains, and delta: the
    // largest displacement since the full pass less the centre of the displacements'
    // bounding box (a translation changes no area), i.e. its half diagonal.
    const Vec2* x = position.data();
    const Vec2* ref = reference_.data();
    Vec2* kept = stage_.data();
    double low_x = infinity, low_y = infinity, high_x = -infinity, high_y = -infinity;
    for (std::size_t p = 0; p < particles; ++p) {
        const Vec2 now = x[p];
        kept[p] = now;
        const Vec2 u = now - ref[p];
        low_x = std::min(low_x, u.x);
        high_x = std::max(high_x, u.x);
        low_y = std::min(low_y, u.y);
        high_y = std::max(high_y, u.y);
    }
    const double delta =
        particles == 0 ? 0.0
                       : displacement_scale * 0.5 * std::hypot(high_x - low_x, high_y - low_y);
    // The base: the eager set of the full pass's step, with the domains its pressure
    // update touched (which go on being touched).
    if (base_pending_) {
        base_eager_ = eager_.count();
        base_pending_ = false;
    }
    trigger(delta);
    // A full pass once the updates beyond the base since the last one cost about as
    // much as one (a full pass with the bound's set-up costs about as much as half as
    // many single updates, which miss the cache): within twice the least cost, whatever
    // the motion (the rent-or-buy rule).
    extra_updates_ += eager_.count() - base_eager_;
    if (2 * extra_updates_ >= domains_) {
        full_pass(network, inventory, stage_, thickness, true);
        return;
    }
    eager_pass(network, inventory, stage_, thickness);
}

void ApparentVolumes::full_pass(FlowNetwork& network, DomainInventory& inventory,
                                std::span<const Vec2> x, double thickness, bool set_bound) {
    const std::size_t n = domains_;
    const std::size_t blocks = (n + block - 1) / block;
    const auto block_count = static_cast<std::int64_t>(blocks);
    const bool parallel = blocks > 1 && static_cast<std::int64_t>(n) >= parallel_min_items_;
    std::size_t first_bad = n;
    double smallest = infinity; // of the thresholds
#pragma omp parallel for schedule(static) reduction(min : first_bad, smallest) if (parallel)
    for (std::int64_t b = 0; b < block_count; ++b) {
        const std::size_t begin = static_cast<std::size_t>(b) * block;
        const std::size_t end = std::min(n, begin + block);
        InventoryCounters events{};
        if (set_bound) {
            for (std::size_t d = begin; d < end; ++d) {
                const auto domain = static_cast<std::int32_t>(d);
                const double area = network.update_area(domain, x);
                const double length = network.perimeter_bound(domain, x);
                if (!update_inventory(inventory, d, area, thickness, events)) {
                    first_bad = std::min(first_bad, d); // thrown below, outside the threads
                    continue;
                }
                const double threshold = bound_threshold(network, inventory, d, length, thickness);
                threshold_[d] = threshold;
                if (threshold >= 0.0)
                    smallest = std::min(smallest, threshold);
            }
        } else {
            for (std::size_t d = begin; d < end; ++d)
                if (!update_domain(network, inventory, d, x, thickness, events))
                    first_bad = std::min(first_bad, d);
        }
        block_counters_[static_cast<std::size_t>(b)] = events;
    }
    if (first_bad < n)
        throw_bad_area(network, first_bad);
    add_block_counters(inventory, blocks);
    fresh_.insert_all(n);
    ++statistics_.full_passes;
    statistics_.domain_updates += static_cast<std::int64_t>(n);
    full_pass_due_ = false;
    if (set_bound) {
        reference_.assign(x.begin(), x.end());
        set_up_bound(smallest);
    }
}

void ApparentVolumes::eager_pass(FlowNetwork& network, DomainInventory& inventory,
                                 std::span<const Vec2> x, double thickness) {
    const std::size_t n = domains_;
    const std::size_t blocks = (n + block - 1) / block;
    const auto block_count = static_cast<std::int64_t>(blocks);
    const bool parallel = blocks > 1 && static_cast<std::int64_t>(eager_.count()) >=
                                            std::max<std::int64_t>(parallel_min_items_, 4096);
    std::size_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (parallel)
    for (std::int64_t b = 0; b < block_count; ++b) {
        const std::size_t begin = static_cast<std::size_t>(b) * block;
        InventoryCounters events{};
        eager_.for_each_between(begin, std::min(n, begin + block), [&](std::size_t d) {
            if (!update_domain(network, inventory, d, x, thickness, events))
                first_bad = std::min(first_bad, d);
        });
        block_counters_[static_cast<std::size_t>(b)] = events;
    }
    if (first_bad < n)
        throw_bad_area(network, first_bad);
    add_block_counters(inventory, blocks);
    fresh_ = eager_; // the same size: no allocation
    statistics_.domain_updates += static_cast<std::int64_t>(eager_.count());
}

// The eager set and the groups of the others from the thresholds of the full pass,
// `smallest` the least of those >= 0.
void ApparentVolumes::set_up_bound(double smallest) {
    const std::size_t n = domains_;
    eager_.clear();
    base_pending_ = true;
    extra_updates_ = 0;
    displacement_bound_ = 0.0;
    next_group_ = 0;
    group_count_ = 0;
    // Counting sort by group, the domains of a group in increasing order.
    const std::uint64_t origin = std::bit_cast<std::uint64_t>(smallest) >> 48;
    const auto group_of = [&](double threshold) {
        return static_cast<std::size_t>(
            std::min(max_groups - 1, (std::bit_cast<std::uint64_t>(threshold) >> 48) - origin));
    };
    group_start_.assign(max_groups + 1, 0);
    group_min_.assign(max_groups, infinity);
    for (std::size_t d = 0; d < n; ++d) {
        const double threshold = threshold_[d];
        if (threshold < 0.0) {
            eager_.insert(d);
            continue;
        }
        const std::size_t g = group_of(threshold);
        ++group_start_[g + 1];
        group_min_[g] = std::min(group_min_[g], threshold);
        group_count_ = std::max(group_count_, g + 1);
    }
    base_eager_ = eager_.count();
    if (base_eager_ == n)
        return;
    for (std::size_t g = 0; g < group_count_; ++g)
        group_start_[g + 1] += group_start_[g];
    group_cursor_.assign(group_start_.begin(),
                         group_start_.begin() + static_cast<std::ptrdiff_t>(group_count_));
    group_domain_.resize(n - base_eager_);
    for (std::size_t d = 0; d < n; ++d)
        if (threshold_[d] >= 0.0)
            group_domain_[at(group_cursor_[group_of(threshold_[d])]++)] =
                static_cast<std::int32_t>(d);
}

// Makes eager every group holding a threshold the displacement bound has reached (the
// groups' smallest thresholds increase with the group).
void ApparentVolumes::trigger(double displacement) {
    displacement_bound_ = std::max(displacement_bound_, displacement);
    while (next_group_ < group_count_) {
        const std::size_t g = next_group_;
        if (group_start_[g + 1] > group_start_[g]) {
            if (!(group_min_[g] <= displacement_bound_))
                break;
            for (std::int32_t k = group_start_[g]; k < group_start_[g + 1]; ++k)
                eager_.insert(at(group_domain_[at(k)]));
        }
        ++next_group_;
    }
}

void ApparentVolumes::prepare(std::int32_t domain, FlowNetwork& network, DomainInventory& inventory,
                              double thickness) {
    if (mode_ == VolumeUpdate::every_step)
        return; // every entry is current
    const std::size_t d = at(domain);
    if (!eager_.insert(d) || fresh_.contains(d))
        return; // eager domains were updated in this step's pass
    InventoryCounters events{};
    update_behind(d, network, inventory, thickness, events);
    add_counters(inventory.counters, events);
    fresh_.insert(d);
}

void ApparentVolumes::prepare_all(FlowNetwork& network, DomainInventory& inventory,
                                  double thickness) {
    synchronise(network, inventory, thickness);
    full_pass_due_ = true;
}

void ApparentVolumes::update_behind(std::size_t d, FlowNetwork& network, DomainInventory& inventory,
                                    double thickness, InventoryCounters& events) {
    const std::int64_t before = events.floor_hits + events.saturated_without_inflow;
    if (!update_domain(network, inventory, d, stage_, thickness, events))
        throw_bad_area(network, d);
    if (events.floor_hits + events.saturated_without_inflow != before)
        ++statistics_.bound_misses;
    ++statistics_.domain_updates;
}

void ApparentVolumes::synchronise(FlowNetwork& network, DomainInventory& inventory,
                                  double thickness) {
    if (synchronised())
        return;
    const std::size_t n = domains_;
    const std::size_t behind = n - fresh_.count();
    const std::size_t blocks = (n + block - 1) / block;
    const auto block_count = static_cast<std::int64_t>(blocks);
    const bool parallel = blocks > 1 && static_cast<std::int64_t>(behind) >= parallel_min_items_;
    std::size_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (parallel)
    for (std::int64_t b = 0; b < block_count; ++b) {
        const std::size_t begin = static_cast<std::size_t>(b) * block;
        const std::size_t end = std::min(n, begin + block);
        InventoryCounters events{};
        for (std::size_t d = begin; d < end; ++d)
            if (!fresh_.contains(d) &&
                !update_domain(network, inventory, d, stage_, thickness, events))
                first_bad = std::min(first_bad, d);
        block_counters_[static_cast<std::size_t>(b)] = events;
    }
    if (first_bad < n)
        throw_bad_area(network, first_bad);
    for (std::size_t b = 0; b < blocks; ++b)
        statistics_.bound_misses +=
            block_counters_[b].floor_hits + block_counters_[b].saturated_without_inflow;
    statistics_.domain_updates += static_cast<std::int64_t>(behind);
    add_block_counters(inventory, blocks);
    fresh_.insert_all(n);
}

void ApparentVolumes::add_block_counters(DomainInventory& inventory, std::size_t blocks) {
    for (std::size_t b = 0; b < blocks; ++b) // in block order
        add_counters(inventory.counters, block_counters_[b]);
}

} // namespace hfdem
