// STL reading and writing (read_stl, write_stl_ascii of triangle_mesh.hpp).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "dem/walls/triangle_mesh.hpp"

namespace burden::dem {

namespace {

constexpr std::size_t kBinaryHeaderBytes = 84;  // 80-byte header + uint32 triangle count
constexpr std::size_t kBinaryTriangleBytes = 50;  // normal, 3 vertices (12 floats), uint16
const char* const kFix = "re-export the geometry as STL (ASCII or binary) from the CAD tool";
// A vertex coordinate beyond +-this, in metres after the unit scale, is a unit or
// export mistake (a blast furnace is ~50 m tall); beyond ~1e10 m the weld's spatial hash of
// finalize() would overflow its integer cells.
constexpr double kMaxVertexDistance_m = 1e5;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError(fmt::format("STL file '{}': {}; {}", path, what, kFix));
}

bool starts_with_solid(const std::string& data) {
  const std::size_t first = data.find_first_not_of(" \t\r\n");
  return first != std::string::npos && data.compare(first, 5, "solid") == 0;
}

float read_float(const char* p) {
  float f;
  std::memcpy(&f, p, sizeof f);  // STL is little-endian, as every supported host
  return f;
}

TriangleMesh parse_binary(const std::string& path, const std::string& data, double scale) {
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, sizeof n);
  TriangleMesh mesh;
  mesh.vertices.reserve(3 * static_cast<std::size_t>(n));
  mesh.triangles.reserve(n);
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* rec = data.data() + kBinaryHeaderBytes + kBinaryTriangleBytes * f;
    const int base = static_cast<int>(mesh.vertices.size());
    for (int v = 0; v < 3; ++v) {
      Vec3 x;
      for (int c = 0; c < 3; ++c) x[c] = read_float(rec + 12 + 12 * v + 4 * c);
      if (!x.allFinite())
        fail(path, fmt::format("triangle {} has a non-finite vertex coordinate", f));
      mesh.vertices.push_back(scale * x);
    }
    mesh.triangles.push_back({base, base + 1, base + 2});
  }
  return mesh;
}

bool parse_number(const std::string& token, double& out) {
  const char* begin = token.c_str();
  char* end = nullptr;
  out = std::strtod(begin, &end);
  return end != begin && *end == '\0' && std::isfinite(out);
}

// Line-oriented: "solid", "facet normal ...", "outer loop", "vertex x y z" (three per facet),
// "endloop", "endfacet", "endsolid". Facet normals are ignored: the winding defines them.
TriangleMesh parse_ascii(const std::string& path, const std::string& data, double scale) {
  TriangleMesh mesh;
  std::istringstream in(data);
  std::string line;
  int line_no = 0;
  bool in_facet = false;
  int facet_line = 0;
  int vertices_in_facet = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    if (key == "solid" || key == "endsolid") {
      if (in_facet)
        fail(path, fmt::format("line {}: '{}' inside the facet opened at line {} (expected "
                               "'endfacet' first)", line_no, key, facet_line));
    } else if (key == "facet") {
      if (in_facet)
        fail(path, fmt::format("line {}: 'facet' inside the facet opened at line {} (expected "
                               "'endfacet' first)", line_no, facet_line));
      in_facet = true;
      facet_line = line_no;
      vertices_in_facet = 0;
    } else if (key == "outer" || key == "endloop") {
      if (!in_facet)
        fail(path, fmt::format("line {}: '{}' outside a facet (expected 'facet normal ...')",
                               line_no, key));
      std::string loop;
      if (key == "outer" && !(words >> loop && loop == "loop"))
        fail(path, fmt::format("line {}: 'outer {}' (expected 'outer loop')", line_no, loop));
    } else if (key == "vertex") {
      if (!in_facet)
        fail(path, fmt::format("line {}: 'vertex' outside a facet", line_no));
      Vec3 x;
      for (int c = 0; c < 3; ++c) {
        std::string token;
        if (!(words >> token))
          fail(path, fmt::format("line {}: expected three coordinates after 'vertex', found {}",
                                 line_no, c));
        if (!parse_number(token, x[c]))
          fail(path, fmt::format("line {}: expected a number, found '{}'", line_no, token));
      }
      if (++vertices_in_facet > 3)
        fail(path, fmt::format("line {}: a fourth 'vertex' in the facet opened at line {} "
                               "(expected 3)", line_no, facet_line));
      mesh.vertices.push_back(scale * x);
    } else if (key == "endfacet") {
      if (!in_facet) fail(path, fmt::format("line {}: 'endfacet' without 'facet'", line_no));
      if (vertices_in_facet != 3)
        fail(path, fmt::format("line {}: the facet opened at line {} has {} 'vertex' lines, "
                               "expected 3", line_no, facet_line, vertices_in_facet));
      const int base = static_cast<int>(mesh.vertices.size()) - 3;
      mesh.triangles.push_back({base, base + 1, base + 2});
      in_facet = false;
    } else {
      const std::string expected = in_facet ? "'vertex x y z', 'outer loop', 'endloop' or "
                                              "'endfacet'"
                                            : "'facet normal nx ny nz' or 'endsolid'";
      fail(path, fmt::format("line {}: expected {}, found '{}'", line_no, expected, line));
    }
  }
  if (in_facet)
    fail(path, fmt::format("the file ends inside the facet opened at line {} (expected "
                           "'endfacet')", facet_line));
  return mesh;
}

}  // namespace

TriangleMesh read_stl(const std::string& path, double scale) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, "cannot open the file (missing or unreadable); check the path");
  const std::string data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (data.empty()) fail(path, "the file is empty");
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw InputError(fmt::format("STL file '{}': expected a positive unit scale, found {}",
                                 path, scale));

  // A binary file's size is exactly 84 + 50 n; that test wins over a header that happens to
  // start with "solid" (some exporters write that).
  bool binary = false;
  if (data.size() >= kBinaryHeaderBytes) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, sizeof n);
    const std::uint64_t expected = kBinaryHeaderBytes + std::uint64_t(kBinaryTriangleBytes) * n;
    if (expected == data.size()) {
      binary = true;
    } else if (!starts_with_solid(data) || data.find('\0') != std::string::npos) {
      // ASCII STL never holds a NUL byte; a binary header may begin with "solid".
      fail(path, fmt::format("truncated or corrupt binary STL: the header announces {} triangles "
                             "({} bytes), the file has {} bytes", n, expected, data.size()));
    }
  } else if (!starts_with_solid(data)) {
    fail(path, fmt::format("truncated binary STL: {} bytes, shorter than the {}-byte header",
                           data.size(), kBinaryHeaderBytes));
  }

  TriangleMesh mesh = binary ? parse_binary(path, data, scale) : parse_ascii(path, data, scale);
  if (mesh.triangles.empty()) fail(path, "the file holds zero triangles");
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!(mesh.vertices[v].cwiseAbs().maxCoeff() <= kMaxVertexDistance_m))
      fail(path, fmt::format("triangle {} has a vertex coordinate of {:g} m (after the unit "
                             "scale {:g}), beyond +-{:g} m: check the scale and the export",
                             v / 3, mesh.vertices[v].cwiseAbs().maxCoeff(), scale,
                             kMaxVertexDistance_m));
  const std::size_t read = mesh.triangles.size();
  mesh.finalize();
  if (mesh.triangles.empty())
    fail(path, "every triangle is degenerate (zero area after welding coincident vertices)");
  if (const std::size_t dropped = read - mesh.triangles.size(); dropped > 0)
    spdlog::warn("STL file '{}': {} of {} triangles are degenerate (zero area after welding "
                 "coincident vertices) and were dropped", path, dropped, read);
  return mesh;
}

void write_stl_ascii(const std::string& path, const TriangleMesh& mesh) {
  std::ofstream out(path);
  if (!out)
    throw InputError(fmt::format("STL file '{}': cannot open for writing; check the folder "
                                 "exists and is writable", path));
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "solid burden\n";
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Vec3 n = f < mesh.normals.size() ? mesh.normals[f] : Vec3((b - a).cross(c - a).normalized());
    out << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
    for (const Vec3* x : {&a, &b, &c})
      out << "      vertex " << x->x() << ' ' << x->y() << ' ' << x->z() << '\n';
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid burden\n";
  if (!out)
    throw InputError(fmt::format("STL file '{}': writing failed (disk full?)", path));
}

}  // namespace burden::dem
