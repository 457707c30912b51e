// `contessa render`: a surface file -> a shaded PNG picture, off-screen (EGL or OSMesa).
#include <cstdio>
#include <filesystem>

#include "apps/cli_args.hpp"
#include "apps/commands.hpp"
#include "gl/camera.hpp"
#include "gl/gl_context.hpp"
#include "gl/image.hpp"
#include "gl/mesh_renderer.hpp"
#include "platform/log.hpp"
#include "recon/contour_stack_io.hpp"
#include "recon/mesh_io.hpp"
#include "recon/metrics.hpp"

namespace contessa::app {
namespace {

int report(const Error& e) {
  std::fprintf(stderr, "contessa render: %s\n", e.message.c_str());
  return exitCodeFor(e);
}

}  // namespace

int runRender(const std::vector<std::string>& argv) {
  auto parsed =
      parseArgs(argv, {"-o", "--out", "--backend", "--size", "--view", "--contours", "--samples"},
                {"--wireframe", "--quiet"});
  if (!parsed) return report(parsed.error());
  const Args& args = *parsed;
  if (args.positional.size() != 1) {
    return report(Error{ErrorCode::BadInput, "expected exactly one SURFACE.{ply,stl,obj,vtk,off}"});
  }
  auto out = args.get("-o");
  if (!out) out = args.get("--out");
  if (!out) return report(Error{ErrorCode::BadInput, "missing -o IMAGE.png"});
  const std::filesystem::path output = *out;
  if (output.extension() != ".png" && output.extension() != ".PNG") {
    return report(Error{ErrorCode::BadInput,
                        output.string() + ": the picture is written as PNG (name it .png)"});
  }
  gl::RenderOptions options;
  options.samples = 4;  // a still picture: smooth edges are worth the 1 ms
  options.wireframe = args.has("--wireframe");
  if (auto s = args.get("--size")) {
    auto size = parseSize(*s, "--size", 8192);
    if (!size) return report(size.error());
    options.width = size->width;
    options.height = size->height;
  }
  if (auto s = args.get("--samples")) {
    auto v = parseNumber(*s, "--samples", 0, 16);
    if (!v) return report(v.error());
    options.samples = static_cast<int>(*v);
  }
  gl::View view = gl::View::Iso;
  if (auto s = args.get("--view")) {
    auto v = gl::parseView(*s);
    if (!v) return report(v.error());
    view = *v;
  }
  gl::GlBackend backend = gl::GlBackend::Auto;
  if (auto s = args.get("--backend")) {
    auto b = gl::parseGlBackend(*s);
    if (!b) return report(b.error());
    backend = *b;
  }
  if (args.has("--quiet")) log::setQuiet(true);

  // Inputs first: a bad file is exit 2 whatever the machine offers.
  auto mesh = recon::readMesh(args.positional[0]);
  if (!mesh) return report(mesh.error());
  if (recon::triangleCount(*mesh) == 0) {
    return report(
        Error{ErrorCode::BadInput, args.positional[0] + ": the surface has no triangles"});
  }
  // Cull back faces only where that hides nothing: a closed surface wound outward (what
  // contessa writes); an open or inward-wound file is drawn from both sides.
  {
    const recon::MeshStats stats = recon::computeMeshStats(*mesh);
    options.cullBackFaces =
        stats.isWatertight && stats.isConsistentlyOriented && stats.volumeMl > 0.0;
    if (!options.cullBackFaces)
      log::info("render: the surface is open or wound inward; drawing both sides");
  }
  recon::ContourStack contours;
  if (auto c = args.get("--contours")) {
    std::vector<std::string> warnings;
    auto stack = recon::readContourStack(*c, &warnings);
    if (!stack) return report(stack.error());
    contours = std::move(*stack);
  }

  auto context = gl::openGlContext(backend);
  if (!context) return report(context.error());
  log::info("render: " + gl::describe((*context)->info()));
  auto renderer = gl::MeshRenderer::create(**context, options);
  if (!renderer) return report(renderer.error());
  if (auto ok = renderer->setMesh(*mesh); !ok)
    return report(ok.error().withContext(args.positional[0]));
  for (const auto& slice : contours.slices) renderer->addContours(slice);
  // Framed on what is drawn: the vertices and the contour points.
  std::vector<recon::Vec3f> framed = mesh->vertices;
  for (const auto& slice : contours.slices) {
    for (const auto& c : slice.contours) {
      for (const auto& p : c.points) framed.push_back(recon::toVec3f({p.x, p.y, slice.zMm}));
    }
  }
  const gl::Camera camera =
      gl::fitCamera(framed, view, static_cast<double>(options.width) / options.height);
  renderer->draw(camera);
  const gl::RgbaImage image = renderer->snapshot();
  if (auto made = ensureParent(output); !made) return report(made.error());
  if (auto ok = gl::writePng(image, output); !ok) return report(ok.error());
  log::info("render: " + output.string() + " (" + std::to_string(options.width) + "x" +
            std::to_string(options.height) + ", " + std::to_string(recon::triangleCount(*mesh)) +
            " triangles, " + std::to_string(renderer->samples()) + "x multisampling)");
  return 0;
}

}  // namespace contessa::app
