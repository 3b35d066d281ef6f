// The grid's files: ROS map_server (grid.pgm + grid.yaml, read and written)
// and the labeling's images (labels.png with a legend, labels.pgm with 0 = no
// label and class index + 1 otherwise). Image row 0 is the highest world y,
// as in map_server; every file is written atomically.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "semap/grid/grid.hpp"

namespace semap {

/// Writes `pgm_path` (P5, occupied 0, free 254, unknown 205) and `yaml_path`
/// (image: <pgm file name>, resolution, origin [x, y, 0], negate 0,
/// occupied_thresh 0.65, free_thresh 0.196), both atomically.
void SaveMapServer(const std::string& pgm_path, const std::string& yaml_path, const OccupancyGrid& grid);

/// Reads a map_server yaml and its image (trinary interpretation with the
/// file's thresholds and negate). Throws InputError naming the file.
OccupancyGrid LoadMapServer(const std::string& yaml_path);

/// Colored PNG: free white, unknown grey, occupied unlabeled black, labeled
/// cells in the class color, each cell a square of LabelPngCellPx pixels
/// (nearest neighbour), with a legend of the classes present on the right
/// (plots/canvas.hpp's style), each shown with its labels.pgm value
/// ("1 chair"). Row 0 is the highest y, as in grid.pgm.
void SaveLabelPng(const std::string& path, const OccupancyGrid& grid, const GridLabeling& labeling,
                  const std::vector<std::string>& class_names);

/// Label grid PGM: 0 = no label, else class index + 1, i.e. the line number of
/// classes.txt (1 = its first line), as map_server users expect of 0. 8-bit
/// with up to 255 classes, 16-bit with up to 65535; more throw Error. Same
/// orientation as grid.pgm.
void SaveLabelPgm(const std::string& path, const OccupancyGrid& grid, const GridLabeling& labeling,
                  size_t num_classes);

/// Pixels per cell edge of labels.png: the smallest integer that makes the
/// grid's long side at least 800 px (1 for a grid that large already).
int LabelPngCellPx(int width_cells, int height_cells);

/// Color of class `index`: the palette of map.ply (PaletteColor), BGR order.
Eigen::Vector3i ClassColorBgr(int index);

}  // namespace semap
