#include "ccplan/collision/checker.hpp"

#include <algorithm>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ccplan {

namespace {
/** Calls columns(begin, end) on contiguous chunks of [0, n), one per thread; with one thread
 *  (or a batch below kMinParallelBatch) on the calling thread, without allocating. */
template <typename Columns>
void splitColumns(Eigen::Index n, int threads, Columns columns) {
  int t = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (n < Checker::kMinParallelBatch) t = 1;
  t = static_cast<int>(std::min<Eigen::Index>(t, std::max<Eigen::Index>(n, 1)));
  const Eigen::Index chunk = (n + t - 1) / t;
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k)
    pool.emplace_back([&, k] { columns(std::min(n, k * chunk), std::min(n, (k + 1) * chunk)); });
  columns(0, std::min(n, chunk));
  for (std::thread& th : pool) th.join();
}
}  // namespace

void Checker::clearanceBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs, Eigen::Ref<Eigen::VectorXd> out,
                             int threads) const {
  if (out.size() != qs.cols()) throw std::invalid_argument("clearanceBatch: out must have one entry per column");
  splitColumns(qs.cols(), threads, [&](Eigen::Index b, Eigen::Index e) {
    if (b < e) clearanceColumns(qs, b, e, out.data() + b);
  });
}

void Checker::isValidBatch(const Eigen::Ref<const Eigen::MatrixXd>& qs,
                           Eigen::Ref<Eigen::Matrix<bool, Eigen::Dynamic, 1>> out, int threads) const {
  if (out.size() != qs.cols()) throw std::invalid_argument("isValidBatch: out must have one entry per column");
  splitColumns(qs.cols(), threads, [&](Eigen::Index b, Eigen::Index e) {
    if (b < e) isValidColumns(qs, b, e, out.data() + b);
  });
}

}  // namespace ccplan
