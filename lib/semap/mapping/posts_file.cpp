#include "semap/mapping/posts_file.hpp"

#include <algorithm>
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

void WriteBeamEndsCsv(const std::string& path, const PostMap& posts) {
  const DetectionFootprints& fp = posts.footprints();
  WriteFileAtomic(path, [&](std::ostream& os) {
    os << "box,frame,label,x,y,z\n" << std::setprecision(9);
    size_t row_box = 0;  // boxes without an end have no row and no number
    for (size_t b = 0; b < fp.boxes(); ++b) {
      if (fp.begin(b) == fp.end(b)) continue;
      const std::string label = CsvField(posts.labels()[fp.label(b)]);
      for (size_t e = fp.begin(b); e < fp.end(b); ++e) {
        const Eigen::Vector3f& x = fp.ends()[e];
        os << row_box << "," << fp.frame(b) << "," << label << "," << x.x() << "," << x.y() << "," << x.z() << "\n";
      }
      ++row_box;
    }
  });
}

DetectionFootprints ReadBeamEndsCsv(const std::string& path, const std::vector<std::string>& label_names) {
  std::ifstream in = OpenText(path, "beam ends file");
  CsvReader reader(in, path, CsvOptions{/*comments=*/false});
  CsvRecord record;
  DetectionFootprints fp;
  bool header = false;
  double last_box = -1;
  while (reader.Next(record)) {
    const std::vector<std::string>& f = record.fields;
    if (!header) {
      if (f.size() != 6 || f[0] != "box" || f[1] != "frame" || f[2] != "label" || f[3] != "x") {
        throw InputError(path, record.line, "expected header 'box,frame,label,x,y,z'");
      }
      header = true;
      continue;
    }
    if (f.size() != 6) throw InputError(path, record.line, "expected 6 columns");
    const double box = CsvNumber(path, record, 0, "box"), frame = CsvNumber(path, record, 1, "frame");
    if (box != std::floor(box) || frame != std::floor(frame) || !(frame >= 0 && frame < (1 << 24))) {
      throw InputError(path, record.line, "box and frame must be whole numbers (frame in [0, 2^24))");
    }
    const auto name = std::find(label_names.begin(), label_names.end(), f[2]);
    if (name == label_names.end()) throw InputError(path, record.line, "label '" + f[2] + "' is not in the map's labels");
    if (box != last_box) {
      if (box != last_box + 1) {
        throw InputError(path, record.line,
                         "box " + f[0] + " does not follow box " + std::to_string(static_cast<int64_t>(last_box)));
      }
      if (fp.boxes() > 0 && frame < fp.frame(fp.boxes() - 1)) {
        throw InputError(path, record.line, "frame " + f[1] + " comes after a later frame");
      }
      fp.BeginBox(static_cast<uint16_t>(name - label_names.begin()), static_cast<uint32_t>(frame));
      last_box = box;
    } else if (fp.label(fp.boxes() - 1) != name - label_names.begin() || fp.frame(fp.boxes() - 1) != frame) {
      throw InputError(path, record.line, "box " + f[0] + " changes its label or frame");
    }
    Eigen::Vector3f x;
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) x[a] = static_cast<float>(CsvNumber(path, record, 3 + a, axes[a]));
    fp.AddEnd(x);
  }
  if (!header) throw InputError(path, "empty beam ends file (no header)");
  return fp;
}

}  // namespace semap
