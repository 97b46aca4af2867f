#include "peduncle/core/base/Random.h"

#include <cmath>

namespace peduncle::core {

namespace {
uint64_t splitmix(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
uint64_t rotl(uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}
}  // namespace

Random::Random(uint64_t seed) {
  for (auto& s : m_s)
    s = splitmix(seed);
}

uint64_t Random::next() {
  const uint64_t result = rotl(m_s[1] * 5, 7) * 9;
  const uint64_t t = m_s[1] << 17;
  m_s[2] ^= m_s[0];
  m_s[3] ^= m_s[1];
  m_s[1] ^= m_s[2];
  m_s[0] ^= m_s[3];
  m_s[2] ^= t;
  m_s[3] = rotl(m_s[3], 45);
  return result;
}

double Random::uniform() {
  return double(next() >> 11) * (1.0 / 9007199254740992.0);
}

double Random::normal(double mean, double sigma) {
  if (m_haveSpare) {
    m_haveSpare = false;
    return mean + sigma * m_spare;
  }
  double u = 0;
  while (u <= 1e-300)
    u = uniform();
  const double v = uniform();
  const double r = std::sqrt(-2.0 * std::log(u));
  m_spare = r * std::sin(6.283185307179586 * v);
  m_haveSpare = true;
  return mean + sigma * r * std::cos(6.283185307179586 * v);
}

int Random::integer(int lo, int hi) {
  return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
}

}  // namespace peduncle::core
