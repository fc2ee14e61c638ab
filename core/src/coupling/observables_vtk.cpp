// ParaView output: VTK XML PolyData (.vtp), ASCII, one vertex cell per point, written to a
// temporary file and renamed (drilos::AtomicFile) so a reader never sees half a file.
#include <charconv>
#include <fstream>
#include <string>
#include <vector>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core {

namespace {

// Shortest round-trip text of a number, then a space
template <class T>
void put(std::string& buf, T v) {
  char tmp[32];
  const auto res = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf.append(tmp, res.ptr);
  buf.push_back(' ');
}

}  // namespace

void write_vtp_points(const std::string& path, std::span<const Vec3> points,
                      std::span<const VtkArray> arrays) {
  const std::size_t n = points.size();
  // Check every array against the number of points
  for (const VtkArray& a : arrays) {
    const std::size_t size = a.data.empty() ? a.int_data.size() : a.data.size();
    if ((a.components != 1 && a.components != 3) ||
        size != static_cast<std::size_t>(a.components) * n)
      throw Error(path + ": array '" + a.name + "' has " + std::to_string(size) + " values and " +
                  std::to_string(a.components) + " components, expected 1 or 3 components × " +
                  std::to_string(n) + " points");
  }
  // Header, point data, points, vertex cells
  std::string buf;
  buf.reserve(64 * n * (arrays.size() + 2) + 1024);
  const std::string ns = std::to_string(n);
  buf += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"" +
         ns + "\" NumberOfVerts=\"" + ns +
         "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<PointData>\n";
  for (const VtkArray& a : arrays) {
    buf += "<DataArray type=\"" + std::string(a.data.empty() ? "Int32" : "Float64") + "\" Name=\"" +
           a.name + "\" NumberOfComponents=\"" + std::to_string(a.components) +
           "\" format=\"ascii\">\n";
    if (a.data.empty())
      for (std::int32_t v : a.int_data) put(buf, v);
    else
      for (double v : a.data) put(buf, v);
    buf += "\n</DataArray>\n";
  }
  buf += "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (const Vec3& p : points) {
    put(buf, p.x());
    put(buf, p.y());
    put(buf, p.z());
  }
  buf += "\n</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) put(buf, static_cast<long long>(i));
  buf += "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) put(buf, static_cast<long long>(i + 1));
  buf += "\n</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  // Write to the temporary, then rename
  AtomicFile file(path);
  {
    std::ofstream os(file.temp_path(), std::ios::binary);
    if (!os) throw Error(path + ": cannot open for writing");
    os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (!os) throw Error(path + ": write failed");
  }
  file.commit();
}

void write_particles_vtp(const std::string& path, const ParticleFrame& f) {
  std::vector<VtkArray> arrays;
  if (!f.radius.empty()) arrays.push_back({.name = "radius", .components = 1, .data = f.radius, .int_data = {}});
  if (!f.displacement.empty())
    arrays.push_back({.name = "displacement", .components = 3, .data = as_doubles(f.displacement), .int_data = {}});
  if (!f.velocity.empty())
    arrays.push_back({.name = "velocity", .components = 3, .data = as_doubles(f.velocity), .int_data = {}});
  if (!f.force.empty())
    arrays.push_back({.name = "force", .components = 3, .data = as_doubles(f.force), .int_data = {}});
  if (!f.broken_bonds.empty())
    arrays.push_back({.name = "broken_bonds", .components = 1, .data = {}, .int_data = f.broken_bonds});
  write_vtp_points(path, f.position, arrays);
}

void write_pores_vtp(const std::string& path, std::span<const Vec3> centre,
                     std::span<const double> volume, std::span<const std::uint8_t> phase) {
  std::vector<std::int32_t> ph(phase.begin(), phase.end());
  std::vector<VtkArray> arrays;
  if (!volume.empty()) arrays.push_back({.name = "volume", .components = 1, .data = volume, .int_data = {}});
  if (!phase.empty()) arrays.push_back({.name = "phase", .components = 1, .data = {}, .int_data = ph});
  write_vtp_points(path, centre, arrays);
}

}  // namespace drilos::core
