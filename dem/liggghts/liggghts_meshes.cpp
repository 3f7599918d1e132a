#include "dem/liggghts/liggghts_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace burden::dem::liggghts {

namespace {

/// Two unit vectors completing `n` to a right-handed frame.
std::pair<Vec3, Vec3> tangents(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = n.cross(helper).normalized();
  return {e1, n.cross(e1)};
}

Vec3 corner(const Box& b, int k) {
  return Vec3(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(),
              k & 4 ? b.hi.z() : b.lo.z());
}

}  // namespace

TriangleMesh plane_in_box(const PlaneWall& w, const Box& box) {
  const Vec3 n = w.normal.normalized();
  // Cut points of the plane with the box's 12 edges (corner pairs differing in one bit).
  std::vector<Vec3> cuts;
  for (int a = 0; a < 8; ++a)
    for (int bit : {1, 2, 4}) {
      if (a & bit) continue;
      const Vec3 p = corner(box, a), q = corner(box, a | bit);
      const double dp = (p - w.point).dot(n), dq = (q - w.point).dot(n);
      if ((dp < 0) == (dq < 0) && dp != 0 && dq != 0) continue;
      const double s = dp == dq ? 0.0 : dp / (dp - dq);
      const Vec3 x = p + s * (q - p);
      const bool known = std::any_of(cuts.begin(), cuts.end(),
                                     [&](const Vec3& c) { return (c - x).norm() < 1e-12; });
      if (!known) cuts.push_back(x);
    }
  TriangleMesh m;
  if (cuts.size() < 3) return m;
  // Order the convex polygon by angle about its mean, counter-clockwise seen along -n.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& c : cuts) mean += c;
  mean /= static_cast<double>(cuts.size());
  const auto [e1, e2] = tangents(n);
  std::sort(cuts.begin(), cuts.end(), [&, e1 = e1, e2 = e2](const Vec3& a, const Vec3& b) {
    return std::atan2((a - mean).dot(e2), (a - mean).dot(e1)) <
           std::atan2((b - mean).dot(e2), (b - mean).dot(e1));
  });
  m.vertices = cuts;
  for (int k = 1; k + 1 < static_cast<int>(cuts.size()); ++k) m.triangles.push_back({0, k, k + 1});
  m.finalize();
  return m;
}

std::pair<double, double> box_extent_along(const Box& box, const Vec3& origin, const Vec3& axis) {
  double lo = 1e300, hi = -1e300;
  for (int k = 0; k < 8; ++k) {
    const double s = (corner(box, k) - origin).dot(axis);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return {lo, hi};
}

int segments_around(double radius_m, double min_particle_radius_m) {
  const double n = kPi * std::sqrt(radius_m / (2.0 * 0.1 * min_particle_radius_m));
  return std::clamp(static_cast<int>(std::ceil(n)), 24, 720);
}

TriangleMesh revolution_band(const Vec3& origin, const Vec3& axis, double s0, double s1, double r0,
                             double r1, int n_around) {
  const Vec3 a = axis.normalized();
  const auto [e1, e2] = tangents(a);
  const double arc = 2.0 * kPi * std::max(r0, r1) / n_around;
  const int m_along = std::clamp(static_cast<int>(std::ceil((s1 - s0) / arc)), 1, 500);
  TriangleMesh m;
  for (int j = 0; j <= m_along; ++j) {
    const double f = static_cast<double>(j) / m_along;
    const double s = s0 + f * (s1 - s0), r = r0 + f * (r1 - r0);
    for (int i = 0; i < n_around; ++i) {
      const double phi = 2.0 * kPi * i / n_around;
      m.vertices.push_back(origin + s * a + r * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
  }
  for (int j = 0; j < m_along; ++j)
    for (int i = 0; i < n_around; ++i) {
      const int i1 = (i + 1) % n_around;
      const int v00 = j * n_around + i, v01 = j * n_around + i1;
      const int v10 = v00 + n_around, v11 = v01 + n_around;
      m.triangles.push_back({v00, v11, v01});  // normals towards the axis
      m.triangles.push_back({v00, v10, v11});
    }
  m.finalize();
  return m;
}

}  // namespace burden::dem::liggghts
