// Where each detector box's beams ended: for every box of every frame, its
// label and the beam ends that placed or merged a post (after the box depth
// gate). Merged posts forget which box placed them; the footprints keep it,
// so the objects step can tell that two pieces of a label were seen inside
// the same box (one desk behind a chair: two pieces, one box). 12 bytes per
// beam end and 14 per box, bounded by frames x boxes x beams. Frame: world W [m].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace semap {

class DetectionFootprints {
 public:
  /// Starts the next box, of `label` (PostMap label index), in frame `frame`.
  void BeginBox(uint16_t label, uint32_t frame);
  /// One beam end of the box begun last.
  void AddEnd(const Eigen::Vector3f& end_W) { ends_.push_back(end_W); }

  size_t boxes() const { return labels_.size(); }
  uint16_t label(size_t box) const { return labels_[box]; }
  uint32_t frame(size_t box) const { return frames_[box]; }
  /// The beam ends of `box`: [begin(box), end(box)) of ends().
  size_t begin(size_t box) const { return first_[box]; }
  size_t end(size_t box) const { return box + 1 < first_.size() ? first_[box + 1] : ends_.size(); }
  const std::vector<Eigen::Vector3f>& ends() const { return ends_; }
  void Clear();
  size_t MemoryBytes() const;

 private:
  std::vector<uint16_t> labels_;
  std::vector<uint32_t> frames_;
  std::vector<size_t> first_;
  std::vector<Eigen::Vector3f> ends_;
};

}  // namespace semap
