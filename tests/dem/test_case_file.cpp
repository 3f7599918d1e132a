// The case file: core sections, --set overrides, unknown sections/keys/models, walls, pour.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "dem/io/case_file.hpp"
#include "dem/io/case_pour.hpp"
#include "dem/io/case_walls.hpp"

namespace fs = std::filesystem;
using namespace burden::dem;

namespace {

const char* kBase = R"(
[simulation]
end_time_s = 0.5
time_step_s = 1e-5

[[materials]]
name = "sinter"
density_kg_per_m3 = 3300.0
youngs_modulus_Pa = 3.5e9
youngs_modulus_reduced = false
poisson_ratio = 0.25

[[materials]]
name = "steel"
is_wall = true
youngs_modulus_Pa = 2e11
youngs_modulus_reduced = false

[contact]
normal = "hertz"
)";

fs::path write_case(const std::string& name, const std::string& text) {
  // One folder per test: ctest runs the tests of this executable in parallel processes.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const fs::path d = fs::path(BURDEN_BINARY_DIR) / "test_case_file_output" / test / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "case.toml") << text;
  return d / "case.toml";
}

/// The InputError message of read_case (empty when it does not throw).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const fs::path f = write_case("error", text);
  try {
    read_case(f.string(), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CaseFile, CoreSectionsAreRead) {
  const fs::path f = write_case("core", kBase);
  const CaseFile cf = read_case(f.parent_path().string());  // the folder works too
  EXPECT_EQ(cf.file, f);
  EXPECT_EQ(cf.run.end_time_s, 0.5);
  EXPECT_EQ(cf.simulation.time_step_s, 1e-5);
  EXPECT_EQ(cf.simulation.gravity_m_per_s2, Vec3(0, 0, -9.81));
  ASSERT_EQ(cf.materials.size(), 2u);
  EXPECT_EQ(cf.materials[0].density_kg_per_m3, 3300.0);
  EXPECT_TRUE(cf.materials[1].is_wall);
  EXPECT_EQ(cf.simulation.contact.normal, "hertz");
  EXPECT_EQ(cf.simulation.contact.tangential, "linear_history");
  // The whole table stays available for the modules that own other sections.
  EXPECT_TRUE(cf.table.contains("contact"));
}

TEST(CaseFile, OverridesApplyBeforeValidation) {
  const fs::path f = write_case("set", kBase);
  const CaseFile cf = read_case(
      f.string(), {"simulation.end_time_s=0.25", "contact.normal=linear",
                   "contact.normal_stiffness_N_per_m=1e4", "materials[0].friction=0.7",
                   "simulation.gravity_m_per_s2=[0, 0, -1.62]", "simulation.seed=7"});
  EXPECT_EQ(cf.run.end_time_s, 0.25);
  EXPECT_EQ(cf.simulation.contact.normal, "linear");  // bare word taken as a string
  EXPECT_EQ(cf.simulation.contact.normal_stiffness_N_per_m, 1e4);
  EXPECT_EQ(cf.materials[0].friction, 0.7);
  EXPECT_EQ(cf.simulation.gravity_m_per_s2, Vec3(0, 0, -1.62));
  EXPECT_EQ(cf.run.seed, 7u);
  EXPECT_EQ(cf.overrides.size(), 6u);
  // An override is validated like the file: a negative end time is refused.
  EXPECT_NE(error_of(kBase, {"simulation.end_time_s=-1"}).find("simulation.end_time_s"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"no_equals_sign"}).find("key=value"), std::string::npos);
  EXPECT_NE(error_of(kBase, {"materials[5].friction=1"}).find("no entry [5]"), std::string::npos);
}

TEST(CaseFile, UnknownSectionListsTheKnownOnes) {
  const std::string e = error_of(std::string(kBase) + "\n[furnance]\nx = 1\n");
  EXPECT_NE(e.find("'furnance'"), std::string::npos) << e;
  for (const char* s : {"simulation", "feed", "furnace", "chute", "charging", "rods",
                        "instruments", "outlet", "landing", "coupling"})
    EXPECT_NE(e.find(s), std::string::npos) << s;
  // Sections other modules own are accepted and left for them.
  EXPECT_EQ(error_of(std::string(kBase) + "\n[feed]\nmass_flow_kg_per_s = 60.2\n"), "");
}

TEST(CaseFile, UnknownModelNameListsValidNames) {
  const std::string e = error_of(kBase, {"contact.normal=hooke"});
  EXPECT_NE(e.find("contact.normal"), std::string::npos) << e;
  EXPECT_NE(e.find("hooke"), std::string::npos) << e;
  EXPECT_NE(e.find("linear, hertz"), std::string::npos) << e;
}

TEST(CaseFile, BadValuesNameFileAndKey) {
  const std::string typo = error_of(kBase, {"simulation.end_tme_s=1"});
  EXPECT_NE(typo.find("simulation.end_tme_s"), std::string::npos) << typo;
  EXPECT_NE(typo.find("case.toml"), std::string::npos) << typo;
  EXPECT_NE(error_of(kBase, {"materials[0].density_kg_per_m3=-5"})
                .find("materials[0].density_kg_per_m3"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"materials[0].poisson_ratio=0.6"}).find("materials[0].poisson_ratio"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"simulation.time_step_s=\"fast\""}).find("a string"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"materials[1].name=\"sinter\""}).find("materials[1].name"),
            std::string::npos);
  // The linear model needs its stiffness.
  EXPECT_NE(error_of(kBase, {"contact.normal=linear"}).find("contact.normal_stiffness_N_per_m"),
            std::string::npos);
}

TEST(CaseFile, ReducedModulusMustBeStated) {
  std::string text = kBase;
  const std::string key = "youngs_modulus_reduced = false\npoisson_ratio = 0.25";
  text.replace(text.find(key), key.size(), "poisson_ratio = 0.25");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("materials[0].youngs_modulus_reduced"), std::string::npos) << e;
}

TEST(CaseFile, ReducedModulusNeedsThePhysicalOne) {
  // Eq. (6)'s contact radius comes from the physical modulus (issue 8, item 1).
  const std::string reduced = "materials[0].youngs_modulus_reduced=true";
  const std::string e = error_of(kBase, {reduced});
  EXPECT_NE(e.find("case.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("materials[0].physical_youngs_modulus_Pa"), std::string::npos) << e;
  EXPECT_NE(e.find("physical_youngs_modulus_Pa = 3.5e9"), std::string::npos) << e;  // the fix
  EXPECT_NE(error_of(kBase, {reduced, "materials[0].physical_youngs_modulus_Pa=0.0"})
                .find("materials[0].physical_youngs_modulus_Pa"),
            std::string::npos);
  // Given without a reduced modulus it would be ambiguous: refused.
  EXPECT_NE(error_of(kBase, {"materials[0].physical_youngs_modulus_Pa=3.5e9"})
                .find("youngs_modulus_reduced = true"),
            std::string::npos);
  const fs::path f = write_case("ok", kBase);
  const CaseFile cf =
      read_case(f.string(), {reduced, "materials[0].youngs_modulus_Pa=1e7",
                             "materials[0].physical_youngs_modulus_Pa=3.5e9"});
  const Material& m = cf.materials[0];
  EXPECT_TRUE(m.youngs_modulus_reduced);
  EXPECT_DOUBLE_EQ(m.youngs_modulus_Pa, 1e7);
  EXPECT_DOUBLE_EQ(m.physical_modulus_Pa(), 3.5e9);
  EXPECT_DOUBLE_EQ(cf.materials[1].physical_modulus_Pa(), 2e11);  // not reduced: the same
}

TEST(CaseFile, MissingFileAndSyntaxError) {
  try {
    read_case("/nonexistent/case.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/case.toml"), std::string::npos);
  }
  EXPECT_NE(error_of("[simulation\nend_time_s = 1\n").find("TOML syntax error"),
            std::string::npos);
}

TEST(CaseWalls, PrimitivesStlAndMotion) {
  const std::string walls = R"(
[[walls]]
type = "plane"
point_m = [0, 0, -1]
normal = [0, 0, 2]
material = "steel"

[[walls]]
type = "cylinder"
axis_point_m = [0, 0, 0]
axis = [0, 0, 1]
radius_m = 0.5
z_min_m = -1.0
z_max_m = 1.0
material = "steel"
[walls.motion]
rotation_axis = [0, 0, 1]
rpm = 60.0

[[walls]]
type = "stl"
file = "tri.stl"
scale = 1e-3
material = "steel"
[walls.motion]
translation_velocity_m_per_s = [0, 0, -0.5]
)";
  const fs::path f = write_case("walls", std::string(kBase) + walls);
  std::ofstream(f.parent_path() / "tri.stl")
      << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1000 0 0\n"
         "vertex 0 1000 0\nendloop\nendfacet\nendsolid t\n";
  const CaseFile cf = read_case(f.string());
  const auto w = read_walls(cf);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].plane.normal, Vec3(0, 0, 1));  // normalised
  EXPECT_EQ(w[0].material, 1);
  EXPECT_EQ(w[1].cylinder.radius_m, 0.5);
  // 60 rpm about z: a quarter turn after 0.25 s.
  const Pose quarter = w[1].motion.pose(0.25);
  EXPECT_NEAR((quarter.R * Vec3::UnitX() - Vec3::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(quarter.angular_velocity.z(), 2.0 * kPi, 1e-12);
  ASSERT_EQ(w[2].mesh.triangles.size(), 1u);
  EXPECT_NEAR(w[2].mesh.vertices[1].x(), 1.0, 1e-12);  // mm -> m
  EXPECT_NEAR(w[2].motion.pose(2.0).T.z(), -1.0, 1e-12);
  // Display meshes: a plane patch of 2 triangles, a 48-facet cylinder band.
  EXPECT_EQ(display_mesh(w[0]).triangles.size(), 2u);
  const TriangleMesh band = display_mesh(w[1]);
  for (const Vec3& v : band.vertices) {
    EXPECT_NEAR(std::hypot(v.x(), v.y()), 0.5, 1e-12);
    EXPECT_NEAR(std::abs(v.z()), 1.0, 1e-12);
  }
}

TEST(CaseWalls, BadWallsNameTheKey) {
  auto wall_error = [](const std::string& wall, const std::string& stl_text = "") {
    const fs::path f = write_case("badwall", std::string(kBase) + "[[walls]]\n" + wall);
    if (!stl_text.empty()) std::ofstream(f.parent_path() / "bad.stl") << stl_text;
    try {
      read_walls(read_case(f.string()));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(wall_error("type = \"sphere\"\nmaterial = \"steel\"\n").find("walls[0].type"),
            std::string::npos);
  EXPECT_NE(wall_error("type = \"stl\"\nfile = \"missing.stl\"\nmaterial = \"steel\"\n")
                .find("walls[0].file"),
            std::string::npos);
  EXPECT_NE(wall_error("type = \"stl\"\nfile = \"bad.stl\"\nmaterial = \"steel\"\n",
                       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n")
                .find("walls[0].file"),
            std::string::npos);
  EXPECT_NE(wall_error("type = \"plane\"\npoint_m = [0,0,0]\nnormal = [0,0,1]\nmaterial = \"wood\"\n")
                .find("walls[0].material"),
            std::string::npos);
  EXPECT_NE(wall_error("type = \"plane\"\npoint_m = [0,0,0]\nnormal = [0,0,0]\nmaterial = \"steel\"\n")
                .find("walls[0].normal"),
            std::string::npos);
}

TEST(CasePour, SettingsAndInsertionWithoutOverlap) {
  const std::string pour = R"(
[pour]
material = "sinter"
count = 200
rate_per_s = 1000.0
[pour.region]
centre_m = [0, 0, 1]
radius_m = 0.1
height_max_m = 0.2
[pour.sizes]
diameters_mm = [10.0, 20.0]
mass_fractions = [0.5, 0.5]
[pour.rolling_friction]
distribution = "uniform"
min = 0.1
max = 0.2
)";
  const fs::path f = write_case("pour", std::string(kBase) + pour);
  const CaseFile cf = read_case(f.string());
  PourSettings s;
  ASSERT_TRUE(read_pour(cf, s));
  EXPECT_EQ(s.count, 200u);
  EXPECT_EQ(s.density_kg_per_m3, 3300.0);
  Pour p(s, 42);
  ParticleStore store;
  p.insert_due(store, 0.05);  // rate 1000/s: 50 due (+1 for the first at t = 0)
  EXPECT_EQ(store.size(), 51u);
  p.insert_due(store, 10.0);
  EXPECT_LE(store.size(), 200u);
  EXPECT_GT(store.size(), 100u);  // the region holds far more than 100 loose spheres
  for (std::size_t i = 0; i < store.size(); ++i) {
    EXPECT_TRUE(store.radius[i] == 0.005 || store.radius[i] == 0.01);
    EXPECT_GE(store.alpha[i], 0.1);
    EXPECT_LE(store.alpha[i], 0.2);
    const Vec3 local = store.x[i] - Vec3(0, 0, 1);
    EXPECT_LE(std::hypot(local.x(), local.y()) + store.radius[i], 0.1 + 1e-12);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((store.x[i] - store.x[j]).norm(), store.radius[i] + store.radius[j] - 1e-12);
  }
  double mass = 0;
  for (double m : store.mass) mass += m;
  EXPECT_NEAR(p.inserted_mass_kg(), mass, 1e-12 * mass);

  const fs::path g = write_case("pour_bad", std::string(kBase) + pour + "\n");
  try {
    read_pour(read_case(g.string(), {"pour.sizes.diameters_mm=[-10.0, 20.0]"}), s);
    FAIL() << "negative diameter accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pour.sizes"), std::string::npos) << e.what();
  }
}

TEST(CaseFile, InfiniteAndAbsurdValuesAreRefusedWithFiniteRanges) {
  // Issue 9, item 3: TOML's inf and nan, and typed exponents, stop with a finite range.
  const std::vector<std::pair<std::string, std::string>> bad{
      {"simulation.end_time_s=inf", "finite"},
      {"simulation.end_time_s=nan", "finite"},
      {"simulation.end_time_s=1e300", "simulation.end_time_s"},
      {"simulation.time_step_s=1e-300", "simulation.time_step_s"},
      {"simulation.skin_m=inf", "simulation.skin_m"},
      {"simulation.gravity_m_per_s2=[0, 0, -1e300]", "simulation.gravity_m_per_s2"},
      {"materials[0].density_kg_per_m3=1e300", "density_kg_per_m3"},
      {"materials[0].youngs_modulus_Pa=inf", "youngs_modulus_Pa"},
      {"contact.normal_stiffness_N_per_m=1e300", "normal_stiffness_N_per_m"},
  };
  for (const auto& [set, key] : bad) {
    const std::string m = error_of(kBase, {set});
    EXPECT_NE(m.find(key), std::string::npos) << set << ": " << m;
    EXPECT_EQ(m.find("inf]"), std::string::npos) << set << ": " << m;
    EXPECT_EQ(m.find("e+308"), std::string::npos) << set << ": " << m;
  }
  // An unbounded range is said as such, not as [0, inf].
  EXPECT_EQ(describe_range(0.0, std::numeric_limits<double>::infinity()), "a finite number >= 0");
  EXPECT_EQ(describe_range(0.0, 1e4), "a number in [0, 10000]");
}
