#include "iwander_cbmpc/sim/map_file.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "iwander_cbmpc/sim/world.h"
#include "yaml_reading.h"

namespace iwander_cbmpc {
namespace sim {
namespace {

using yaml_reading::checkKeys;
using yaml_reading::fail;
using yaml_reading::readNumber;
using yaml_reading::readVector;

// A PGM image (P5 binary with maxval <= 255, or P2 ASCII with maxval <= 65535), as values
// scaled to 0..255. Row 0 is the top row.
struct Pgm {
  int width = 0;
  int height = 0;
  std::vector<double> value;  // width * height, row-major
};

Pgm readPgm(const std::string& path) {
  constexpr long kMaxCells = 4096L * 4096L;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldFileError(path + ": cannot open the map image");
  const auto bad = [&path](const std::string& what) {
    return WorldFileError(path + ": not a usable PGM image: " + what);
  };
  // Header tokens, skipping whitespace and '#' comments.
  const auto token = [&]() {
    std::string t;
    char c = 0;
    while (in.get(c)) {
      if (c == '#') {
        std::string comment;
        std::getline(in, comment);
      } else if (!std::isspace(static_cast<unsigned char>(c))) {
        t.push_back(c);
        break;
      }
    }
    while (in.get(c) && !std::isspace(static_cast<unsigned char>(c))) t.push_back(c);
    return t;
  };
  const auto number = [&](const char* what, long max) {
    const std::string t = token();
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      throw bad(std::string("bad ") + what + " '" + t + "'");
    }
    const long v = std::stol(t);
    if (v < 1 || v > max) throw bad(std::string(what) + " " + t + " out of range");
    return v;
  };
  const std::string magic = token();
  if (magic != "P5" && magic != "P2") throw bad("magic '" + magic + "', expected P5 or P2");
  Pgm pgm;
  pgm.width = static_cast<int>(number("width", 4096));
  pgm.height = static_cast<int>(number("height", 4096));
  const long maxval = number("maxval", magic == "P5" ? 255 : 65535);
  const long cells = static_cast<long>(pgm.width) * pgm.height;
  if (cells > kMaxCells) throw bad("more than 4096 x 4096 cells");
  pgm.value.resize(static_cast<std::size_t>(cells));
  const double scale = 255.0 / static_cast<double>(maxval);
  if (magic == "P5") {
    // The single whitespace after maxval was consumed by token().
    std::vector<unsigned char> bytes(static_cast<std::size_t>(cells));
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(cells));
    if (in.gcount() != cells) throw bad("the pixel data ends early");
    for (long i = 0; i < cells; ++i) {
      if (bytes[static_cast<std::size_t>(i)] > maxval) throw bad("a pixel exceeds maxval");
      pgm.value[static_cast<std::size_t>(i)] = bytes[static_cast<std::size_t>(i)] * scale;
    }
  } else {
    for (long i = 0; i < cells; ++i) {
      const std::string t = token();
      if (t.empty()) throw bad("the pixel data ends early");
      if (t.size() > 5 || t.find_first_not_of("0123456789") != std::string::npos) {
        throw bad("bad pixel '" + t + "'");
      }
      const long v = std::stol(t);
      if (v > maxval) throw bad("a pixel exceeds maxval");
      pgm.value[static_cast<std::size_t>(i)] = static_cast<double>(v) * scale;
    }
  }
  return pgm;
}

std::string imagePath(const std::string& map_yaml_path, const std::string& image) {
  if (image.front() == '/') return image;
  const std::size_t slash = map_yaml_path.find_last_of('/');
  return slash == std::string::npos ? image : map_yaml_path.substr(0, slash + 1) + image;
}

double readThreshold(const YAML::Node& root, const std::string& key, const std::string& source) {
  const double v = readNumber(root[key], source, key);
  if (!(v >= 0.0 && v <= 1.0)) fail(source, key, "must be in [0, 1]");
  return v;
}

}  // namespace

OccupancyGrid loadOccupancyMap(const std::string& map_yaml_path, bool unknown_is_occupied) {
  std::ifstream in(map_yaml_path);
  if (!in) throw WorldFileError(map_yaml_path + ": cannot open the map file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw WorldFileError(map_yaml_path + ": not valid YAML: " + e.what());
  }
  const std::string& source = map_yaml_path;
  if (!root.IsMap()) throw WorldFileError(source + ": expected a map at the top level");
  checkKeys(root, {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh",
                   "mode"},
            {"image", "resolution", "origin", "occupied_thresh", "free_thresh"}, source, "map");
  if (!root["image"].IsScalar() || root["image"].Scalar().empty()) {
    fail(source, "image", "expected a file name");
  }
  const double resolution = readNumber(root["resolution"], source, "resolution");
  if (!(resolution > 0.0)) fail(source, "resolution", "must be > 0 [m]");
  const Eigen::Vector3d origin = readVector(root["origin"], 3, source, "origin");
  const double occupied = readThreshold(root, "occupied_thresh", source);
  const double free = readThreshold(root, "free_thresh", source);
  if (free > occupied) fail(source, "free_thresh", "must not exceed occupied_thresh");
  bool negate = false;
  if (root["negate"]) {
    const double n = readNumber(root["negate"], source, "negate");
    if (n != 0.0 && n != 1.0) fail(source, "negate", "must be 0 or 1");
    negate = n == 1.0;
  }
  if (root["mode"] && (!root["mode"].IsScalar() || root["mode"].Scalar() != "trinary")) {
    fail(source, "mode", "only 'trinary' (the default) is supported");
  }
  const Pgm pgm = readPgm(imagePath(map_yaml_path, root["image"].Scalar()));

  std::vector<CellState> cells(pgm.value.size());
  for (int row = 0; row < pgm.height; ++row) {
    // The image's row 0 is the top; the grid's row 0 is the bottom.
    const std::size_t image_row = static_cast<std::size_t>(pgm.height - 1 - row) * pgm.width;
    for (int col = 0; col < pgm.width; ++col) {
      const double v = pgm.value[image_row + col];
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      cells[static_cast<std::size_t>(row) * pgm.width + col] =
          p > occupied ? CellState::kOccupied : p < free ? CellState::kFree : CellState::kUnknown;
    }
  }
  return OccupancyGrid(pgm.width, pgm.height, resolution, origin, std::move(cells),
                       unknown_is_occupied);
}

}  // namespace sim
}  // namespace iwander_cbmpc
