#include "control/rng.h"

namespace ramone::control {
namespace {

std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& word : state_.s) word = SplitMix64(&x);
}

std::uint64_t Rng::Next() {
  auto& s = state_.s;
  const std::uint64_t result = Rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = Rotl(s[3], 45);
  return result;
}

double Rng::Uniform() { return UnitUniform(Next()); }

double Rng::Normal() {
  if (state_.has_spare) {
    state_.has_spare = false;
    return state_.spare;
  }
  const auto [first, second] = PolarNormalPair([this] { return Uniform(); });
  state_.spare = second;
  state_.has_spare = true;
  return first;
}

double SplitMixStream::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const auto [first, second] = PolarNormalPair([this] { return Uniform(); });
  spare_ = first;
  has_spare_ = true;
  return second;
}

}  // namespace ramone::control
