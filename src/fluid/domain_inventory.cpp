#include "fluid/domain_inventory.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hfdem {

namespace {

// The update runs in blocks of inventory_update_block domains. Below
// min_parallel_domains it runs on one thread (a parallel region costs more than the
// work).
constexpr std::size_t update_block_domains = inventory_update_block;
constexpr std::size_t min_parallel_domains = 4096;

bool valid_volume(double v) {
    return v > 0.0 && std::isfinite(v);
}

void check_volume(double v, std::size_t d) {
    if (!valid_volume(v)) {
        throw SimulationError("fluid domain " + std::to_string(d) +
                              " has a non-positive apparent volume " + std::to_string(v));
    }
}

} // namespace

void DomainInventory::initialise(std::span<const double> apparent_volume0,
                                 const InventoryParameters& params, double fluid_bulk_modulus) {
    if (!(params.porosity > 0.0 && params.porosity <= 1.0) ||
        !(params.initial_saturation >= 0.0 && params.initial_saturation <= 1.0) ||
        !(params.floor_fraction > 0.0 && params.floor_fraction <= 1.0) ||
        !(fluid_bulk_modulus > 0.0)) {
        throw std::invalid_argument("DomainInventory: parameter out of range");
    }
    const std::size_t n = apparent_volume0.size();
    fluid_volume.assign(n, 0.0);
    solid_volume.assign(n, 0.0);
    apparent_volume.assign(apparent_volume0.begin(), apparent_volume0.end());
    floor_volume.assign(n, 0.0);
    pressure.assign(n, 0.0);
    kind.assign(n, DomainKind::rock);
    hit_floor.assign(n, 0);
    saturated_dry.assign(n, 0);
    bulk_modulus = fluid_bulk_modulus;
    porosity_capacity = hfdem::porosity_capacity(params);
    counters = {};
    for (std::size_t d = 0; d < n; ++d) {
        check_volume(apparent_volume[d], d);
        solid_volume[d] = (1.0 - params.porosity) * apparent_volume[d];
        const double pore0 = apparent_volume[d] - solid_volume[d]; // phi V_r0
        fluid_volume[d] = params.initial_saturation * pore0;       // S_0 phi V_r0
        floor_volume[d] = params.floor_fraction * pore0;           // eps phi V_r0
    }
    refresh_pressures();
}

void DomainInventory::make_open_cavity(int d, double solid, const InventoryParameters& params) {
    const auto i = static_cast<std::size_t>(d);
    if (d < 0 || i >= size() || !(solid >= 0.0) || !(solid < apparent_volume[i])) {
        throw std::invalid_argument("make_open_cavity: bad domain or solid volume");
    }
    kind[i] = DomainKind::cavity;
    solid_volume[i] = solid;
    fluid_volume[i] = apparent_volume[i] - solid; // full at 0 Pa
    floor_volume[i] = params.floor_fraction * fluid_volume[i];
    pressure[i] = 0.0;
}

void DomainInventory::update_apparent_volumes(std::span<const double> apparent) {
    if (apparent.size() != size()) {
        throw std::invalid_argument("update_apparent_volumes: wrong number of domains");
    }
    const std::size_t n = size();
    const std::size_t blocks = (n + update_block_domains - 1) / update_block_domains;
    block_counters.resize(blocks); // allocates only when the network outgrows it
    std::size_t first_bad = n;
    const auto block_count = static_cast<std::int64_t>(blocks);
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= min_parallel_domains)
    for (std::int64_t b = 0; b < block_count; ++b) {
        const std::size_t begin = static_cast<std::size_t>(b) * update_block_domains;
        const std::size_t end = std::min(n, begin + update_block_domains);
        InventoryCounters block{};
        for (std::size_t d = begin; d < end; ++d) {
            if (!valid_volume(apparent[d])) {
                first_bad = std::min(first_bad, d); // thrown below, outside the threads
                continue;
            }
            update_apparent_volume(d, apparent[d], block);
        }
        block_counters[static_cast<std::size_t>(b)] = block;
    }
    if (first_bad < n)
        check_volume(apparent[first_bad], first_bad);
    for (const InventoryCounters& block : block_counters) { // in block order
        counters.floor_hits += block.floor_hits;
        counters.floor_domains += block.floor_domains;
        counters.saturated_without_inflow += block.saturated_without_inflow;
        counters.capacity_change += block.capacity_change;
        counters.floor_capacity += block.floor_capacity;
    }
}

void DomainInventory::fill_to_pressure(int d, double p) {
    const auto i = static_cast<std::size_t>(d);
    if (d < 0 || i >= size() || !(p >= 0.0)) {
        throw std::invalid_argument("fill_to_pressure: bad domain or pressure");
    }
    fluid_volume[i] = pore_volume(i) + apparent_volume[i] * p / bulk_modulus;
    pressure[i] =
        inventory_pressure(fluid_volume[i], pore_volume(i), apparent_volume[i], bulk_modulus);
}

void DomainInventory::refresh_pressures() {
    for (std::size_t d = 0; d < size(); ++d) {
        pressure[d] =
            inventory_pressure(fluid_volume[d], pore_volume(d), apparent_volume[d], bulk_modulus);
    }
}

double DomainInventory::saturation(std::size_t d) const {
    const double pore = pore_volume(d);
    return fluid_volume[d] >= pore ? 1.0 : fluid_volume[d] / pore;
}

double DomainInventory::stored_volume() const {
    // Neumaier summation: the balance compares this with small flow totals.
    double sum = 0.0;
    double compensation = 0.0;
    for (double v : fluid_volume) {
        const double t = sum + v;
        compensation += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
        sum = t;
    }
    return sum + compensation;
}

} // namespace hfdem
