// The old -> new domain transfer: link by surviving half-edges, fall back on the
// side next to a corner, group by union-find, share by area, remainder to the
// largest. docs/fluid-network.md has the conservation argument.

#include "fluid/domain_transfer.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

namespace hfdem {

namespace {

using Index = std::int32_t;

std::size_t at(Index i) {
    return static_cast<std::size_t>(i);
}

// The side found next to a domain's first corner in the other network, looking
// along its first channel (which the other network lacks).
Index side_next_to(const FlowNetwork& domain_network, Index domain, const FlowNetwork& other,
                   std::span<const Vec2> position) {
    const FlowCorner& c = domain_network.corners(domain)[0];
    const Vec2 x = position[at(c.particle)];
    if (other.has_channels(c.particle))
        return other.side_in_direction(c.particle, position[at(c.next)] - x, position);
    // An isolated particle lies inside one face: a domain, or the outside.
    const Index d = other.locate(x, position);
    return d >= 0 ? d : boundary_code(nearest_side(x, other.width(), other.height()));
}

} // namespace

Index DomainTransfer::root(Index node) {
    while (parent_[at(node)] != node) {
        parent_[at(node)] = parent_[at(parent_[at(node)])];
        node = parent_[at(node)];
    }
    return node;
}

// old_side, new_side: domain ids or negative (the outside) on the left of one
// half-edge that exists in both networks.
void DomainTransfer::link(Index old_side, Index new_side) {
    if (old_side >= 0) {
        linked_[at(old_side)] = 1;
        if (new_side < 0 && old_opened_[at(old_side)] == 0) {
            old_opened_[at(old_side)] = 1;
            old_opened_side_[at(old_side)] = new_side;
        }
    }
    if (new_side >= 0)
        linked_[at(old_count_ + new_side)] = 1;
    if (old_side >= 0 && new_side >= 0) {
        const Index a = root(old_side);
        const Index b = root(old_count_ + new_side);
        if (a != b)
            parent_[at(std::max(a, b))] = std::min(a, b);
    }
}

void DomainTransfer::compute(const FlowNetwork& before, const FlowNetwork& after,
                             std::span<const Vec2> position) {
    if (position.size() < static_cast<std::size_t>(before.particle_count()) ||
        position.size() < static_cast<std::size_t>(after.particle_count()))
        throw std::invalid_argument("DomainTransfer::compute: fewer positions than particles");
    old_count_ = before.domain_count();
    const Index new_count = after.domain_count();
    const Index nodes = old_count_ + new_count;
    parent_.resize(at(nodes));
    for (Index v = 0; v < nodes; ++v)
        parent_[at(v)] = v;
    linked_.assign(at(nodes), 0);
    old_opened_.assign(at(old_count_), 0);
    old_opened_side_.assign(at(old_count_), 0);

    // 1. Half-edges that survived: what lies left of u -> v before and after.
    const auto channels = after.channels();
    for (const FlowChannel& c : channels) {
        const Index k = before.find_channel(c.i, c.j);
        if (k < 0)
            continue;
        const FlowChannel& o = before.channels()[at(k)];
        const bool same = o.i == c.i;
        link(same ? o.plus_side : o.minus_side, c.plus_side);
        link(same ? o.minus_side : o.plus_side, c.minus_side);
    }
    // 2. Domains none of whose channels survived.
    for (Index n = 0; n < new_count; ++n)
        if (linked_[at(old_count_ + n)] == 0)
            link(side_next_to(after, n, before, position), n);
    for (Index o = 0; o < old_count_; ++o)
        if (linked_[at(o)] == 0)
            link(o, side_next_to(before, o, after, position));

    // 3. Groups, numbered by their first new domain, then their first old one.
    new_group_.resize(at(new_count));
    old_group_.resize(at(old_count_));
    cursor_.assign(at(nodes), -1); // group of each root
    Index groups = 0;
    for (Index n = 0; n < new_count; ++n) {
        const Index r = root(old_count_ + n);
        if (cursor_[at(r)] < 0)
            cursor_[at(r)] = groups++;
        new_group_[at(n)] = cursor_[at(r)];
    }
    for (Index o = 0; o < old_count_; ++o) {
        const Index r = root(o);
        if (cursor_[at(r)] < 0)
            cursor_[at(r)] = groups++;
        old_group_[at(o)] = cursor_[at(r)];
    }
    auto fill_csr = [&](const std::vector<Index>& group_of, std::vector<Index>& begin,
                        std::vector<Index>& members) {
        begin.assign(at(groups) + 1, 0);
        for (const Index g : group_of)
            ++begin[at(g) + 1];
        for (Index g = 0; g < groups; ++g)
            begin[at(g) + 1] += begin[at(g)];
        members.resize(group_of.size());
        cursor_.assign(begin.begin(), begin.end() - 1);
        for (std::size_t d = 0; d < group_of.size(); ++d)
            members[at(cursor_[at(group_of[d])]++)] = static_cast<Index>(d);
    };
    fill_csr(old_group_, group_old_begin_, group_old_);
    fill_csr(new_group_, group_new_begin_, group_new_);

    // 4. Shares by area.
    opened_.assign(at(groups), 0);
    opened_side_.assign(at(groups), 0);
    group_old_area_.assign(at(groups), 0.0);
    group_new_area_.assign(at(groups), 0.0);
    for (Index o = 0; o < old_count_; ++o) {
        const Index g = old_group_[at(o)];
        if (old_opened_[at(o)] != 0 && opened_[at(g)] == 0) {
            opened_[at(g)] = 1;
            opened_side_[at(g)] = old_opened_side_[at(o)];
        }
        group_old_area_[at(g)] += before.polygon_area(o, position);
    }
    new_share_.resize(at(new_count));
    for (Index n = 0; n < new_count; ++n) {
        new_share_[at(n)] = after.polygon_area(n, position);
        group_new_area_[at(new_group_[at(n)])] += new_share_[at(n)];
    }
    recipient_.assign(at(groups), -1);
    for (Index g = 0; g < groups; ++g) {
        const auto members = new_domains(g);
        if (members.empty())
            continue; // all of it leaves
        const double a_new = group_new_area_[at(g)];
        const double a_old = group_old_area_[at(g)];
        // Opened: at most the old content per area stays, the rest leaves.
        const bool keeps_all = opened_[at(g)] == 0 || a_new >= a_old;
        const double denominator = keeps_all ? a_new : a_old;
        Index largest = members[0];
        for (const Index n : members) {
            new_share_[at(n)] = denominator > 0.0
                                    ? new_share_[at(n)] / denominator
                                    : (keeps_all ? 1.0 / static_cast<double>(members.size()) : 0.0);
            if (new_share_[at(n)] > new_share_[at(largest)])
                largest = n;
        }
        if (keeps_all)
            recipient_[at(g)] = largest;
    }
}

double DomainTransfer::apply(std::span<const double> old_values, std::span<double> new_values,
                             std::array<double, 4>* outside_by_side) const {
    if (old_values.size() != old_group_.size() || new_values.size() != new_group_.size())
        throw std::invalid_argument("DomainTransfer::apply: sizes differ from the networks");
    double outside = 0.0;
    for (Index g = 0; g < group_count(); ++g) {
        double pool = 0.0;
        for (const Index o : old_domains(g))
            pool += old_values[at(o)];
        double given = 0.0;
        for (const Index n : new_domains(g)) {
            if (n == recipient_[at(g)])
                continue;
            const double v = pool * new_share_[at(n)];
            new_values[at(n)] = v;
            given += v;
        }
        if (recipient_[at(g)] >= 0)
            new_values[at(recipient_[at(g)])] = pool - given;
        else {
            outside += pool - given;
            if (outside_by_side != nullptr) {
                // A group without recipient opened (it met the outside), or lost all its
                // new domains to it: opened_side is where its content goes (every such
                // group has opened; the left side only guards the impossible case).
                const WallSide met =
                    opened_[at(g)] != 0 ? boundary_side(opened_side_[at(g)]) : WallSide::left;
                const auto side = static_cast<std::size_t>(met);
                (*outside_by_side)[side] += pool - given;
            }
        }
    }
    return outside;
}

std::int32_t DomainTransfer::old_group(std::int32_t old_domain) const {
    return old_group_[at(old_domain)];
}
std::int32_t DomainTransfer::new_group(std::int32_t new_domain) const {
    return new_group_[at(new_domain)];
}
double DomainTransfer::new_share(std::int32_t new_domain) const {
    return new_share_[at(new_domain)];
}
std::int32_t DomainTransfer::recipient(std::int32_t group) const {
    return recipient_[at(group)];
}
bool DomainTransfer::opened(std::int32_t group) const {
    return opened_[at(group)] != 0;
}
std::int32_t DomainTransfer::opened_side(std::int32_t group) const {
    return opened_side_[at(group)];
}
std::span<const std::int32_t> DomainTransfer::old_domains(std::int32_t group) const {
    const Index b = group_old_begin_[at(group)];
    return std::span<const Index>(group_old_)
        .subspan(at(b), at(group_old_begin_[at(group) + 1] - b));
}
std::span<const std::int32_t> DomainTransfer::new_domains(std::int32_t group) const {
    const Index b = group_new_begin_[at(group)];
    return std::span<const Index>(group_new_)
        .subspan(at(b), at(group_new_begin_[at(group) + 1] - b));
}
bool DomainTransfer::unsourced(std::int32_t new_domain) const {
    return old_domains(new_group_[at(new_domain)]).empty();
}
bool DomainTransfer::unchanged(std::int32_t group) const {
    return old_domains(group).size() == 1 && new_domains(group).size() == 1 && !opened(group);
}

} // namespace hfdem
