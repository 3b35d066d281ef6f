#include "semap/io/io_settings.hpp"

namespace semap {

SettingTable Settings(BackProjectConfig& c) {
  return {
      Integer("stride", &c.stride, "px", "use every N-th pixel", ">= 1"),
      Real("min-depth", &c.min_depth_m, "m", "nearer depth readings are dropped", ">= 0"),
      Real("max-depth", &c.max_depth_m, "m", "farther depth readings are dropped", "> 0"),
  };
}

SettingTable Settings(PreselectConfig& c) {
  return {
      Integer("top-n", &c.top_n, "", "keep the N labels with the largest summed probability (Sec. III-B)", ">= 1"),
      List("keep", &c.keep, "labels always kept (repeat or comma-separate)"),
      List("drop", &c.drop, "labels removed by hand (repeat or comma-separate)"),
      Text("keep-file", &c.keep_file, "FILE", "labels always kept, one per line ('#' comments)"),
      Text("drop-file", &c.drop_file, "FILE", "labels removed by hand, one per line (drops win over keeps)"),
  };
}

}  // namespace semap
