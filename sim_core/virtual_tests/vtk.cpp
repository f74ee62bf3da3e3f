#include "sim_core/virtual_tests/vtk.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sim_core/virtual_tests/procedures.hpp"

namespace wetbase::sim {

namespace {

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

}  // namespace

void write_vtu(const World& w, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
    out.precision(9);
    const std::size_t n = w.particle_count();
    const auto& x = w.state().position_m;
    const auto& v = w.state().velocity_m_per_s;
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "<UnstructuredGrid>\n<Piece NumberOfPoints=\""
        << n << "\" NumberOfCells=\"" << n << "\">\n<Points>\n"
        << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << x[i].x << ' ' << x[i].y << ' ' << x[i].z << '\n';
    out << "</DataArray>\n</Points>\n<PointData Scalars=\"radius_m\" "
           "Vectors=\"velocity_m_per_s\">\n"
        << "<DataArray type=\"Float64\" Name=\"radius_m\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << w.model().radius_m[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity_m_per_s\" "
           "NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << v[i].x << ' ' << v[i].y << ' ' << v[i].z << '\n';
    out << "</DataArray>\n</PointData>\n<Cells>\n"
        << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << i << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << i + 1 << '\n';
    out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << "1\n";  // VTK_VERTEX
    out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
  }
  commit(tmp, path);
}

void write_pvd(const std::string& path, const std::vector<VtkFrame>& frames) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
    out.precision(12);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
           "<Collection>\n";
    for (const VtkFrame& f : frames) {
      out << "<DataSet timestep=\"" << f.time_s << "\" part=\"0\" file=\"" << f.file << "\"/>\n";
    }
    out << "</Collection>\n</VTKFile>\n";
    if (!out)
      throw std::runtime_error("cannot write " + tmp);
  }
  commit(tmp, path);
}

}  // namespace wetbase::sim
