// registration.csv: one row per frame of Tracker::Track (FrameRegistration,
// tracker.hpp), written atomically.
#pragma once

#include <string>
#include <vector>

namespace semap {

struct FrameRegistration;

/// Writes the rows as CSV (header: timestamp,tx,ty,tz,qx,qy,qz,qw,converged,
/// fallback,iterations,inlier_ratio,rmse_m,conditioning,elapsed_ms,
/// valid_depth_pixels,failure) atomically. Throws Error with the path.
void WriteRegistrationCsv(const std::string& path, const std::vector<FrameRegistration>& rows);

}  // namespace semap
