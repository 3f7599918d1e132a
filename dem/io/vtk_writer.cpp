#include "dem/io/vtk_writer.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>

#include "dem/io/atomic_file.hpp"

namespace burden::dem {

namespace {

/// Builds the XML part and the appended raw block side by side: each array is a UInt64 byte
/// count followed by the bytes; the XML refers to it by its offset into the block.
class AppendedVtp {
 public:
  template <class T>
  void array(const std::string& type, const std::string& name, int components,
             const std::vector<T>& values) {
    add_xml(type, name, components);
    append_block(values.data(), values.size() * sizeof(T));
  }
  void vec3_array(const std::string& name, const std::vector<Vec3>& values) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
    add_xml("Float64", name, 3);
    append_block(values.data(), values.size() * sizeof(Vec3));
  }
  void open(const std::string& tag) { xml_ += fmt::format("      <{}>\n", tag); }
  void close(const std::string& tag) { xml_ += fmt::format("      </{}>\n", tag); }
  void raw_xml(const std::string& s) { xml_ += s; }

  std::string finish() const {
    std::string out;
    out += "<?xml version=\"1.0\"?>\n";
    out += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n";
    out += "  <PolyData>\n";
    out += xml_;
    out += "  </PolyData>\n";
    out += "  <AppendedData encoding=\"raw\">\n   _";
    out += block_;
    out += "\n  </AppendedData>\n</VTKFile>\n";
    return out;
  }

 private:
  void add_xml(const std::string& type, const std::string& name, int components) {
    xml_ += fmt::format(
        "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
        "format=\"appended\" offset=\"{}\"/>\n",
        type, name, components, block_.size());
  }
  void append_block(const void* data, std::size_t bytes) {
    const std::uint64_t n = bytes;
    block_.append(reinterpret_cast<const char*>(&n), sizeof(n));
    block_.append(static_cast<const char*>(data), bytes);
  }
  std::string xml_;
  std::string block_;
};

/// The particles' point data, in the order write_particles_vtp writes it: (VTK type, name,
/// components). The .pvtp index repeats it, and a reader matches the pieces against it.
struct ArrayHeader {
  const char* type;
  const char* name;
  int components;
};
constexpr ArrayHeader kParticlePointData[] = {
    {"Float64", "velocity", 3}, {"Float64", "angular_velocity", 3}, {"Float64", "radius", 1},
    {"Float64", "diameter", 1}, {"UInt64", "id", 1},                {"Float64", "alpha", 1},
    {"Int32", "material", 1},   {"Float64", "mass", 1}};

bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

void write_particles_vtp(const std::string& path, const ParticleStore& p) {
  if (!little_endian()) throw std::runtime_error("VTK writer assumes a little-endian machine");
  const std::size_t n = p.size();
  std::vector<double> diameter(n);
  for (std::size_t i = 0; i < n; ++i) diameter[i] = 2.0 * p.radius[i];
  std::vector<std::int32_t> material(p.material.begin(), p.material.end());
  std::vector<std::int64_t> connectivity(n), offsets(n);
  for (std::size_t i = 0; i < n; ++i) {
    connectivity[i] = static_cast<std::int64_t>(i);
    offsets[i] = static_cast<std::int64_t>(i + 1);
  }

  AppendedVtp vtp;
  vtp.raw_xml(fmt::format(
      "    <Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
      n));
  vtp.raw_xml("      <PointData Scalars=\"diameter\" Vectors=\"velocity\">\n");
  // In the order of kParticlePointData.
  vtp.vec3_array("velocity", p.v);
  vtp.vec3_array("angular_velocity", p.omega);
  vtp.array("Float64", "radius", 1, p.radius);
  vtp.array("Float64", "diameter", 1, diameter);
  vtp.array("UInt64", "id", 1, p.id);
  vtp.array("Float64", "alpha", 1, p.alpha);
  vtp.array("Int32", "material", 1, material);
  vtp.array("Float64", "mass", 1, p.mass);
  vtp.close("PointData");
  vtp.open("Points");
  vtp.vec3_array("Points", p.x);
  vtp.close("Points");
  vtp.open("Verts");
  vtp.array("Int64", "connectivity", 1, connectivity);
  vtp.array("Int64", "offsets", 1, offsets);
  vtp.close("Verts");
  vtp.raw_xml("    </Piece>\n");
  write_file_atomic(path, vtp.finish());
}

void write_particles_pvtp(const std::string& path, const std::vector<std::string>& pieces) {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n";
  out += "  <PPolyData GhostLevel=\"0\">\n";
  out += "    <PPointData Scalars=\"diameter\" Vectors=\"velocity\">\n";
  for (const ArrayHeader& a : kParticlePointData)
    out += fmt::format(
        "      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", a.type,
        a.name, a.components);
  out += "    </PPointData>\n";
  out += "    <PPoints>\n";
  out += "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n";
  out += "    </PPoints>\n";
  for (const std::string& piece : pieces) out += fmt::format("    <Piece Source=\"{}\"/>\n", piece);
  out += "  </PPolyData>\n</VTKFile>\n";
  write_file_atomic(path, out);
}

void write_walls_vtp(const std::string& path, const std::vector<WallSurface>& surfaces) {
  if (!little_endian()) throw std::runtime_error("VTK writer assumes a little-endian machine");
  std::vector<Vec3> points;
  std::vector<std::int64_t> connectivity, offsets;
  std::vector<std::int32_t> wall;
  for (const WallSurface& s : surfaces) {
    if (!s.mesh) continue;
    const auto base = static_cast<std::int64_t>(points.size());
    points.insert(points.end(), s.mesh->vertices.begin(), s.mesh->vertices.end());
    for (const auto& t : s.mesh->triangles) {
      for (int k = 0; k < 3; ++k) connectivity.push_back(base + t[k]);
      offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
      wall.push_back(s.wall);
    }
  }
  AppendedVtp vtp;
  vtp.raw_xml(fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
      points.size(), offsets.size()));
  vtp.raw_xml("      <CellData Scalars=\"wall\">\n");
  vtp.array("Int32", "wall", 1, wall);
  vtp.close("CellData");
  vtp.open("Points");
  vtp.vec3_array("Points", points);
  vtp.close("Points");
  vtp.open("Polys");
  vtp.array("Int64", "connectivity", 1, connectivity);
  vtp.array("Int64", "offsets", 1, offsets);
  vtp.close("Polys");
  vtp.raw_xml("    </Piece>\n");
  write_file_atomic(path, vtp.finish());
}

void PvdCollection::add(double time_s, const std::string& file) {
  entries_.emplace_back(time_s, file);
  write();
}

void PvdCollection::write() const {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const auto& [t, file] : entries_)
    out += fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                       t, file);
  out += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path_, out);
}

}  // namespace burden::dem
