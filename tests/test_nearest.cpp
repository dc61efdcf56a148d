// SPDX-License-Identifier: GPL-3.0-or-later
//
// The exact nearest-point index behind clearance queries, against brute
// force: points on curves in the plane and on the unit sphere, queries
// inside, on and far outside the points' bounding box.
#include "nearest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using catageo::detail::NearestPoints;

namespace {

template <int D>
double bruteForce(const std::vector<std::array<double, D>>& pts, const std::array<double, D>& q, int& at) {
  double best = INFINITY;
  for (size_t i = 0; i < pts.size(); ++i) {
    double s = 0.0;
    for (int k = 0; k < D; ++k) s += (pts[i][k] - q[k]) * (pts[i][k] - q[k]);
    if (s < best) {
      best = s;
      at = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace

TEST(NearestPoints, PlaneCurvesMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // A wobbly outline and a small hole: boundary samples of a free space.
  std::vector<std::array<double, 2>> pts;
  for (int i = 0; i < 3000; ++i) {
    const double t = 2.0 * M_PI * i / 3000.0, r = 200.0 + 40.0 * std::sin(5.0 * t);
    pts.push_back({400.0 + r * std::cos(t), 300.0 + r * std::sin(t)});
  }
  for (int i = 0; i < 200; ++i) {
    const double t = 2.0 * M_PI * i / 200.0;
    pts.push_back({450.0 + 15.0 * std::cos(t), 280.0 + 15.0 * std::sin(t)});
  }
  const NearestPoints<2> index(pts);
  for (int n = 0; n < 2000; ++n) {
    const double scale = n < 1500 ? 300.0 : 3000.0;  // a quarter far outside
    const std::array<double, 2> q = {400.0 + scale * u(rng), 300.0 + scale * u(rng)};
    int expect = -1, got = -1;
    const double want = bruteForce<2>(pts, q, expect);
    EXPECT_DOUBLE_EQ(index.nearestSquared(q, &got), want);
    EXPECT_DOUBLE_EQ(index.nearestSquared(pts[static_cast<size_t>(got)]), 0.0);
  }
}

TEST(NearestPoints, SphereCurvesMatchBruteForce) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  // Unit rays around a cone (the outline of a free space seen on the sphere).
  std::vector<std::array<double, 3>> pts;
  for (int i = 0; i < 4000; ++i) {
    const double t = 2.0 * M_PI * i / 4000.0, polar = 2.0 + 0.3 * std::cos(3.0 * t);
    pts.push_back({std::sin(polar) * std::cos(t), std::sin(polar) * std::sin(t), std::cos(polar)});
  }
  const NearestPoints<3> index(pts);
  for (int n = 0; n < 2000; ++n) {
    std::array<double, 3> q = {g(rng), g(rng), g(rng)};
    const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    for (double& c : q) c /= len;
    int expect = -1;
    EXPECT_DOUBLE_EQ(index.nearestSquared(q), bruteForce<3>(pts, q, expect));
  }
}

TEST(NearestPoints, EmptyAndSinglePoint) {
  EXPECT_TRUE(std::isinf(NearestPoints<2>().nearestSquared({0.0, 0.0})));
  const NearestPoints<2> one(std::vector<std::array<double, 2>>{{3.0, 4.0}});
  EXPECT_DOUBLE_EQ(one.nearestSquared({0.0, 0.0}), 25.0);
  EXPECT_DOUBLE_EQ(one.nearestSquared({1e6, -1e6}), (1e6 - 3.0) * (1e6 - 3.0) + (1e6 + 4.0) * (1e6 + 4.0));
}

// Queries along paths (small steps, now and then a jump, some far outside
// the box): the batch gives exactly what one query at a time gives, and
// what brute force gives.
template <int D>
void expectAlongMatchesOneByOne(const std::vector<std::array<double, D>>& pts, std::array<double, D> q, double step,
                                double jump, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_int_distribution<int> every(0, 99);
  std::vector<std::array<double, D>> path;
  for (int n = 0; n < 3000; ++n) {
    const double s = every(rng) == 0 ? jump : step;
    for (int k = 0; k < D; ++k) q[k] += s * g(rng);
    path.push_back(q);
  }
  const NearestPoints<D> index(pts);
  std::vector<double> along;
  index.nearestSquaredAlong(path, along);
  ASSERT_EQ(along.size(), path.size());
  for (size_t i = 0; i < path.size(); ++i) {
    int at = -1;
    ASSERT_EQ(along[i], index.nearestSquared(path[i])) << "query " << i;
    ASSERT_EQ(along[i], bruteForce<D>(pts, path[i], at)) << "query " << i;
  }
}

TEST(NearestPoints, QueriesAlongAPathMatchOneByOne) {
  std::vector<std::array<double, 2>> plane;
  for (int i = 0; i < 3000; ++i) {
    const double t = 2.0 * M_PI * i / 3000.0, r = 200.0 + 40.0 * std::sin(5.0 * t);
    plane.push_back({400.0 + r * std::cos(t), 300.0 + r * std::sin(t)});
  }
  expectAlongMatchesOneByOne<2>(plane, {400.0, 300.0}, 0.25, 150.0, 3);
  expectAlongMatchesOneByOne<2>(plane, {400.0, 300.0}, 2.0, 600.0, 4);  // wanders far outside
  std::vector<std::array<double, 3>> rays;
  for (int i = 0; i < 4000; ++i) {
    const double t = 2.0 * M_PI * i / 4000.0, polar = 2.0 + 0.3 * std::cos(3.0 * t);
    rays.push_back({std::sin(polar) * std::cos(t), std::sin(polar) * std::sin(t), std::cos(polar)});
  }
  expectAlongMatchesOneByOne<3>(rays, {0.0, 0.0, -1.0}, 0.002, 0.3, 5);
  std::vector<double> none;
  NearestPoints<2>().nearestSquaredAlong({{1.0, 2.0}, {3.0, 4.0}}, none);
  ASSERT_EQ(none.size(), 2u);
  EXPECT_TRUE(std::isinf(none[0]) && std::isinf(none[1]));
}
