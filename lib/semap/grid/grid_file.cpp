#include "semap/grid/grid_file.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/image_file.hpp"
#include "semap/io/palette.hpp"
#include "semap/plots/canvas.hpp"

namespace semap {
namespace {

/// labels.pgm: 0 = no label, class index l is stored as l + 1.
constexpr int kPgmNone = 0;
constexpr size_t kMaxPgmLabel = 65535;
inline int PgmValue(int32_t class_index) { return class_index + 1; }

/// The legend's text of class l: its labels.pgm value and its name.
std::string LegendText(int l, const std::vector<std::string>& class_names) {
  return std::to_string(PgmValue(l)) + " " +
         (l < static_cast<int>(class_names.size()) ? class_names[l] : std::to_string(l));
}

/// Image row of grid row y (map_server: first row = highest y).
inline int ImageRow(const OccupancyGrid& grid, int y) { return grid.height - 1 - y; }

std::string TrimSpaces(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace

void SaveMapServer(const std::string& pgm_path, const std::string& yaml_path, const OccupancyGrid& grid) {
  if (grid.width <= 0 || grid.height <= 0) throw Error(pgm_path + ": empty grid (no map points in the z band)");
  cv::Mat image(grid.height, grid.width, CV_8UC1);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const int8_t v = grid.At({x, y});
      image.at<uint8_t>(ImageRow(grid, y), x) =
          v == OccupancyGrid::kOccupied ? 0 : (v == OccupancyGrid::kFree ? 254 : 205);
    }
  WritePgmAtomic(pgm_path, image);
  std::ostringstream yaml;
  yaml << std::setprecision(10) << "image: " << std::filesystem::path(pgm_path).filename().string() << "\n"
       << "resolution: " << grid.resolution_m << "\n"
       << "origin: [" << grid.origin_m.x() << ", " << grid.origin_m.y() << ", 0.0]\n"
       << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  WriteTextAtomic(yaml_path, yaml.str());
}

OccupancyGrid LoadMapServer(const std::string& yaml_path) {
  std::ifstream in = OpenText(yaml_path, "map yaml");
  std::string line, image_name;
  double resolution = 0, occupied_thresh = 0.65, free_thresh = 0.196;
  int negate = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  bool has_origin = false;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = TrimSpaces(line);
    if (line.empty()) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) throw InputError(yaml_path, line_no, "expected 'key: value'");
    const std::string key = TrimSpaces(line.substr(0, colon)), value = TrimSpaces(line.substr(colon + 1));
    try {
      if (key == "image") {
        image_name = value;
      } else if (key == "resolution") {
        resolution = std::stod(value);
      } else if (key == "origin") {
        std::string v = value;
        std::replace(v.begin(), v.end(), '[', ' ');
        std::replace(v.begin(), v.end(), ']', ' ');
        std::replace(v.begin(), v.end(), ',', ' ');
        std::istringstream ss(v);
        if (!(ss >> origin.x() >> origin.y())) throw std::invalid_argument("origin");
        has_origin = true;
      } else if (key == "negate") {
        negate = std::stoi(value);
      } else if (key == "occupied_thresh") {
        occupied_thresh = std::stod(value);
      } else if (key == "free_thresh") {
        free_thresh = std::stod(value);
      }  // other keys (mode, ...) are ignored
    } catch (const std::exception&) {
      throw InputError(yaml_path, line_no, "malformed value of '" + key + "'");
    }
  }
  if (image_name.empty()) throw InputError(yaml_path, "no 'image' key");
  if (!(resolution > 0)) throw InputError(yaml_path, "missing or non-positive 'resolution'");
  if (!has_origin) throw InputError(yaml_path, "no 'origin' key");
  std::filesystem::path image_path(image_name);
  if (image_path.is_relative()) image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  const cv::Mat image = ReadImage(image_path.string(), ImageRead::kGray);
  OccupancyGrid grid;
  grid.resolution_m = resolution;
  grid.origin_m = origin;
  grid.width = image.cols;
  grid.height = image.rows;
  grid.cells.resize(static_cast<size_t>(grid.width) * grid.height);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const double v = image.at<uint8_t>(ImageRow(grid, y), x);
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      grid.cells[static_cast<size_t>(y) * grid.width + x] =
          p > occupied_thresh ? OccupancyGrid::kOccupied : (p < free_thresh ? OccupancyGrid::kFree : OccupancyGrid::kUnknown);
    }
  return grid;
}

Eigen::Vector3i ClassColorBgr(int index) {
  if (index < 0) return {0, 0, 0};
  const auto rgb = PaletteColor(index);  // the colors of map.ply
  return {rgb[2], rgb[1], rgb[0]};
}

int LabelPngCellPx(int width_cells, int height_cells) {
  constexpr int kMinLongSidePx = 800;
  const int long_side = std::max({width_cells, height_cells, 1});
  return (kMinLongSidePx + long_side - 1) / long_side;
}

void SaveLabelPng(const std::string& path, const OccupancyGrid& grid, const GridLabeling& labeling,
                  const std::vector<std::string>& class_names) {
  std::vector<int> present;
  for (int32_t l : labeling.labels) {
    if (l >= 0 && std::find(present.begin(), present.end(), l) == present.end()) present.push_back(l);
  }
  std::sort(present.begin(), present.end());
  std::vector<LegendEntry> legend;
  for (int l : present) legend.push_back({LegendText(l, class_names), LabelColorBgr(l)});
  constexpr int kMargin = 8;
  const cv::Size legend_px = LegendSize(legend);
  cv::Mat cells(std::max(1, grid.height), std::max(1, grid.width), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const size_t i = static_cast<size_t>(y) * grid.width + x;
      const int8_t v = grid.cells[i];
      cv::Vec3b color(255, 255, 255);
      if (v == OccupancyGrid::kUnknown) color = cv::Vec3b(205, 205, 205);
      if (v == OccupancyGrid::kOccupied) color = cv::Vec3b(0, 0, 0);
      if (i < labeling.labels.size() && labeling.labels[i] >= 0) {
        const Eigen::Vector3i c = ClassColorBgr(labeling.labels[i]);
        color = cv::Vec3b(c[0], c[1], c[2]);
      }
      cells.at<cv::Vec3b>(ImageRow(grid, y), x) = color;
    }
  const int k = LabelPngCellPx(grid.width, grid.height);
  cv::Mat scaled;
  cv::resize(cells, scaled, cv::Size(cells.cols * k, cells.rows * k), 0, 0, cv::INTER_NEAREST);
  const int legend_w = legend.empty() ? 0 : legend_px.width + 2 * kMargin;
  cv::Mat image = WhiteCanvas({scaled.cols + legend_w, std::max(scaled.rows, legend_px.height + 2 * kMargin)});
  scaled.copyTo(image(cv::Rect(0, 0, scaled.cols, scaled.rows)));
  DrawLegend(image, legend, {scaled.cols + kMargin, kMargin});
  WritePngAtomic(path, image);
}

void SaveLabelPgm(const std::string& path, const OccupancyGrid& grid, const GridLabeling& labeling,
                  size_t num_classes) {
  if (grid.width <= 0 || grid.height <= 0) throw Error(path + ": empty grid");
  if (num_classes > kMaxPgmLabel) {
    throw Error(path + ": " + std::to_string(num_classes) + " classes; a 16-bit PGM holds at most " +
                std::to_string(kMaxPgmLabel));
  }
  const bool wide = num_classes > 255;
  const int max_value = wide ? 65535 : 255;
  cv::Mat image(grid.height, grid.width, wide ? CV_16UC1 : CV_8UC1);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const int32_t l = labeling.labels[static_cast<size_t>(y) * grid.width + x];
      const int v = l >= 0 ? PgmValue(l) : kPgmNone;
      if (v > max_value) throw Error(path + ": label " + std::to_string(l) + " is not below the class count");
      if (wide) {
        image.at<uint16_t>(ImageRow(grid, y), x) = static_cast<uint16_t>(v);
      } else {
        image.at<uint8_t>(ImageRow(grid, y), x) = static_cast<uint8_t>(v);
      }
    }
  WritePgmAtomic(path, image);
}

}  // namespace semap
