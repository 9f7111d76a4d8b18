#pragma once

// How the content of the domains passes from one flow network to the next when the
// adjoining set changes (spec section 8: V_f and V_s are additive on a merge and
// shared out by area on a split). docs/fluid-network.md gives the argument.
//
// Old and new domains are joined into GROUPS, the connected pieces of the relation
// "an old and a new domain lie left of the same half-edge u -> v" (a half-edge that
// survived the change bounds the same region on its left before and after); a
// domain none of whose channels survived is joined to the domain found next to its
// first corner in the other network. A group pools the content of its old domains
// (each old domain gives all of it: weight exactly 1) and shares the pool among its
// new domains in proportion to their areas; the largest new domain takes the
// remainder, so the shares sum to the pool to round-off. A group whose old region
// opened to the outside (one of its old half-edges now borders the specimen side)
// gives each new domain at most the group's old content per area, and hands the
// rest to the outside.

#include "fluid/flow_network.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

class DomainTransfer {
  public:
    // Relates the domains of `before` to those of `after` (both built on the same
    // particles), with areas at `position` (the current positions). Allocation-free
    // once the buffers have grown.
    void compute(const FlowNetwork& before, const FlowNetwork& after,
                 std::span<const Vec2> position);

    // Distributes an additive per-domain quantity (V_f, V_s) from the old domains
    // to the new ones; returns the part handed to the outside. Sum of new_values
    // plus the return value equals the sum of old_values to round-off. With
    // `outside_by_side`, the part handed out is also added to the entry of the side
    // each opened group first met (indexed by WallSide): where its outflow goes.
    double apply(std::span<const double> old_values, std::span<double> new_values,
                 std::array<double, 4>* outside_by_side = nullptr) const;

    std::int32_t group_count() const { return static_cast<std::int32_t>(recipient_.size()); }
    std::int32_t old_group(std::int32_t old_domain) const;
    std::int32_t new_group(std::int32_t new_domain) const;
    // The fraction of its group's pool that a new domain receives (the recipient
    // gets the exact remainder instead).
    double new_share(std::int32_t new_domain) const;
    // The new domain that receives the group's remainder, -1 for the outside.
    std::int32_t recipient(std::int32_t group) const;
    // True when the group's old region opened to the outside.
    bool opened(std::int32_t group) const;
    // The specimen side (boundary_code) an opened group first met: where its
    // outflow goes. Meaningless when !opened(group).
    std::int32_t opened_side(std::int32_t group) const;
    std::span<const std::int32_t> old_domains(std::int32_t group) const;
    std::span<const std::int32_t> new_domains(std::int32_t group) const;
    // True when a new domain holds no region of an old domain (it was closed off
    // the outside, or formed where there were no domains): it starts empty.
    bool unsourced(std::int32_t new_domain) const;
    // True when an old domain passes unchanged: alone in its group with one new
    // domain (its content is copied exactly).
    bool unchanged(std::int32_t group) const;

  private:
    void link(std::int32_t old_side, std::int32_t new_side);
    std::int32_t root(std::int32_t node);

    std::int32_t old_count_ = 0;
    std::vector<std::int32_t> old_group_;
    std::vector<std::int32_t> new_group_;
    std::vector<double> new_share_;
    std::vector<std::int32_t> recipient_;
    std::vector<std::uint8_t> opened_;
    std::vector<std::int32_t> opened_side_;
    std::vector<std::int32_t> group_old_begin_;
    std::vector<std::int32_t> group_old_;
    std::vector<std::int32_t> group_new_begin_;
    std::vector<std::int32_t> group_new_;

    // Scratch: union-find over old domains [0, old) and new domains [old, old + new).
    std::vector<std::int32_t> parent_;
    std::vector<std::uint8_t> linked_;
    std::vector<std::uint8_t> old_opened_;
    std::vector<std::int32_t> old_opened_side_;
    std::vector<std::int32_t> cursor_;
    std::vector<double> group_old_area_;
    std::vector<double> group_new_area_;
};

} // namespace hfdem
