#pragma once

#include "core/vec2.hpp"
#include "model/spring_state.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace hfdem {

enum class WallSide : std::uint8_t { left = 0, right = 1, bottom = 2, top = 3 };
inline constexpr std::array<WallSide, 4> all_wall_sides = {WallSide::left, WallSide::right,
                                                           WallSide::bottom, WallSide::top};
const char* wall_name(WallSide side);

enum class WallControl : std::uint8_t {
    fixed,    // does not move
    velocity, // moves at a prescribed velocity along its inward normal (platen)
    servo,    // velocity from the stress error (section 6)
};

// An axis-aligned rigid wall. Its inward normal points into the specimen.
struct Wall {
    bool active = false;
    WallControl control = WallControl::fixed;
    double position = 0.0;        // x of a left/right wall, y of a bottom/top wall
    double inward_velocity = 0.0; // d(position)/dt along the inward normal, m/s
    double target_stress = 0.0;   // servo target, Pa (compression positive)
    double normal_force = 0.0;    // sum of the normal contact forces of the last step, N
    double shear_force = 0.0;     // sum of the tangential forces (along the wall), N
    double length = 0.0;          // contact length used for the wall stress, m
};

struct Walls {
    std::array<Wall, 4> wall{};
    Wall& operator[](WallSide s) { return wall[static_cast<int>(s)]; }
    const Wall& operator[](WallSide s) const { return wall[static_cast<int>(s)]; }
};

Vec2 inward_normal(WallSide side);
// Signed distance from the wall to point p, positive on the specimen side.
double distance_from_wall(WallSide side, const Wall& wall, Vec2 p);

// A particle near a wall, with the wall contact's springs and shear history
// (mechanics/wall_law.hpp).
struct WallContact : SpringState {
    std::int32_t particle = 0;
    WallSide side = WallSide::left;
};

using WallContacts = std::vector<WallContact>;

} // namespace hfdem
