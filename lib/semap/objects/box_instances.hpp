// Object instances told by the detector's boxes (the beam ends each box
// left, DetectionFootprints): pieces of a label that the same boxes reached
// are one object, and a piece that two boxes of one frame reached holds two,
// since a detector gives one box per object and frame. A box reaches a
// piece with ObjectConfig::box_min_ends of its beam ends in the piece's
// voxels, and reaches it mostly with more than half of its ends on the
// label's pieces. Pieces are lists of map voxels; frame W [m].
#pragma once

#include <cstdint>
#include <vector>

#include "semap/mapping/detection_footprints.hpp"
#include "semap/mapping/voxel_map.hpp"
#include "semap/objects/map_objects.hpp"

namespace semap {

/// Joins the pieces (`groups`) of label `label` that the same boxes reached
/// (ObjectConfig::box_share of the boxes that reached the one that fewer
/// reached), in the order of the pairs, never two pieces that two boxes of
/// one frame each reached mostly, not through a third either. Joined pieces
/// move into the first; the others are left empty. A piece that boxes
/// reached but none mostly is emptied: the spill of other objects' boxes
/// (the wall behind a desk). Adds to report.joined and report.dropped.
void JoinByBoxes(const VoxelMap& map, std::vector<std::vector<uint32_t>>& groups, const DetectionFootprints& fp,
                 uint16_t label, const ObjectConfig& config, BoxJoinReport& report);

/// Per piece, the pieces that two boxes of one frame reached mostly, one
/// each, with it, their ends there ObjectConfig::split_m apart (mean to
/// mean; a box hidden behind an object reaches it near where the object's
/// own box does), in no particular order: two objects, whatever else joins
/// them.
std::vector<std::vector<int>> PiecesApartByBoxes(const VoxelMap& map, const std::vector<std::vector<uint32_t>>& groups,
                                                 const DetectionFootprints& fp, uint16_t label,
                                                 const ObjectConfig& config);

/// The objects each group holds by the pieces apart in it (`apart_from`,
/// per piece, of the pieces before they were joined; piece_of[k]: the
/// piece of voxels[k], voxels increasing, -1 = none): the most pieces
/// pairwise apart (taken in order; 1 when none). The bases of two chairs
/// side by side, joined by the noise over the floor, stand under both
/// seats and join them.
std::vector<int> ObjectsPerGroupByApartPieces(const std::vector<uint32_t>& voxels, const std::vector<int>& piece_of,
                                              const std::vector<std::vector<int>>& apart_from,
                                              const std::vector<std::vector<uint32_t>>& groups);

/// The objects each piece holds by the boxes: the most boxes of one frame
/// that reached it mostly with their ends' means ObjectConfig::split_m
/// apart, in at least two frames (1 when none); a box hidden behind an
/// object reaches it near where the object's own box does.
std::vector<int> ObjectsPerGroupByBoxes(const VoxelMap& map, const std::vector<std::vector<uint32_t>>& groups,
                                        const DetectionFootprints& fp, uint16_t label, const ObjectConfig& config);

/// Merges objects seen under look-alike labels (ObjectConfig::
/// look_alike_share): objects a and b of two labels A and B, where no frame
/// whose boxes of A reached a (box_min_ends beam ends) has boxes of B that
/// reached b, and that are one thing: a lies with that share of its voxels
/// inside b's box (5 cm around it), or two boxes of B reached both a and b
/// (a file cabinet's front called a door in some frames). The one whose
/// boxes reached it in fewer frames (ties: the smaller) moves into the
/// other, label and all, and is left empty. Returns the indices of the
/// objects that grew, in increasing order.
std::vector<size_t> MergeLookAlikes(const VoxelMap& map, std::vector<MapObject>& objects,
                                    const DetectionFootprints& fp, const ObjectConfig& config);

}  // namespace semap
