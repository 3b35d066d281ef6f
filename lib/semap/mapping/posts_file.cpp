#include "semap/mapping/posts_file.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/atomic_file.hpp"
#include "semap/io/csv.hpp"

namespace semap {

void WritePostsCsv(const std::string& path, const PostMap& posts) {
  size_t k = 0;
  posts.ForEachPost([&](const Post&, const PostAlternatives& alts) { k = std::max(k, alts.size()); });
  WriteFileAtomic(path, [&](std::ostream& os) {
    os << "x,y,z,label,score_max,score_mean,count,strength,timestamp";
    for (size_t j = 0; j < k; ++j) os << ",label" << j + 2 << ",score" << j + 2;
    os << "\n" << std::setprecision(9);
    posts.ForEachPost([&](const Post& p, const PostAlternatives& alts) {
      const Eigen::Vector3f x = p.position_W();
      os << x.x() << "," << x.y() << "," << x.z() << "," << CsvField(posts.labels()[p.label]) << "," << p.score_max << ","
         << p.score_mean() << "," << p.count << "," << posts.Strength(p) << "," << std::setprecision(17) << posts.FrameTimestamp(p) << std::setprecision(9);
      for (size_t j = 0; j < k; ++j) {
        if (j < alts.size()) {
          os << "," << CsvField(posts.labels()[alts[j].first]) << "," << alts[j].second;
        } else {
          os << ",,";
        }
      }
      os << "\n";
    });
  });
}

void WritePostsPcd(const std::string& path, const PostMap& posts) {
  WriteFileAtomic(path, [&](std::ostream& os) {
    const size_t n = posts.size();
    os << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z label score count\n"
          "SIZE 4 4 4 4 4 4\nTYPE F F F U F U\nCOUNT 1 1 1 1 1 1\nWIDTH "
       << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA ascii\n"
       << std::setprecision(9);
    posts.ForEachPost([&](const Post& p, const PostAlternatives&) {
      const Eigen::Vector3f x = p.position_W();
      os << x.x() << " " << x.y() << " " << x.z() << " " << p.label << " "
         << p.score_mean() << " " << p.count << "\n";
    });
  });
}

std::vector<PostRecord> ReadPostsCsv(const std::string& path) {
  std::ifstream in = OpenText(path, "posts file");
  CsvReader reader(in, path, CsvOptions{/*comments=*/false});
  CsvRecord record;
  std::vector<PostRecord> records;
  bool header = false;
  while (reader.Next(record)) {
    const std::vector<std::string>& f = record.fields;
    const int line_no = record.line;
    if (!header) {
      if (f.size() < 9 || f[0] != "x" || f[3] != "label" || f[8] != "timestamp") {
        throw InputError(path, line_no, "expected header 'x,y,z,label,score_max,score_mean,count,strength,timestamp'");
      }
      header = true;
      continue;
    }
    if (f.size() < 9) throw InputError(path, line_no, "expected at least 9 columns");
    PostRecord r;
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) r.position_W[a] = static_cast<float>(CsvNumber(path, record, a, axes[a]));
    r.label = f[3];
    if (r.label.empty()) throw InputError(path, line_no, "label is empty");
    r.score_max = static_cast<float>(CsvNumber(path, record, 4, "score_max"));
    r.score_mean = static_cast<float>(CsvNumber(path, record, 5, "score_mean"));
    const double count = CsvNumber(path, record, 6, "count");
    if (!(count >= 0 && count <= std::numeric_limits<int>::max()) || count != std::floor(count)) {
      throw InputError(path, line_no, "count must be a whole number in [0, 2^31)");
    }
    r.count = static_cast<int>(count);
    r.strength = static_cast<float>(CsvNumber(path, record, 7, "strength"));
    r.timestamp = CsvNumber(path, record, 8, "timestamp");
    records.push_back(r);
  }
  if (!header) throw InputError(path, "empty posts file (no header)");
  return records;
}

}  // namespace semap
