// Labeling of points by the influence of nearby posts (Sec. IV-C of "An
// Efficient Probability-Based Method of Fusing Mapping Data with Neural Network
// Object Detection Labels"). For a point x and a label, P is the set of that
// label's posts with ||x - p|| <= D (plain distance; the index compares squared
// distances against D^2 internally). Distances are in metres, all in frame W.
//
// Why a full labeling pass instead of an incremental cache (Sec. IV-F): the
// PostIndex is built in O(N) with a radix sort and a full pass labels millions
// of points per second on two cores (see tests/bench/bench_influence.cpp), so
// relabeling the whole map once at the end costs less than bookkeeping which
// neighbourhoods changed after every frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace semap {

enum class InfluenceKind {
  kLinear,    ///< I_e = ( sum_p (D - ||x-p||) / (|P| D) )^(1/|P|)
  kGaussian,  ///< I_r = (1/|P|) sum_p exp(-(eps / sqrt|P|) ||x-p||^2)
};

/// "linear" or "gaussian"; throws UsageError("--influence") otherwise.
InfluenceKind ParseInfluenceKind(const std::string& name);
const char* ToString(InfluenceKind kind);

struct InfluenceConfig {
  double radius_m = 0.1;          ///< D: posts farther than this have no influence [m]
  InfluenceKind kind = InfluenceKind::kLinear;  ///< formula
  /// eps of the gaussian formula [1/m^2]; 200 gives a single post exp(-2) = 0.14
  /// at 0.1 m and 0.61 at 5 cm.
  double epsilon_per_m2 = 200.0;
  bool score_weight = false;      ///< multiply each post's term by its weight (score)
  double min_influence = 0.1;     ///< points below this stay unlabeled [0..1 for unit weights]
  int threads = 2;                ///< worker threads of LabelPoints
};

/// Throws UsageError naming the flag (--radius, --epsilon, --min-influence).
void Validate(const InfluenceConfig& config);

/// The formulas for one label's posts. `dist_m` are plain distances,
/// `dist2_m2` squared distances; `weight` may be null (all 1). n = 0 gives 0.
double LinearInfluence(const float* dist_m, const float* weight, int n, double radius_m);
double GaussianInfluence(const float* dist2_m2, const float* weight, int n, double epsilon_per_m2);

/// One post near a point: its label, squared distance and weight.
struct LabeledDistance {
  int32_t label;
  float dist2_m2;  ///< squared distance [m^2]
  float weight;    ///< used when score_weight is set
};

/// The label of strongest influence among a point's neighbours (any order;
/// reordered in place), -1 when below config.min_influence (ties: smaller
/// label); `influence` receives the best influence (0 without neighbours).
void StrongestLabel(LabeledDistance* neighbours, int n, const InfluenceConfig& config, int32_t* label,
                    float* influence);

/// Posts as structure-of-arrays; weights empty = all 1. Labels >= 0.
struct InfluencePosts {
  std::vector<Eigen::Vector3f> positions_W;  ///< [m]
  std::vector<int32_t> labels;
  std::vector<float> weights;                ///< used when score_weight is set
};

/// A static cell list over posts: cubic cells of edge `cell_m` (normally D),
/// posts sorted by cell into CSR arrays. When the posts' bounding box holds at
/// most 2N + 2^20 cells the CSR offsets are dense over the box (a counting
/// sort, O(N), two threads; a cell lookup is one array access); otherwise only
/// non-empty cells are kept (LSD radix sort) with an open-addressing table
/// from cell to range. A query of radius r visits the cells within
/// ceil(r / cell_m) cells of the point's cell. Non-finite positions are dropped.
class PostIndex {
 public:
  PostIndex() = default;
  /// Throws UsageError("--radius") unless cell_m > 0.
  PostIndex(const InfluencePosts& posts, double cell_m, int threads = 2);

  size_t size() const { return label_.size(); }
  bool empty() const { return label_.empty(); }
  double cell_m() const { return cell_m_; }
  /// Non-empty cells.
  size_t cells() const { return non_empty_cells_; }
  bool dense() const { return dense_; }
  /// Bytes held by the index.
  size_t MemoryBytes() const;

  /// Indices (into the build input) of posts with ||x - p||^2 <= radius_m^2.
  /// Order unspecified. For tests and tools.
  std::vector<uint32_t> RadiusSearch(const Eigen::Vector3f& x_W, double radius_m) const;

 private:
  friend struct PostIndexAccess;
  using Cell = Eigen::Matrix<int64_t, 3, 1>;
  /// Posts of cell (cx, cy, cz) are [*begin, *end); false when empty/absent.
  bool FindRange(int64_t cx, int64_t cy, int64_t cz, uint32_t* begin, uint32_t* end) const;

  double cell_m_ = 1.0;
  float inv_cell_ = 1.0f;
  bool dense_ = true;
  size_t non_empty_cells_ = 0;
  Cell min_cell_ = Cell::Zero();
  Cell dims_ = Cell::Zero();          ///< cells per axis of the posts' box
  std::vector<uint32_t> cell_start_;  ///< CSR offsets: per box cell (dense) or per non-empty cell
  std::vector<uint64_t> table_key_;   ///< sparse only: hash table of linear key + 1 (0 = empty)
  std::vector<uint32_t> table_cell_;  ///< sparse only: slot -> non-empty cell
  // Posts in cell order.
  std::vector<float> x_, y_, z_, weight_;
  std::vector<int32_t> label_;
  std::vector<uint32_t> original_;    ///< index in the build input
};

struct Labeling {
  std::vector<int32_t> labels;   ///< per point, -1 = unlabeled
  std::vector<float> influence;  ///< influence of the chosen (or best) label, 0 if none
  size_t labeled = 0;            ///< points with a label
};

/// Labels every point with the label of strongest influence if it reaches
/// config.min_influence (ties: smaller label). Uses config.threads threads.
/// config.radius_m must not exceed index.cell_m().
Labeling LabelPoints(const std::vector<Eigen::Vector3f>& points_W, const PostIndex& index,
                     const InfluenceConfig& config);

/// Same result by testing every post (the oracle of the tests; O(points x posts)).
Labeling LabelPointsBruteForce(const std::vector<Eigen::Vector3f>& points_W, const InfluencePosts& posts,
                               const InfluenceConfig& config);

}  // namespace semap
