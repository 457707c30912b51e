#include "bench/vtk_peers.hpp"

#include <vtkCellArray.h>
#include <vtkImageData.h>
#include <vtkMarchingCubes.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStripper.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVoxelContoursToSurfaceFilter.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace contessa::bench {
namespace {

using Clock = std::chrono::steady_clock;

bool insidePolygon(const std::vector<recon::Vec2>& p, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    if ((p[i].y > y) != (p[j].y > y) &&
        x < (p[j].x - p[i].x) * (y - p[i].y) / (p[j].y - p[i].y) + p[i].x) {
      in = !in;
    }
  }
  return in;
}

recon::StripMesh toMesh(vtkPolyData* pd) {
  vtkNew<vtkTriangleFilter> tri;
  tri->SetInputData(pd);
  tri->Update();
  vtkPolyData* t = tri->GetOutput();
  recon::StripMesh m;
  for (vtkIdType i = 0; i < t->GetNumberOfPoints(); ++i) {
    double q[3];
    t->GetPoint(i, q);
    m.vertices.push_back(recon::toVec3f(recon::Vec3{q[0], q[1], q[2]}));
  }
  vtkCellArray* polys = t->GetPolys();
  vtkIdType npts = 0;
  const vtkIdType* ids = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(npts, ids);) {
    if (npts != 3) continue;
    for (int k = 0; k < 3; ++k) m.triangles.push_back(static_cast<std::uint32_t>(ids[k]));
  }
  return m;
}

double stripCost(vtkPolyData* pd) {
  vtkNew<vtkStripper> strip;
  strip->SetInputData(pd);
  strip->Update();
  vtkCellArray* strips = strip->GetOutput()->GetStrips();
  vtkCellArray* polys = strip->GetOutput()->GetPolys();
  double indices = 0.0, tris = 0.0;
  vtkIdType npts = 0;
  const vtkIdType* ids = nullptr;
  for (strips->InitTraversal(); strips->GetNextCell(npts, ids);) {
    indices += static_cast<double>(npts) + 1.0;  // + restart marker
    tris += static_cast<double>(npts - 2);
  }
  for (polys->InitTraversal(); polys->GetNextCell(npts, ids);) {
    indices += 3.0;
    tris += 1.0;
  }
  return tris > 0 ? indices / tris : 0.0;
}

}  // namespace

PeerResult runVtkMarchingCubes(const recon::ContourStack& stack, double voxel, int repeats) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : stack.slices)
    for (const auto& c : s.contours)
      for (const auto& p : c.points) {
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
        y1 = std::max(y1, p.y);
      }
  const std::size_t ns = stack.slices.size();
  const double first = stack.slices.front().zMm, last = stack.slices.back().zMm;
  const double half = ns > 1 ? 0.5 * (last - first) / static_cast<double>(ns - 1) : 1.0;
  const double z0 = first - half, z1 = last + half;
  const double pad = 2.0 * voxel;
  const int nx = static_cast<int>((x1 - x0 + 2 * pad) / voxel) + 1;
  const int ny = static_cast<int>((y1 - y0 + 2 * pad) / voxel) + 1;
  const int nz = static_cast<int>((z1 - z0 + 2 * pad) / voxel) + 1;
  vtkNew<vtkImageData> img;
  img->SetDimensions(nx, ny, nz);
  img->SetSpacing(voxel, voxel, voxel);
  img->SetOrigin(x0 - pad, y0 - pad, z0 - pad);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
  for (int k = 0; k < nz; ++k) {
    const double z = z0 - pad + k * voxel;
    // The slab a voxel lies in: the nearest slice (nothing outside [z0, z1]).
    std::size_t best = 0;
    for (std::size_t s = 1; s < ns; ++s)
      if (std::abs(stack.slices[s].zMm - z) < std::abs(stack.slices[best].zMm - z)) best = s;
    const bool inStack = z >= z0 && z <= z1;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        bool in = false;
        if (inStack)
          for (const auto& c : stack.slices[best].contours)
            in = in != insidePolygon(c.points, x0 - pad + i * voxel, y0 - pad + j * voxel);
        px[(static_cast<std::size_t>(k) * ny + j) * nx + i] = in ? 1 : 0;
      }
  }
  PeerResult r;
  r.ms = 1e300;
  vtkSmartPointer<vtkPolyData> out;
  for (int rep = 0; rep < repeats; ++rep) {
    vtkNew<vtkMarchingCubes> mc;
    mc->SetInputData(img);
    mc->SetValue(0, 0.5);
    mc->ComputeNormalsOff();
    mc->ComputeGradientsOff();
    mc->ComputeScalarsOff();
    const auto t0 = Clock::now();
    mc->Update();
    const auto t1 = Clock::now();
    r.ms = std::min(r.ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    out = mc->GetOutput();
  }
  r.mesh = toMesh(out);
  r.stripIndicesPerTriangle = stripCost(out);
  return r;
}

PeerResult runVtkVoxelContours(const recon::ContourStack& stack, int repeats) {
  // The filter's contract: contours as polys on integer coordinates, sampled 1x1x1, in
  // increasing z; Spacing scales the result. So x, y go to a 0.5 mm grid and z to the slice
  // index (the stacks here are evenly spaced), and the output is moved back afterwards.
  const double grid = 0.5;
  double x0 = 1e300, y0 = 1e300;
  for (const auto& sl : stack.slices)
    for (const auto& c : sl.contours)
      for (const auto& p : c.points) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
  x0 -= 2.0;
  y0 -= 2.0;
  const std::size_t ns = stack.slices.size();
  const double z0 = stack.slices.front().zMm;
  const double dz = ns > 1 ? (stack.slices.back().zMm - z0) / static_cast<double>(ns - 1) : 1.0;
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> polys;
  for (std::size_t k = 0; k < ns; ++k)
    for (const auto& c : stack.slices[k].contours) {
      polys->InsertNextCell(static_cast<int>(c.points.size()));
      for (const auto& p : c.points) {
        polys->InsertCellPoint(pts->InsertNextPoint(
            std::round((p.x - x0) / grid), std::round((p.y - y0) / grid), static_cast<double>(k)));
      }
    }
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  PeerResult r;
  r.ms = 1e300;
  vtkSmartPointer<vtkPolyData> out;
  for (int rep = 0; rep < repeats; ++rep) {
    vtkNew<vtkVoxelContoursToSurfaceFilter> f;
    f->SetInputData(pd);
    f->SetSpacing(grid, grid, dz);
    const auto t0 = Clock::now();
    f->Update();
    const auto t1 = Clock::now();
    r.ms = std::min(r.ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    out = f->GetOutput();
  }
  r.mesh = toMesh(out);
  for (recon::Vec3f& v : r.mesh.vertices) {
    v.x += static_cast<float>(x0);
    v.y += static_cast<float>(y0);
    v.z += static_cast<float>(z0);
  }
  r.stripIndicesPerTriangle = stripCost(out);
  return r;
}

}  // namespace contessa::bench
