// SdfChecker (collision/sdf_checker.hpp): exact cavity terms plus the interpolated obstacle field.
#include "ccplan/collision/sdf_checker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <limits>
#include <vector>

namespace ccplan {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/** \brief Slack for the double-precision evaluation of the interpolant (its value is below a
 *  few hundred mm, so its rounding is below 1e-12 mm). */
constexpr double kEvalSlack = 1e-9;

/** \brief A centre coordinate's index into the block table: its cell floor(u), u = (c - origin)
 *  inv, and that cell's block floor(u / kBlock) (the division by a power of two is exact),
 *  shifted by the table's border and clamped into it, so that a centre outside the grid reads
 *  a border (-inf) block. One lane per axis (blockBound) or per centre (centreBounds). */
template <class Lanes, class Scalars>
Lanes blockIndex(const Lanes& c, const Scalars& origin, double invBlock, const Scalars& last) {
  // invBlock = inv / kBlock: (c - origin) inv / kBlock with one product, the same double (a
  // power of two scales a rounded product exactly), so the block is the one of interpolate's cell.
  return (((c - origin) * invBlock).floor() + 1.0).max(0.0).min(last);
}

/** \brief Bit l set where v[l] < limit, for l < count <= 64 (compared in double: exact). */
inline std::uint64_t belowMask(const float* v, std::size_t count, double limit) {
  std::uint64_t mask = 0;
  for (std::size_t s = 0; s < count; ++s) mask |= static_cast<std::uint64_t>(static_cast<double>(v[s]) < limit) << s;
  return mask;
}
}  // namespace

SdfChecker::SdfChecker(BodyModel body, const Scene& scene, SdfOptions options)
    : Checker(std::move(body)), scene_(scene), options_(std::move(options)) {
  const double h = options_.cell;
  if (!(h >= 0.25 && h <= 100.0))
    throw std::invalid_argument("sdf cell must be in [0.25, 100] mm (got " + std::to_string(h) + ")");
  if (!(options_.band >= 4.0 * h && options_.band <= 10000.0))
    throw std::invalid_argument("sdf band must be in [4 cell, 10000] mm (got " + std::to_string(options_.band) + ")");
  if (options_.threads < 0 || options_.threads > 256)
    throw std::invalid_argument("sdf threads must be in [0, 256] (got " + std::to_string(options_.threads) + ")");
  const double rho = this->body().sphereRadius();
  double dThr = 0.0;
  if (scene.cavity) {
    const Cavity& c = *scene.cavity;
    cavity_.emplace(this->body(), c);  // validates the cavity
    hasCavity_ = true;
    dThr = c.dangerThreshold;
    ox_ = c.center.x();
    oy_ = c.center.y();
    rMin_ = cavity_->minRadius();
    rMax_ = cavity_->maxRadius();
  }
  inflate_ = rho + dThr;
  obstacles_ = std::make_shared<const ObstacleDistance>(scene);
  if (obstacles_->empty()) return;

  // Every backbone point lies within the robot's length of the base origin (a point is never
  // farther from the base than its arc length); beyond band + a cell from every obstacle's box
  // the samples are all `band`, so the grid need not reach farther.
  const double reach = robot().totalLength() + h;
  const double far = options_.band + 2.0 * h;
  const Eigen::Vector3d lo = (obstacles_->bounds().min().array() - far).max(-reach).matrix();
  const Eigen::Vector3d hi = (obstacles_->bounds().max().array() + far).min(reach).matrix();
  // Obstacles wholly out of reach leave no grid: every centre is then measured exactly.
  if ((hi.array() > lo.array()).all()) grid_ = DistanceGrid::obtain(scene, *obstacles_, lo, hi, options_, &info_);
  if (!grid_) return;
  data_ = grid_->data();
  gx_ = grid_->origin().x();
  gy_ = grid_->origin().y();
  gz_ = grid_->origin().z();
  invCell_ = 1.0 / grid_->cell();
  invBlock_ = invCell_ / DistanceGrid::kBlock;
  nx_ = grid_->nx();
  nxy_ = static_cast<std::ptrdiff_t>(grid_->nx()) * grid_->ny();
  ix_ = grid_->nx() - 2;
  iy_ = grid_->ny() - 2;
  iz_ = grid_->nz() - 2;
  maxU_ = grid_->nx() - 1;
  maxV_ = grid_->ny() - 1;
  maxW_ = grid_->nz() - 1;
  // Samples s_v <= d(v) of a 1-Lipschitz d: I(x) <= d(x) + h sqrt(3)/2 (Jensen over the corner
  // weights, docs/sdf.md), so o = I - error - r <= t = d - r.
  error_ = 0.5 * std::sqrt(3.0) * grid_->cell() + kEvalSlack;
  offset_ = error_ + inflate_;
  // The other side: s_v >= min(d(v), band) - u (u: one float ulp of the largest sample), so
  // I(x) >= min(d(x), band) - h sqrt(3)/2 - u, and I < r - error - u proves d < r (band > r).
  const double ulp = grid_->maxAbs() * std::ldexp(1.0, -23);
  ulp_ = options_.band > inflate_ ? ulp + kEvalSlack : kInf;
  rejectLevel_ = inflate_ - error_ - ulp_;
  // phi(I) = Psi(I) - Psi(offset), Psi' = 1 / max(1, slope bound of the level): phi o I is
  // 1-Lipschitz and phi(v + offset) <= v for v >= 0 (docs/sdf.md).
  const std::vector<double>& slope = grid_->levelSlope();
  levelLo_ = grid_->levelLo();
  levelWidth_ = grid_->levelWidth();
  invLevelWidth_ = 1.0 / levelWidth_;
  levels_.resize(slope.size());
  levelLast_ = slope.size() - 1;
  double psi = 0.0, maxSlope = 1.0;
  for (std::size_t b = 0; b < slope.size(); ++b) {
    const double l = std::max(1.0, slope[b]) * (1.0 + 1e-12);
    maxSlope = std::max(maxSlope, l);
    const double start = levelLo_ + static_cast<double>(b) * levelWidth_;
    levels_[b] = {psi - start / l, 1.0 / l};
    psi += levelWidth_ / l;
  }
  maxLipschitz_ = maxSlope;
  const double psiOffset = phi(offset_);  // Psi(offset): the bins' bases are not shifted yet
  for (LevelBin& b : levels_) b.base -= psiOffset;
  // G(x) >= levelBound(I(x)) (levelBound is non-decreasing), and I >= the block's smallest
  // sample: so G >= the block bound everywhere in the block (rounded down to float).
  // The table has one block of -inf on every side, and the blocks tile the grid exactly (its
  // cells per axis are whole blocks, DistanceGrid::obtain): so a centre's clamped block index
  // needs no bounds test, and a finite bound says the centre is inside the grid (a centre on
  // the grid's far faces reads the border, -inf, and is read by level()).
  const std::array<int, 3>& blocks = grid_->blocks();
  std::array<std::size_t, 3> padded{};
  for (std::size_t a = 0; a < 3; ++a) {
    padded[a] = static_cast<std::size_t>(blocks[a]) + 2;
    blockLast_[static_cast<Eigen::Index>(a)] = static_cast<double>(padded[a] - 1);
  }
  bx_ = padded[0];
  bxy_ = padded[0] * padded[1];
  blockBounds_.assign(bxy_ * padded[2], -std::numeric_limits<float>::infinity());
  for (int c = 0; c < blocks[2]; ++c)
    for (int b = 0; b < blocks[1]; ++b)
      for (int a = 0; a < blocks[0]; ++a) {
        const std::size_t from = (static_cast<std::size_t>(c) * static_cast<std::size_t>(blocks[1]) +
                                  static_cast<std::size_t>(b)) * static_cast<std::size_t>(blocks[0]) +
                                 static_cast<std::size_t>(a);
        const double v = levelBound(grid_->blockMin()[from]);
        float f = static_cast<float>(v);
        if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
        blockBounds_[static_cast<std::size_t>(c + 1) * bxy_ + static_cast<std::size_t>(b + 1) * bx_ +
                     static_cast<std::size_t>(a + 1)] = f;
      }
  // Outside the grid but band + a cell from every obstacle's box, d >= band: the samples of the
  // grid's outer cells there are all the band, so this level continues I.
  boundsLo_ = obstacles_->bounds().min();
  boundsHi_ = obstacles_->bounds().max();
  farSq_ = (options_.band + h) * (options_.band + h);
  float band = static_cast<float>(options_.band);
  if (static_cast<double>(band) > options_.band) band = std::nextafter(band, 0.0f);
  farLevel_ = static_cast<double>(band);
}

template <bool kClamp>
__attribute__((always_inline)) inline double SdfChecker::interpolate(double u, double v, double w) const {
  // u <= maxU_: the far face's nodes belong to the last cell. Without kClamp the caller knows
  // u < maxU_ (a finite block bound: the far faces read the table's border).
  const int i = kClamp ? std::min(static_cast<int>(u), ix_) : static_cast<int>(u),
            j = kClamp ? std::min(static_cast<int>(v), iy_) : static_cast<int>(v),
            k = kClamp ? std::min(static_cast<int>(w), iz_) : static_cast<int>(w);
  const double tx = u - i, ty = v - j, tz = w - k;
  const float* c = data_ + (static_cast<std::ptrdiff_t>(k) * nxy_ + static_cast<std::ptrdiff_t>(j) * nx_ + i);
  const double c00 = c[0] + tx * (c[1] - c[0]);
  const double c10 = c[nx_] + tx * (c[nx_ + 1] - c[nx_]);
  const double c01 = c[nxy_] + tx * (c[nxy_ + 1] - c[nxy_]);
  const double c11 = c[nxy_ + nx_] + tx * (c[nxy_ + nx_ + 1] - c[nxy_ + nx_]);
  const double c0 = c00 + ty * (c10 - c00), c1 = c01 + ty * (c11 - c01);
  return c0 + tz * (c1 - c0);
}

__attribute__((always_inline)) inline double SdfChecker::level(const Eigen::Vector3d& x) const {
  const double u = (x.x() - gx_) * invCell_, v = (x.y() - gy_) * invCell_, w = (x.z() - gz_) * invCell_;
  if (!(u >= 0.0 && u <= maxU_ && v >= 0.0 && v <= maxV_ && w >= 0.0 && w <= maxW_)) {
    if ((boundsLo_ - x).cwiseMax(x - boundsHi_).cwiseMax(0.0).squaredNorm() >= farSq_) return farLevel_;
    return std::numeric_limits<double>::quiet_NaN();  // not reachable by the body: measured exactly
  }
  return interpolate<true>(u, v, w);
}

__attribute__((always_inline)) inline double SdfChecker::phi(double level) const {
  const double b = (level - levelLo_) * invLevelWidth_;
  const std::size_t k = std::min(static_cast<std::size_t>(std::max(b, 0.0)), levelLast_);
  return levels_[k].base + level * levels_[k].invSlope;
}

__attribute__((always_inline)) inline double SdfChecker::blockBound(const Eigen::Vector3d& x) const {
  if (!grid_) return -kInf;
  // Axis by axis, in scalar registers (1 x 1 arrays): the three axes in the lanes of one
  // register cost a store-forwarding stall (the lanes written as scalars, read as a vector).
  using A1 = Eigen::Array<double, 1, 1>;
  const auto axis = [this](double c, double origin, double last) {
    return static_cast<std::size_t>(blockIndex(A1(c), A1(origin), invBlock_, A1(last))(0));
  };
  return blockBounds_[axis(x.z(), gz_, blockLast_.z()) * bxy_ + axis(x.y(), gy_, blockLast_.y()) * bx_ +
                      axis(x.x(), gx_, blockLast_.x())];
}

double SdfChecker::localError(const Eigen::Vector3d& x) const {
  // level()'s cell and weights at x: sum_v w_v |v - x|^2 = h^2 sum_k t_k (1 - t_k), so the
  // Jensen steps of docs/sdf.md (step 1 and the other side in step 4) bound I(x) - d(x) and
  // min(d(x), band) - u - I(x) by h sqrt(that) here, not only by h sqrt(3) / 2 (its largest
  // value, at a cell's centre). Not Lipschitz at the nodes, so it decides queries only.
  const double u = (x.x() - gx_) * invCell_, v = (x.y() - gy_) * invCell_, w = (x.z() - gz_) * invCell_;
  if (!(u >= 0.0 && u <= maxU_ && v >= 0.0 && v <= maxV_ && w >= 0.0 && w <= maxW_)) return error_;
  const double tx = u - std::min(static_cast<int>(u), ix_), ty = v - std::min(static_cast<int>(v), iy_),
               tz = w - std::min(static_cast<int>(w), iz_);
  const double spread = tx * (1.0 - tx) + ty * (1.0 - ty) + tz * (1.0 - tz);
  return std::min(error_, grid_->cell() * std::sqrt(std::max(spread, 0.0)) + kEvalSlack);
}

double SdfChecker::levelBound(double level) const {
  const double f = phi(level);
  return f >= kExactMargin ? f : std::min(level - offset_, kExactMargin);
}

double SdfChecker::rescaledLevel(const Eigen::Vector3d& x) const {
  const double lv = grid_ ? level(x) : std::numeric_limits<double>::quiet_NaN();
  return lv == lv ? phi(lv) : lv;
}

double SdfChecker::sphereObstacleClearance(const Eigen::Vector3d& x) const {
  if (obstacles_->empty()) return kInf;
  const double lv = grid_ ? level(x) : std::numeric_limits<double>::quiet_NaN();
  if (!(lv == lv)) return obstacles_->distance(x, kInf) - inflate_;  // outside the grid: exact
  const double f = phi(lv);
  if (f >= kExactMargin) return f;
  // G = min(t, 2 m - phi): equal to phi where phi = m, and to t within m of contact.
  const double cap = 2.0 * kExactMargin - f;
  // t >= I - e(x) - r: when that reaches the cap, G = min(t, cap) = cap without a query.
  if (lv - localError(x) - inflate_ >= cap) return cap;
  return obstacles_->distance(x, inflate_ + cap) - inflate_;
}

double SdfChecker::centreBounds(double* x, double* y, double* z, std::size_t n, float* out) const {
  // Four centres at a time: blockBound's index (blockIndex) in double arithmetic (exact
  // integers), one conversion and one table load per centre, no branch, no bounds test (the
  // table's border). The arrays' entries past n (the points' slack) are set to the base
  // point's (0, 0, 0), so that every lane's index is finite and the cavity extremes stay.
  using A = Eigen::Array4d;
  for (std::size_t s = n; s % 4 != 0; ++s) x[s] = y[s] = z[s] = 0.0;
  // Locals, so that the loop's stores (which may alias the members) do not reload them.
  const float* table = out && grid_ ? blockBounds_.data() : nullptr;
  const double bx = static_cast<double>(bx_), bxy = static_cast<double>(bxy_);
  const double ox = ox_, oy = oy_, gx = gx_, gy = gy_, gz = gz_, inv = invBlock_, lastA = blockLast_.x(),
               lastB = blockLast_.y(), lastC = blockLast_.z();
  A lo = A::Constant(kInf), hi = A::Zero();
  for (std::size_t s = 0; s < n; s += 4) {
    const A px = A::Map(x + s), py = A::Map(y + s), pz = A::Map(z + s);
    const A d2 = (px - ox).square() + (py - oy).square();
    lo = lo.min(d2);
    hi = hi.max(d2);
    if (!table) continue;
    const A index = blockIndex(px, gx, inv, lastA) + bx * blockIndex(py, gy, inv, lastB) +
                    bxy * blockIndex(pz, gz, inv, lastC);
    for (int l = 0; l < 4; ++l) out[s + l] = table[static_cast<std::ptrdiff_t>(index[l])];
  }
  if (out && !table)
    for (std::size_t s = 0; s < n; ++s) out[s] = -std::numeric_limits<float>::infinity();
  return hasCavity_ ? std::min(std::sqrt(lo.minCoeff()) - rMin_, rMax_ - std::sqrt(hi.maxCoeff())) : kInf;
}

double SdfChecker::sphereFree(const Eigen::Vector3d& p) const {
  const double lv = grid_ ? level(p) : std::numeric_limits<double>::quiet_NaN();
  if (lv >= offset_) return phi(lv);  // t >= o >= 0
  if (lv < rejectLevel_) return -kInf;  // d < r without an exact query
  const double e = localError(p);
  if (lv - e - inflate_ >= 0.0) return 0.0;  // t >= I - e(x) - r >= 0, so G >= min(t, cap) >= 0
  if (lv < inflate_ - e - ulp_) return -kInf;  // I >= min(d, band) - e(x) - u, and band > r: d < r
  // Within reach of contact (or outside the grid) the exact distance decides.
  return obstacles_->distance(p, inflate_) < inflate_ ? -kInf : 0.0;
}

double SdfChecker::clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return -kInf;
  const BackboneGrid& backbone = body().grid();
  const std::size_t n = backbone.numPoints();
  if (n > kMaxCentres) {  // a body of more spheres than the stack buffers: sphere by sphere
    double lo = kInf, hi = 0.0, best = kInf;
    backbone.forEachPoint(q, [&](std::size_t, const Eigen::Vector3d& p) {
      const double dx = p.x() - ox_, dy = p.y() - oy_, d2 = dx * dx + dy * dy;
      lo = std::min(lo, d2);
      hi = std::max(hi, d2);
      best = std::min(best, sphereObstacleClearance(p));
      return true;
    });
    return hasCavity_ ? std::min(best, std::min(std::sqrt(lo) - rMin_, rMax_ - std::sqrt(hi))) : best;
  }
  // The result is the least of the cavity terms and of G over the spheres. A sphere may be
  // skipped when a lower bound of its G reaches any upper bound of that least value; the
  // running minimum is one.
  // Pass 1: the centres (BackboneGrid::points), the cavity terms (exact, cheap), which start
  // the running minimum, and every centre's block bound (a small table), all without a
  // branch per sphere. Pass 2, base to tool, visits only the spheres whose block bound is
  // below the running minimum (a mask per 64 spheres); a visited sphere's lower bound is the
  // larger of its block bound and the last visited one's bound minus the spacing times their
  // index gap (G is 1-Lipschitz in the centre and consecutive centres are at most the spacing
  // apart); only where that is below the running minimum is the grid read, G = phi(I) when
  // phi(I) >= m. A sphere within m of contact needs an exact query: it is deferred, and the
  // running minimum takes its cap (G <= cap), so the spheres after it prune against it.
  // Pass 3: the deferred spheres, least lower bound min(o, cap) (o <= t) first, each queried
  // only while that bound is below the running minimum.
  alignas(32) double xs[kMaxCentres + BackboneGrid::kPointsSlack], ys[kMaxCentres + BackboneGrid::kPointsSlack],
      zs[kMaxCentres + BackboneGrid::kPointsSlack];
  backbone.points(q, xs, ys, zs);
  float lower[kMaxCentres + BackboneGrid::kPointsSlack];
  double best = centreBounds(xs, ys, zs, n, lower);
  if (obstacles_->empty()) return best;
  // Deferred spheres: index, lower bound of G, and the cap of its exact query.
  struct Near {
    std::size_t index;
    double lower, cap;
  };
  std::array<Near, kMaxCentres> near;
  std::size_t numNear = 0;
  const double step = body().spacing();
  double bound = -kInf;  // a lower bound of the G of sphere `last`
  std::size_t last = 0;
  for (std::size_t chunk = 0; chunk < n; chunk += 64)
    for (std::uint64_t mask = belowMask(lower + chunk, std::min<std::size_t>(64, n - chunk), best); mask != 0;
         mask &= mask - 1) {
      const std::size_t i = chunk + static_cast<std::size_t>(__builtin_ctzll(mask));
      bound = std::max(bound - step * static_cast<double>(i - last), static_cast<double>(lower[i]));
      last = i;
      if (bound >= best) continue;
      const Eigen::Vector3d centre(xs[i], ys[i], zs[i]);
      // A finite block bound says the centre is in the grid (centreBounds): no second bounds test.
      const double lv = lower[i] > -kInf ? interpolate<false>((xs[i] - gx_) * invCell_, (ys[i] - gy_) * invCell_, (zs[i] - gz_) * invCell_)
                        : grid_         ? level(centre)
                                        : std::numeric_limits<double>::quiet_NaN();
      if (!(lv == lv)) {  // outside the grid: exact, no cap
        near[numNear++] = {i, -kInf, kInf};
        continue;
      }
      const double f = phi(lv);
      if (f >= kExactMargin) {
        best = std::min(best, f);
        bound = f;
        continue;
      }
      // G = min(t, cap), cap = 2 m - phi, and t >= o = I - error - r.
      const double cap = 2.0 * kExactMargin - f;
      best = std::min(best, cap);
      // t >= o = I - e(x) - r, with e(x) the error at x (localError); o >= cap settles
      // G = min(t, cap) = cap without an exact query.
      const double o = lv - localError(centre) - inflate_;
      if (o >= cap) {
        bound = cap;
        continue;
      }
      bound = std::min(o, cap);
      near[numNear++] = {i, bound, cap};
    }
  for (;;) {
    std::size_t next = numNear;
    double least = best;
    for (std::size_t k = 0; k < numNear; ++k)
      if (near[k].lower < least) {
        least = near[k].lower;
        next = k;
      }
    if (next == numNear) return best;  // every bound left reaches best
    const Near& s = near[next];
    const Eigen::Vector3d centre(xs[s.index], ys[s.index], zs[s.index]);
    // min(G, best) is all the running minimum needs: the query stops at that distance.
    best = std::min(best, obstacles_->distance(centre, inflate_ + std::min(s.cap, best)) - inflate_);
    near[next].lower = kInf;
  }
}

bool SdfChecker::isValid(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!robot().inBounds(q)) return false;
  const BackboneGrid& backbone = body().grid();
  const std::size_t n = backbone.numPoints();
  const double step = body().spacing();
  const bool obstacles = !obstacles_->empty();
  double bound = -kInf;  // as in clearance(): G >= bound >= 0 needs no look-up
  if (n > kMaxCentres) {  // sphere by sphere, as clearance()
    double lo = kInf, hi = 0.0;
    const bool free = backbone.forEachPoint(q, [&](std::size_t, const Eigen::Vector3d& p) {
      const double dx = p.x() - ox_, dy = p.y() - oy_, d2 = dx * dx + dy * dy;
      lo = std::min(lo, d2);
      hi = std::max(hi, d2);
      if (!obstacles) return true;
      bound -= step;  // the block bound only where this is below 0, as below
      if (bound >= 0.0) return true;
      bound = blockBound(p);
      if (bound < 0.0) bound = sphereFree(p);
      return bound >= 0.0;
    });
    return free && (!hasCavity_ || (std::sqrt(lo) >= rMin_ && rMax_ - std::sqrt(hi) >= 0.0));
  }
  alignas(32) double xs[kMaxCentres + BackboneGrid::kPointsSlack], ys[kMaxCentres + BackboneGrid::kPointsSlack],
      zs[kMaxCentres + BackboneGrid::kPointsSlack];
  backbone.points(q, xs, ys, zs);
  // The cavity first: exact, and it refuses most colliding configurations. The block bounds
  // are looked up one by one here, only where the last bound minus the spacing is below 0:
  // after one free sphere far from the obstacles that skips the next several.
  if (!(centreBounds(xs, ys, zs, n, nullptr) >= 0.0)) return false;
  if (!obstacles) return true;
  for (std::size_t i = 0; i < n; ++i) {
    bound -= step;
    if (bound >= 0.0) continue;
    const Eigen::Vector3d p(xs[i], ys[i], zs[i]);
    bound = blockBound(p);
    if (bound < 0.0) bound = sphereFree(p);
    if (bound < 0.0) return false;
  }
  return true;
}

Contact SdfChecker::closest(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  // The cavity's closest sphere is the annulus test's; the obstacles' then compete with it.
  Contact c;
  if (cavity_) {
    c = cavity_->closest(q);
  } else if (!robot().inBounds(q)) {
    c.clearance = -kInf;
    c.obstacle = "joint limits";
  }
  if (c.obstacle == "joint limits" || obstacles_->empty()) return c;
  int obstacleSphere = -1;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  body().grid().forEachPoint(q, [&](std::size_t k, const Eigen::Vector3d& p) {
    const double g = sphereObstacleClearance(p);
    if (g < c.clearance) {
      c.clearance = g;
      obstacleSphere = static_cast<int>(k);
      at = p;
    }
    return true;
  });
  if (obstacleSphere >= 0) {
    // Name the obstacle nearest to that sphere's centre.
    int which = -1;
    obstacles_->distance(at, kInf, &which);
    c.sphere = obstacleSphere;
    c.obstacle = which >= 0 ? obstacles_->name(static_cast<std::size_t>(which)) : "obstacle";
    c.arcLength = body().grid().arcLengths()[static_cast<std::size_t>(obstacleSphere)];
  }
  return c;
}

SdfOptions sdfOptionsFromName(const std::string& name) {
  SdfOptions o;
  if (name == "sdf") return o;
  const std::string cell = name.rfind("sdf:", 0) == 0 ? name.substr(4) : std::string();
  char* end = nullptr;
  const double h = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size() || !(h >= 0.25 && h <= 100.0))
    throw std::invalid_argument("checker '" + name + "': expected sdf or sdf:CELL with CELL the grid spacing in mm, in [0.25, 100]");
  o.cell = h;
  o.band = std::max(o.band, 4.0 * h);
  return o;
}

}  // namespace ccplan
