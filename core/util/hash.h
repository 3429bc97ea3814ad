#pragma once
/// Seeded hashing and a small counter-based RNG, so per-item randomness is hash(seed, frame, id)
/// and results never depend on thread count or call order.
#include <cstdint>
#include <initializer_list>

namespace plume {

/// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Hash of several integers, order-sensitive.
constexpr std::uint64_t hashValues(std::initializer_list<std::uint64_t> values) {
  std::uint64_t h = 0x84222325CBF29CE4ull;
  for (std::uint64_t v : values) h = mix64(h ^ mix64(v));
  return h;
}

/// Deterministic stream of random numbers for one item.
class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed) : state_(seed) {}
  constexpr std::uint64_t nextU64() { return mix64(state_ += 0x9E3779B97F4A7C15ull); }
  /// Uniform in [0, 1).
  constexpr double uniform() { return double(nextU64() >> 11) * (1.0 / 9007199254740992.0); }
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

/// FNV-1a over bytes, for content hashes of files and settings (stable across platforms).
std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t seed = 0xCBF29CE484222325ull);

}  // namespace plume
