// dem/io: VTK PolyData and .pvd (written, then parsed back by a minimal reader here), CSV,
// summary.json, checkpoints (bit-exact round trip, history by global id, damage detection).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "dem/io/atomic_file.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/csv.hpp"
#include "dem/io/json_summary.hpp"
#include "dem/io/vtk_writer.hpp"

namespace fs = std::filesystem;
using namespace burden::dem;

namespace {

fs::path fresh_dir(const std::string& name) {
  // One folder per test: ctest runs the tests of this executable in parallel processes.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const fs::path d = fs::path(BURDEN_BINARY_DIR) / "test_io_output" / test / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ParticleStore random_store(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ParticleStore p;
  p.enable_coupling();  // the drag arrays are part of the round trip
  for (std::size_t i = 0; i < n; ++i) {
    NewParticle np;
    np.position = Vec3(u(rng), u(rng), u(rng));
    np.velocity = Vec3(u(rng), u(rng), u(rng));
    np.angular_velocity = Vec3(u(rng), u(rng), u(rng)) * 10.0;
    np.radius_m = 0.005 + 0.004 * (u(rng) + 1.0);
    np.material = static_cast<int>(i % 3);
    np.rolling_friction = 0.1 * (u(rng) + 1.0);
    np.density_kg_per_m3 = 3300.0;
    p.add(np);
  }
  for (std::size_t i = 0; i < n; ++i) {
    p.force[i] = Vec3(u(rng), u(rng), u(rng));
    p.torque[i] = Vec3(u(rng), u(rng), u(rng));
    p.rolling_torque[i] = u(rng) + 1.0;
    p.drag_K[i] = u(rng) + 1.0;
    p.drag_u[i] = Vec3(u(rng), u(rng), u(rng));
    p.extra_force[i] = Vec3(u(rng), u(rng), u(rng));
    p.drag_impulse[i] = Vec3(u(rng), u(rng), u(rng));
  }
  return p;
}

/// Minimal reader of the files vtk_writer produces: the XML head (everything before the
/// appended block), and each DataArray's attributes and raw bytes.
struct VtpFile {
  std::string head;
  std::map<std::string, std::map<std::string, std::string>> arrays;  // Name -> attributes
  std::map<std::string, std::string> bytes;                          // Name -> raw data
  std::string piece_attr(const std::string& key) const {
    std::smatch m;
    const std::regex re(key + "=\"([^\"]*)\"");
    return std::regex_search(head, m, re) ? m[1].str() : "";
  }
  template <class T>
  std::vector<T> values(const std::string& name) const {
    const std::string& b = bytes.at(name);
    std::vector<T> out(b.size() / sizeof(T));
    std::memcpy(out.data(), b.data(), b.size());
    return out;
  }
};

VtpFile read_vtp(const std::string& path) {
  const std::string all = read_file_bytes(path);
  VtpFile f;
  const std::string marker = "<AppendedData encoding=\"raw\">";
  const std::size_t at = all.find(marker);
  EXPECT_NE(at, std::string::npos);
  f.head = all.substr(0, at);
  const std::size_t data = all.find('_', at + marker.size()) + 1;  // VTK: data follows '_'
  const std::regex array_re("<DataArray ([^>]*)/>");
  const std::regex attr_re("(\\w+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(f.head.begin(), f.head.end(), array_re);
       it != std::sregex_iterator(); ++it) {
    std::map<std::string, std::string> attrs;
    const std::string a = (*it)[1].str();
    for (auto jt = std::sregex_iterator(a.begin(), a.end(), attr_re); jt != std::sregex_iterator();
         ++jt)
      attrs[(*jt)[1].str()] = (*jt)[2].str();
    const std::size_t offset = std::stoull(attrs.at("offset"));
    std::uint64_t n;
    std::memcpy(&n, all.data() + data + offset, sizeof(n));
    f.bytes[attrs.at("Name")] = all.substr(data + offset + sizeof(n), n);
    f.arrays[attrs.at("Name")] = attrs;
  }
  // The file must close properly after the block.
  EXPECT_NE(all.rfind("</AppendedData>\n</VTKFile>\n"), std::string::npos);
  return f;
}

/// Checks that the tags of an XML text (no appended data) nest and close properly; returns the
/// sequence of opened element names.
std::vector<std::string> check_xml_nesting(const std::string& xml) {
  std::vector<std::string> stack, opened;
  const std::regex tag_re("<(/?)([A-Za-z?][\\w]*)([^>]*?)(/?)>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag_re);
       it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[2].str();
    if (name == "?xml") continue;
    if ((*it)[1].length() > 0) {
      EXPECT_FALSE(stack.empty()) << "closing </" << name << "> without an opening tag";
      if (stack.empty()) return opened;
      EXPECT_EQ(stack.back(), name);
      stack.pop_back();
    } else {
      opened.push_back(name);
      if ((*it)[4].length() == 0) stack.push_back(name);
    }
  }
  EXPECT_TRUE(stack.empty()) << "unclosed element " << (stack.empty() ? "" : stack.back());
  return opened;
}

}  // namespace

TEST(VtkWriter, ParticlesReadBackEqual) {
  const fs::path dir = fresh_dir("vtk_particles");
  const ParticleStore p = random_store(137, 7);
  const std::string path = (dir / "particles_0.vtp").string();
  write_particles_vtp(path, p);
  const VtpFile f = read_vtp(path);
  EXPECT_EQ(f.piece_attr("NumberOfPoints"), "137");
  EXPECT_EQ(f.piece_attr("header_type"), "UInt64");
  EXPECT_EQ(f.arrays.at("id").at("type"), "UInt64");
  EXPECT_EQ(f.arrays.at("velocity").at("NumberOfComponents"), "3");

  const auto x = f.values<double>("Points");
  const auto v = f.values<double>("velocity");
  const auto w = f.values<double>("angular_velocity");
  const auto r = f.values<double>("radius");
  const auto d = f.values<double>("diameter");
  const auto id = f.values<std::uint64_t>("id");
  const auto alpha = f.values<double>("alpha");
  const auto mat = f.values<std::int32_t>("material");
  const auto mass = f.values<double>("mass");
  const auto conn = f.values<std::int64_t>("connectivity");
  const auto off = f.values<std::int64_t>("offsets");
  ASSERT_EQ(x.size(), 3 * p.size());
  ASSERT_EQ(r.size(), p.size());
  ASSERT_EQ(conn.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(x[3 * i + k], p.x[i][k]);  // binary: bit-exact
      EXPECT_EQ(v[3 * i + k], p.v[i][k]);
      EXPECT_EQ(w[3 * i + k], p.omega[i][k]);
    }
    EXPECT_EQ(r[i], p.radius[i]);
    EXPECT_EQ(d[i], 2.0 * p.radius[i]);
    EXPECT_EQ(id[i], p.id[i]);
    EXPECT_EQ(alpha[i], p.alpha[i]);
    EXPECT_EQ(mat[i], p.material[i]);
    EXPECT_EQ(mass[i], p.mass[i]);
    EXPECT_EQ(conn[i], static_cast<std::int64_t>(i));
    EXPECT_EQ(off[i], static_cast<std::int64_t>(i + 1));
  }
  const auto tags = check_xml_nesting(f.head + "<AppendedData encoding=\"raw\"></AppendedData></VTKFile>");
  ASSERT_GE(tags.size(), 4u);
  EXPECT_EQ(tags[0], "VTKFile");
  EXPECT_EQ(tags[1], "PolyData");
  EXPECT_EQ(tags[2], "Piece");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(VtkWriter, EmptyStoreIsValid) {
  const fs::path dir = fresh_dir("vtk_empty");
  const std::string path = (dir / "particles_0.vtp").string();
  write_particles_vtp(path, ParticleStore());
  const VtpFile f = read_vtp(path);
  EXPECT_EQ(f.piece_attr("NumberOfPoints"), "0");
  EXPECT_TRUE(f.bytes.at("Points").empty());
}

TEST(VtkWriter, ParallelIndexNamesThePiecesAndTheirArrays) {
  // A snapshot in two pieces (two ranks' particles) and its .pvtp: the index lists the pieces,
  // and every array it declares is one the pieces hold, with the same type and components,
  // in the same order (ParaView takes the pieces' arrays by the index's declarations).
  const fs::path dir = fresh_dir("vtk_pieces");
  const ParticleStore all = random_store(50, 3);
  ParticleStore a = all, b = all;
  a.remove_if([](std::size_t i) { return i >= 20; });
  b.remove_if([](std::size_t i) { return i < 20; });
  write_particles_vtp((dir / "particles_10_0.vtp").string(), a);
  write_particles_vtp((dir / "particles_10_1.vtp").string(), b);
  const std::string index = (dir / "particles_10.pvtp").string();
  write_particles_pvtp(index, {"particles_10_0.vtp", "particles_10_1.vtp"});
  const std::string xml = read_file_bytes(index);
  const auto tags = check_xml_nesting(xml);
  ASSERT_GE(tags.size(), 3u);
  EXPECT_EQ(tags[0], "VTKFile");
  EXPECT_EQ(tags[1], "PPolyData");
  EXPECT_NE(xml.find("type=\"PPolyData\""), std::string::npos);
  const std::regex source("<Piece Source=\"([^\"]*)\"/>");
  std::vector<std::string> pieces;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), source); it != std::sregex_iterator();
       ++it)
    pieces.push_back((*it)[1].str());
  EXPECT_EQ(pieces, (std::vector<std::string>{"particles_10_0.vtp", "particles_10_1.vtp"}));
  // Declared arrays (name, type, components) in order, against a piece's own DataArrays.
  const auto declared = [](const std::string& text, const std::string& element) {
    std::vector<std::string> out;
    const std::regex re("<" + element +
                        " type=\"([^\"]*)\" Name=\"([^\"]*)\" NumberOfComponents=\"([^\"]*)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re);
         it != std::sregex_iterator(); ++it)
      out.push_back((*it)[2].str() + ":" + (*it)[1].str() + ":" + (*it)[3].str());
    return out;
  };
  const VtpFile piece = read_vtp((dir / "particles_10_0.vtp").string());
  std::vector<std::string> in_piece = declared(piece.head, "DataArray");
  in_piece.erase(std::remove_if(in_piece.begin(), in_piece.end(),
                                [](const std::string& a) {
                                  return a.rfind("connectivity:", 0) == 0 ||
                                         a.rfind("offsets:", 0) == 0;
                                }),
                 in_piece.end());
  EXPECT_EQ(declared(xml, "PDataArray"), in_piece);  // point data, then Points
  EXPECT_EQ(read_vtp((dir / "particles_10_1.vtp").string()).piece_attr("NumberOfPoints"), "30");
  EXPECT_FALSE(fs::exists(index + ".tmp"));
}

TEST(VtkWriter, WallMeshesReadBackEqual) {
  const fs::path dir = fresh_dir("vtk_walls");
  TriangleMesh a, b;
  a.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0.5)};
  a.triangles = {{0, 1, 2}, {1, 3, 2}};
  b.vertices = {Vec3(0, 0, 2), Vec3(0.25, 0, 2), Vec3(0, 0.125, 2)};
  b.triangles = {{0, 1, 2}};
  const std::string path = (dir / "walls_0.vtp").string();
  write_walls_vtp(path, {{&a, 0}, {&b, 3}});
  const VtpFile f = read_vtp(path);
  EXPECT_EQ(f.piece_attr("NumberOfPolys"), "3");
  const auto x = f.values<double>("Points");
  const auto conn = f.values<std::int64_t>("connectivity");
  const auto off = f.values<std::int64_t>("offsets");
  const auto wall = f.values<std::int32_t>("wall");
  ASSERT_EQ(x.size(), 3u * 7u);
  EXPECT_EQ(x[3 * 3 + 2], 0.5);
  EXPECT_EQ(x[3 * 5 + 0], 0.25);
  EXPECT_EQ(conn, (std::vector<std::int64_t>{0, 1, 2, 1, 3, 2, 4, 5, 6}));
  EXPECT_EQ(off, (std::vector<std::int64_t>{3, 6, 9}));
  EXPECT_EQ(wall, (std::vector<std::int32_t>{0, 0, 3}));
  check_xml_nesting(f.head + "<AppendedData encoding=\"raw\"></AppendedData></VTKFile>");
}

TEST(VtkWriter, PvdListsSnapshotsWithTimes) {
  const fs::path dir = fresh_dir("pvd");
  PvdCollection pvd((dir / "particles.pvd").string());
  pvd.add(0.0, "particles_0.vtp");
  pvd.add(0.1, "particles_1000.vtp");
  pvd.add(0.30000000000000004, "particles_3000.vtp");
  const std::string xml = read_file_bytes((dir / "particles.pvd").string());
  const auto tags = check_xml_nesting(xml);
  ASSERT_EQ(tags.size(), 5u);
  EXPECT_EQ(tags[0], "VTKFile");
  EXPECT_EQ(tags[1], "Collection");
  EXPECT_NE(xml.find("type=\"Collection\""), std::string::npos);
  const std::regex ds("<DataSet timestep=\"([^\"]*)\"[^>]*file=\"([^\"]*)\"/>");
  std::vector<std::pair<double, std::string>> got;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), ds); it != std::sregex_iterator();
       ++it)
    got.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1].first, 0.1);
  EXPECT_EQ(got[2].first, 0.30000000000000004);  // %.17g round-trips
  EXPECT_EQ(got[2].second, "particles_3000.vtp");
}

TEST(Csv, HeaderWithUnitsAndRowsReadBack) {
  const fs::path dir = fresh_dir("csv");
  const std::string path = (dir / "sub" / "flow.csv").string();
  {
    CsvWriter w(path, {{"time", "s"}, {"mass_flow", "kg/s"}, {"count", ""}}, {"a comment"});
    w.row({0.0, 60.2, 3});
    w.row({0.1, 1.0 / 3.0, 4});
    EXPECT_THROW(w.row({1.0}), std::invalid_argument);
  }
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "# a comment");
  std::getline(f, line);
  EXPECT_EQ(line, "time [s],mass_flow [kg/s],count [-]");
  std::getline(f, line);
  EXPECT_EQ(line, "0,60.2,3");
  std::getline(f, line);
  EXPECT_EQ(std::stod(line.substr(line.find(',') + 1)), 1.0 / 3.0);  // shortest round-trip
}

TEST(JsonSummary, AtomicWriteAndDottedKeys) {
  const fs::path dir = fresh_dir("json");
  RunSummary s((dir / "summary.json").string());
  s.set("mass_kg.inserted", 1.5);
  s.set("mass_kg.deleted", 0.0);
  s.set("steps", 42);
  s.save();
  s.set("steps", 43);
  s.save();
  const auto j = read_json(s.path());
  EXPECT_EQ(j["mass_kg"]["inserted"].get<double>(), 1.5);
  EXPECT_EQ(j["steps"].get<int>(), 43);
  EXPECT_FALSE(fs::exists(s.path() + ".tmp"));
  EXPECT_THROW(read_json((dir / "missing.json").string()), InputError);
  write_file_atomic((dir / "bad.json").string(), "{ not json");
  EXPECT_THROW(read_json((dir / "bad.json").string()), InputError);
}

namespace {
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST(Checkpoint, RoundTripIsBitExact) {
  const fs::path dir = fresh_dir("checkpoint");
  Checkpoint c;
  c.time_s = 0.123456789012345678;
  c.step_count = 987654321;
  c.particles = random_store(250, 11);
  c.particles.remove_if([](std::size_t i) { return i % 7 == 0; });  // ids with gaps
  c.particles.set_next_id(c.particles.next_id() + 5);
  c.history = {{3, 8, Vec3(1e-5, -2e-6, 3.3e-7)}, {12, 1, Vec3(-0.0, 1e-300, 4.0)}};
  c.wall_history = {{5, 2, 77, Vec3(1e-6, 0.0, -3e-7)}};
  c.time_step_s = 4.4e-5;
  c.neighbor_builds = 321;
  c.neighbor_appends = 45;
  c.run_state["rng"] = std::string("binary\0state", 12);
  c.run_state["mass_kg.inserted"] = "12.5";
  const std::string path = (dir / "checkpoint_987654321.bin").string();
  write_checkpoint(path, c);
  const Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(std::memcmp(&r.time_s, &c.time_s, sizeof(double)), 0);
  EXPECT_EQ(r.step_count, c.step_count);
  EXPECT_EQ(r.particles.next_id(), c.particles.next_id());
  const ParticleStore &a = c.particles, &b = r.particles;
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.rolling_torque, b.rolling_torque));
  EXPECT_TRUE(same_bits(a.radius, b.radius));
  EXPECT_TRUE(same_bits(a.mass, b.mass));
  EXPECT_TRUE(same_bits(a.inertia, b.inertia));
  EXPECT_TRUE(same_bits(a.alpha, b.alpha));
  EXPECT_TRUE(same_bits(a.material, b.material));
  EXPECT_TRUE(same_bits(a.id, b.id));
  EXPECT_TRUE(same_bits(a.drag_K, b.drag_K));
  EXPECT_TRUE(same_bits(a.drag_u, b.drag_u));
  EXPECT_TRUE(same_bits(a.extra_force, b.extra_force));
  EXPECT_TRUE(same_bits(a.drag_impulse, b.drag_impulse));
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_EQ(r.history[1].owner, 12u);
  EXPECT_EQ(std::memcmp(r.history[1].displacement.data(), c.history[1].displacement.data(),
                        sizeof(Vec3)), 0);
  ASSERT_EQ(r.wall_history.size(), 1u);
  EXPECT_EQ(r.wall_history[0].particle, 5u);
  EXPECT_EQ(r.wall_history[0].wall, 2u);
  EXPECT_EQ(r.wall_history[0].element, 77u);
  EXPECT_EQ(r.wall_history[0].displacement, c.wall_history[0].displacement);
  EXPECT_EQ(r.time_step_s, c.time_step_s);
  EXPECT_EQ(r.neighbor_builds, 321u);
  EXPECT_EQ(r.neighbor_appends, 45u);
  EXPECT_EQ(r.run_state, c.run_state);
  // Writing the read-back checkpoint gives the same bytes.
  EXPECT_EQ(encode_checkpoint(r), encode_checkpoint(c));
}

TEST(Checkpoint, DamagedFilesAreRefused) {
  Checkpoint c;
  c.particles = random_store(20, 3);
  const std::string good = encode_checkpoint(c);
  EXPECT_NO_THROW(decode_checkpoint(good, "x"));
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_THROW(decode_checkpoint(flipped, "x"), InputError);
  EXPECT_THROW(decode_checkpoint(good.substr(0, good.size() - 9), "x"), InputError);
  EXPECT_THROW(decode_checkpoint("BURDENCK", "x"), InputError);
  EXPECT_THROW(decode_checkpoint(std::string(100, 'z'), "x"), InputError);
  EXPECT_THROW(read_checkpoint("/nonexistent/checkpoint_1.bin"), InputError);
}

TEST(Checkpoint, HistoryFollowsGlobalIdsThroughResort) {
  // A dense cluster so that many pairs are in the list; fill the history with a value derived
  // from the pair's ids, save, shuffle the store, rebuild, restore and compare.
  ParticleStore p;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  for (int i = 0; i < 300; ++i) {
    NewParticle np;
    np.position = Vec3(u(rng), u(rng), u(rng));
    np.radius_m = 0.004 + 0.01 * u(rng);
    np.density_kg_per_m3 = 2500;
    p.add(np);
  }
  NeighborList list(0.002);
  list.build(p, true);
  ASSERT_GT(list.pairs(), 100u);
  auto value_of = [](ParticleId a, ParticleId b) {
    return Vec3(static_cast<double>(a), static_cast<double>(b), 0.5 * static_cast<double>(a + b));
  };
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index k = list.offsets()[i]; k < list.offsets()[i + 1]; ++k)
      list.set_history(k, value_of(p.id[i], p.id[list.partner()[k]]) + Vec3(1, 1, 1));
  const auto saved = capture_history(p, list);
  EXPECT_EQ(saved.size(), list.pairs());

  Checkpoint c;
  c.particles = p;
  c.history = saved;
  Checkpoint r = decode_checkpoint(encode_checkpoint(c), "memory");
  std::vector<Index> order(r.particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<Index>(order.size() - 1 - i);
  r.particles.permute(order);
  NeighborList fresh(0.002);
  fresh.build(r.particles, true);
  ASSERT_EQ(fresh.pairs(), list.pairs());
  EXPECT_EQ(restore_history(r.particles, fresh, r.history), list.pairs());
  for (std::size_t i = 0; i < fresh.rows(); ++i)
    for (Index k = fresh.offsets()[i]; k < fresh.offsets()[i + 1]; ++k)
      EXPECT_EQ(fresh.history_at(k),
                value_of(r.particles.id[i], r.particles.id[fresh.partner()[k]]) + Vec3(1, 1, 1));
}

TEST(Checkpoint, ScheduleWritesOnTimeAndKeepsLastTwo) {
  const fs::path dir = fresh_dir("schedule");
  CheckpointSchedule s(dir.string(), 0, 0.01, 2);
  Checkpoint c;
  c.particles = random_store(5, 1);
  int written = 0;
  const double dt = 1e-3;
  for (std::uint64_t step = 1; step <= 45; ++step) {
    c.step_count = step;
    c.time_s = static_cast<double>(step) * dt;
    if (s.due(c.time_s, c.step_count)) {
      s.write(c);
      ++written;
    }
  }
  EXPECT_EQ(written, 4);  // t = 0.01, 0.02, 0.03, 0.04
  const auto files = CheckpointSchedule::list(dir.string());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0]).filename(), "checkpoint_30.bin");
  EXPECT_EQ(fs::path(files[1]).filename(), "checkpoint_40.bin");
  EXPECT_EQ(CheckpointSchedule::latest(dir.string()), files[1]);
  EXPECT_EQ(read_checkpoint(files[1]).step_count, 40u);

  CheckpointSchedule by_steps((dir / "steps").string(), 10, 0.0, 2);
  EXPECT_FALSE(by_steps.due(0.0, 9));
  EXPECT_TRUE(by_steps.due(0.0, 10));
}
