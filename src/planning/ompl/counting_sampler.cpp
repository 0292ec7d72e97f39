// CountingSampler and its generator. Built with floating-point contraction off (CMakeLists.txt):
// the draws must round as OMPL's own sampler's do, which multiplies and adds separately.
#include <algorithm>

#include "ccplan/planning/ompl/adapters.hpp"

namespace ob = ompl::base;

namespace ccplan {

namespace detail {

void Mt19937::seed(std::uint32_t seed) {
  next_ = 0;
  // The same seed within the first generation: the words regenerated so far are the ones the
  // sequence starts with, and the rest are still the seeding's, so rewinding is enough.
  if (seed == seed_ && firstGeneration_) return;
  x_[0] = seed;
  for (std::uint32_t i = 1; i < kN; ++i) x_[i] = 1812433253u * (x_[i - 1] ^ (x_[i - 1] >> 30)) + i;
  ready_ = 0;  // the seeded words are the generation before the first one returned
  seed_ = seed;
  firstGeneration_ = true;
}

void Mt19937::regenerate() {
  // std::mt19937's regeneration, word by word in its order: word k reads words k + 1 and
  // k + 397 (mod 624) of the previous generation, or of the new one where already replaced.
  constexpr std::uint32_t upper = 0x80000000u, lower = 0x7fffffffu, a = 0x9908b0dfu;
  const std::size_t end = std::min(kN, ready_ + kBlock);
  for (std::size_t k = ready_; k < end; ++k) {
    const std::uint32_t y = (x_[k] & upper) | (x_[(k + 1) % kN] & lower);
    x_[k] = x_[(k + kM) % kN] ^ (y >> 1) ^ ((y & 1u) ? a : 0u);
  }
  ready_ = end;
}

}  // namespace detail

void CountingSampler::beforeDraw() {
  if (counters_) ++counters_->samples;
  if (seedPending_) {
    generator_.seed(pendingSeed_);
    uniform_.reset();
    normal_.reset();
    seedPending_ = false;
  }
}

// OMPL's RNG::uniformReal and RNG::gaussian, term for term.
double CountingSampler::uniformReal(double low, double high) { return (high - low) * uniform_(generator_) + low; }

void CountingSampler::sampleUniform(ob::State* state) {
  beforeDraw();
  const unsigned dim = space_->getDimension();
  const ob::RealVectorBounds& bounds = static_cast<const ob::RealVectorStateSpace*>(space_)->getBounds();
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (unsigned i = 0; i < dim; ++i) v[i] = uniformReal(bounds.low[i], bounds.high[i]);
}

void CountingSampler::sampleUniformNear(ob::State* state, const ob::State* near, double distance) {
  beforeDraw();
  const unsigned dim = space_->getDimension();
  const ob::RealVectorBounds& bounds = static_cast<const ob::RealVectorStateSpace*>(space_)->getBounds();
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  const double* n = near->as<ob::RealVectorStateSpace::StateType>()->values;
  for (unsigned i = 0; i < dim; ++i)
    v[i] = uniformReal(std::max(bounds.low[i], n[i] - distance), std::min(bounds.high[i], n[i] + distance));
}

void CountingSampler::sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) {
  beforeDraw();
  const unsigned dim = space_->getDimension();
  const ob::RealVectorBounds& bounds = static_cast<const ob::RealVectorStateSpace*>(space_)->getBounds();
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  const double* m = mean->as<ob::RealVectorStateSpace::StateType>()->values;
  for (unsigned i = 0; i < dim; ++i) {
    double x = normal_(generator_) * stdDev + m[i];
    if (x < bounds.low[i])
      x = bounds.low[i];
    else if (x > bounds.high[i])
      x = bounds.high[i];
    v[i] = x;
  }
}

}  // namespace ccplan
