#include "semap/registration/registration_csv.hpp"

#include <cstdio>
#include <ostream>

#include "semap/io/atomic_file.hpp"
#include "semap/registration/tracker.hpp"

namespace semap {

void WriteRegistrationCsv(const std::string& path, const std::vector<FrameRegistration>& rows) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    out << "timestamp,tx,ty,tz,qx,qy,qz,qw,converged,fallback,iterations,inlier_ratio,rmse_m,"
           "conditioning,elapsed_ms,valid_depth_pixels,failure,init,feature_inliers,degenerate_directions,"
           "keyframe,reseeded,loops,optimized\n";
    char buf[512];
    for (const auto& r : rows) {
      const Eigen::Quaterniond q(r.T_W_C.rotation());
      const Eigen::Vector3d t = r.T_W_C.translation();
      std::string failure = r.failure;
      for (char& ch : failure) {
        if (ch == ',' || ch == '\n' || ch == '"') ch = ';';
      }
      std::snprintf(buf, sizeof buf, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%.4f,%.6f,%.3g,%.3f,%d,",
                    r.timestamp, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), r.converged ? 1 : 0,
                    r.fallback ? 1 : 0, r.iterations, r.inlier_ratio, r.rmse_m, r.conditioning, r.elapsed_ms,
                    r.valid_depth_pixels);
      // Loop edges closed at this frame: the timestamps of their keyframes, ';'-separated.
      std::string loops;
      for (int frame : r.loops) {
        char stamp[32];
        std::snprintf(stamp, sizeof stamp, "%s%.6f", loops.empty() ? "" : ";",
                      frame >= 0 && frame < static_cast<int>(rows.size()) ? rows[frame].timestamp : -1.0);
        loops += stamp;
      }
      out << buf << failure << "," << r.init << "," << r.feature_inliers << "," << r.degenerate_directions << ","
          << (r.keyframe ? 1 : 0) << "," << (r.reseeded ? 1 : 0) << "," << loops << "," << (r.optimized ? 1 : 0)
          << "\n";
    }
  });
}

}  // namespace semap
