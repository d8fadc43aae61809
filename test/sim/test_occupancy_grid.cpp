// The occupancy-grid layer of the simulator's world and the map_server map reader:
// hand-computed ray casts and clearances, the same cells as boxes giving the same answers on
// random rays and poses, map_server's trinary reading with negate and unknown_is_occupied,
// and errors that name the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "iwander_cbmpc/sim/map_file.h"
#include "iwander_cbmpc/sim/occupancy_grid.h"
#include "iwander_cbmpc/sim/world.h"

namespace {

using iwander_cbmpc::FootprintSettings;
using iwander_cbmpc::Point2;
using iwander_cbmpc::sim::CellState;
using iwander_cbmpc::sim::loadOccupancyMap;
using iwander_cbmpc::sim::OccupancyGrid;
using iwander_cbmpc::sim::World;
using iwander_cbmpc::sim::WorldFile;
using iwander_cbmpc::sim::WorldFileError;
using iwander_cbmpc::sim::WorldPose;
using Vec2 = Eigen::Vector2d;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr CellState F = CellState::kFree;
constexpr CellState O = CellState::kOccupied;
constexpr CellState U = CellState::kUnknown;

// A 10 x 10 grid of 0.1 m cells at the world origin with the given cells occupied.
OccupancyGrid gridWith(const std::vector<std::pair<int, int>>& occupied,
                       const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  std::vector<CellState> cells(100, F);
  for (const auto& [col, row] : occupied) cells[static_cast<std::size_t>(row) * 10 + col] = O;
  return OccupancyGrid(10, 10, 0.1, origin, cells, true);
}

TEST(OccupancyGrid, RayCastsHandComputed) {
  // Cell (5, 2) spans x 0.5..0.6, y 0.2..0.3.
  const OccupancyGrid g = gridWith({{5, 2}});
  EXPECT_NEAR(g.rayCast(Point2(0.05, 0.25), Vec2(1, 0), 5.0), 0.45, 1e-12);
  EXPECT_NEAR(g.rayCast(Point2(0.55, 0.95), Vec2(0, -1), 5.0), 0.65, 1e-12);
  // From outside the grid, entering through its left side: x = -1 to the cell's face at 0.5.
  EXPECT_NEAR(g.rayCast(Point2(-1.0, 0.25), Vec2(1, 0), 5.0), 1.5, 1e-12);
  // At 45 degrees from (0.3, 0.0): the line y = x - 0.3 enters the cell's bottom face
  // y = 0.2 at x = 0.5, a distance 0.2 sqrt(2).
  EXPECT_NEAR(g.rayCast(Point2(0.3, 0.0), Vec2(1, 1).normalized(), 5.0), 0.2 * std::sqrt(2.0),
              1e-12);
  EXPECT_EQ(g.rayCast(Point2(0.05, 0.25), Vec2(1, 0), 0.4), kInf);  // beyond max_range
  EXPECT_EQ(g.rayCast(Point2(0.05, 0.25), Vec2(-1, 0), 5.0), kInf);  // leaves the grid
  EXPECT_EQ(g.rayCast(Point2(0.05, 0.55), Vec2(1, 0), 5.0), kInf);   // passes above it
  EXPECT_EQ(g.rayCast(Point2(0.55, 0.25), Vec2(1, 0), 5.0), 0.0);    // starts inside it
  EXPECT_EQ(g.rayCast(Point2(-1.0, 2.0), Vec2(1, 0), 5.0), kInf);    // misses the grid
}

TEST(OccupancyGrid, ARotatedGridIsItsCellsRotated) {
  // The grid frame at (1, 2) turned by 90 degrees: cell (5, 2) spans, in the world,
  // x 1 - 0.3 .. 1 - 0.2 and y 2.5 .. 2.6.
  const OccupancyGrid g = gridWith({{5, 2}}, Eigen::Vector3d(1.0, 2.0, M_PI / 2));
  EXPECT_NEAR(g.rayCast(Point2(0.75, 2.0), Vec2(0, 1), 5.0), 0.5, 1e-12);
  EXPECT_NEAR(g.rayCast(Point2(0.0, 2.55), Vec2(1, 0), 5.0), 0.7, 1e-12);
  const std::vector<Point2> outline = g.cellOutline(5, 2);
  EXPECT_NEAR(outline[0].x(), 0.8, 1e-12);
  EXPECT_NEAR(outline[0].y(), 2.5, 1e-12);
}

TEST(OccupancyGrid, ClearanceHandComputedNearAndFar) {
  const FootprintSettings footprint;  // a = 0.45, b = 0.40
  // One cell at x 0.5..0.6, y 0.2..0.3; the footprint at (-0.5, 0.25) reaches x = -0.05.
  const OccupancyGrid g = gridWith({{5, 2}});
  EXPECT_NEAR(g.clearance(WorldPose(-0.5, 0.25, 0.0), footprint), 0.55, 1e-12);
  // Far beyond the first search square: the footprint at (-20, 0.25), its front face at
  // x = -19.55, 20.05 m from the cell.
  EXPECT_NEAR(g.clearance(WorldPose(-20.0, 0.25, 0.0), footprint), 20.05, 1e-9);
  // Diagonal: from the footprint's corner (-0.05, 0.0) to the cell's corner (0.5, 0.2).
  EXPECT_NEAR(g.clearance(WorldPose(-0.5, -0.4, 0.0), footprint), std::hypot(0.55, 0.2),
              1e-12);
  // Overlapping: the footprint's front face at x = 0.55 is 0.05 into the cell.
  EXPECT_NEAR(g.clearance(WorldPose(0.1, 0.25, 0.0), footprint), -0.05, 1e-12);
  EXPECT_TRUE(g.collides(WorldPose(0.1, 0.25, 0.0), footprint));
  // Touching counts: the front face exactly on the cell's face.
  EXPECT_TRUE(g.collides(WorldPose(0.05, 0.25, 0.0), footprint));
  EXPECT_FALSE(g.collides(WorldPose(0.0499, 0.25, 0.0), footprint));
  // No solid cell: +inf and no collision.
  const OccupancyGrid empty = gridWith({});
  EXPECT_EQ(empty.clearance(WorldPose(0.5, 0.5, 0.0), footprint), kInf);
  EXPECT_FALSE(empty.collides(WorldPose(0.5, 0.5, 0.0), footprint));
}

TEST(OccupancyGrid, UnknownCellsAreSolidOnlyWhenAskedTo) {
  std::vector<CellState> cells(100, F);
  cells[2 * 10 + 5] = U;
  const OccupancyGrid solid(10, 10, 0.1, Eigen::Vector3d::Zero(), cells, true);
  const OccupancyGrid open(10, 10, 0.1, Eigen::Vector3d::Zero(), cells, false);
  EXPECT_EQ(solid.solidCount(), 1u);
  EXPECT_EQ(open.solidCount(), 0u);
  EXPECT_NEAR(solid.rayCast(Point2(0.05, 0.25), Vec2(1, 0), 5.0), 0.45, 1e-12);
  EXPECT_EQ(open.rayCast(Point2(0.05, 0.25), Vec2(1, 0), 5.0), kInf);
  EXPECT_EQ(open.state(5, 2), U);  // the state is kept for publishing either way
}

TEST(OccupancyGrid, BadConstructionThrows) {
  EXPECT_THROW(OccupancyGrid(0, 1, 0.1, Eigen::Vector3d::Zero(), {}, true), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(2, 2, 0.1, Eigen::Vector3d::Zero(), {F, F, F}, true),
               std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(1, 1, -0.1, Eigen::Vector3d::Zero(), {F}, true),
               std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(1, 1, 0.1, Eigen::Vector3d(NAN, 0, 0), {F}, true),
               std::invalid_argument);
}

// The grid and the same solid cells added as squares to a shape world must agree: the grid is
// an index over those squares, not an approximation of them.
TEST(OccupancyGrid, AgreesWithItsCellsAsShapesOnRandomRaysAndPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int width = 40, height = 30;
  std::vector<CellState> cells(static_cast<std::size_t>(width) * height, F);
  for (CellState& c : cells) {
    const double u = unit(rng);
    c = u < 0.06 ? O : u < 0.08 ? U : F;
  }
  // Two walls, so that poses meet long runs as well as scattered cells.
  for (int col = 5; col < 35; ++col) cells[static_cast<std::size_t>(20) * width + col] = O;
  for (int row = 2; row < 15; ++row) cells[static_cast<std::size_t>(row) * width + 8] = O;
  const Eigen::Vector3d origin(-1.0, 0.5, 0.3);
  World grid_world;
  grid_world.addGrid(OccupancyGrid(width, height, 0.1, origin, cells, true));
  World shape_world;
  const OccupancyGrid& g = grid_world.grids().front();
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      if (g.solid(col, row)) shape_world.addPolygon(g.cellOutline(col, row));
    }
  }
  ASSERT_EQ(shape_world.obstacles().size(), g.solidCount());

  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Point2 o(-2.5 + 6.0 * unit(rng), -1.0 + 5.5 * unit(rng));
    const double a = 2.0 * M_PI * unit(rng);
    const Vec2 d(std::cos(a), std::sin(a));
    const double expected = shape_world.rayCast(o, d, 5.0);
    const double actual = grid_world.rayCast(o, d, 5.0);
    if (std::isinf(expected)) {
      EXPECT_EQ(actual, kInf) << "ray " << i;
    } else {
      EXPECT_NEAR(actual, expected, 1e-9) << "ray " << i;
      ++hits;
    }
  }
  EXPECT_GT(hits, 1000);

  const FootprintSettings footprint;
  int overlapping = 0;
  for (int i = 0; i < 600; ++i) {
    const WorldPose pose(-3.0 + 7.0 * unit(rng), -1.5 + 6.5 * unit(rng), M_PI * unit(rng));
    const double expected = shape_world.clearance(pose, footprint);
    EXPECT_NEAR(grid_world.clearance(pose, footprint), expected, 1e-9) << "pose " << i;
    EXPECT_EQ(grid_world.collides(pose, footprint), shape_world.collides(pose, footprint))
        << "pose " << i;
    overlapping += expected <= 0.0 ? 1 : 0;
  }
  EXPECT_GT(overlapping, 100);
  EXPECT_LT(overlapping, 500);
}

TEST(OccupancyGrid, MixesWithShapesInOneWorld) {
  World w;
  w.addCircle(Point2(-1.0, 0.25), 0.1);
  w.addGrid(gridWith({{5, 2}}));
  const FootprintSettings footprint;
  int nearest = -2;
  // Nearer the cell (x = 0.5) than the circle (x = -0.9) from the footprint at (-0.05 .. 0.05).
  EXPECT_NEAR(w.clearance(WorldPose(0.0, 0.25, 0.0), footprint, &nearest), 0.05, 1e-12);
  EXPECT_EQ(nearest, 1);  // the first grid comes after the one shape
  EXPECT_NEAR(w.rayCast(Point2(0.0, 0.25), Vec2(-1, 0), 5.0), 0.9, 1e-12);
  EXPECT_NEAR(w.rayCast(Point2(0.0, 0.25), Vec2(1, 0), 5.0), 0.5, 1e-12);
  EXPECT_THROW(w.clearance(WorldPose(NAN, 0.0, 0.0), footprint), std::invalid_argument);
  EXPECT_THROW(w.collides(WorldPose(0.0, INFINITY, 0.0), footprint), std::invalid_argument);
}

// ---- map_server maps ---------------------------------------------------------------------------

// A fresh directory for one test's files.
std::filesystem::path scratchDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("iwander_grid_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// 4 x 3 pixels, row 0 at the top: black (0) occupied, white (255) free, 128 (occupancy 0.498,
// between the thresholds) unknown, 205 (map_saver's unknown, 0.196) unknown, 254 free.
const char* kPgmAscii = "P2\n# a comment\n4 3\n255\n0 0 254 255\n255 205 255 0\n255 128 255 255\n";
const char* kMapYaml =
    "image: map.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

TEST(MapFile, TrinaryAsMapServerReadsIt) {
  const auto dir = scratchDir("trinary");
  writeFile(dir / "map.pgm", kPgmAscii);
  writeFile(dir / "map.yaml", kMapYaml);
  const OccupancyGrid g = loadOccupancyMap((dir / "map.yaml").string(), false);
  ASSERT_EQ(g.width(), 4);
  ASSERT_EQ(g.height(), 3);
  EXPECT_EQ(g.resolution(), 0.5);
  // Grid row 0 is the image's bottom row.
  const std::vector<CellState> expected{F, U, F, F,   // image row 2
                                        F, U, F, O,   // image row 1
                                        O, O, F, F};  // image row 0
  EXPECT_EQ(g.cells(), expected);
  // Column 3's bottom cell is free, the one above it occupied: y = 2 + 0.5 = 2.5.
  EXPECT_NEAR(g.rayCast(Point2(2.75, 0.0), Vec2(0, 1), 10.0), 2.5, 1e-12);
  // Column 1: unknown cells free, so the ray meets the top row at y = 3.0.
  EXPECT_NEAR(g.rayCast(Point2(1.75, 0.0), Vec2(0, 1), 10.0), 3.0, 1e-12);
  // With unknown as occupied the bottom cell stops it at y = 2.0.
  const OccupancyGrid solid = loadOccupancyMap((dir / "map.yaml").string(), true);
  EXPECT_NEAR(solid.rayCast(Point2(1.75, 0.0), Vec2(0, 1), 10.0), 2.0, 1e-12);
  EXPECT_EQ(solid.solidCount(), 5u);

  // negate: p = v / 255, so white is occupied and black free; 205 (0.80) is occupied, 128
  // (0.502) unknown, 254 occupied.
  writeFile(dir / "negated.yaml", std::string(kMapYaml).replace(
                                      std::string(kMapYaml).find("negate: 0"), 9, "negate: 1"));
  const OccupancyGrid n = loadOccupancyMap((dir / "negated.yaml").string(), false);
  const std::vector<CellState> negated{O, U, O, O, O, O, O, F, F, F, O, O};
  EXPECT_EQ(n.cells(), negated);

  // The same image as binary P5 gives the same grid.
  const unsigned char pixels[] = {0, 0, 254, 255, 255, 205, 255, 0, 255, 128, 255, 255};
  writeFile(dir / "map.pgm", std::string("P5\n4 3\n255\n") +
                                 std::string(reinterpret_cast<const char*>(pixels), 12));
  EXPECT_EQ(loadOccupancyMap((dir / "map.yaml").string(), false).cells(), expected);
  std::filesystem::remove_all(dir);
}

TEST(MapFile, AWorldFileReferencesItsMapRelativelyWithUnknownSolidByDefault) {
  const auto dir = scratchDir("world");
  writeFile(dir / "map.pgm", kPgmAscii);
  writeFile(dir / "map.yaml", kMapYaml);
  writeFile(dir / "w.yaml",
            "name: mapped\nstart: [0, 0, 0]\nmap: map.yaml\n"
            "obstacles:\n  - {type: circle, center: [-3, 0], radius: 0.2}\n");
  const WorldFile f = iwander_cbmpc::sim::loadWorldFile((dir / "w.yaml").string());
  EXPECT_EQ(f.world.obstacles().size(), 1u);
  ASSERT_EQ(f.world.grids().size(), 1u);
  EXPECT_TRUE(f.world.grids()[0].unknownIsOccupied());
  EXPECT_NEAR(f.world.rayCast(Point2(1.75, 0.0), Vec2(0, 1), 10.0), 2.0, 1e-12);
  EXPECT_NEAR(f.world.rayCast(Point2(-1.0, 0.0), Vec2(-1, 0), 10.0), 1.8, 1e-12);  // circle

  writeFile(dir / "w_open.yaml",
            "name: mapped\nstart: [0, 0, 0]\nmap: {file: map.yaml, unknown_is_occupied: false}\n");
  const WorldFile open = iwander_cbmpc::sim::loadWorldFile((dir / "w_open.yaml").string());
  EXPECT_FALSE(open.world.grids()[0].unknownIsOccupied());
  EXPECT_NEAR(open.world.rayCast(Point2(1.75, 0.0), Vec2(0, 1), 10.0), 3.0, 1e-12);

  const auto errorOf = [&](const std::string& yaml) {
    try {
      iwander_cbmpc::sim::parseWorldFile(yaml, "w.yaml", dir.string());
    } catch (const WorldFileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf("name: m\nstart: [0, 0, 0]\nmap: {file: map.yaml, unknown_is_occupied: "
                    "maybe}\n")
                .find("unknown_is_occupied"),
            std::string::npos);
  EXPECT_NE(errorOf("name: m\nstart: [0, 0, 0]\nmap: {file: map.yaml, unknown: true}\n")
                .find("unknown key 'unknown'"),
            std::string::npos);
  EXPECT_NE(errorOf("name: m\nstart: [0, 0, 0]\nmap: [map.yaml]\n").find("map"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MapFile, BadMapsNameTheFileAndTheProblem) {
  const auto dir = scratchDir("bad");
  const std::string map = (dir / "map.yaml").string();
  const auto errorOfMap = [&](const std::string& yaml, const std::string& pgm) {
    writeFile(dir / "map.yaml", yaml);
    writeFile(dir / "map.pgm", pgm);
    try {
      loadOccupancyMap(map, true);
    } catch (const WorldFileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  const std::string yaml(kMapYaml);
  const auto with = [&yaml](const std::string& from, const std::string& to) {
    std::string y = yaml;
    return y.replace(y.find(from), from.size(), to);
  };
  std::string m = errorOfMap(yaml, "P3\n4 3\n255\n");
  EXPECT_TRUE(has(m, "map.pgm") && has(m, "magic")) << m;
  m = errorOfMap(yaml, std::string("P5\n4 3\n255\n") + std::string(5, '\0'));
  EXPECT_TRUE(has(m, "ends early")) << m;
  m = errorOfMap(yaml, "P2\n4 3\n255\n0 0 0\n");
  EXPECT_TRUE(has(m, "ends early")) << m;
  m = errorOfMap(yaml, "P2\n0 3\n255\n");
  EXPECT_TRUE(has(m, "width")) << m;
  m = errorOfMap(yaml, "P2\n2 1\n100\n0 101\n");
  EXPECT_TRUE(has(m, "exceeds maxval")) << m;
  m = errorOfMap(with("resolution: 0.5", "resolution: 0.0"), kPgmAscii);
  EXPECT_TRUE(has(m, "map.yaml") && has(m, "resolution")) << m;
  m = errorOfMap(yaml + "colour: red\n", kPgmAscii);
  EXPECT_TRUE(has(m, "unknown key 'colour'")) << m;
  m = errorOfMap(with("free_thresh: 0.196\n", ""), kPgmAscii);
  EXPECT_TRUE(has(m, "missing key 'free_thresh'")) << m;
  m = errorOfMap(with("free_thresh: 0.196", "free_thresh: 0.7"), kPgmAscii);
  EXPECT_TRUE(has(m, "free_thresh") && has(m, "occupied_thresh")) << m;
  m = errorOfMap(with("occupied_thresh: 0.65", "occupied_thresh: 1.5"), kPgmAscii);
  EXPECT_TRUE(has(m, "occupied_thresh") && has(m, "[0, 1]")) << m;
  m = errorOfMap(with("negate: 0", "negate: 2"), kPgmAscii);
  EXPECT_TRUE(has(m, "negate")) << m;
  m = errorOfMap(yaml + "mode: scale\n", kPgmAscii);
  EXPECT_TRUE(has(m, "trinary")) << m;
  m = errorOfMap(with("image: map.pgm", "image: missing.pgm"), kPgmAscii);
  EXPECT_TRUE(has(m, "missing.pgm") && has(m, "cannot open")) << m;
  std::filesystem::remove_all(dir);
}

}  // namespace
