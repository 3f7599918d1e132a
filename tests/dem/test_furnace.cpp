// Furnace geometry: case-file validation, trough/pipe meshes (closed seams, orientation, area)
// and the particle-fits check.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <map>
#include <string>
#include <utility>

#include "dem/furnace/chute_kinematics.hpp"
#include "dem/furnace/furnace_geometry.hpp"
#include "dem/furnace/furnace_meshes.hpp"
#include "dem/furnace/furnace_stl.hpp"

namespace burden::dem {
namespace {

constexpr const char* kFile = "case.toml";

// 1/3-scale rig as in docs/cases.md.
std::string rig_toml() {
  return R"(
[furnace]
stock_line_height_m = 0.0
[furnace.feeder]
inner_diameter_m = 0.23
outlet_height_above_pivot_m = 0.2
length_m = 1.0
[furnace.chute]
length_m = 1.4
cross_section = "semicircular"
radius_m = 0.135
pivot_height_m = 2.0
pivot_radial_offset_m = 0.0
bottom_offset_m = 0.15
liner_material = "liner"
[furnace.throat]
radius_m = 1.6
z_min_m = -0.3
z_max_m = 1.8
)";
}

FurnaceGeometry parse(const std::string& text) {
  const toml::table root = toml::parse(text);
  const TomlContext c{kFile, ""};
  return FurnaceGeometry::from_toml(*root["furnace"].as_table(), c.child("furnace"));
}

// Replaces the first "key = old" line by "key = value" (or removes it for an empty value).
std::string with(std::string text, const std::string& key, const std::string& value) {
  const std::size_t at = text.find("\n" + key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, value.empty() ? "" : key + " = " + value);
  return text;
}

void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
  }
}

double triangle_area(const TriangleMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  return 0.5 * (m.vertices[t[1]] - m.vertices[t[0]])
                   .cross(m.vertices[t[2]] - m.vertices[t[0]])
                   .norm();
}

double area(const TriangleMesh& m) {
  double a = 0.0;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) a += triangle_area(m, f);
  return a;
}

Vec3 centroid(const TriangleMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}

Vec3 face_normal(const TriangleMesh& m, std::size_t f) {
  const auto& t = m.triangles[f];
  return (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).normalized();
}

// Counts boundary edges and checks that every other edge is shared by exactly two triangles
// traversing it in opposite directions (a consistently oriented, seam-welded surface).
int oriented_boundary_edges(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  int boundary = 0;
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " used twice in one direction";
    if (!directed.count({e.second, e.first})) ++boundary;
  }
  return boundary;
}

TEST(Furnace, ReadsTheRigGeometry) {
  const FurnaceGeometry g = parse(rig_toml());
  EXPECT_EQ(g.chute.cross_section, ChuteCrossSection::Semicircular);
  EXPECT_DOUBLE_EQ(g.chute.radius_m, 0.135);
  EXPECT_DOUBLE_EQ(g.chute.tilt_max_deg, 70.0);
  EXPECT_EQ(g.feeder.material, "liner");  // defaults to the chute liner
  EXPECT_EQ(g.source_file, kFile);
  EXPECT_TRUE(g.pivot_position().isApprox(Vec3(0.0, 0.0, 2.0)));
  const CylinderWall w = g.throat_wall();
  EXPECT_DOUBLE_EQ(w.axis_point.z(), -0.3);
  EXPECT_DOUBLE_EQ(w.z_max_m, 2.1);
  EXPECT_TRUE(w.inside);
}

TEST(Furnace, ValidationNamesFileAndKey) {
  const std::string t = rig_toml();
  expect_input_error([&] { parse(with(t, "radius_m", "-0.1")); },
                     {kFile, "furnace.chute.radius_m", "positive"});
  expect_input_error([&] { parse(with(t, "cross_section", "\"oval\"")); },
                     {kFile, "furnace.chute.cross_section", "semicircular, rectangular", "oval"});
  expect_input_error([&] { parse(with(t, "cross_section", "\"rectangular\"")); },
                     {"furnace.chute.radius_m", "rectangular"});
  expect_input_error([&] { parse(with(t, "liner_material", "")); },
                     {"furnace.chute.liner_material", "missing"});
  expect_input_error([&] { parse(with(t, "bottom_offset_m", "2.0")); },
                     {"furnace.chute.bottom_offset_m", "[0, 1.4]"});
  expect_input_error([&] { parse(with(t, "pivot_radial_offset_m", "-0.2")); },
                     {"furnace.chute.pivot_radial_offset_m"});
  expect_input_error([&] { parse(with(t, "length_m", "1.4\nlenght_m = 2")); },
                     {"furnace.feeder.lenght_m", "unknown key"});
  expect_input_error([&] { parse(with(t, "z_max_m", "-1.0")); },
                     {"furnace.throat.z_max_m", "above z_min_m"});
  expect_input_error([&] { parse(with(t, "stock_line_height_m", "2.5")); },
                     {"furnace.stock_line_height_m", "pivot"});
  expect_input_error([&] { parse(with(t, "inner_diameter_m", "4.0")); },
                     {"furnace.feeder.inner_diameter_m", "narrower than the throat"});
}

TEST(Furnace, RefusesImpossibleTiltRange) {
  std::string t = rig_toml();
  t.insert(t.find("liner_material"), "tilt_min_deg = 40.0\ntilt_max_deg = 30.0\n");
  expect_input_error([&] { parse(t); }, {"furnace.chute.tilt_max_deg", "above tilt_min_deg"});
  std::string u = rig_toml();
  u.insert(u.find("liner_material"), "tilt_max_deg = 95.0\n");
  expect_input_error([&] { parse(u); }, {"furnace.chute.tilt_max_deg", "[0, 90]"});
}

TEST(Furnace, RefusesAChuteThatHitsTheThroatOrTheFeeder) {
  // At 70° the rim of the 1.4 m chute reaches about 1.32 m from the axis.
  std::string t = rig_toml();
  t.replace(t.find("radius_m = 1.6"), 14, "radius_m = 1.2");
  expect_input_error([&] { parse(t); }, {"furnace.throat.radius_m", "chute's reach", "70"});
  // A chute whose rim rises above its pivot (radius > bottom offset) meets a feeder outlet
  // placed at the pivot level.
  std::string u = with(rig_toml(), "bottom_offset_m", "0.0");
  u = with(u, "outlet_height_above_pivot_m", "0.05");
  expect_input_error([&] { parse(u); }, {"furnace.feeder.outlet_height_above_pivot_m", "upper end"});
}

TEST(Furnace, CheckTiltRangeAndStockLine) {
  const FurnaceGeometry g = parse(rig_toml());
  const TomlContext c{kFile, "charging"};
  EXPECT_NO_THROW(g.check_tilt(51.1, c, "tilt_angle_deg"));
  expect_input_error([&] { g.check_tilt(75.0, c, "tilt_angle_deg"); },
                     {kFile, "charging.tilt_angle_deg", "[0, 70]", "75"});
  // Raising the stock line to 0.8 m puts the tip of the near-vertical chute (z ≈ 2 - 1.4 = 0.6)
  // into the burden; a flat chute stays above it.
  const FurnaceGeometry h = parse(with(rig_toml(), "stock_line_height_m", "0.8"));
  expect_input_error([&] { h.check_tilt(5.0, c, "matrix[0]"); },
                     {"charging.matrix[0]", "stock line"});
  EXPECT_NO_THROW(h.check_tilt(51.1, c, "matrix[0]"));
}

TEST(Furnace, ParticleFitsCheck) {
  const FurnaceGeometry g = parse(rig_toml());
  EXPECT_NO_THROW(g.check_particle_fits(0.020));
  expect_input_error([&] { g.check_particle_fits(0.25); },
                     {kFile, "furnace.feeder.inner_diameter_m", "widen"});
  std::string t = with(rig_toml(), "radius_m", "0.05");
  const FurnaceGeometry small = parse(t);
  expect_input_error([&] { small.check_particle_fits(0.12); },
                     {kFile, "furnace.chute.radius_m", "enlarge the chute"});
  EXPECT_NO_THROW(small.check_particle_fits(0.09));
  std::string r = with(rig_toml(), "radius_m", "");
  r = with(r, "cross_section", "\"rectangular\"\nwidth_m = 0.1\nside_wall_height_m = 0.04");
  const FurnaceGeometry rect = parse(r);
  expect_input_error([&] { rect.check_particle_fits(0.11); }, {"furnace.chute.width_m"});
  expect_input_error([&] { rect.check_particle_fits(0.09); },
                     {"furnace.chute.side_wall_height_m", "raise the walls"});
  EXPECT_NO_THROW(rect.check_particle_fits(0.07));
}

TEST(Furnace, SemicircularTroughIsWeldedOrientedAndHasTheArcArea) {
  const double R = 0.135, L = 1.4, e = 0.15;
  for (int n : {7, 64}) {
    const int m = 10;
    TriangleMesh mesh = semicircular_trough_mesh(R, L, e, n, m);
    EXPECT_EQ(mesh.triangles.size(), static_cast<std::size_t>(2 * n * m));
    // Boundary: the two open ends (n edges each) and the two rims (m edges each).
    EXPECT_EQ(oriented_boundary_edges(mesh), 2 * n + 2 * m);
    // Polygon area exactly; the half-cylinder π R L within the chord error.
    EXPECT_NEAR(area(mesh), L * n * 2.0 * R * std::sin(kPi / (2 * n)), 1e-12);
    if (n == 64) EXPECT_NEAR(area(mesh) / (kPi * R * L), 1.0, 1e-3);
    // Every normal points to the trough axis (x = R - e, y = 0) and the bottom is x = -e.
    double x_min = 1e9;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      const Vec3 c = centroid(mesh, f);
      const Vec3 to_axis(R - e - c.x(), -c.y(), 0.0);
      EXPECT_GT(face_normal(mesh, f).dot(to_axis.normalized()), 0.99);
    }
    for (const Vec3& v : mesh.vertices) x_min = std::min(x_min, v.x());
    if (n % 2 == 0) EXPECT_NEAR(x_min, -e, 1e-14);
    // finalize() keeps every triangle and vertex (already welded) and agrees on normals.
    const std::size_t nv = mesh.vertices.size();
    mesh.finalize();
    EXPECT_EQ(mesh.vertices.size(), nv);
    EXPECT_EQ(mesh.triangles.size(), static_cast<std::size_t>(2 * n * m));
    int open = 0;
    for (const auto& a : mesh.edge_neighbour)
      for (int k : a) open += k < 0;
    EXPECT_EQ(open, 2 * n + 2 * m);
  }
}

TEST(Furnace, RectangularTroughIsWeldedOrientedAndHasItsArea) {
  const double W = 0.3, H = 0.12, L = 1.4, e = 0.1;
  const int n_width = 6, n_wall = 3, m = 8;
  const TriangleMesh mesh = rectangular_trough_mesh(W, H, L, e, n_width, n_wall, m);
  EXPECT_NEAR(area(mesh), (W + 2 * H) * L, 1e-12);
  const int around = n_width + 2 * n_wall;
  EXPECT_EQ(oriented_boundary_edges(mesh), 2 * around + 2 * m);
  const Vec3 inside(-e + 0.5 * H, 0.0, 0.0);  // a point in the channel (per cross-section)
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    Vec3 to_inside = inside - centroid(mesh, f);
    to_inside.z() = 0.0;
    const Vec3 n = face_normal(mesh, f);
    EXPECT_GT(n.dot(to_inside), 0.0);
    // Faces are the flat bottom (+x) or the walls (±y), nothing in between.
    EXPECT_NEAR(std::abs(n.x()) + std::abs(n.y()), 1.0, 1e-12);
  }
}

TEST(Furnace, OpenCylinderIsClosedAroundAndPointsInwards) {
  const Vec3 base(0.0, 0.0, 2.2), axis = Vec3::UnitZ();
  const double R = 0.115, L = 1.0;
  const int n = 48, m = 4;
  const TriangleMesh mesh = open_cylinder_mesh(base, axis, R, L, n, m);
  EXPECT_EQ(mesh.vertices.size(), static_cast<std::size_t>(n * (m + 1)));
  EXPECT_EQ(oriented_boundary_edges(mesh), 2 * n);  // only the two rims are open
  EXPECT_NEAR(area(mesh), n * 2.0 * R * std::sin(kPi / n) * L, 1e-12);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Vec3 c = centroid(mesh, f);
    EXPECT_GT(face_normal(mesh, f).dot(Vec3(-c.x(), -c.y(), 0.0).normalized()), 0.99);
    EXPECT_GE(c.z(), 2.2);
    EXPECT_LE(c.z(), 3.2);
  }
  // A tilted axis: every vertex at distance R from the axis line.
  const Vec3 a = Vec3(1.0, 1.0, 1.0).normalized();
  const TriangleMesh tilted = open_cylinder_mesh(base, a, R, L, n, m);
  for (const Vec3& v : tilted.vertices) {
    const Vec3 d = v - base;
    EXPECT_NEAR((d - d.dot(a) * a).norm(), R, 1e-12);
  }
}

TEST(Furnace, ChuteMeshSitsAtThePivotAndTiltsOutwards) {
  const FurnaceGeometry g = parse(rig_toml());
  const TriangleMesh m = g.chute_mesh();
  double z_min = 1e9, z_max = -1e9;
  for (const Vec3& v : m.vertices) {
    z_min = std::min(z_min, v.z());
    z_max = std::max(z_max, v.z());
  }
  // The trough runs from the tip to the pivot plane, and the default head (0.75 R) above it.
  EXPECT_NEAR(z_max, 2.0 + 0.75 * 0.135, 1e-12);
  EXPECT_NEAR(z_min, 2.0 - 1.4, 1e-12);
  double z_max_open = -1e9;
  for (const Vec3& v : parse(with(rig_toml(), "liner_material", "\"liner\"\nhead = \"open\""))
                           .chute_mesh()
                           .vertices)
    z_max_open = std::max(z_max_open, v.z());
  EXPECT_NEAR(z_max_open, 2.0, 1e-12);
  // Tip bottom point at 51.1°: x = L sinθ - e cosθ, z = z_p - L cosθ - e sinθ.
  const double th = 51.1 * kPi / 180.0;
  const Vec3 tip = g.body_point_at_tilt(Vec3(-0.15, 0.0, 2.0 - 1.4), 51.1);
  EXPECT_NEAR(tip.x(), 1.4 * std::sin(th) - 0.15 * std::cos(th), 1e-12);
  EXPECT_NEAR(tip.z(), 2.0 - 1.4 * std::cos(th) - 0.15 * std::sin(th), 1e-12);
  EXPECT_NEAR(tip.y(), 0.0, 1e-15);
  // The feeder hangs on the axis from the outlet at pivot + 0.2 m upwards.
  const TriangleMesh f = g.feeder_mesh();
  for (const Vec3& v : f.vertices) {
    EXPECT_NEAR(std::hypot(v.x(), v.y()), 0.115, 1e-12);
    EXPECT_GE(v.z(), 2.2 - 1e-12);
    EXPECT_LE(v.z(), 3.2 + 1e-12);
  }
}

// The TOML snippets of docs/cases.md are what the case files will use: they must read, pass
// validation, take the cases' largest particles and every tilt the report used.
TEST(Furnace, CaseSnippetsInTheDocsAreValid) {
  std::ifstream in(std::string(BURDEN_SOURCE_DIR) + "/docs/cases.md");
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  std::vector<std::string> blocks;
  for (std::size_t at = doc.find("```toml\n"); at != std::string::npos;
       at = doc.find("```toml\n", at + 1)) {
    const std::size_t begin = at + 8, end = doc.find("```", begin);
    blocks.push_back(doc.substr(begin, end - begin));
  }
  ASSERT_EQ(blocks.size(), 3u);  // rig, Nagoya, matrix example
  struct Case {
    double max_diameter_m;
    std::vector<double> tilts_deg;
    double rpm;
  };
  const Case cases[2] = {{0.020, {51.1, 49.3, 47.4, 41.2}, 13.4}, {0.035, {51.1, 38.8}, 8.0}};
  FurnaceGeometry nagoya;
  for (int k = 0; k < 2; ++k) {
    const toml::table root = toml::parse(blocks[k]);
    const TomlContext c{"docs/cases.md", ""};
    const FurnaceGeometry g = FurnaceGeometry::from_toml(*root["furnace"].as_table(), c.child("furnace"));
    EXPECT_NO_THROW(g.check_particle_fits(cases[k].max_diameter_m));
    for (double tilt : cases[k].tilts_deg) EXPECT_NO_THROW(g.check_tilt(tilt, c, "tilt"));
    const ChuteKinematics kin =
        ChuteKinematics::from_toml(*root["charging"].as_table(), c.child("charging"), g);
    EXPECT_NEAR(kin.total_duration_s(), 60.0 / cases[k].rpm, 1e-12);  // one rotation
    nagoya = g;
  }
  const toml::table matrix = toml::parse(blocks[2]);
  const ChuteKinematics m = ChuteKinematics::from_toml(
      *matrix["charging"].as_table(), {"docs/cases.md", "charging"}, nagoya);
  EXPECT_EQ(m.phases().size(), 4u);
  EXPECT_NEAR(m.total_duration_s(), 6.0 * 7.5 + (51.1 - 38.8) / 1.0, 1e-9);
}

// --- the chute head (issue 8, item 4) ------------------------------------------------------

std::string rig_with_head(const std::string& keys) {
  return with(rig_toml(), "liner_material", "\"liner\"\n" + keys);
}

// First triangle a vertical ray from `top` downwards meets: its index, or -1.
int first_hit_below(const TriangleMesh& m, const Vec3& top, double& z_hit) {
  int best = -1;
  z_hit = -1e300;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Vec3 a = m.vertices[m.triangles[f][0]], b = m.vertices[m.triangles[f][1]],
               c = m.vertices[m.triangles[f][2]];
    // Barycentric coordinates of (top.x, top.y) in the triangle's projection on z = 0.
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-15) continue;  // a vertical face: a vertical ray only grazes it
    const double px = top.x() - a.x(), py = top.y() - a.y();
    const double u = (px * (c.y() - a.y()) - (c.x() - a.x()) * py) / det;
    const double w = ((b.x() - a.x()) * py - px * (b.y() - a.y())) / det;
    if (u < 0.0 || w < 0.0 || u + w > 1.0) continue;
    const double z = a.z() + u * (b.z() - a.z()) + w * (c.z() - a.z());
    if (z < top.z() && z > z_hit) {
      z_hit = z;
      best = static_cast<int>(f);
    }
  }
  return best;
}

// Every vertical line from the feeder's outlet (the stream falls straight down from it) meets
// the chute first on its flow side (the side the mesh normals point to), at every tilt the
// report used; with the open upper end of before, the lines near the feeder's back edge miss
// the chute (the trough's bottom edge at the pivot plane lies at x = -0.15 cos θ, inside the
// 0.115 m feeder radius for θ > 40°) and fall past it.
TEST(Furnace, ClosedHeadCatchesEveryLineOfTheFallingStream) {
  const FurnaceGeometry closed = parse(rig_toml());
  const FurnaceGeometry open = parse(rig_with_head("head = \"open\""));
  const double r_feed = 0.115 - 0.01;  // centres of the rig's largest (20 mm) particles
  const double z_top = 2.0 + 0.2;
  for (double tilt : {41.2, 47.4, 49.3, 51.1}) {
    SCOPED_TRACE(tilt);
    TriangleMesh c = closed.chute_mesh(), o = open.chute_mesh();
    for (TriangleMesh* m : {&c, &o})
      for (Vec3& v : m->vertices) v = closed.body_point_at_tilt(v, tilt);
    int missed_open = 0, lines = 0;
    for (double x = -r_feed; x <= r_feed + 1e-12; x += r_feed / 10)
      for (double y = -r_feed; y <= r_feed + 1e-12; y += r_feed / 10) {
        if (std::hypot(x, y) > r_feed) continue;
        ++lines;
        double z = 0.0;
        const int f = first_hit_below(c, Vec3(x, y, z_top), z);
        ASSERT_GE(f, 0) << "missed at x = " << x << ", y = " << y;
        EXPECT_GT(face_normal(c, f).z(), 0.0) << "lands on the back of a wall at " << x << ", " << y;
        // The open trough lies at x >= -e cos θ (its bottom edge at the pivot plane): every
        // line behind that edge misses it.
        if (x < -0.15 * std::cos(tilt * kPi / 180.0)) {
          EXPECT_LT(first_hit_below(o, Vec3(x, y, z_top), z), 0);
          ++missed_open;
        }
      }
    EXPECT_GT(lines, 250);
    if (tilt > 45.0) EXPECT_GT(missed_open, 0);  // e cos θ < 0.105 m: some of the stream
  }
}

// The head's parts and their areas, exactly (polygon areas of the inscribed profile), with
// every normal pointing into the flow region; a back wall as high as the trough is deep is the
// half-disc polygon.
TEST(Furnace, ChuteHeadMeshHasItsPartsAndFacesTheFlow) {
  const double R = 0.135, L = 1.4, e = 0.15, h = 0.1, H = 0.08, reach = 0.4;
  const int n = 24;
  const FurnaceGeometry g = parse(rig_with_head(fmt::format(
      "head_length_m = {}\nhead_side_wall_height_m = {}\nhead_side_wall_reach_m = {}\n"
      "head_back_wall_height_m = {}\nsegments_around = {}", h, H, reach, R, n)));
  const TriangleMesh m = g.chute_mesh();
  const double profile = 2.0 * n * R * std::sin(kPi / (2 * n));  // arc polygon length
  const double trough = profile * (L + h), side_walls = 2.0 * H * (h + reach);
  const double plate = 0.5 * n * R * R * std::sin(kPi / n);
  double a_trough = 0.0, a_side = 0.0, a_plate = 0.0;
  const Vec3 p = g.pivot_position();
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Vec3 c = centroid(m, f) - p, nrm = face_normal(m, f);
    if (std::abs(c.z() - h) < 1e-12 && std::abs(nrm.z()) > 0.5) {
      EXPECT_NEAR(nrm.z(), -1.0, 1e-12);  // the back wall faces down the chute
      a_plate += triangle_area(m, f);
    } else if (c.x() > R - e + 1e-12) {  // above the rims: the side walls
      EXPECT_NEAR(nrm.y(), c.y() > 0.0 ? -1.0 : 1.0, 1e-12);
      EXPECT_LE(c.z(), h);
      EXPECT_GE(c.z(), -reach);
      a_side += triangle_area(m, f);
    } else {
      const Vec3 to_axis(R - e - c.x(), -c.y(), 0.0);
      EXPECT_GT(nrm.dot(to_axis.normalized()), 0.99);
      a_trough += triangle_area(m, f);
    }
  }
  EXPECT_NEAR(a_trough, trough, 1e-12);
  EXPECT_NEAR(a_side, side_walls, 1e-12);
  EXPECT_NEAR(a_plate, plate, 1e-12);
  EXPECT_NEAR(area(m), trough + side_walls + plate, 1e-12);
}

TEST(Furnace, ChuteHeadInputErrorsNameTheKey) {
  expect_input_error([&] { parse(rig_with_head("head = \"hooded\"")); },
                     {kFile, "furnace.chute.head", "closed, open"});
  expect_input_error([&] { parse(rig_with_head("head_length_m = -0.1")); },
                     {"furnace.chute.head_length_m", "-0.1"});
  expect_input_error([&] { parse(rig_with_head("head_side_wall_height_m = -0.01")); },
                     {"furnace.chute.head_side_wall_height_m"});
  // The back wall spans the trough (0.135 m) and the side walls above it (0.1 m), no more.
  expect_input_error(
      [&] { parse(rig_with_head("head_side_wall_height_m = 0.1\nhead_back_wall_height_m = 0.3")); },
      {"furnace.chute.head_back_wall_height_m", "[0, 0.235]"});
  expect_input_error([&] { parse(rig_with_head("head_side_wall_reach_m = 1.5")); },
                     {"furnace.chute.head_side_wall_reach_m", "[0, 1.4]"});
  expect_input_error([&] { parse(rig_with_head("head = \"open\"\nhead_length_m = 0.1")); },
                     {"furnace.chute.head_length_m", "head = \"open\""});
  expect_input_error([&] { parse(rig_with_head("head_lenght_m = 0.1")); },
                     {"furnace.chute.head_lenght_m", "unknown key"});
  // A head that would reach into the feeder pipe. Its top edge (0.165 m above the bottom line
  // at the rims, 0.12 m behind the pivot plane) stays below the outlet (0.2 m above the pivot)
  // at both ends of the 0-70° range but rises to hypot(0.165, 0.12) = 0.204 m at 54°.
  const std::string tall = "head_length_m = 0.12\nhead_side_wall_height_m = 0.18";
  expect_input_error([&] { parse(rig_with_head(tall)); },
                     {"furnace.feeder.outlet_height_above_pivot_m", "0.204"});
  EXPECT_NO_THROW(parse(rig_with_head("head_length_m = 0.12\nhead_side_wall_height_m = 0.15")));
}

TEST(Furnace, StlExportReadsBackAsTheSameMeshes) {
  const FurnaceGeometry g = parse(rig_toml());
  const std::vector<std::string> paths =
      write_furnace_stl(g, BURDEN_BINARY_DIR, "test_furnace_rig");
  ASSERT_EQ(paths.size(), 3u);
  const TriangleMesh expected[3] = {g.chute_mesh(), g.feeder_mesh(), g.throat_mesh()};
  for (int k = 0; k < 3; ++k) {
    TriangleMesh back = read_stl(paths[k]);
    back.finalize();
    EXPECT_EQ(back.triangles.size(), expected[k].triangles.size()) << paths[k];
    EXPECT_EQ(back.vertices.size(), expected[k].vertices.size()) << paths[k];  // welded again
    EXPECT_NEAR(area(back), area(expected[k]), 1e-6 * area(expected[k])) << paths[k];
  }
}

}  // namespace
}  // namespace burden::dem
