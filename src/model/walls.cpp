#include "model/walls.hpp"

namespace hfdem {

const char* wall_name(WallSide side) {
    switch (side) {
    case WallSide::left:
        return "left";
    case WallSide::right:
        return "right";
    case WallSide::bottom:
        return "bottom";
    case WallSide::top:
        return "top";
    }
    return "?";
}

Vec2 inward_normal(WallSide side) {
    switch (side) {
    case WallSide::left:
        return {1.0, 0.0};
    case WallSide::right:
        return {-1.0, 0.0};
    case WallSide::bottom:
        return {0.0, 1.0};
    case WallSide::top:
        return {0.0, -1.0};
    }
    return {};
}

double distance_from_wall(WallSide side, const Wall& wall, Vec2 p) {
    switch (side) {
    case WallSide::left:
        return p.x - wall.position;
    case WallSide::right:
        return wall.position - p.x;
    case WallSide::bottom:
        return p.y - wall.position;
    case WallSide::top:
        return wall.position - p.y;
    }
    return 0.0;
}

} // namespace hfdem
