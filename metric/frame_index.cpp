#include "metric/frame_index.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "metric/coarse_codes.h"

namespace plm {
namespace {

// Slack of the bounds against float rounding. The stored projections carry
// a relative error of about 6e-8 of |e − mean| and the float kernels about
// 2e-6 of the distance; 1e-5 covers both with room to spare.
constexpr double kSlack = 1e-5;
constexpr int kGiveUpAfter = 8192;  // frames bounded before a query may fall back to a scan
constexpr int kScan = 1024;         // frames per chunk of a scan in memory order
constexpr int kPcaSample = 20000;   // frames the principal directions are estimated from

// The k best (distance, database index) pairs seen so far, ascending.
class TopK {
 public:
  explicit TopK(int k) : k_(k) { best_.reserve(k + 1); }
  // Largest distance still admitted (+inf until k frames are in).
  double tau() const {
    return static_cast<int>(best_.size()) < k_ ? std::numeric_limits<double>::infinity() : best_.back().distance;
  }
  // True when the set changed.
  bool offer(float d, int frame) {
    auto less = [](const FrameMatch& a, const FrameMatch& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.frame < b.frame);
    };
    const FrameMatch m{frame, d};
    if (static_cast<int>(best_.size()) == k_ && !less(m, best_.back())) return false;
    if (!(d == d)) return false;  // NaN never ranks
    best_.insert(std::upper_bound(best_.begin(), best_.end(), m, less), m);
    if (static_cast<int>(best_.size()) > k_) best_.pop_back();
    return true;
  }
  std::vector<FrameMatch> take() { return std::move(best_); }

 private:
  int k_;
  std::vector<FrameMatch> best_;
};

// A bound's contribution to the lower bound of the distance, from its float
// squared projected distance L: √L, less the slack, squared for squared terms.
double contribution(bool squared, double L, double eta) {
  const double s = std::max(0.0, std::sqrt(L) * (1 - kSlack) - eta);
  return squared ? s * s : s;
}

// The largest L whose contribution does not rule a frame out at τ.
double threshold(bool squared, double tau, double eta) {
  if (!std::isfinite(tau)) return std::numeric_limits<double>::infinity();
  const double t = tau / (1 - kSlack);
  const double root = (squared ? std::sqrt(t) : t) + eta;
  return root / (1 - kSlack) * (root / (1 - kSlack));
}

// Sample pairs of frames for the build's estimates: fixed, spread over the
// database (the same index for the same database).
std::vector<std::pair<int, int>> sample_pairs(int N) {
  std::vector<std::pair<int, int>> p;
  const int n = std::min(N, 1024);
  for (int s = 0; s < n; ++s)
    p.emplace_back(static_cast<int>((s * 7919LL) % N), static_cast<int>((s * 104729LL + N / 2) % N));
  return p;
}

}  // namespace

void FrameIndex::embed(const Bound& b, const FrameFeatures& f, int frame, double* e) const {
  const float* rows[3] = {f.rotations(frame), f.positions(frame), f.velocities(frame)};
  for (size_t d = 0; d < b.scale.size(); ++d) {
    const float* r = rows[b.component[d]];
    e[d] = b.scale[d] * r[b.offset[d]] * (b.second[d] < 0 ? 1.0f : r[b.second[d]]);
  }
}

Result<FrameIndex> FrameIndex::build(FrameMetric metric, FrameFeatures database, FrameIndexOptions options) {
  if (options.projection_dims < 1)
    return InputError{"", "", "projection_dims must be >= 1 (got " + std::to_string(options.projection_dims) + ")"};
  if (database.frames() > 0)
    if (std::string e = metric.mismatch(database); !e.empty()) return InputError{"", "", "database: " + e};
  FrameIndex ix;
  ix.metric_ = std::move(metric);
  const int N = database.frames();
  // The database is stored and compared on the weighted joints alone when
  // that saves chunks (FrameMetric::weighted_joints).
  const FrameMetric& ev = ix.metric_.compact();
  if (ix.metric_.compact_ && N > 0) database = database.joint_subset(ix.metric_.weighted_);
  const int stride = (ev.joints() + FrameFeatures::kLanes - 1) / FrameFeatures::kLanes * FrameFeatures::kLanes;

  // The bound coordinates, for a joint of weight w in a term of scale s:
  //   positions, velocities p: squared √w/s·p (the term is |e − e'|²),
  //     Manhattan w/s·p (the term is >= |e − e'|, as Σ a_k >= √(Σ a_k²));
  //   angles, through Q = q qᵀ (the same for q and −q): |Q − Q'|² =
  //     2 sin²(θ/2) (Frobenius) and θ >= 2 sin(θ/2), so (θ/s)² >= 2|Q − Q'|²/s²
  //     and θ/s >= √2·|Q − Q'|/s; the 10 entries q_a q_b, a <= b, off-diagonal
  //     ones twice in the norm (scale √2).
  Bound sq, man;
  sq.squared = true, man.squared = false;
  for (size_t ti = 0; ti < ev.terms().size(); ++ti) {
    const FrameTerm& t = ev.terms()[ti];
    if (t.shaping != Shaping::squared && t.shaping != Shaping::manhattan) continue;
    const bool squared = t.shaping == Shaping::squared;
    const double scale = t.scale;
    Bound& b = squared ? sq : man;
    b.terms.push_back(static_cast<int>(ti));
    const int comp = t.component == Component::angles ? 0 : t.component == Component::positions ? 1 : 2;
    for (int k = 0; k < ev.joints(); ++k) {
      const double w = t.joint_weights[k];
      if (w <= 0) continue;
      if (comp == 0) {
        const double c = squared ? std::sqrt(2 * w) / scale : std::sqrt(2.0) * w / scale;
        for (int x = 0; x < 4; ++x)
          for (int y = x; y < 4; ++y) {
            b.component.push_back(0);
            b.offset.push_back(x * stride + k);
            b.second.push_back(y * stride + k);
            b.scale.push_back(x == y ? c : c * std::sqrt(2.0));
          }
        continue;
      }
      const double c = squared ? std::sqrt(w) / scale : w / scale;
      for (int axis = 0; axis < 3; ++axis) {
        b.component.push_back(comp);
        b.offset.push_back(axis * stride + k);
        b.second.push_back(-1);
        b.scale.push_back(c);
      }
    }
    ix.bound_terms_.push_back(std::string(to_string(t.component)) + " " + to_string(t.shaping));
  }
  ix.unbounded_terms_ = static_cast<int>(ev.terms().size() - ix.bound_terms_.size());
  if (options.prune) {
    if (!sq.scale.empty()) ix.bounds_.push_back(std::move(sq));
    if (!man.scale.empty()) ix.bounds_.push_back(std::move(man));
  }
  if (ix.bounds_.empty()) ix.bound_terms_.clear();

  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  if (N == 0 || ix.bounds_.empty()) {
    ix.frames_ = std::move(database);
    ix.original_ = std::move(order);
    return ix;
  }

  std::vector<std::vector<float>> y, residual;  // per bound: m × N dimension-major, and N
  for (Bound& b : ix.bounds_) {
    const int D = static_cast<int>(b.scale.size());
    const int m = std::min(options.projection_dims, D);
    b.dims = m;
    // Principal directions of a sample of the frames (any orthonormal basis
    // gives a valid bound; a good one gives a tight bound).
    const int step = std::max(1, N / kPcaSample);
    const int S = (N + step - 1) / step;
    Eigen::MatrixXd X(D, S);
    for (int s = 0; s < S; ++s) ix.embed(b, database, s * step, X.col(s).data());
    const Eigen::VectorXd mean = X.rowwise().mean();
    X.colwise() -= mean;
    const Eigen::MatrixXd C = X * X.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
    const Eigen::MatrixXd U = es.eigenvectors().rightCols(m).rowwise().reverse();  // largest first
    b.mean.assign(mean.data(), mean.data() + D);
    b.basis.assign(U.data(), U.data() + static_cast<size_t>(D) * m);
    // Every frame's projection and residual norm (frame order as given;
    // placed into block records after the sort).
    y.emplace_back(static_cast<size_t>(m) * N);
    residual.emplace_back(N);
    std::vector<float>& yb = y.back();
    std::vector<float>& rb = residual.back();
    constexpr int kChunk = 4096;
    Eigen::MatrixXd Z(D, kChunk);
    for (int f0 = 0; f0 < N; f0 += kChunk) {
      const int n = std::min(kChunk, N - f0);
      for (int f = 0; f < n; ++f) ix.embed(b, database, f0 + f, Z.col(f).data());
      auto Zn = Z.leftCols(n);
      Zn.colwise() -= mean;
      const Eigen::MatrixXd Y = U.transpose() * Zn;
      const Eigen::VectorXd norms = Zn.colwise().norm().transpose();
      for (int f = 0; f < n; ++f) b.magnitude = std::max(b.magnitude, (Zn.col(f) + mean).norm());
      const Eigen::VectorXd res = (Zn - U * Y).colwise().norm().transpose();
      if (!Y.allFinite() || !res.allFinite())
        return InputError{"", "", "database: a frame near " + std::to_string(f0) + " has a non-finite position or velocity"};
      for (int f = 0; f < n; ++f) {
        for (int d = 0; d < m; ++d) yb[static_cast<size_t>(d) * N + f0 + f] = static_cast<float>(Y(d, f));
        rb[f0 + f] = static_cast<float>(res[f]);
        b.radius = std::max(b.radius, norms[f]);
      }
    }
  }

  ix.order_bounds(y, residual);
  ix.pick_screen_term(database);

  // Sort by the first principal coordinate of the first bound (ties by index).
  const std::vector<float>& key = y[0];
  std::sort(order.begin(), order.end(), [&](int a, int c) { return key[a] < key[c] || (key[a] == key[c] && a < c); });
  ix.key_.resize(N);
  for (int i = 0; i < N; ++i) ix.key_[i] = key[order[i]];
  const int blocks = (N + kBlock - 1) / kBlock;
  for (size_t bi = 0; bi < ix.bounds_.size(); ++bi) {
    Bound& b = ix.bounds_[bi];
    const size_t record = static_cast<size_t>(b.dims + 1) * kBlock;
    b.blocks.assign(record * blocks, 0.0f);
    for (int i = 0; i < N; ++i) {
      float* r = b.blocks.data() + record * (i / kBlock) + i % kBlock;
      for (int d = 0; d < b.dims; ++d) r[d * kBlock] = y[bi][static_cast<size_t>(d) * N + order[i]];
      r[b.dims * kBlock] = residual[bi][order[i]];
    }
  }
  ix.frames_ = database.subset(order);
  ix.original_ = std::move(order);
  for (Bound& b : ix.bounds_) ix.build_codes(b, ix.frames_);
  return ix;
}

void FrameIndex::build_codes(Bound& b, const FrameFeatures& sorted) const {
  // The grid spans the database's coordinates: first their ranges, then the
  // codes of every frame in sorted order.
  const int D = static_cast<int>(b.scale.size());
  if (D > coarse::kMaxDims) return;
  const int N = sorted.frames();
  std::vector<double> e(D), low(D, std::numeric_limits<double>::infinity()),
      high(D, -std::numeric_limits<double>::infinity());
  for (int f = 0; f < N; ++f) {
    embed(b, sorted, f, e.data());
    for (int d = 0; d < D; ++d) low[d] = std::min(low[d], e[d]), high[d] = std::max(high[d], e[d]);
  }
  b.code_step = coarse::step_for(low, high);
  b.code_bytes = coarse::row_bytes(D);
  b.codes.assign(static_cast<size_t>(N) * b.code_bytes, 0);
  b.code_residual.resize(N);
  b.code_norms.resize(N);
  for (int f = 0; f < N; ++f) {
    embed(b, sorted, f, e.data());
    uint8_t* row = b.codes.data() + static_cast<size_t>(f) * b.code_bytes;
    const double r = coarse::encode(low, b.code_step, e.data(), row);
    b.code_norms[f] = coarse::squared_norm(row, b.code_bytes);
    // Rounded up: the bound subtracts it.
    b.code_residual[f] = std::nextafter(static_cast<float>(r), std::numeric_limits<float>::infinity());
  }
  b.code_low = std::move(low);
}

void FrameIndex::order_bounds(std::vector<std::vector<float>>& y, std::vector<std::vector<float>>& residual) {
  // The walk goes along the first bound's first coordinate and stops when
  // that coordinate alone rules frames out: first the bound whose first
  // coordinate contributes most to the distance between frames.
  const int N = static_cast<int>(residual[0].size());
  const auto pairs = sample_pairs(N);
  size_t best = 0;
  double best_spread = -1;
  for (size_t b = 0; b < bounds_.size(); ++b) {
    double spread = 0;
    for (auto [i, j] : pairs) {
      const double g = static_cast<double>(y[b][i]) - y[b][j];
      spread += bounds_[b].squared ? g * g : std::abs(g);
    }
    if (spread > best_spread) best = b, best_spread = spread;
  }
  std::swap(bounds_[0], bounds_[best]);
  std::swap(y[0], y[best]);
  std::swap(residual[0], residual[best]);
}

void FrameIndex::pick_screen_term(const FrameFeatures& database) {
  // The term of largest mean value over sample pairs is the screen (see
  // nearest()); a metric of one term has none.
  const FrameMetric& ev = metric_.compact();
  const int terms = static_cast<int>(ev.terms().size());
  if (terms < 2) return;
  const auto pairs = sample_pairs(database.frames());
  double best = -1;
  for (int t = 0; t < terms; ++t) {
    double sum = 0;
    for (auto [i, j] : pairs) {
      float v = 0;
      ev.term_values(t, database, i, database, j, j + 1, &v);
      sum += v;
    }
    if (sum > best) best = sum, screen_term_ = t;
  }
  for (size_t b = 0; b < bounds_.size(); ++b)
    if (std::find(bounds_[b].terms.begin(), bounds_[b].terms.end(), screen_term_) != bounds_[b].terms.end())
      screen_bound_ = static_cast<int>(b);
}

std::string FrameIndex::pruning_terms() const {
  std::string s;
  for (const std::string& t : bound_terms_) s += (s.empty() ? "" : ", ") + t;
  return s;
}

Result<std::vector<FrameMatch>> FrameIndex::nearest(const FrameFeatures& query, int frame, int k,
                                                    FrameQueryStats* stats) const {
  if (k < 1) return InputError{"", "", "k must be >= 1 (got " + std::to_string(k) + ")"};
  if (std::string e = metric_.mismatch(query); !e.empty()) return InputError{"", "", "query: " + e};
  if (frame < 0 || frame >= query.frames())
    return InputError{"", "", "query frame " + std::to_string(frame) + " outside its " + std::to_string(query.frames()) + " frames"};
  FrameQueryStats local;
  FrameQueryStats& st = stats ? *stats : local;
  st = {};
  const int N = size();
  if (N == 0) return std::vector<FrameMatch>{};
  TopK top(std::min(k, N));
  // The query frame on the joints the database is stored on.
  const FrameMetric& ev = metric_.compact();
  FrameFeatures compacted;
  const FrameFeatures* q = &query;
  if (metric_.compact_) {
    compacted = query.subset({frame}).joint_subset(metric_.weighted_);
    q = &compacted, frame = 0;
  }

  if (bounds_.empty()) {
    // Full scan, one block of distances at a time.
    float d[kScan];
    for (int f0 = 0; f0 < N; f0 += kScan) {
      const int n = std::min(kScan, N - f0);
      ev.distances(*q, frame, frames_, f0, f0 + n, d);
      for (int f = 0; f < n; ++f) top.offer(d[f], original_[f0 + f]);
    }
    st.evaluated = N;
    return top.take();
  }

  // The query's projections, residual norms and slack per bound.
  const int B = static_cast<int>(bounds_.size());
  std::vector<std::vector<float>> yq(B);
  std::vector<float> rq(B);
  std::vector<double> eta(B);
  std::vector<std::vector<uint8_t>> cq(B);  // the query's coarse codes and residual per bound
  std::vector<float> rcq(B);
  std::vector<int32_t> ncq(B);
  bool coarse_ok = true;
  for (int b = 0; b < B; ++b) {
    const Bound& bd = bounds_[b];
    const int D = static_cast<int>(bd.scale.size());
    std::vector<double> z(D);
    embed(bd, *q, frame, z.data());
    coarse_ok = coarse_ok && bd.code_bytes > 0;
    if (bd.code_bytes > 0) {
      cq[b].resize(bd.code_bytes);
      rcq[b] = std::nextafter(static_cast<float>(coarse::encode(bd.code_low, bd.code_step, z.data(), cq[b].data())),
                              std::numeric_limits<float>::infinity());
      ncq[b] = coarse::squared_norm(cq[b].data(), bd.code_bytes);
    }
    double norm2 = 0;
    for (int d = 0; d < D; ++d) z[d] -= bd.mean[d], norm2 += z[d] * z[d];
    yq[b].resize(bd.dims);
    std::vector<double> res = z;
    for (int c = 0; c < bd.dims; ++c) {
      const double* u = bd.basis.data() + static_cast<size_t>(c) * D;
      double y = 0;
      for (int d = 0; d < D; ++d) y += u[d] * z[d];
      for (int d = 0; d < D; ++d) res[d] -= y * u[d];
      yq[b][c] = static_cast<float>(y);
    }
    double r2 = 0;
    for (double r : res) r2 += r * r;
    rq[b] = static_cast<float>(std::sqrt(r2));
    // The stored projections' rounding is relative to |e − mean|; the
    // quaternions' departure from unit length is relative to |e|.
    eta[b] = kSlack * (std::sqrt(norm2) + bd.radius + bd.magnitude);
  }

  const bool single = B == 1;
  const Bound& b0 = bounds_[0];
  double T = threshold(b0.squared, top.tau(), eta[0]);  // single bound: prune when L > T
  const float* key = key_.data();
  // A side of the walk is done when the first coordinate alone rules out its next frame.
  auto beyond = [&](int i) {
    const double g = static_cast<double>(key[i]) - yq[0][0];
    if (single) return g * g > T;
    return contribution(b0.squared, g * g, eta[0]) * (1 - kSlack) > top.tau();
  };
  // Block buffers as Eigen arrays (no heap): the sums of squares and the
  // bounds' square roots vectorise, which scalar std::sqrt does not.
  // Whole blocks always (the last one's record is zero-padded, and frames
  // past its end are never looked at): fixed sizes unroll and vectorise.
  using BlockArray = Eigen::Array<float, kBlock, 1>;
  alignas(32) float L[kBlock];
  alignas(32) float lbs[kBlock];
  const bool parts = !single || screen_term_ >= 0;
  // The frames a bound keeps are scattered, and each is about 16 cache lines
  // in three arrays: fetching all of a block's at once overlaps the misses
  // that, one frame at a time, cost more than the arithmetic.
  const bool uses[3] = {
      std::any_of(ev.kernels_.begin(), ev.kernels_.end(), [](const auto& k) { return k.component == Component::angles; }),
      std::any_of(ev.kernels_.begin(), ev.kernels_.end(), [](const auto& k) { return k.component == Component::positions; }),
      std::any_of(ev.kernels_.begin(), ev.kernels_.end(), [](const auto& k) { return k.component == Component::velocities; })};
  const size_t row_bytes[3] = {4 * sizeof(float) * frames_.stride(), 3 * sizeof(float) * frames_.stride(),
                               3 * sizeof(float) * frames_.stride()};
  const int screen_rows = screen_term_ < 0 ? -1 : static_cast<int>(ev.kernels_[screen_term_].component);
  // Another term on the screen term's rows: those are still needed after it.
  const bool screen_shares_rows =
      screen_term_ >= 0 && std::count_if(ev.kernels_.begin(), ev.kernels_.end(), [&](const auto& k) {
                             return static_cast<int>(k.component) == screen_rows;
                           }) > 1;
  // only: one component's rows, -1 all the metric uses, -2 all but the screen term's
  auto prefetch = [&](int f, int only) {
    const char* rows[3] = {reinterpret_cast<const char*>(frames_.rotations(f)),
                           reinterpret_cast<const char*>(frames_.positions(f)),
                           reinterpret_cast<const char*>(frames_.velocities(f))};
    for (int c = 0; c < 3; ++c)
      if (only >= 0 ? c == only : uses[c] && (only == -1 || c != screen_rows || screen_shares_rows))
        for (size_t o = 0; o < row_bytes[c]; o += 64) __builtin_prefetch(rows[c] + o);
  };
  // Each bound's contribution to the lower bounds of a block, or of a scan
  // chunk (the screen needs them apart).
  alignas(32) float part[2][kScan];
  // The screen term's value v at frame f of a block plus the other bounds'
  // contributions there: a lower bound of the distance.
  auto with_screen = [&](int f, float v) {
    for (int b = 0; b < B; ++b)
      if (b != screen_bound_) v += part[b][f];
    return v;
  };
  // Full distances of the kept frames kept[0..count) of the block at f0
  // whose lower bound lower[f − f0] is still within τ. The screen term's
  // values there (screen[f − f0]) are computed first when not given, for
  // these frames alone (its rows are a third of a frame's cache lines); the
  // distance then adds the other terms to it (the same float).
  static_assert(kBlock <= kScan);
  int kept[kScan];
  float screen_values[kScan];
  auto evaluate_kept = [&](int f0, int count, float* lower, const float* screen) {
    if (!screen && screen_term_ >= 0 && count > 1) {
      for (int i = 0; i < count; ++i) prefetch(f0 + kept[i], screen_rows);
      int still = 0;
      for (int i = 0; i < count; ++i) {
        const int f = kept[i];
        ev.term_values(screen_term_, *q, frame, frames_, f0 + f, f0 + f + 1, &screen_values[f]);
        lower[f] = std::max(lower[f], with_screen(f, screen_values[f]));
        if (lower[f] * (1 - kSlack) <= top.tau()) kept[still++] = f;
      }
      st.screened += count;
      count = still;
      screen = screen_values;
    }
    for (int i = 0; i < count; ++i) prefetch(f0 + kept[i], screen ? -2 : -1);
    for (int i = 0; i < count; ++i) {
      const int f = kept[i];
      if (lower[f] * (1 - kSlack) > top.tau()) continue;
      ++st.evaluated;
      const float d = screen ? ev.distance_given_term(*q, frame, frames_, f0 + f, screen_term_, screen[f])
                             : ev.distance(*q, frame, frames_, f0 + f);
      if (top.offer(d, original_[f0 + f])) T = threshold(b0.squared, top.tau(), eta[0]);
    }
  };

  // Coarse lower bounds (metric/coarse_codes.h) of the frames f0 + f, for
  // f = which[i], i < n (which null: f = i): each bound's contribution into
  // part[b][f], their sum into lower[f].
  int32_t code_sums[kScan];
  alignas(32) float gathered[kScan], coarse_part[kScan];
  auto coarse_bounds = [&](int f0, int n, const int* which, float* lower) {
    using Chunk = Eigen::Map<Eigen::ArrayXf, Eigen::Aligned32>;
    for (int b = 0; b < B; ++b) {
      const Bound& bd = bounds_[b];
      const coarse::CodeRows rows{bd.codes.data() + static_cast<size_t>(f0) * bd.code_bytes,
                                  bd.code_norms.data() + f0, bd.code_bytes};
      coarse::squared_distances(rows, n, which, cq[b].data(), ncq[b], code_sums);
      const float* residual = bd.code_residual.data() + f0;
      if (which)
        for (int i = 0; i < n; ++i) gathered[i] = residual[which[i]];
      // δ·|c − c'| − r − r', less the slack: a lower bound of |e − e'| (in
      // float, its rounding far inside the slack), squared for squared terms.
      // In a scan (contiguous frames) straight into part[b], else gathered.
      Chunk s(which ? coarse_part : part[b], n);
      s = ((Eigen::Map<const Eigen::ArrayXi>(code_sums, n).cast<float>().sqrt() * static_cast<float>(bd.code_step) -
            rcq[b] - Eigen::Map<const Eigen::ArrayXf>(which ? gathered : residual, n)) *
               static_cast<float>(1 - kSlack) -
           static_cast<float>(eta[b]))
              .max(0.0f);
      if (bd.squared) s = s.square();
      if (!which) {
        Chunk sum(lower, n);
        if (b == 0) sum = s;
        else sum += s;
        continue;
      }
      for (int i = 0; i < n; ++i) {
        const int f = which[i];
        part[b][f] = coarse_part[i];
        lower[f] = (b == 0 ? 0.0f : lower[f]) + coarse_part[i];
      }
    }
    st.coarse += n;
  };

  // The frames f < n with lower[f] within τ into kept; returns their count.
  // Eight at a time (most are out in a scan): a float threshold rounded up,
  // so it keeps every frame the double test would.
  auto within = [&](const float* lower, int n) {
    const float t = std::nextafter(static_cast<float>(top.tau() / (1 - kSlack)), std::numeric_limits<float>::infinity());
    int count = 0, f = 0;
    for (; f + 8 <= n; f += 8) {
      bool any = false;
      for (int j = 0; j < 8; ++j) any |= lower[f + j] <= t;
      if (any)
        for (int j = 0; j < 8; ++j)
          if (lower[f + j] <= t) kept[count++] = f + j;
    }
    for (; f < n; ++f)
      if (lower[f] <= t) kept[count++] = f;
    return count;
  };

  // In the walk, the coarse bound pays where it bounds the whole distance;
  // beside a sigmoid or power term the screen term does better.
  const bool coarse_walk = coarse_ok && unbounded_terms_ == 0;
  int walk_kept = 0;  // frames the projections kept in the walk
  // Bounds, then distances, of the frames of block f0 / kBlock (f0 a
  // multiple of kBlock, n its frame count).
  auto visit = [&](int f0, int n) {
    st.bounded += n;
    Eigen::Map<BlockArray, Eigen::Aligned32> lb(lbs);
    for (int b = 0; b < B; ++b) {
      const Bound& bd = bounds_[b];
      const float* rec = bd.blocks.data() + static_cast<size_t>(bd.dims + 1) * f0;
      alignas(32) float tmp[kBlock];
      Eigen::Map<BlockArray, Eigen::Aligned32> acc(b == 0 ? L : tmp);
      const float rqb = rq[b];
      acc = (Eigen::Map<const BlockArray>(rec + static_cast<size_t>(bd.dims) * kBlock) - rqb).square();
      for (int d = 0; d < bd.dims; ++d)
        acc += (Eigen::Map<const BlockArray>(rec + static_cast<size_t>(d) * kBlock) - yq[b][d]).square();
      if (parts) {
        // contribution() for the whole block, in float: its rounding (1e-7)
        // is far inside the slack.
        const BlockArray s = (acc.sqrt() * static_cast<float>(1 - kSlack) - static_cast<float>(eta[b])).max(0.0f);
        Eigen::Map<BlockArray, Eigen::Aligned32> pb(part[b]);
        pb = bd.squared ? BlockArray(s.square()) : s;
        if (b == 0) lb = pb;
        else lb += pb;
      }
    }
    const double tau = top.tau();
    int keep = 0;
    for (int f = 0; f < n; ++f) keep += !(single ? L[f] > T : lbs[f] * (1 - kSlack) > tau);
    walk_kept += keep;
    // The frames the projections keep into kept (their count), with their
    // lower bounds in lbs for evaluate_kept's later checks.
    auto projections_keep = [&] {
      int count = 0;
      for (int f = 0; f < n; ++f)
        if (!(single ? L[f] > T : lbs[f] * (1 - kSlack) > tau)) kept[count++] = f;
      if (single)  // the single bound's contribution
        for (int i = 0; i < count; ++i) lbs[kept[i]] = static_cast<float>(contribution(b0.squared, L[kept[i]], eta[0]));
      return count;
    };
    if (coarse_walk && 2 * keep > n) {
      // Most of the block survives the projections: the coarse bound of what
      // they keep, every term at a byte per coordinate (a tighter bound).
      const int count = projections_keep();
      alignas(32) float coarse_lower[kBlock];
      coarse_bounds(f0, count, kept, coarse_lower);
      int still = 0;
      for (int i = 0; i < count; ++i) {
        const int f = kept[i];
        lbs[f] = std::max(lbs[f], coarse_lower[f]);
        if (lbs[f] * (1 - kSlack) <= tau) kept[still++] = f;
      }
      evaluate_kept(f0, still, lbs, nullptr);
      return;
    }
    if (2 * keep > n && screen_term_ >= 0) {
      // Most of the block survives: its screen term, exact and batched, plus
      // the bounds of the other terms is a tighter lower bound (a term is
      // never more than the distance it is part of). Only what that keeps
      // is evaluated in full.
      ev.term_values(screen_term_, *q, frame, frames_, f0, f0 + n, screen_values);
      st.screened += n;
      int count = 0;
      for (int f = 0; f < n; ++f) {
        lbs[f] = std::max(lbs[f], with_screen(f, screen_values[f]));
        if (lbs[f] * (1 - kSlack) <= tau) kept[count++] = f;
      }
      evaluate_kept(f0, count, lbs, screen_values);
      return;
    }
    if (2 * keep > n) {
      // Most of the block survives: one batched call is cheaper, and
      // offering frames the bounds rule out changes nothing.
      float d[kBlock];
      ev.distances(*q, frame, frames_, f0, f0 + n, d);
      st.evaluated += n;
      for (int f = 0; f < n; ++f) top.offer(d[f], original_[f0 + f]);
      T = threshold(b0.squared, top.tau(), eta[0]);
      return;
    }
    evaluate_kept(f0, projections_keep(), lbs, nullptr);
  };

  // Walk outward from the query's first coordinate, a block at a time, on the
  // side whose next frame is nearer in that coordinate. The block holding the
  // query's place first: every frame above it is then at or beyond the query
  // in that coordinate, every frame below it short of it.
  const int start = std::min(static_cast<int>(std::lower_bound(key, key + N, yq[0][0]) - key), N - 1) / kBlock * kBlock;
  int lo = start, hi = std::min(N, start + kBlock);
  visit(lo, hi - lo);
  while (true) {
    const bool up = hi < N && !beyond(hi);
    const bool down = lo > 0 && !beyond(lo - 1);
    if (!up && !down) break;
    if (st.bounded >= kGiveUpAfter && 2 * walk_kept > st.bounded) {
      // The bounds rule out little here (frames without structure): scan
      // the rest in memory order, which is faster than walking it.
      // With a screen term, only the frames it keeps are evaluated in full.
      // With coarse codes, only the frames their bound keeps are looked at:
      // a byte per coordinate read for every frame, not four.
      alignas(32) float d[kScan];
      for (auto [from, to] : {std::pair{hi, N}, std::pair{0, lo}})
        for (int f0 = from; f0 < to; f0 += kScan) {
          const int n = std::min(kScan, to - f0);
          if (coarse_ok) {
            coarse_bounds(f0, n, nullptr, d);
            evaluate_kept(f0, within(d, n), d, nullptr);
            continue;
          }
          if (screen_term_ < 0) {
            ev.distances(*q, frame, frames_, f0, f0 + n, d);
            st.evaluated += n;
            for (int f = 0; f < n; ++f) top.offer(d[f], original_[f0 + f]);
            continue;
          }
          ev.term_values(screen_term_, *q, frame, frames_, f0, f0 + n, d);
          st.screened += n;
          const double tau = top.tau();
          int count = 0;
          for (int f = 0; f < n; ++f)
            if (d[f] * (1 - kSlack) <= tau) kept[count++] = f;
          evaluate_kept(f0, count, d, d);
        }
      break;
    }
    if (up && (!down || key[hi] - yq[0][0] <= yq[0][0] - key[lo - 1])) {
      const int n = std::min(kBlock, N - hi);
      visit(hi, n);
      hi += n;
    } else {
      const int n = std::min(kBlock, lo);
      visit(lo - n, n);
      lo -= n;
    }
  }
  return top.take();
}

}  // namespace plm
