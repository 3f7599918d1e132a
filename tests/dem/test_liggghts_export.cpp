// The LIGGGHTS export (dem/liggghts): meshes for analytic walls lie where the walls are, and the
// exported chute stands where burden's chute stands at t = 0.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/charging/charging_settings.hpp"
#include "dem/io/case_file.hpp"
#include "dem/liggghts/liggghts_deck.hpp"
#include "dem/liggghts/liggghts_meshes.hpp"

using namespace burden::dem;
using namespace burden::dem::liggghts;

namespace {

double area(const TriangleMesh& m) {
  double a = 0.0;
  for (const auto& t : m.triangles)
    a += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  return a;
}

}  // namespace

TEST(LiggghtsMeshes, TiltedPlaneIsItsPolygonInsideTheBox) {
  const Box box{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  const PlaneWall w{Vec3(0.5, 0.5, 0.5), Vec3(1, 0, 1).normalized()};  // x + z = 1
  const TriangleMesh m = plane_in_box(w, box);
  ASSERT_EQ(m.triangles.size(), 2u);  // a rectangle
  EXPECT_NEAR(area(m), std::sqrt(2.0), 1e-12);
  for (const Vec3& v : m.vertices) {
    EXPECT_NEAR((v - w.point).dot(w.normal), 0.0, 1e-12);
    EXPECT_TRUE((v.array() >= -1e-12).all() && (v.array() <= 1 + 1e-12).all());
  }
  for (const Vec3& n : m.normals) EXPECT_NEAR(std::abs(n.dot(w.normal)), 1.0, 1e-12);
  EXPECT_TRUE(plane_in_box({Vec3(0, 0, 2), Vec3(0.1, 0, 1).normalized()}, box).triangles.empty());
}

TEST(LiggghtsMeshes, RevolutionBandHasTheRadiusAndExtentAsked) {
  const Vec3 base(0.1, -0.2, 0.3), axis = Vec3(0, 1, 1).normalized();
  const TriangleMesh m = revolution_band(base, axis, 0.5, 1.5, 0.2, 0.4, 48);
  for (const Vec3& v : m.vertices) {
    const double s = (v - base).dot(axis);
    const double r = ((v - base) - s * axis).norm();
    EXPECT_GE(s, 0.5 - 1e-12);
    EXPECT_LE(s, 1.5 + 1e-12);
    EXPECT_NEAR(r, 0.2 + 0.2 * (s - 0.5), 1e-12);
  }
  // Normals point towards the axis.
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 c = (m.vertices[m.triangles[t][0]] + m.vertices[m.triangles[t][1]] +
                    m.vertices[m.triangles[t][2]]) / 3.0;
    const Vec3 radial = (c - base) - (c - base).dot(axis) * axis;
    EXPECT_LT(m.normals[t].dot(radial), 0.0);
  }
}

TEST(LiggghtsDeck, ChuteStandsWhereBurdensChuteIsAtTimeZero) {
  const CaseFile cf = read_case(std::string(BURDEN_SOURCE_DIR) + "/cases/demo");
  const ChargingSettings cs = ChargingSettings::from_toml(cf);
  const std::vector<WallSpec> walls;
  ExportInput in;
  in.cf = &cf;
  in.walls = &walls;
  in.charging = &cs;
  in.time_step_s = 4e-5;
  in.skin_m = 0.008;
  in.end_time_s = 1.0;
  const Deck deck = build_deck(in);
  ASSERT_GE(deck.meshes.size(), 3u);
  const TriangleMesh body = cs.furnace.chute_mesh();
  const TriangleMesh& exported = deck.meshes[0].mesh;
  ASSERT_EQ(exported.vertices.size(), body.vertices.size());
  const ChuteKinematics k = cs.kinematics();
  for (std::size_t i = 0; i < body.vertices.size(); ++i)
    EXPECT_NEAR((exported.vertices[i] - k.world_point(body.vertices[i], 0.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(deck.steps, 25000);  // 1 s / 4e-5 s
  EXPECT_NE(deck.input.find("period 4.4776"), std::string::npos);
}
