// ObstacleDistance and DistanceGrid (collision/distance_field.hpp): exact samples, parallel build, caches.
#include "ccplan/collision/distance_field.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

namespace ccplan {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/** \brief Cache file magic and format version (a new layout, or samples computed differently,
 *  get a new version). 3: PointMeshTree's triangle distance no longer skips a triangle of no
 *  area (a version 2 file of a mesh with such triangles may hold samples above the distance). */
constexpr char kMagic[8] = {'C', 'C', 'P', 'L', 'S', 'D', 'F', '\n'};
constexpr std::uint32_t kVersion = 3;

/** \brief A 64-bit word hash (FNV-1a's offset and prime over 8-byte words, with a final
 *  avalanche): fast enough to checksum tens of MB in a few ms; not cryptographic (it guards
 *  against stale and damaged files, not against forgery). */
class Hasher {
 public:
  explicit Hasher(std::uint64_t seed = 0xcbf29ce484222325ULL) : h_(seed) {}
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, c + i, 8);
      word(w);
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, c + i, n - i);
    word(tail ^ (static_cast<std::uint64_t>(n - i) << 56));
  }
  void word(std::uint64_t w) {
    h_ ^= w;
    h_ *= 0x100000001b3ULL;
    h_ ^= h_ >> 29;
  }
  void number(double v) { bytes(&v, sizeof v); }
  void integer(std::int64_t v) { bytes(&v, sizeof v); }
  std::uint64_t value() const {
    std::uint64_t x = h_;
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ULL;
    x ^= x >> 33;
    return x;
  }

 private:
  std::uint64_t h_;
};

/** \brief The payload's checksum: samples, level slopes and block minima. */
std::uint64_t checksum(const std::vector<float>& v, const std::vector<double>& slopes, const std::vector<float>& blocks) {
  Hasher h(0x84222325cbf29ce4ULL);
  h.bytes(v.data(), v.size() * sizeof(float));
  h.bytes(slopes.data(), slopes.size() * sizeof(double));
  h.bytes(blocks.data(), blocks.size() * sizeof(float));
  return h.value();
}

/** \brief Blocks of DistanceGrid::kBlock cells per axis for n nodes. */
std::array<int, 3> blockCounts(const std::array<int, 3>& n) {
  std::array<int, 3> b{};
  for (std::size_t a = 0; a < 3; ++a) b[a] = (n[a] - 2) / DistanceGrid::kBlock + 1;
  return b;
}

/** \brief Everything the samples depend on, hashed twice with different seeds (128 bits). */
std::string gridKey(const Scene& scene, const Eigen::Vector3d& origin, const std::array<int, 3>& n, double cell,
                    double band) {
  char out[40];
  std::uint64_t parts[2];
  for (int s = 0; s < 2; ++s) {
    Hasher h(s == 0 ? 0xcbf29ce484222325ULL : 0x9e3779b97f4a7c15ULL);
    h.integer(kVersion);
    for (int k = 0; k < 3; ++k) {
      h.number(origin[k]);
      h.integer(n[static_cast<std::size_t>(k)]);
    }
    h.number(cell);
    h.number(band);
    h.integer(static_cast<std::int64_t>(scene.obstacles.size()));
    for (const Obstacle& o : scene.obstacles) {
      h.integer(static_cast<std::int64_t>(o.type));
      for (int k = 0; k < 3; ++k) h.number(o.size[k]);
      h.number(o.radius);
      h.number(o.length);
      h.number(o.scale);
      h.bytes(o.pose.matrix().data(), 16 * sizeof(double));
      if (o.type == Obstacle::Type::Mesh && o.mesh) {
        // The loaded triangles (the file's content with its scale applied) are what the
        // samples depend on; hashing them covers a mesh file edited in place.
        h.integer(static_cast<std::int64_t>(o.mesh->vertices.size()));
        for (const Eigen::Vector3d& v : o.mesh->vertices) h.bytes(v.data(), 3 * sizeof(double));
        h.integer(static_cast<std::int64_t>(o.mesh->triangles.size()));
        for (const auto& t : o.mesh->triangles) h.bytes(t.data(), 3 * sizeof(int));
      }
    }
    parts[s] = h.value();
  }
  std::snprintf(out, sizeof out, "%016llx%016llx", static_cast<unsigned long long>(parts[0]),
                static_cast<unsigned long long>(parts[1]));
  return out;
}

/** \brief The file header, written and read field by field (no padding in the file). */
struct Header {
  std::uint64_t key[2] = {0, 0};
  double origin[3] = {0, 0, 0};
  double cell = 0.0, band = 0.0, maxAbs = 0.0;
  std::int32_t n[3] = {0, 0, 0};
  std::uint64_t payloadChecksum = 0;
  std::int32_t bins = 0;  // level bins (DistanceGrid::levelSlope)
  double levelLo = 0.0, levelWidth = 0.0;
};

std::uint64_t parseHex(const std::string& s) { return std::strtoull(s.c_str(), nullptr, 16); }

void makeDirs(const std::string& dir) {
  std::string partial;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || (dir[i] == '/' && i > 0)) {
      partial = dir.substr(0, i);
      ::mkdir(partial.c_str(), 0755);  // an existing directory is fine
    }
  }
}

float roundDown(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

// ------------------------------------------------------------------------------ ObstacleDistance

ObstacleDistance::ObstacleDistance(const Scene& scene) {
  bounds_.setEmpty();
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& o = scene.obstacles[i];
    const std::shared_ptr<const Mesh> mesh = validateObstacle(o, i);
    Item item;
    item.type = o.type;
    item.toLocal = o.pose.inverse();
    switch (o.type) {
      case Obstacle::Type::Box:
        item.half = 0.5 * o.size;
        break;
      case Obstacle::Type::Cylinder:
      case Obstacle::Type::Capsule:
        item.radius = o.radius;
        item.half = Eigen::Vector3d(o.radius, o.radius, 0.5 * o.length);
        break;
      case Obstacle::Type::Sphere:
        item.radius = o.radius;
        break;
      case Obstacle::Type::Mesh: {
        item.mesh = std::make_shared<PointMeshTree>(*mesh, o.pose);
        break;
      }
    }
    const Eigen::AlignedBox3d local = obstacleLocalBounds(o, mesh.get());
    const Eigen::Vector3d c = o.pose * local.center();
    const Eigen::Vector3d h = o.pose.linear().cwiseAbs() * (0.5 * local.sizes());
    item.lo = c - h;
    item.hi = c + h;
    bounds_.extend(item.lo);
    bounds_.extend(item.hi);
    items_.push_back(std::move(item));
    names_.push_back(obstacleDisplayName(o, i));
  }
}

double ObstacleDistance::itemDistance(const Item& it, const Eigen::Vector3d& world, double limit) const {
  if (it.mesh) {
    double d = limit;
    return it.mesh->distance(world, limit, &d) ? d : limit;
  }
  const Eigen::Vector3d p = it.toLocal * world;
  switch (it.type) {
    case Obstacle::Type::Box: {
      const Eigen::Vector3d q = p.cwiseAbs() - it.half;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case Obstacle::Type::Cylinder: {
      const double dr = std::hypot(p.x(), p.y()) - it.radius, dz = std::abs(p.z()) - it.half.z();
      return std::min(std::max(dr, dz), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    }
    case Obstacle::Type::Capsule: {
      const double z = std::clamp(p.z(), -it.half.z(), it.half.z());
      return std::sqrt(p.x() * p.x() + p.y() * p.y() + (p.z() - z) * (p.z() - z)) - it.radius;
    }
    case Obstacle::Type::Sphere:
      return p.norm() - it.radius;
    case Obstacle::Type::Mesh:
      break;
  }
  return limit;
}

double ObstacleDistance::distance(const Eigen::Vector3d& p, double limit, int* which) const {
  double best = limit;
  int index = -1;
  for (std::size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    // The obstacle lies in its box: the distance to the box bounds its distance from below
    // (a point inside the box may be inside the obstacle: 0 then bounds nothing).
    const double box = (it.lo - p).cwiseMax(p - it.hi).cwiseMax(0.0).norm();
    if (box > 0.0 && box >= best) continue;
    const double d = itemDistance(it, p, best);
    if (d < best) {
      best = d;
      index = static_cast<int>(i);
    }
  }
  if (which) *which = index;
  return best;
}

// ------------------------------------------------------------------------------ DistanceGrid

std::string DistanceGrid::defaultCacheDir() {
  if (const char* d = std::getenv("CCPLAN_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/ccplan";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/ccplan";
  return "";
}

void DistanceGrid::save(const std::string& path) const {
  Header h;
  h.key[0] = parseHex(key_.substr(0, 16));
  h.key[1] = parseHex(key_.substr(16, 16));
  for (int k = 0; k < 3; ++k) {
    h.origin[k] = origin_[k];
    h.n[k] = n_[static_cast<std::size_t>(k)];
  }
  h.cell = cell_;
  h.band = band_;
  h.maxAbs = maxAbs_;
  h.payloadChecksum = checksum(values_, levelSlope_, blockMin_);
  h.bins = static_cast<std::int32_t>(levelSlope_.size());
  h.levelLo = levelLo_;
  h.levelWidth = levelWidth_;
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write the distance-field cache " + tmp);
    f.write(kMagic, 8);
    f.write(reinterpret_cast<const char*>(&kVersion), 4);
    f.write(reinterpret_cast<const char*>(h.key), 16);
    f.write(reinterpret_cast<const char*>(h.origin), 24);
    f.write(reinterpret_cast<const char*>(&h.cell), 8);
    f.write(reinterpret_cast<const char*>(&h.band), 8);
    f.write(reinterpret_cast<const char*>(&h.maxAbs), 8);
    f.write(reinterpret_cast<const char*>(h.n), 12);
    f.write(reinterpret_cast<const char*>(&h.payloadChecksum), 8);
    f.write(reinterpret_cast<const char*>(&h.bins), 4);
    f.write(reinterpret_cast<const char*>(&h.levelLo), 8);
    f.write(reinterpret_cast<const char*>(&h.levelWidth), 8);
    f.write(reinterpret_cast<const char*>(values_.data()), static_cast<std::streamsize>(bytes()));
    f.write(reinterpret_cast<const char*>(levelSlope_.data()),
            static_cast<std::streamsize>(levelSlope_.size() * sizeof(double)));
    f.write(reinterpret_cast<const char*>(blockMin_.data()), static_cast<std::streamsize>(blockMin_.size() * sizeof(float)));
    if (!f) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write the distance-field cache " + tmp);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename the distance-field cache to " + path);
  }
}

std::shared_ptr<DistanceGrid> DistanceGrid::load(const std::string& path, const std::string& key, std::string* why) {
  auto fail = [&](const std::string& w) -> std::shared_ptr<DistanceGrid> {
    if (why) *why = path + ": " + w;
    return nullptr;
  };
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail("no cache file");
  char magic[8];
  std::uint32_t version = 0;
  Header h;
  f.read(magic, 8);
  f.read(reinterpret_cast<char*>(&version), 4);
  f.read(reinterpret_cast<char*>(h.key), 16);
  f.read(reinterpret_cast<char*>(h.origin), 24);
  f.read(reinterpret_cast<char*>(&h.cell), 8);
  f.read(reinterpret_cast<char*>(&h.band), 8);
  f.read(reinterpret_cast<char*>(&h.maxAbs), 8);
  f.read(reinterpret_cast<char*>(h.n), 12);
  f.read(reinterpret_cast<char*>(&h.payloadChecksum), 8);
  f.read(reinterpret_cast<char*>(&h.bins), 4);
  f.read(reinterpret_cast<char*>(&h.levelLo), 8);
  f.read(reinterpret_cast<char*>(&h.levelWidth), 8);
  if (!f) return fail("truncated header");
  if (std::memcmp(magic, kMagic, 8) != 0) return fail("not a ccplan distance-field file");
  if (version != kVersion) return fail("format version " + std::to_string(version));
  if (h.key[0] != parseHex(key.substr(0, 16)) || h.key[1] != parseHex(key.substr(16, 16)))
    return fail("key mismatch (stale)");
  for (int k = 0; k < 3; ++k)
    if (h.n[k] < 2 || h.n[k] > 4096 || (h.n[k] - 1) % kBlock != 0) return fail("bad grid size");
  if (h.bins < 1 || h.bins > (1 << 24)) return fail("bad level bin count");
  const std::size_t count = static_cast<std::size_t>(h.n[0]) * static_cast<std::size_t>(h.n[1]) *
                            static_cast<std::size_t>(h.n[2]);
  const std::array<int, 3> blocks = blockCounts({h.n[0], h.n[1], h.n[2]});
  const std::size_t blockCount =
      static_cast<std::size_t>(blocks[0]) * static_cast<std::size_t>(blocks[1]) * static_cast<std::size_t>(blocks[2]);
  const std::size_t payload =
      count * sizeof(float) + static_cast<std::size_t>(h.bins) * sizeof(double) + blockCount * sizeof(float);
  // The payload's size is checked before it is allocated (a damaged size field must not ask
  // for gigabytes).
  const std::streamoff headerEnd = f.tellg();
  f.seekg(0, std::ios::end);
  const std::streamoff fileSize = f.tellg();
  if (fileSize - headerEnd < static_cast<std::streamoff>(payload)) return fail("truncated payload");
  if (fileSize - headerEnd > static_cast<std::streamoff>(payload)) return fail("trailing bytes");
  f.seekg(headerEnd);
  auto g = std::make_shared<DistanceGrid>();
  g->values_.resize(count);
  g->levelSlope_.resize(static_cast<std::size_t>(h.bins));
  g->blockMin_.resize(blockCount);
  f.read(reinterpret_cast<char*>(g->values_.data()), static_cast<std::streamsize>(count * sizeof(float)));
  f.read(reinterpret_cast<char*>(g->levelSlope_.data()),
         static_cast<std::streamsize>(g->levelSlope_.size() * sizeof(double)));
  f.read(reinterpret_cast<char*>(g->blockMin_.data()), static_cast<std::streamsize>(blockCount * sizeof(float)));
  if (!f) return fail("truncated payload");
  if (f.peek() != std::char_traits<char>::eof()) return fail("trailing bytes");
  if (checksum(g->values_, g->levelSlope_, g->blockMin_) != h.payloadChecksum) return fail("checksum mismatch (damaged)");
  g->blocks_ = blocks;
  g->levelLo_ = h.levelLo;
  g->levelWidth_ = h.levelWidth;
  for (int k = 0; k < 3; ++k) {
    g->origin_[k] = h.origin[k];
    g->n_[static_cast<std::size_t>(k)] = h.n[k];
  }
  g->cell_ = h.cell;
  g->band_ = h.band;
  g->maxAbs_ = h.maxAbs;
  g->key_ = key;
  if (!(std::isfinite(g->cell_) && g->cell_ > 0.0 && std::isfinite(g->maxAbs_)) || !g->origin_.allFinite() ||
      !(std::isfinite(g->levelLo_) && g->levelWidth_ > 0.0 && std::isfinite(g->levelWidth_)))
    return fail("bad header numbers");
  return g;
}

void DistanceGrid::computeLevelSlopes(int threads) {
  const auto [mn, mx] = std::minmax_element(values_.begin(), values_.end());
  levelWidth_ = 0.25 * cell_;
  levelLo_ = std::floor(static_cast<double>(*mn) / levelWidth_) * levelWidth_ - levelWidth_;
  const double inv = 1.0 / levelWidth_;
  const auto bins = static_cast<std::size_t>((static_cast<double>(*mx) - levelLo_) * inv) + 3;
  const std::ptrdiff_t nx = n_[0], nxy = nx * n_[1];
  const float* v = values_.data();
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::vector<double>> partial(static_cast<std::size_t>(threads), std::vector<double>(bins, 0.0));
  blocks_ = blockCounts(n_);
  blockMin_.assign(static_cast<std::size_t>(blocks_[0]) * static_cast<std::size_t>(blocks_[1]) *
                       static_cast<std::size_t>(blocks_[2]),
                   std::numeric_limits<float>::infinity());
  std::atomic<int> next{0};
  // Threads take whole z-slabs of blocks, so no two write the same block minimum.
  auto work = [&](std::vector<double>& s2) {
    for (int kb = next++; kb < blocks_[2]; kb = next++)
      for (int k = kb * kBlock; k < std::min(n_[2] - 1, (kb + 1) * kBlock); ++k)
      for (int j = 0; j + 1 < n_[1]; ++j) {
        float* bmin = blockMin_.data() + (static_cast<std::size_t>(kb) * static_cast<std::size_t>(blocks_[1]) +
                                          static_cast<std::size_t>(j / kBlock)) * static_cast<std::size_t>(blocks_[0]);
        const float* a = v + k * nxy + j * nx;
        const float *b = a + nx, *c = a + nxy, *d = c + nx;
        for (std::ptrdiff_t i = 0; i + 1 < nx; ++i) {
          const double c000 = a[i], c100 = a[i + 1], c010 = b[i], c110 = b[i + 1];
          const double c001 = c[i], c101 = c[i + 1], c011 = d[i], c111 = d[i + 1];
          const double lo = std::min({c000, c100, c010, c110, c001, c101, c011, c111});
          const double hi = std::max({c000, c100, c010, c110, c001, c101, c011, c111});
          float& m = bmin[i / kBlock];
          m = std::min(m, static_cast<float>(lo));  // lo is one of the float samples
          if (lo == hi) continue;  // a constant cell: I is constant there
          const double ax = std::max({std::abs(c100 - c000), std::abs(c110 - c010), std::abs(c101 - c001),
                                      std::abs(c111 - c011)});
          const double ay = std::max({std::abs(c010 - c000), std::abs(c110 - c100), std::abs(c011 - c001),
                                      std::abs(c111 - c101)});
          const double az = std::max({std::abs(c001 - c000), std::abs(c101 - c100), std::abs(c011 - c010),
                                      std::abs(c111 - c110)});
          const double g2 = ax * ax + ay * ay + az * az;
          // One bin of margin on each side: a reader's bin of the same level may round apart.
          const auto b0 = static_cast<std::size_t>((lo - levelLo_) * inv) - 1;
          const auto b1 = std::min(bins - 1, static_cast<std::size_t>((hi - levelLo_) * inv) + 1);
          for (std::size_t bin = b0; bin <= b1; ++bin) s2[bin] = std::max(s2[bin], g2);
        }
      }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, std::ref(partial[static_cast<std::size_t>(t)]));
  work(partial[0]);
  for (std::thread& t : pool) t.join();
  levelSlope_.assign(bins, 0.0);
  for (const std::vector<double>& p : partial)
    for (std::size_t b = 0; b < bins; ++b) levelSlope_[b] = std::max(levelSlope_[b], p[b]);
  for (double& s : levelSlope_) s = std::sqrt(s) / cell_;
}

std::shared_ptr<const DistanceGrid> DistanceGrid::obtain(const Scene& scene, const ObstacleDistance& obstacles,
                                                         const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                                         const SdfOptions& options, GridInfo* info) {
  const auto start = std::chrono::steady_clock::now();
  const double h = options.cell;
  if (!(h >= 0.25 && h <= 100.0)) throw std::invalid_argument("sdf cell must be in [0.25, 100] mm (got " + std::to_string(h) + ")");
  if (!(options.band >= 4.0 * h && options.band <= 10000.0))
    throw std::invalid_argument("sdf band must be in [4 cell, 10000] mm (got " + std::to_string(options.band) + ")");
  if (options.threads < 0 || options.threads > 256)
    throw std::invalid_argument("sdf threads must be in [0, 256] (got " + std::to_string(options.threads) + ")");
  if (!lo.allFinite() || !hi.allFinite() || !(hi.array() > lo.array()).all())
    throw std::invalid_argument("sdf grid box is empty or not finite");
  Eigen::Vector3d origin;
  std::array<int, 3> n{};
  for (int k = 0; k < 3; ++k) {
    origin[k] = std::floor(lo[k] / h) * h;
    // Whole blocks: kBlock divides the cells per axis, so the block table tiles the grid exactly
    // (SdfChecker's look-up needs no bounds test).
    const double cells = std::ceil(std::ceil((hi[k] - origin[k]) / h) / kBlock) * kBlock;
    if (cells + 1 > 4096) throw std::invalid_argument("sdf grid too large: more than 4096 nodes along an axis");
    n[static_cast<std::size_t>(k)] = static_cast<int>(cells) + 1;
  }
  const std::size_t count = static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  if (count > (std::size_t{1} << 31)) throw std::invalid_argument("sdf grid too large (more than 2^31 nodes)");
  const std::string key = gridKey(scene, origin, n, h, options.band);
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  // In-process cache: checkers of the same scene share one grid while any of them lives.
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const DistanceGrid>> live;
  std::lock_guard<std::mutex> lock(mutex);  // one build at a time; the build itself is parallel
  if (auto it = live.find(key); it != live.end())
    if (auto g = it->second.lock()) {
      if (info) *info = GridInfo{"memory", seconds(), "", ""};
      return g;
    }

  GridInfo gi;
  std::string file;
  if (options.diskCache) {
    const std::string dir = options.cacheDir.empty() ? defaultCacheDir() : options.cacheDir;
    if (!dir.empty()) file = dir + "/sdf-" + key + ".grid";
  }
  gi.file = file;
  if (!file.empty()) {
    std::string why;
    auto g = load(file, key, &why);
    if (g && (g->n_ != n || g->origin_ != origin || g->cell_ != h || g->band_ != options.band)) {
      why = file + ": header geometry differs from the key's";
      g.reset();
    }
    if (g) {
      live[key] = g;
      if (info) *info = GridInfo{"disk", seconds(), file, ""};
      return g;
    }
    gi.cacheNote = why;
  }

  auto g = std::make_shared<DistanceGrid>();
  g->origin_ = origin;
  g->cell_ = h;
  g->band_ = options.band;
  g->n_ = n;
  g->key_ = key;
  g->values_.assign(count, 0.0f);
  const int threads = options.threads > 0 ? options.threads
                                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Slabs of constant z handed out one at a time: the obstacles are uneven, so a fixed split
  // would leave a core idle.
  std::atomic<int> next{0};
  std::vector<double> slabMax(static_cast<std::size_t>(n[2]), 0.0);
  const double band = options.band;
  auto work = [&] {
    for (int k = next++; k < n[2]; k = next++) {
      double m = 0.0;
      for (int j = 0; j < n[1]; ++j) {
        float* row = g->values_.data() + (static_cast<std::size_t>(k) * static_cast<std::size_t>(n[1]) +
                                          static_cast<std::size_t>(j)) * static_cast<std::size_t>(n[0]);
        for (int i = 0; i < n[0]; ++i) {
          const Eigen::Vector3d p = origin + h * Eigen::Vector3d(i, j, k);
          const double d = obstacles.distance(p, band);
          row[i] = roundDown(d);
          m = std::max(m, std::abs(static_cast<double>(row[i])));
        }
      }
      slabMax[static_cast<std::size_t>(k)] = m;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  g->maxAbs_ = *std::max_element(slabMax.begin(), slabMax.end());
  g->computeLevelSlopes(threads);
  if (!file.empty()) {
    try {
      makeDirs(file.substr(0, file.rfind('/')));
      g->save(file);
    } catch (const std::exception& e) {
      gi.cacheNote += (gi.cacheNote.empty() ? "" : "; ") + std::string(e.what());
    }
  }
  for (auto it = live.begin(); it != live.end();) it = it->second.expired() ? live.erase(it) : std::next(it);
  live[key] = g;
  gi.source = "built";
  gi.seconds = seconds();
  if (info) *info = gi;
  return g;
}

}  // namespace ccplan
