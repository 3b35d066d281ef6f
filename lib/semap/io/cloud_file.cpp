#include "semap/io/cloud_file.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <ostream>
#include <cmath>
#include <sstream>
#include <type_traits>
#include <vector>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

// PCL's writers refuse empty clouds (semap writes empty label clouds on
// purpose) and its readers crash on some malformed headers, so the simple
// binary/ascii PCD and PLY codecs are our own; tests check them against PCL.
namespace {

template <typename PointT>
constexpr bool kHasRgb = std::is_same_v<PointT, pcl::PointXYZRGB> ||
                         std::is_same_v<PointT, pcl::PointXYZRGBL>;
template <typename PointT>
constexpr bool kHasLabel = std::is_same_v<PointT, pcl::PointXYZL> ||
                           std::is_same_v<PointT, pcl::PointXYZRGBL>;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

CloudFormats ParseCloudFormats(const std::string& text) {
  CloudFormats f{false, false};
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const std::string name = Trim(item);
    bool& on = name == "pcd" ? f.pcd : f.ply;
    if ((name != "pcd" && name != "ply") || on) {
      throw UsageError("--formats", "must be pcd, ply or pcd,ply, not '" + text + "'");
    }
    on = true;
  }
  if (!f.pcd && !f.ply) throw UsageError("--formats", "must be pcd, ply or pcd,ply, not '" + text + "'");
  return f;
}

std::string ToString(const CloudFormats& f) { return f.pcd && f.ply ? "pcd,ply" : f.pcd ? "pcd" : "ply"; }

namespace {

constexpr size_t kBlockPoints = size_t{1} << 15;

/// `label_field`: the name of PointT's label in the file.
template <typename PointT>
std::string PcdHeader(size_t n, const std::string& label_field = "label") {
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  if constexpr (kHasRgb<PointT>) fields += " rgb", sizes += " 4", types += " F", counts += " 1";
  if constexpr (kHasLabel<PointT>) fields += " " + label_field, sizes += " 4", types += " U", counts += " 1";
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " << fields
         << "\nSIZE " << sizes << "\nTYPE " << types << "\nCOUNT " << counts << "\nWIDTH " << n
         << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  return header.str();
}

template <typename PointT>
constexpr size_t kPcdRecord = 12 + (kHasRgb<PointT> ? 4 : 0) + (kHasLabel<PointT> ? 4 : 0);

template <typename PointT>
void EncodePcd(const PointT& p, char* dst) {
  std::memcpy(dst, &p.x, 4), std::memcpy(dst + 4, &p.y, 4), std::memcpy(dst + 8, &p.z, 4);
  if constexpr (kHasRgb<PointT>) std::memcpy(dst + 12, &p.rgba, 4);
  if constexpr (kHasLabel<PointT>) std::memcpy(dst + (kHasRgb<PointT> ? 16 : 12), &p.label, 4);
}

template <typename PointT>
std::string PlyHeader(size_t n) {
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by semap\nelement vertex " << n
         << "\nproperty float x\nproperty float y\nproperty float z\n";
  if constexpr (kHasRgb<PointT>) {
    header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  if constexpr (kHasLabel<PointT>) header << "property uint label\n";
  header << "end_header\n";
  return header.str();
}

template <typename PointT>
constexpr size_t kPlyRecord = 12 + (kHasRgb<PointT> ? 3 : 0) + (kHasLabel<PointT> ? 4 : 0);

template <typename PointT>
void EncodePly(const PointT& p, char* dst) {
  std::memcpy(dst, &p.x, 4), std::memcpy(dst + 4, &p.y, 4), std::memcpy(dst + 8, &p.z, 4);
  if constexpr (kHasRgb<PointT>) dst[12] = static_cast<char>(p.r), dst[13] = static_cast<char>(p.g),
                                 dst[14] = static_cast<char>(p.b);
  if constexpr (kHasLabel<PointT>) {
    const auto label = static_cast<uint32_t>(p.label);
    std::memcpy(dst + (kHasRgb<PointT> ? 15 : 12), &label, 4);
  }
}

// Fills the points block by block, encodes each block into a buffer that
// stays in the cache and writes it to every open file (PCD, PLY or both):
// no copy of the whole file in memory, and each point is filled once.
template <typename PointT>
void WriteRecords(std::ostream* pcd, std::ostream* ply, size_t n, const PointBlockFill<PointT>& fill) {
  std::vector<PointT> points(std::min(kBlockPoints, n));
  std::vector<char> block(points.size() * std::max(kPcdRecord<PointT>, kPlyRecord<PointT>));
  for (size_t first = 0; first < n; first += kBlockPoints) {
    const size_t count = std::min(kBlockPoints, n - first);
    fill(first, count, points.data());
    if (pcd) {
      char* dst = block.data();
      for (size_t i = 0; i < count; ++i, dst += kPcdRecord<PointT>) EncodePcd(points[i], dst);
      pcd->write(block.data(), static_cast<std::streamsize>(count * kPcdRecord<PointT>));
    }
    if (ply) {
      char* dst = block.data();
      for (size_t i = 0; i < count; ++i, dst += kPlyRecord<PointT>) EncodePly(points[i], dst);
      ply->write(block.data(), static_cast<std::streamsize>(count * kPlyRecord<PointT>));
    }
  }
}

template <typename PointT>
PointBlockFill<PointT> FillFrom(const pcl::PointCloud<PointT>& cloud) {
  return [&cloud](size_t first, size_t count, PointT* points) {
    std::copy(cloud.points.begin() + first, cloud.points.begin() + first + count, points);
  };
}

}  // namespace

template <typename PointT>
void SaveClouds(const std::string& pcd_path, const std::string& ply_path, size_t n,
                const PointBlockFill<PointT>& fill) {
  if (pcd_path.empty() && ply_path.empty()) return;
  if (ply_path.empty()) {
    WriteFileAtomic(pcd_path, [&](std::ostream& pcd) {
      pcd << PcdHeader<PointT>(n);
      WriteRecords<PointT>(&pcd, nullptr, n, fill);
    });
  } else if (pcd_path.empty()) {
    WriteFileAtomic(ply_path, [&](std::ostream& ply) {
      ply << PlyHeader<PointT>(n);
      WriteRecords<PointT>(nullptr, &ply, n, fill);
    });
  } else {
    WriteFileAtomic(pcd_path, [&](std::ostream& pcd) {
      WriteFileAtomic(ply_path, [&](std::ostream& ply) {
        pcd << PcdHeader<PointT>(n);
        ply << PlyHeader<PointT>(n);
        WriteRecords<PointT>(&pcd, &ply, n, fill);
      });
    });
  }
}

template <typename PointT>
void SavePcd(const std::string& path, size_t n, const PointBlockFill<PointT>& fill) {
  SaveClouds<PointT>(path, "", n, fill);
}

void SaveCountedPcd(const std::string& path, size_t n, const PointBlockFill<pcl::PointXYZRGBL>& fill) {
  WriteFileAtomic(path, [&](std::ostream& pcd) {
    pcd << PcdHeader<pcl::PointXYZRGBL>(n, "count");
    WriteRecords<pcl::PointXYZRGBL>(&pcd, nullptr, n, fill);
  });
}

template <typename PointT>
void SavePly(const std::string& path, size_t n, const PointBlockFill<PointT>& fill) {
  SaveClouds<PointT>("", path, n, fill);
}

template <typename PointT>
void SavePcd(const std::string& path, const pcl::PointCloud<PointT>& cloud) {
  SavePcd<PointT>(path, cloud.size(), FillFrom(cloud));
}

template <typename PointT>
void SavePly(const std::string& path, const pcl::PointCloud<PointT>& cloud) {
  SavePly<PointT>(path, cloud.size(), FillFrom(cloud));
}

namespace {

/// One scalar property of a PCD/PLY record.
struct Field {
  std::string name;
  char type = 'F';  ///< F float, U unsigned, I signed
  int size = 4;     ///< bytes
  int count = 1;
  size_t offset = 0;  ///< within a binary record
};

struct CloudHeader {
  std::vector<Field> fields;
  size_t points = 0;
  bool binary = true;
  size_t record = 0;       ///< bytes per point (binary)
  std::streamoff data = 0; ///< offset of the data
};

int PlySize(const std::string& type, char& kind) {
  if (type == "float" || type == "float32") return kind = 'F', 4;
  if (type == "double" || type == "float64") return kind = 'F', 8;
  if (type == "uchar" || type == "uint8") return kind = 'U', 1;
  if (type == "char" || type == "int8") return kind = 'I', 1;
  if (type == "ushort" || type == "uint16") return kind = 'U', 2;
  if (type == "short" || type == "int16") return kind = 'I', 2;
  if (type == "uint" || type == "uint32") return kind = 'U', 4;
  if (type == "int" || type == "int32") return kind = 'I', 4;
  return 0;
}

/// Parses and checks a PCD or PLY header; PCL's readers crash on some
/// malformed files, so nothing reaches them unchecked.
CloudHeader ReadHeader(std::istream& in, const std::string& path, bool ply) {
  CloudHeader h;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& why) -> InputError { return InputError(path, line_no, why); };
  if (ply) {
    if (!std::getline(in, line) || line.rfind("ply", 0) != 0) throw InputError(path, 1, "not a PLY file");
    ++line_no;
    bool in_vertex = false, format = false;
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream w(line);
      std::string key;
      w >> key;
      if (key == "format") {
        std::string f;
        w >> f;
        if (f == "ascii") h.binary = false;
        else if (f != "binary_little_endian") throw fail("unsupported PLY format '" + f + "'");
        format = true;
      } else if (key == "element") {
        std::string name;
        long n = -1;
        w >> name >> n;
        if (in_vertex || (!h.fields.empty())) {
          if (name != "vertex") break;  // later elements (faces) are ignored
        }
        in_vertex = name == "vertex";
        if (in_vertex) {
          if (n < 0) throw fail("bad vertex count");
          h.points = static_cast<size_t>(n);
        } else if (!h.fields.empty()) {
          throw fail("elements after vertex are not supported");
        } else if (n != 0) {
          throw fail("the first element must be 'vertex'");
        }
      } else if (key == "property" && in_vertex) {
        std::string type, name;
        w >> type;
        if (type == "list") throw fail("list properties on vertices are not supported");
        w >> name;
        Field f;
        f.name = name;
        f.size = PlySize(type, f.type);
        if (f.size == 0) throw fail("unknown PLY type '" + type + "'");
        f.offset = h.record;
        h.record += static_cast<size_t>(f.size);
        h.fields.push_back(f);
      } else if (key == "end_header") {
        if (!format) throw fail("PLY header has no format line");
        h.data = in.tellg();
        return h;
      }
    }
    throw fail("PLY header has no end_header");
  }
  std::vector<std::string> names, sizes, types, counts;
  auto words = [](std::istringstream& w) {
    std::vector<std::string> v;
    std::string x;
    while (w >> x) v.push_back(x);
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "FIELDS") names = words(w);
    else if (key == "SIZE") sizes = words(w);
    else if (key == "TYPE") types = words(w);
    else if (key == "COUNT") counts = words(w);
    else if (key == "POINTS") {
      long n = -1;
      if (!(w >> n) || n < 0) throw fail("bad POINTS");
      h.points = static_cast<size_t>(n);
    } else if (key == "DATA") {
      std::string kind;
      w >> kind;
      if (kind == "ascii") h.binary = false;
      else if (kind != "binary") throw fail("unsupported PCD DATA '" + kind + "' (ascii or binary)");
      if (names.empty() || names.size() != sizes.size() || names.size() != types.size()) {
        throw fail("FIELDS, SIZE and TYPE do not match");
      }
      if (counts.empty()) counts.assign(names.size(), "1");
      if (counts.size() != names.size()) throw fail("COUNT does not match FIELDS");
      for (size_t i = 0; i < names.size(); ++i) {
        Field f;
        f.name = names[i];
        f.type = types[i].empty() ? '?' : types[i][0];
        f.size = std::atoi(sizes[i].c_str());
        f.count = std::atoi(counts[i].c_str());
        if ((f.type != 'F' && f.type != 'U' && f.type != 'I') || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8) ||
            f.count < 1) {
          throw fail("bad field '" + f.name + "'");
        }
        f.offset = h.record;
        h.record += static_cast<size_t>(f.size) * f.count;
        h.fields.push_back(f);
      }
      h.data = in.tellg();
      return h;
    } else if (key != "VERSION" && key != "WIDTH" && key != "HEIGHT" && key != "VIEWPOINT") {
      throw fail("not a PCD header line: '" + key + "'");
    }
  }
  throw InputError(path, "not a PCD file (no DATA line)");
}

double Decode(const char* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      if (f.size == 8) { double v; std::memcpy(&v, p, 8); return v; }
      break;
    case 'U':
      if (f.size == 1) return static_cast<uint8_t>(*p);
      if (f.size == 2) { uint16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { uint32_t v; std::memcpy(&v, p, 4); return v; }
      break;
    case 'I':
      if (f.size == 1) return static_cast<int8_t>(*p);
      if (f.size == 2) { int16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 4) { int32_t v; std::memcpy(&v, p, 4); return v; }
      break;
  }
  return 0;
}

/// The byte count of a file's data after its header at `data`; `in` is left there.
size_t DataBytes(std::istream& in, std::streamoff data) {
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  in.seekg(data);
  return end > data ? static_cast<size_t>(end - data) : 0;
}

/// `v` as an unsigned integer field value in [0, max]; else InputError naming the point.
uint32_t ToUnsigned(double v, double max, const char* what, const std::string& path, size_t point) {
  if (!(v >= 0 && v <= max)) {
    std::ostringstream text;
    text << "point " << point << ": " << what << " " << v << " is outside [0, " << max << "]";
    throw InputError(path, text.str());
  }
  return static_cast<uint32_t>(v);
}

}  // namespace

namespace {

/// LoadCloud with PointT's label read from the field `label_field`; false
/// when the file has no such field (the labels are then 0).
template <typename PointT>
bool LoadFields(const std::string& path, pcl::PointCloud<PointT>& cloud, const char* label_field,
                NonFinitePoints non_finite) {
  cloud.clear();
  const bool ply = EndsWith(path, ".ply");
  if (!ply && !EndsWith(path, ".pcd")) throw InputError(path, "unknown point cloud format (expected .pcd or .ply)");
  RequireRegularFile(path, "point cloud");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open point cloud");
  const CloudHeader h = ReadHeader(in, path, ply);
  auto index = [&](std::initializer_list<const char*> names) {
    for (size_t i = 0; i < h.fields.size(); ++i) {
      for (const char* n : names) if (h.fields[i].name == n) return static_cast<int>(i);
    }
    return -1;
  };
  const int ix = index({"x"}), iy = index({"y"}), iz = index({"z"});
  const int irgb = index({"rgb", "rgba"}), ired = index({"red", "r"}), igreen = index({"green", "g"}),
            iblue = index({"blue", "b"}), ilabel = index({label_field});
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path, "point cloud has no x y z fields");
  if (irgb >= 0 && h.fields[irgb].size != 4) throw InputError(path, "field 'rgb' must have 4 bytes (packed colour)");
  // The counts of the header must fit the file before anything is allocated:
  // a binary point takes `record` bytes, an ascii value at least 2 ("0 ").
  const size_t data_bytes = DataBytes(in, h.data);
  size_t values_per_point = 0;
  for (const Field& f : h.fields) values_per_point += static_cast<size_t>(f.count);
  const size_t point_bytes = h.binary ? h.record : 2 * values_per_point;
  if (h.points > 0 && (point_bytes > data_bytes + 1 || h.points > (data_bytes + 1) / point_bytes)) {
    throw InputError(path, "header gives " + std::to_string(h.points) + " points of at least " +
                               std::to_string(point_bytes) + " bytes, but the file has " +
                               std::to_string(data_bytes) + " bytes of data");
  }
  std::vector<double> values(h.fields.size());
  std::string record(h.binary ? h.record : 0, '\0');
  cloud.reserve(h.points);
  for (size_t n = 0; n < h.points; ++n) {
    if (h.binary) {
      if (!in.read(&record[0], static_cast<std::streamsize>(h.record))) {
        throw InputError(path, "file ends after " + std::to_string(n) + " of " + std::to_string(h.points) + " points");
      }
      for (size_t i = 0; i < h.fields.size(); ++i) values[i] = Decode(record.data() + h.fields[i].offset, h.fields[i]);
    } else {
      for (size_t i = 0; i < h.fields.size(); ++i) {
        for (int c = 0; c < h.fields[i].count; ++c) {
          double v = 0;
          if (!(in >> v)) throw InputError(path, "ascii data ends or is not a number at point " + std::to_string(n));
          if (c == 0) values[i] = v;
        }
      }
    }
    PointT p;
    p.x = static_cast<float>(values[ix]), p.y = static_cast<float>(values[iy]), p.z = static_cast<float>(values[iz]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      if (non_finite == NonFinitePoints::kSkip) continue;
      std::ostringstream text;
      text << "point " << n << " of " << h.points << " is (" << p.x << ", " << p.y << ", " << p.z
           << "): a coordinate that is not a finite number";
      throw InputError(path, text.str());
    }
    if constexpr (kHasRgb<PointT>) {
      if (irgb >= 0) {
        const Field& f = h.fields[irgb];
        uint32_t packed = 0;
        if (h.binary) std::memcpy(&packed, record.data() + f.offset, 4);
        else if (f.type == 'F') { const float v = static_cast<float>(values[irgb]); std::memcpy(&packed, &v, 4); }
        else packed = ToUnsigned(values[irgb], 4294967295.0, "rgb", path, n);
        p.rgba = packed | 0xff000000u;
      } else if (ired >= 0 && igreen >= 0 && iblue >= 0) {
        p.r = static_cast<uint8_t>(ToUnsigned(values[ired], 255, "red", path, n));
        p.g = static_cast<uint8_t>(ToUnsigned(values[igreen], 255, "green", path, n));
        p.b = static_cast<uint8_t>(ToUnsigned(values[iblue], 255, "blue", path, n));
        p.a = 255;
      }
    }
    if constexpr (kHasLabel<PointT>) {
      p.label = ilabel >= 0 ? ToUnsigned(values[ilabel], 4294967295.0, label_field, path, n) : 0u;
    }
    cloud.push_back(p);
  }
  return ilabel >= 0;
}

}  // namespace

template <typename PointT>
void LoadCloud(const std::string& path, pcl::PointCloud<PointT>& cloud, NonFinitePoints non_finite) {
  LoadFields(path, cloud, "label", non_finite);
}

bool LoadCountedCloud(const std::string& path, pcl::PointCloud<pcl::PointXYZRGBL>& cloud) {
  return LoadFields(path, cloud, "count", NonFinitePoints::kReject);
}

#define SEMAP_INSTANTIATE(T)                                                 \
  template void SavePcd<T>(const std::string&, const pcl::PointCloud<T>&); \
  template void SavePly<T>(const std::string&, const pcl::PointCloud<T>&); \
  template void SavePcd<T>(const std::string&, size_t, const PointBlockFill<T>&); \
  template void SavePly<T>(const std::string&, size_t, const PointBlockFill<T>&); \
  template void SaveClouds<T>(const std::string&, const std::string&, size_t, const PointBlockFill<T>&); \
  template void LoadCloud<T>(const std::string&, pcl::PointCloud<T>&, NonFinitePoints);
SEMAP_INSTANTIATE(pcl::PointXYZ)
SEMAP_INSTANTIATE(pcl::PointXYZRGB)
SEMAP_INSTANTIATE(pcl::PointXYZL)
SEMAP_INSTANTIATE(pcl::PointXYZRGBL)
#undef SEMAP_INSTANTIATE

}  // namespace semap
