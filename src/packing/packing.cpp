// Constructive specimen packing of spec section 7, rule "disk-first with max-fit".
// Read top to bottom, pack_specimen runs the stages in order:
//   validate -> edge chains (corners first) or the disc's rim chain -> borehole ring
//   -> fill front by front -> porosity.
// docs/packing.md explains every choice made here and why.

#include "packing/packing.hpp"

#include "core/constants.hpp"
#include "core/random.hpp"
#include "packing/disk_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hfdem {

Vec2 SpecimenShape::centre() const {
    if (outline == Outline::disc)
        return {0.5 * diameter, 0.5 * diameter};
    return {0.5 * width, 0.5 * height};
}

namespace {

// Bisection steps for every "largest radius that still fits" search: the bracket is
// at most r_max wide, so 60 halvings reach the spacing of doubles.
constexpr int bisection_steps = 60;

// Smallest specimen dimension, in units of radius_max, that the packing accepts.
constexpr double min_size_in_radius_max = 8.0;

// The placement accepts overlaps up to contact_tolerance * this, to absorb the
// round-off of tangency computations (about 1e-16 m) without ever creating an
// overlap that counts as one at the contact tolerance.
constexpr double overlap_fraction_of_tolerance = 1e-3;

std::string describe(double value_m) {
    std::ostringstream out;
    out << value_m << " m";
    return out.str();
}

[[noreturn]] void reject(const std::string& message) {
    throw std::invalid_argument("pack_specimen: " + message);
}

// Largest x in [lo, hi] with fits(x), given fits(lo) and !fits(hi); assumes fits is
// true below some threshold and false above it.
template <class Fits> double largest_fitting(double lo, double hi, Fits&& fits) {
    for (int step = 0; step < bisection_steps && lo < hi; ++step) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi)
            break;
        if (fits(mid))
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

// Intersection of the circles (a, ra) and (b, rb) on one side of the line a -> b
// (side +1: to its left).
std::optional<Vec2> circle_circle(Vec2 a, double ra, Vec2 b, double rb, int side) {
    const Vec2 ab = b - a;
    const double d = norm(ab);
    if (!(d > 0.0))
        return std::nullopt;
    const Vec2 u = ab / d;
    const double x = (d * d + ra * ra - rb * rb) / (2.0 * d);
    const double h2 = ra * ra - x * x;
    if (h2 < 0.0)
        return std::nullopt;
    return a + x * u + (side * std::sqrt(h2)) * perp(u);
}

// A wall disks rest against: a straight edge of the rectangle (point, inward unit
// normal) or the disc's rim (centre, radius; the disks lie inside).
struct Wall {
    bool is_line = true;
    Vec2 point;
    Vec2 normal;
    double radius = 0.0;

    double gap(Vec2 p, double r) const {
        return is_line ? dot(p - point, normal) - r : radius - norm(p - point) - r;
    }
    // Centre of a disk of radius r that touches this wall and the circle (a, rho),
    // on one side: for a line, side -1 is "forward" along the edge (counter-clockwise
    // round the rectangle); for the rim, side -1 is counter-clockwise round the disc.
    std::optional<Vec2> touching(Vec2 a, double rho, double r, int side) const {
        if (!is_line)
            return circle_circle(a, rho, point, radius - r, side);
        const double s = r - dot(a - point, normal);
        const double t2 = rho * rho - s * s;
        if (t2 < 0.0)
            return std::nullopt;
        return a + s * normal + (side * std::sqrt(t2)) * perp(normal);
    }
    // Unit vector from a disk centre p towards its contact with the wall.
    Vec2 towards(Vec2 p) const {
        if (is_line)
            return -normal;
        const Vec2 d = p - point;
        return d / norm(d);
    }
};

// Where the fill may put a new disk: tangent to the front disk and to a partner,
// either another disk or a wall, on one side of the line joining them.
struct Site {
    int partner_disk = -1;
    int partner_wall = -1;
    int side = 1;
    double partner_gap =
        0.0; // surface gap front disk <-> partner; the site exists for r >= gap / 2
};

class Packer {
  public:
    explicit Packer(const PackingParameters& parameters, BoreholeRing ring);
    Packing run();

  private:
    // --- stages ---
    void lay_rectangle_edges();
    void lay_disc_rim();
    void lay_chain(int start, int end, int wall);
    void lay_borehole_ring();
    void fill();
    Packing result() const;

    // --- helpers ---
    int add(Vec2 centre, double r, PackingRole role, Vec2 anchor);
    bool fits(Vec2 p, double r) const;
    std::optional<Vec2> site_position(int front, const Site& site, double r) const;
    void collect_sites(int front, double r, std::vector<Site>& sites) const;
    double angle_from_anchor(int front, Vec2 p) const;

    PackingParameters par_;
    BoreholeRing ring_;
    double r_min_;
    double r_max_;
    double overlap_allowance_;
    Vec2 centre_;
    double hole_radius_;
    std::vector<Wall> walls_;
    DiskGrid grid_;
    Random random_;

    std::vector<Vec2> centres_;
    std::vector<double> radii_;
    std::vector<PackingRole> roles_;
    // Per disk, the unit vector from its centre towards its first contact: the fill's
    // candidate angles around a front disk are measured counter-clockwise from it.
    std::vector<Vec2> anchors_;
    PackingStatistics statistics_;
};

Vec2 outline_upper(const SpecimenShape& shape) {
    if (shape.outline == SpecimenShape::Outline::disc)
        return {shape.diameter, shape.diameter};
    return {shape.width, shape.height};
}

Packer::Packer(const PackingParameters& parameters, BoreholeRing ring)
    : par_(parameters), ring_(ring), r_min_(parameters.radius_min), r_max_(parameters.radius_max),
      overlap_allowance_(overlap_fraction_of_tolerance * parameters.contact_tolerance),
      centre_(parameters.shape.centre()), hole_radius_(0.5 * parameters.shape.borehole_diameter),
      grid_({0.0, 0.0}, outline_upper(parameters.shape), 2.0 * parameters.radius_max),
      random_(parameters.seed) {
    const SpecimenShape& shape = parameters.shape;
    if (shape.outline == SpecimenShape::Outline::rectangle) {
        const double w = shape.width;
        const double h = shape.height;
        walls_.push_back({true, {0.0, 0.0}, {0.0, 1.0}, 0.0}); // bottom
        walls_.push_back({true, {w, 0.0}, {-1.0, 0.0}, 0.0});  // right
        walls_.push_back({true, {0.0, h}, {0.0, -1.0}, 0.0});  // top
        walls_.push_back({true, {0.0, 0.0}, {1.0, 0.0}, 0.0}); // left
    } else {
        walls_.push_back({false, centre_, {0.0, 0.0}, 0.5 * shape.diameter}); // rim
    }
}

Packing Packer::run() {
    if (par_.shape.outline == SpecimenShape::Outline::rectangle)
        lay_rectangle_edges();
    else
        lay_disc_rim();
    if (ring_.count > 0)
        lay_borehole_ring();
    fill();
    return result();
}

int Packer::add(Vec2 centre, double r, PackingRole role, Vec2 anchor) {
    const int id = static_cast<int>(radii_.size());
    centres_.push_back(centre);
    radii_.push_back(r);
    roles_.push_back(role);
    anchors_.push_back(anchor);
    grid_.insert(id, centre);
    return id;
}

// A disk (p, r) fits when it overlaps no wall, no disk and not the borehole by more
// than the overlap allowance.
bool Packer::fits(Vec2 p, double r) const {
    for (const Wall& wall : walls_)
        if (wall.gap(p, r) < -overlap_allowance_)
            return false;
    if (hole_radius_ > 0.0 && norm(p - centre_) - r - hole_radius_ < -overlap_allowance_)
        return false;
    return grid_.visit_near(p, r + r_max_ + overlap_allowance_, [&](int k) {
        const double s = r + radii_[k] - overlap_allowance_;
        return norm_squared(p - centres_[k]) >= s * s;
    });
}

// --- stage 1: the chains along the outline ---------------------------------------

void Packer::lay_rectangle_edges() {
    const double w = par_.shape.width;
    const double h = par_.shape.height;
    // Corner disks first, each touching both of its walls; the anchor points into the
    // corner.
    const Vec2 corner_points[4] = {{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}};
    const Vec2 inward[4] = {{1.0, 1.0}, {-1.0, 1.0}, {-1.0, -1.0}, {1.0, -1.0}};
    int corners[4];
    for (int k = 0; k < 4; ++k) {
        const double r = random_.uniform(r_min_, r_max_);
        corners[k] = add(corner_points[k] + r * inward[k], r, PackingRole::edge,
                         -inward[k] / std::sqrt(2.0));
    }
    // Then one chain per edge, counter-clockwise: bottom, right, top, left.
    for (int k = 0; k < 4; ++k)
        lay_chain(corners[k], corners[(k + 1) % 4], k);
}

void Packer::lay_disc_rim() {
    const Wall& rim = walls_[0];
    const double r = random_.uniform(r_min_, r_max_);
    const Vec2 p = centre_ + Vec2{rim.radius - r, 0.0};
    const int first = add(p, r, PackingRole::edge, rim.towards(p));
    lay_chain(first, first, 0);
}

// A chain of disks that all touch `wall`, each tangent to the previous one, laid
// forward from disk `start` until it meets disk `end`. The last disk closes the chain
// tangent to `end` when a radius in [r_min, r_max] can (see docs/packing.md, "chain
// end"); otherwise the gap is left to the fill.
void Packer::lay_chain(int start, int end, int wall_index) {
    const Wall& wall = walls_[static_cast<std::size_t>(wall_index)];
    constexpr int forward = -1;
    const auto next_after = [&](Vec2 c, double rc, double r) {
        return wall.touching(c, rc + r, r, forward);
    };
    // Signed gap between the end disk and a disk of radius r laid after (c, rc).
    const auto gap_to_end = [&](Vec2 c, double rc, double r) {
        const std::optional<Vec2> p = next_after(c, rc, r);
        if (!p)
            return -std::numeric_limits<double>::infinity();
        return norm(*p - centres_[end]) - r - radii_[end];
    };

    int prev = start;
    for (;;) {
        const Vec2 c = centres_[prev];
        const double rc = radii_[prev];
        double r = random_.uniform(r_min_, r_max_);
        bool closes = false;
        if (prev != end) { // the disc's rim chain starts at its own end disk
            if (gap_to_end(c, rc, r_min_) < 0.0) {
                ++statistics_.chains_with_gap; // not even an r_min disk fits before the end disk
                return;
            }
            // Whether, after a disk of radius x, an r_min disk still fits before the end.
            const auto room_after = [&](double x) {
                const std::optional<Vec2> p = next_after(c, rc, x);
                return p && gap_to_end(*p, x, r_min_) >= 0.0;
            };
            const bool can_close = gap_to_end(c, rc, r_max_) < 0.0;
            if (can_close) {
                const double closing = largest_fitting(
                    r_min_, r_max_, [&](double x) { return gap_to_end(c, rc, x) >= 0.0; });
                if (r >= closing || !room_after(r)) {
                    r = closing;
                    closes = true;
                }
            } else if (!room_after(r) && room_after(r_min_)) {
                // Shrink so that the next disk can still close the chain.
                r = largest_fitting(r_min_, r, room_after);
            }
        }
        // Near a corner the disk may reach the other edge's chain or wall: shrink it.
        const auto fits_here = [&](double x) {
            const std::optional<Vec2> p = next_after(c, rc, x);
            return p && fits(*p, x);
        };
        if (!fits_here(r)) {
            if (!fits_here(r_min_)) {
                ++statistics_.chains_with_gap;
                return;
            }
            r = largest_fitting(r_min_, r, fits_here);
            closes = false;
        }
        const Vec2 p = *next_after(c, rc, r);
        prev = add(p, r, PackingRole::edge, wall.towards(p));
        if (closes) {
            ++statistics_.chains_closed;
            return;
        }
    }
}

// --- stage 2: the borehole ring ---------------------------------------------------

void Packer::lay_borehole_ring() {
    const double distance = hole_radius_ + ring_.radius;
    for (int k = 0; k < ring_.count; ++k) {
        const double angle = 2.0 * pi * k / ring_.count;
        const Vec2 u{std::cos(angle), std::sin(angle)};
        add(centre_ + distance * u, ring_.radius, PackingRole::borehole_ring, -u);
    }
}

// --- stage 3: the fill, front by front --------------------------------------------

std::optional<Vec2> Packer::site_position(int front, const Site& site, double r) const {
    const Vec2 c = centres_[front];
    const double rho = radii_[front] + r;
    if (site.partner_disk >= 0)
        return circle_circle(c, rho, centres_[site.partner_disk], radii_[site.partner_disk] + r,
                             site.side);
    return walls_[static_cast<std::size_t>(site.partner_wall)].touching(c, rho, r, site.side);
}

// Every partner close enough that a disk of radius r can touch it and the front disk.
void Packer::collect_sites(int front, double r, std::vector<Site>& sites) const {
    sites.clear();
    const Vec2 c = centres_[front];
    const double rf = radii_[front];
    grid_.visit_near(c, rf + 2.0 * r + r_max_, [&](int j) {
        if (j != front) {
            const double gap = norm(centres_[j] - c) - rf - radii_[j];
            if (gap <= 2.0 * r) {
                sites.push_back({j, -1, 1, gap});
                sites.push_back({j, -1, -1, gap});
            }
        }
        return true;
    });
    for (std::size_t w = 0; w < walls_.size(); ++w) {
        const double gap = walls_[w].gap(c, rf);
        if (gap <= 2.0 * r) {
            sites.push_back({-1, static_cast<int>(w), 1, gap});
            sites.push_back({-1, static_cast<int>(w), -1, gap});
        }
    }
}

double Packer::angle_from_anchor(int front, Vec2 p) const {
    const Vec2 a = anchors_[front];
    const Vec2 d = p - centres_[front];
    double angle = std::atan2(cross(a, d), dot(a, d));
    if (angle < 0.0)
        angle += 2.0 * pi;
    return angle;
}

void Packer::fill() {
    std::vector<int> front(radii_.size());
    for (std::size_t k = 0; k < front.size(); ++k)
        front[k] = static_cast<int>(k);
    std::vector<Site> sites;
    std::size_t oldest = 0;
    while (oldest < front.size()) {
        const int f = front[oldest];
        const double drawn = random_.uniform(r_min_, r_max_);
        collect_sites(f, drawn, sites);

        // The drawn radius at the feasible site with the lowest angle.
        std::optional<Vec2> best;
        double best_r = 0.0;
        double best_angle = std::numeric_limits<double>::infinity();
        for (const Site& site : sites) {
            const std::optional<Vec2> p = site_position(f, site, drawn);
            if (!p || !fits(*p, drawn))
                continue;
            const double angle = angle_from_anchor(f, *p);
            if (angle < best_angle) {
                best = p;
                best_r = drawn;
                best_angle = angle;
            }
        }

        // Max-fit: the largest r' < drawn that fits at some site, ties by angle.
        if (!best) {
            for (const Site& site : sites) {
                const auto fits_here = [&](double x) {
                    const std::optional<Vec2> p = site_position(f, site, x);
                    return p && fits(*p, x);
                };
                // Below half the partner gap the site does not exist (no tangent disk).
                const double lowest = std::max(r_min_, 0.5 * site.partner_gap + 1e-9 * r_min_);
                if (lowest >= drawn)
                    continue;
                double lo = lowest;
                if (best && best_r > lowest) {
                    if (!fits_here(best_r))
                        continue; // cannot beat the best site found so far
                    lo = best_r;
                } else if (!fits_here(lowest)) {
                    continue;
                }
                const double r = largest_fitting(lo, drawn, fits_here);
                const Vec2 p = *site_position(f, site, r);
                const double angle = angle_from_anchor(f, p);
                if (!best || r > best_r || (r == best_r && angle < best_angle)) {
                    best = p;
                    best_r = r;
                    best_angle = angle;
                }
            }
        }

        if (!best) {
            ++oldest; // not even r_min fits next to this disk: retire it from the front
            continue;
        }
        if (best_r == drawn)
            ++statistics_.interior_as_drawn;
        else
            ++statistics_.interior_shrunk;
        const Vec2 towards_front = (centres_[f] - *best) / norm(centres_[f] - *best);
        front.push_back(add(*best, best_r, PackingRole::interior, towards_front));
    }
}

// --- stage 4: porosity ------------------------------------------------------------

Packing Packer::result() const {
    Packing packing;
    packing.centres = centres_;
    packing.radii = radii_;
    packing.roles = roles_;
    packing.borehole_ring_radius = ring_.radius;
    packing.borehole_ring_count = ring_.count;
    packing.statistics = statistics_;
    double disk_area = 0.0;
    for (const double r : radii_)
        disk_area += pi * r * r;
    const SpecimenShape& shape = par_.shape;
    const double outline_area = shape.outline == SpecimenShape::Outline::disc
                                    ? 0.25 * pi * shape.diameter * shape.diameter
                                    : shape.width * shape.height;
    const double hole_area = pi * hole_radius_ * hole_radius_;
    packing.porosity = 1.0 - disk_area / (outline_area - hole_area);
    return packing;
}

// --- validation -------------------------------------------------------------------

double smallest_dimension(const SpecimenShape& shape) {
    return shape.outline == SpecimenShape::Outline::disc ? shape.diameter
                                                         : std::min(shape.width, shape.height);
}

BoreholeRing validate(const PackingParameters& par) {
    const SpecimenShape& shape = par.shape;
    const double r_min = par.radius_min;
    const double r_max = par.radius_max;
    if (!std::isfinite(r_min) || !(r_min > 0.0))
        reject("radius_min must be positive and finite (got " + describe(r_min) + ")");
    if (!std::isfinite(r_max) || !(r_min < r_max))
        reject("radius_min (" + describe(r_min) + ") must be smaller than radius_max (" +
               describe(r_max) + ")");
    if (shape.outline == SpecimenShape::Outline::rectangle) {
        if (!std::isfinite(shape.width) || !std::isfinite(shape.height) || !(shape.width > 0.0) ||
            !(shape.height > 0.0))
            reject("the rectangle's width and height must be positive (got " +
                   describe(shape.width) + " x " + describe(shape.height) + ")");
    } else if (!std::isfinite(shape.diameter) || !(shape.diameter > 0.0)) {
        reject("the disc's diameter must be positive (got " + describe(shape.diameter) + ")");
    }
    const double size = smallest_dimension(shape);
    if (size < min_size_in_radius_max * r_max)
        reject("radius_max (" + describe(r_max) + ") is too large for the specimen: its smallest " +
               "dimension (" + describe(size) + ") must be at least 8 radius_max");
    const double tol = par.contact_tolerance;
    if (!std::isfinite(tol) || tol < 1e-10 * size || tol > 0.01 * r_min)
        reject("contact_tolerance (" + describe(tol) +
               ") must lie between 1e-10 of the specimen size and 0.01 radius_min");

    const double hole = shape.borehole_diameter;
    if (!std::isfinite(hole) || hole < 0.0)
        reject("borehole_diameter must be zero (no hole) or positive (got " + describe(hole) + ")");
    if (hole == 0.0)
        return {};
    if (hole >= size)
        reject("the borehole (diameter " + describe(hole) +
               ") must be smaller than the specimen (" + describe(size) + ")");
    const BoreholeRing ring = choose_borehole_ring(0.5 * hole, r_min, r_max, par.ring_size);
    const double ring_outer = 0.5 * hole + 2.0 * ring.radius;
    if (ring_outer + 2.0 * r_max > 0.5 * size)
        reject("the borehole (diameter " + describe(hole) + ") is too large for the specimen (" +
               describe(size) + "): its ring of disks (outer radius " + describe(ring_outer) +
               ") must stay 2 radius_max clear of the outline");
    return ring;
}

} // namespace

BoreholeRing choose_borehole_ring(double hole_radius, double radius_min, double radius_max,
                                  BoreholeRingSize size) {
    if (!std::isfinite(hole_radius) || !(hole_radius > 0.0))
        throw std::invalid_argument("choose_borehole_ring: the hole radius must be positive");
    const bool finest = size == BoreholeRingSize::min_radius;
    const double target = finest ? radius_min : 0.5 * (radius_min + radius_max);
    const auto radius_for = [&](int n) {
        const double s = std::sin(pi / n);
        return hole_radius * s / (1.0 - s);
    };
    // The radius decreases with the count; the count for the target radius, as a real
    // number, is pi / asin(target / (hole_radius + target)). Check its neighbours: the
    // closest radius, or (finest) the smallest not below r_min.
    const double n_real = pi / std::asin(target / (hole_radius + target));
    const int n_low = std::max(3, static_cast<int>(std::floor(n_real)) - 1);
    BoreholeRing best;
    for (int n = n_low; n <= n_low + 3; ++n) {
        const double r = radius_for(n);
        const bool better =
            finest ? r >= radius_min && (best.count == 0 || r < best.radius)
                   : best.count == 0 || std::abs(r - target) < std::abs(best.radius - target);
        if (better)
            best = {n, r};
    }
    if (best.count == 0) // finest, and even n_low's radius is below r_min (n_low = 3)
        best = {n_low, radius_for(n_low)};
    if (!(best.radius >= radius_min && best.radius <= radius_max)) {
        std::ostringstream out;
        out << "choose_borehole_ring: no ring of equal tangent disks with radii in [" << radius_min
            << ", " << radius_max << "] m closes round a hole of radius " << hole_radius
            << " m (closest: " << best.count << " disks of radius " << best.radius << " m)";
        throw std::invalid_argument(out.str());
    }
    return best;
}

Packing pack_specimen(const PackingParameters& parameters) {
    const BoreholeRing ring = validate(parameters);
    Packer packer(parameters, ring);
    return packer.run();
}

} // namespace hfdem
