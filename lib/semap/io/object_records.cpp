#include "semap/io/object_records.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/io/atomic_file.hpp"

namespace semap {

namespace {

using Json = nlohmann::json;

/// One JSON object on one line, fields in the order they are added.
/// Positions are written to the micrometre (far below any map's
/// resolution, and the files stay readable), rotations to 10 digits.
class JsonLine {
 public:
  JsonLine& Raw(const char* key, const std::string& value) {
    text_ += (text_.empty() ? "{\"" : ", \"") + std::string(key) + "\": " + value;
    return *this;
  }
  JsonLine& Text(const char* key, const std::string& value) {
    try {
      return Raw(key, Json(value).dump());
    } catch (const Json::exception&) {
      throw Error(std::string(key) + " '" + Excerpt(value) + "' is not valid UTF-8");
    }
  }
  JsonLine& Count(const char* key, long long value) { return Raw(key, std::to_string(value)); }
  JsonLine& Metres(const char* key, const Eigen::Vector3d& v) {
    return Raw(key, "[" + Fixed(v.x()) + ", " + Fixed(v.y()) + ", " + Fixed(v.z()) + "]");
  }
  JsonLine& Ints(const char* key, const std::vector<int>& values) {
    std::string list = "[";
    for (size_t i = 0; i < values.size(); ++i) list += (i ? ", " : "") + std::to_string(values[i]);
    return Raw(key, list + "]");
  }
  JsonLine& Numbers(const char* key, const double* values, int n) {
    std::string list = "[";
    for (int i = 0; i < n; ++i) list += (i ? ", " : "") + Significant(values[i]);
    return Raw(key, list + "]");
  }
  std::string Done() const { return text_ + "}"; }

  /// "%.6f" without trailing zeros: 0.07, 2.5, -0.000027.
  static std::string Fixed(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6f", x);
    std::string t = buf;
    while (t.back() == '0') t.pop_back();
    if (t.back() == '.') t.pop_back();
    return t == "-0" ? "0" : t;
  }
  static std::string Significant(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", x);
    return buf;
  }

 private:
  std::string text_;
};

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// One object per line inside the array `key` of the top-level object.
std::string ArrayText(const std::string& head, const std::string& key, const std::vector<std::string>& rows) {
  std::string text = "{" + head + "\"" + key + "\": [";
  for (size_t i = 0; i < rows.size(); ++i) text += (i ? ",\n  " : "\n  ") + rows[i];
  text += rows.empty() ? "]}\n" : "\n]}\n";
  return text;
}

Json ParseFile(const std::string& path, const std::string& what) {
  std::ifstream in = OpenText(path, what);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read");
  try {
    return Json::parse(text.str());
  } catch (const Json::exception& e) {
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }
}

/// The fields of one JSON object; every error names the file, the object's
/// place ("object 3") and the field.
class Fields {
 public:
  Fields(const Json& j, const std::string& path, std::string where) : j_(j), path_(path), where_(std::move(where)) {
    if (!j_.is_object()) throw InputError(path_, where_ + ": not a JSON object");
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& reason) const {
    throw InputError(path_, where_ + ": field '" + field + "' " + reason);
  }

  /// nullptr when absent (or null) and optional.
  const Json* Find(const std::string& field, bool required) const {
    const auto it = j_.find(field);
    if (it == j_.end() || it->is_null()) {
      if (required) Fail(field, "is missing");
      return nullptr;
    }
    return &*it;
  }

  double Number(const std::string& field) const { return NumberOf(*Find(field, true), field); }

  std::optional<double> OptionalNumber(const std::string& field) const {
    const Json* v = Find(field, false);
    if (!v) return std::nullopt;
    return NumberOf(*v, field);
  }

  int Int(const std::string& field) const {
    const Json& v = *Find(field, true);
    if (!v.is_number_integer()) Fail(field, "must be an integer");
    const long long x = v.get<long long>();
    if (x < -2147483647LL || x > 2147483647LL) Fail(field, "is out of range");
    return static_cast<int>(x);
  }

  size_t Count(const std::string& field) const {
    const Json& v = *Find(field, true);
    if (!v.is_number_unsigned()) Fail(field, "must be a non-negative integer");
    return v.get<size_t>();
  }

  std::string Text(const std::string& field, bool required) const {
    const Json* v = Find(field, required);
    if (!v) return "";
    if (!v->is_string()) Fail(field, "must be a string");
    return v->get<std::string>();
  }

  /// `n` finite numbers.
  Eigen::VectorXd Numbers(const std::string& field, int n) const {
    const Json& v = *Find(field, true);
    if (!v.is_array() || static_cast<int>(v.size()) != n) Fail(field, "must be an array of " + std::to_string(n) + " numbers");
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) out[i] = NumberOf(v[i], field);
    return out;
  }

  Eigen::Vector3d Vec3(const std::string& field) const { return Numbers(field, 3); }

  std::vector<int> Ints(const std::string& field) const {
    const Json* v = Find(field, false);
    std::vector<int> out;
    if (!v) return out;
    if (!v->is_array()) Fail(field, "must be an array of integers");
    for (const Json& x : *v) {
      if (!x.is_number_integer() || x.get<long long>() < -2147483647LL || x.get<long long>() > 2147483647LL) {
        Fail(field, "must be an array of integers");
      }
      out.push_back(x.get<int>());
    }
    return out;
  }

  Fields Object(const std::string& field) const {
    return Fields(*Find(field, true), path_, where_ + ": field '" + field + "'");
  }

 private:
  double NumberOf(const Json& v, const std::string& field) const {
    if (!v.is_number()) Fail(field, "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(field, "is not finite");
    return x;
  }

  const Json& j_;
  const std::string& path_;
  std::string where_;
};

/// The "objects" array of a file's top-level object.
const Json& ObjectsArray(const Json& root, const std::string& path) {
  if (!root.is_object()) throw InputError(path, "expected a JSON object with an \"objects\" array");
  const auto it = root.find("objects");
  if (it == root.end() || !it->is_array()) throw InputError(path, "missing the \"objects\" array");
  return *it;
}

void CheckBox(const Fields& f, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if ((lo.array() > hi.array()).any()) f.Fail("aabb_min", "exceeds aabb_max");
}

void CheckUniqueIds(const std::string& path, std::map<int, size_t>& seen, int id, size_t index) {
  const auto [it, fresh] = seen.emplace(id, index);
  if (!fresh) {
    throw InputError(path, "object " + std::to_string(index) + ": id " + std::to_string(id) + " repeats object " +
                               std::to_string(it->second));
  }
}

}  // namespace

void WriteObjectsJson(const std::string& path, const std::vector<ObjectRecord>& objects) {
  std::vector<std::string> rows;
  rows.reserve(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectRecord& o = objects[i];
    const std::string where = path + ": object " + std::to_string(i);
    if (o.label.empty()) throw Error(where + ": empty label");
    if (!Finite(o.centroid_W) || !Finite(o.aabb_min_W) || !Finite(o.aabb_max_W) ||
        (o.obb && (!Finite(o.obb->center_W) || !Finite(o.obb->extents_m) || !o.obb->R_W_B.allFinite())) ||
        (o.score && !std::isfinite(*o.score))) {
      throw Error(where + ": non-finite value");
    }
    JsonLine j;
    j.Count("id", o.id).Text("label", o.label).Metres("centroid", o.centroid_W);
    j.Metres("aabb_min", o.aabb_min_W).Metres("aabb_max", o.aabb_max_W);
    if (o.obb) {
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = o.obb->R_W_B;
      JsonLine box;
      box.Metres("center", o.obb->center_W).Metres("extents", o.obb->extents_m).Numbers("rotation", R.data(), 9);
      j.Raw("obb", box.Done());
    }
    j.Count("points", static_cast<long long>(o.points)).Ints("frames", o.frames);
    if (o.score) j.Raw("score", JsonLine::Significant(*o.score));
    j.Ints("posts", o.posts);
    rows.push_back(j.Done());
  }
  WriteTextAtomic(path, ArrayText("", "objects", rows));
}

std::vector<ObjectRecord> ReadObjectsJson(const std::string& path) {
  const Json root = ParseFile(path, "objects file");
  const Json& array = ObjectsArray(root, path);
  std::vector<ObjectRecord> objects;
  objects.reserve(array.size());
  std::map<int, size_t> ids;
  for (size_t i = 0; i < array.size(); ++i) {
    const Fields f(array[i], path, "object " + std::to_string(i));
    ObjectRecord o;
    o.id = f.Int("id");
    o.label = f.Text("label", true);
    if (o.label.empty()) f.Fail("label", "is empty");
    o.centroid_W = f.Vec3("centroid");
    o.aabb_min_W = f.Vec3("aabb_min");
    o.aabb_max_W = f.Vec3("aabb_max");
    CheckBox(f, o.aabb_min_W, o.aabb_max_W);
    o.points = f.Count("points");
    if (f.Find("obb", false)) {
      const Fields b = f.Object("obb");
      OrientedBox obb;
      obb.center_W = b.Vec3("center");
      obb.extents_m = b.Vec3("extents");
      if ((obb.extents_m.array() < 0.0).any()) b.Fail("extents", "must not be negative");
      const Eigen::VectorXd r = b.Numbers("rotation", 9);
      for (int k = 0; k < 9; ++k) obb.R_W_B(k / 3, k % 3) = r[k];
      o.obb = obb;
    }
    o.frames = f.Ints("frames");
    o.score = f.OptionalNumber("score");
    o.posts = f.Ints("posts");
    CheckUniqueIds(path, ids, o.id, i);
    objects.push_back(std::move(o));
  }
  return objects;
}

ObjectRecord Transformed(const ObjectRecord& record_A, const Eigen::Isometry3d& T_B_A) {
  ObjectRecord out = record_A;
  out.centroid_W = T_B_A * record_A.centroid_W;
  Eigen::AlignedBox3d box;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p_A((corner & 1) ? record_A.aabb_max_W.x() : record_A.aabb_min_W.x(),
                              (corner & 2) ? record_A.aabb_max_W.y() : record_A.aabb_min_W.y(),
                              (corner & 4) ? record_A.aabb_max_W.z() : record_A.aabb_min_W.z());
    box.extend(T_B_A * p_A);
  }
  out.aabb_min_W = box.min();
  out.aabb_max_W = box.max();
  if (record_A.obb) {
    out.obb->center_W = T_B_A * record_A.obb->center_W;
    out.obb->R_W_B = T_B_A.linear() * record_A.obb->R_W_B;
  }
  return out;
}

void WriteGroundTruthObjectsJson(const std::string& path, const GroundTruthObjects& objects) {
  if (!(objects.voxel_m > 0.0) || !std::isfinite(objects.voxel_m)) throw Error(path + ": voxel_m must be positive");
  std::vector<std::string> rows;
  rows.reserve(objects.objects.size());
  for (size_t i = 0; i < objects.objects.size(); ++i) {
    const GroundTruthObject& o = objects.objects[i];
    if (o.label.empty()) throw Error(path + ": object " + std::to_string(i) + ": empty label");
    if (!Finite(o.centroid_W) || !Finite(o.aabb_min_W) || !Finite(o.aabb_max_W)) {
      throw Error(path + ": object " + std::to_string(i) + ": non-finite value");
    }
    JsonLine j;
    j.Count("id", o.id).Text("label", o.label).Text("name", o.name).Metres("centroid", o.centroid_W);
    j.Metres("aabb_min", o.aabb_min_W).Metres("aabb_max", o.aabb_max_W);
    rows.push_back(j.Count("voxels", static_cast<long long>(o.voxels)).Done());
  }
  WriteTextAtomic(path, ArrayText("\"voxel_m\": " + JsonLine::Significant(objects.voxel_m) + ", ", "objects", rows));
}

GroundTruthObjects ReadGroundTruthObjectsJson(const std::string& path) {
  const Json root = ParseFile(path, "ground-truth objects file");
  const Json& array = ObjectsArray(root, path);
  GroundTruthObjects out;
  const Fields top(root, path, "top level");
  out.voxel_m = top.Number("voxel_m");
  if (!(out.voxel_m > 0.0)) top.Fail("voxel_m", "must be positive");
  std::map<int, size_t> ids;
  for (size_t i = 0; i < array.size(); ++i) {
    const Fields f(array[i], path, "object " + std::to_string(i));
    GroundTruthObject o;
    o.id = f.Int("id");
    o.label = f.Text("label", true);
    if (o.label.empty()) f.Fail("label", "is empty");
    o.name = f.Text("name", false);
    o.centroid_W = f.Vec3("centroid");
    o.aabb_min_W = f.Vec3("aabb_min");
    o.aabb_max_W = f.Vec3("aabb_max");
    CheckBox(f, o.aabb_min_W, o.aabb_max_W);
    o.voxels = f.Count("voxels");
    CheckUniqueIds(path, ids, o.id, i);
    out.objects.push_back(std::move(o));
  }
  return out;
}

}  // namespace semap
