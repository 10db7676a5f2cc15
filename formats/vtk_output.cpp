#include "formats/vtk_output.hpp"
#include <cstring>
#include <cerrno>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace formats {

using common::Vec3;
using sim::GrainState;
using sim::ParticleArrays;
using sim::Wall;
using sim::WallShape;

VtkSeries::VtkSeries(std::string dir, std::string stem) : dir_(std::move(dir)), stem_(std::move(stem)) {}

namespace {
std::FILE* open_or_throw(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path + " (" + std::strerror(errno) + ")");
  return f;
}
}  // namespace

void VtkSeries::write_frame(const DemSystem& sys) { write_frame(sys, sys.time()); }

void VtkSeries::repeat_frame(double time) {
  if (files_ == 0) return;
  times_.push_back(time);
  file_of_.push_back(static_cast<double>(files_ - 1));
  write_pvd();
}

void VtkSeries::resume(std::vector<double> times, std::vector<double> files) {
  times_ = std::move(times);
  file_of_ = std::move(files);
  if (file_of_.size() != times_.size()) {  // a series of one entry per frame
    file_of_.clear();
    for (std::size_t k = 0; k < times_.size(); ++k) file_of_.push_back(static_cast<double>(k));
  }
  files_ = file_of_.empty() ? 0 : static_cast<std::size_t>(file_of_.back()) + 1;
  write_pvd();
}

void VtkSeries::write_frame(const DemSystem& sys, double time) {
  const ParticleArrays& p = sys.particles();
  const std::size_t n = p.size();
  const std::string name = stem_ + "_" + std::to_string(files_) + ".vtp";
  std::FILE* f = open_or_throw(dir_ + "/" + name);
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
  std::fprintf(f, "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n", n, n);
  std::fprintf(f, "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%.9g\n", p.radius[i]);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%.9g %.9g %.9g\n", p.vx[i], p.vy[i], p.vz[i]);
  // Contact force: the total force less gravity. A sleeping grain's frozen
  // contacts are not re-evaluated, but it is at rest: they hold it against
  // gravity and its awake neighbours, so all its contacts together carry
  // exactly its weight.
  const Vec3 g = sys.settings().gravity;
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"contact_force\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i)
    std::fprintf(f, "%.9g\n", sys.state(i) == GrainState::Asleep ? norm(g) * p.mass[i] : norm(p.force(i) - g * p.mass[i]));
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"sleeping\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%d\n", sys.state(i) == GrainState::Asleep ? 1 : 0);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"in_flight\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%d\n", sys.state(i) == GrainState::Ballistic ? 1 : 0);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%lld\n", static_cast<long long>(p.id[i]));
  std::fprintf(f, "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%.9g %.9g %.9g\n", p.x[i], p.y[i], p.z[i]);
  std::fprintf(f, "</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%zu\n", i);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < n; ++i) std::fprintf(f, "%zu\n", i + 1);
  std::fprintf(f, "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
  std::fclose(f);
  times_.push_back(time);
  file_of_.push_back(static_cast<double>(files_++));
  write_pvd();
}

void VtkSeries::write_pvd() const {
  std::FILE* f = open_or_throw(dir_ + "/" + stem_ + ".pvd");
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
  for (std::size_t k = 0; k < times_.size(); ++k)
    std::fprintf(f, "<DataSet timestep=\"%.9g\" file=\"%s_%zu.vtp\"/>\n", times_[k], stem_.c_str(),
                 static_cast<std::size_t>(file_of_[k]));
  std::fprintf(f, "</Collection>\n</VTKFile>\n");
  std::fclose(f);
}

void VtkSeries::write_walls(const DemSystem& sys, double extent, double z_lo, double z_hi) const {
  std::vector<Vec3> pts;
  std::vector<std::vector<int>> polys;
  for (const Wall& w : sys.walls()) {
    const Vec3 a = w.direction;
    // Two unit vectors spanning the plane normal to the wall direction.
    const Vec3 t0 = std::fabs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 u = cross(a, t0);
    u *= 1.0 / norm(u);
    const Vec3 v = cross(a, u);
    if (w.shape == WallShape::Plane) {
      const int b = static_cast<int>(pts.size());
      for (const auto& [s, t] : {std::pair{-1, -1}, std::pair{1, -1}, std::pair{1, 1}, std::pair{-1, 1}})
        pts.push_back(w.point + u * (s * extent) + v * (t * extent));
      polys.push_back({b, b + 1, b + 2, b + 3});
    } else {
      const double lo = std::max(w.axial_min, z_lo), hi = std::min(w.axial_max, z_hi);
      const int seg = 48, b = static_cast<int>(pts.size());
      for (int k = 0; k < seg; ++k) {
        const double phi = 2 * M_PI * k / seg;
        const Vec3 rim = (u * std::cos(phi) + v * std::sin(phi)) * w.radius;
        pts.push_back(w.point + a * lo + rim);
        pts.push_back(w.point + a * hi + rim);
      }
      for (int k = 0; k < seg; ++k) {
        const int k1 = (k + 1) % seg;
        polys.push_back({b + 2 * k, b + 2 * k1, b + 2 * k1 + 1, b + 2 * k + 1});
      }
    }
  }
  std::FILE* f = open_or_throw(dir_ + "/walls.vtp");
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
  std::fprintf(f, "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"%zu\">\n",
               pts.size(), polys.size());
  std::fprintf(f, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (const Vec3& q : pts) std::fprintf(f, "%.9g %.9g %.9g\n", q.x, q.y, q.z);
  std::fprintf(f, "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const auto& poly : polys)
    for (int i : poly) std::fprintf(f, "%d\n", i);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  std::size_t off = 0;
  for (const auto& poly : polys) std::fprintf(f, "%zu\n", off += poly.size());
  std::fprintf(f, "</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
  std::fclose(f);
}

}  // namespace formats
