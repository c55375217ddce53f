#include "metric/frame_index.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace plm {
namespace {

// Slack of the bounds against float rounding. The stored projections carry
// a relative error of about 6e-8 of |e − mean| and the float kernels about
// 2e-6 of the distance; 1e-5 covers both with room to spare.
constexpr double kSlack = 1e-5;
constexpr int kBlock = 64;          // frames per bound block
constexpr int kGiveUpAfter = 8192;  // frames bounded before a query may fall back to a scan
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
  for (const FrameTerm& t : ev.terms()) {
    if (t.shaping != Shaping::squared && t.shaping != Shaping::manhattan) continue;
    const bool squared = t.shaping == Shaping::squared;
    const double scale = t.scale;
    Bound& b = squared ? sq : man;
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
    // Every frame's projection and residual norm.
    b.y.resize(static_cast<size_t>(m) * N);
    b.residual.resize(N);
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
        for (int d = 0; d < m; ++d) b.y[static_cast<size_t>(d) * N + f0 + f] = static_cast<float>(Y(d, f));
        b.residual[f0 + f] = static_cast<float>(res[f]);
        b.radius = std::max(b.radius, norms[f]);
      }
    }
  }

  // Sort by the first principal coordinate of the first bound (ties by index).
  const std::vector<float>& key = ix.bounds_[0].y;
  std::sort(order.begin(), order.end(), [&](int a, int c) { return key[a] < key[c] || (key[a] == key[c] && a < c); });
  for (Bound& b : ix.bounds_) {
    std::vector<float> y(b.y.size()), r(N);
    for (int d = 0; d < b.dims; ++d)
      for (int i = 0; i < N; ++i) y[static_cast<size_t>(d) * N + i] = b.y[static_cast<size_t>(d) * N + order[i]];
    for (int i = 0; i < N; ++i) r[i] = b.residual[order[i]];
    b.y = std::move(y), b.residual = std::move(r);
  }
  ix.frames_ = database.subset(order);
  ix.original_ = std::move(order);
  return ix;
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
    constexpr int kScan = 1024;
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
  for (int b = 0; b < B; ++b) {
    const Bound& bd = bounds_[b];
    const int D = static_cast<int>(bd.scale.size());
    std::vector<double> z(D);
    embed(bd, *q, frame, z.data());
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
  const float* key = b0.y.data();
  // A side of the walk is done when the first coordinate alone rules out its next frame.
  auto beyond = [&](int i) {
    const double g = static_cast<double>(key[i]) - yq[0][0];
    if (single) return g * g > T;
    return contribution(b0.squared, g * g, eta[0]) * (1 - kSlack) > top.tau();
  };
  // Block buffers as Eigen arrays (no heap): the sums of squares and the
  // bounds' square roots vectorise, which scalar std::sqrt does not.
  using BlockArray = Eigen::Array<float, Eigen::Dynamic, 1, Eigen::ColMajor, kBlock, 1>;
  float L[kBlock];
  float lbs[kBlock];
  auto visit = [&](int f0, int n) {
    st.bounded += n;
    Eigen::Map<BlockArray> lb(lbs, n);
    for (int b = 0; b < B; ++b) {
      const Bound& bd = bounds_[b];
      float tmp[kBlock];
      Eigen::Map<BlockArray> acc(b == 0 ? L : tmp, n);
      const float rqb = rq[b];
      acc = (Eigen::Map<const BlockArray>(bd.residual.data() + f0, n) - rqb).square();
      for (int d = 0; d < bd.dims; ++d)
        acc += (Eigen::Map<const BlockArray>(bd.y.data() + static_cast<size_t>(d) * N + f0, n) - yq[b][d]).square();
      if (!single) {
        // contribution() for the whole block, in float: its rounding (1e-7)
        // is far inside the slack.
        const BlockArray s = (acc.sqrt() * static_cast<float>(1 - kSlack) - static_cast<float>(eta[b])).max(0.0f);
        if (b == 0) lb = bd.squared ? BlockArray(s.square()) : s;
        else lb += bd.squared ? BlockArray(s.square()) : s;
      }
    }
    const double tau = top.tau();
    int keep = 0;
    for (int f = 0; f < n; ++f) keep += !(single ? L[f] > T : lbs[f] * (1 - kSlack) > tau);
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
    for (int f = 0; f < n; ++f) {
      if (single ? L[f] > T : lbs[f] * (1 - kSlack) > top.tau()) continue;
      ++st.evaluated;
      if (top.offer(ev.distance(*q, frame, frames_, f0 + f), original_[f0 + f]))
        T = threshold(b0.squared, top.tau(), eta[0]);
    }
  };

  // Walk outward from the query's first coordinate, a block at a time, on the
  // side whose next frame is nearer in that coordinate.
  int hi = static_cast<int>(std::lower_bound(key, key + N, yq[0][0]) - key), lo = hi;
  while (true) {
    const bool up = hi < N && !beyond(hi);
    const bool down = lo > 0 && !beyond(lo - 1);
    if (!up && !down) break;
    if (st.bounded >= kGiveUpAfter && 2 * st.evaluated > st.bounded) {
      // The bounds rule out little here (frames without structure): scan
      // the rest in memory order, which is faster than walking it.
      constexpr int kScan = 1024;
      float d[kScan];
      for (auto [from, to] : {std::pair{hi, N}, std::pair{0, lo}})
        for (int f0 = from; f0 < to; f0 += kScan) {
          const int n = std::min(kScan, to - f0);
          ev.distances(*q, frame, frames_, f0, f0 + n, d);
          st.evaluated += n;
          for (int f = 0; f < n; ++f) top.offer(d[f], original_[f0 + f]);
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
