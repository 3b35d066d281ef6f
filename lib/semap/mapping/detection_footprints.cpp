#include "semap/mapping/detection_footprints.hpp"

namespace semap {

void DetectionFootprints::BeginBox(uint16_t label, uint32_t frame) {
  labels_.push_back(label);
  frames_.push_back(frame);
  first_.push_back(ends_.size());
}

void DetectionFootprints::Clear() {
  labels_.clear();
  frames_.clear();
  first_.clear();
  ends_.clear();
}

size_t DetectionFootprints::MemoryBytes() const {
  return labels_.capacity() * sizeof(uint16_t) + frames_.capacity() * sizeof(uint32_t) + first_.capacity() * sizeof(size_t) +
         ends_.capacity() * sizeof(Eigen::Vector3f);
}

}  // namespace semap
