// contessa::gl — draws a growing StripMesh, shaded, off-screen.
//
// The whole mesh is three draw calls whatever its size: every strip in one
// glDrawElements(GL_TRIANGLE_STRIP) (strips joined by GL_PRIMITIVE_RESTART_FIXED_INDEX, the
// StripMesh layout as is), every fan in one GL_TRIANGLE_FAN call the same way, the loose
// triangles in one GL_TRIANGLES call (a cache-ordered triangle list is drawn through this one:
// see vertex_cache.hpp). Optional wireframe (triangle edges as GL_LINES) and the input contours
// (GL_LINE_LOOP) are drawn over the shading.
//
// Incremental: append(MeshDelta) mirrors SurfaceBuilder::addSlice/replaceSlice. It writes only
// the new vertices and indices at the ends of pre-allocated GPU buffers that grow
// geometrically (copied on the GPU when they grow), overwrites only the cleared ranges (the
// caps a slice replaces), and re-sends only the normals of the vertices whose triangles
// changed. Per-vertex normals are the area-weighted sums of the adjacent face normals, kept
// up to date by adding the new triangles' face normals and subtracting the removed ones'; the
// shader normalises them. Cost of an append: O(delta + the strips it touches), never O(mesh).
//
// Shading: Blinn-Phong, a key light from the upper left and a weak fill, on white, colours
// chosen to read well in print; back faces culled (RenderOptions::cullBackFaces) or, when
// not, drawn in a grey-blue (the inside of an open surface).
//
// Thread rules: a MeshRenderer belongs to its GlContext and to the thread where that context is
// current; every call must come from that thread. Movable, not copyable or assignable; destroy it
// before its context (the destructor makes its context current to delete its GL objects).
// Memory: a CPU mirror of the mesh (mesh()) and the GPU buffers, both grown geometrically, so
// append() allocates now and then (amortised): call it from a render thread, not from the
// acquisition thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gl/camera.hpp"
#include "gl/detail/gl_object.hpp"
#include "gl/detail/gpu_buffer.hpp"
#include "gl/detail/render_target.hpp"
#include "gl/gl_context.hpp"
#include "gl/image.hpp"
#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::gl {

/// An sRGB colour, each channel 0..1.
struct Rgb {
  float r = 0.0F;
  float g = 0.0F;
  float b = 0.0F;
  friend constexpr bool operator==(const Rgb&, const Rgb&) = default;
};

struct RenderOptions {
  int width = 512;  ///< picture size, pixels (1..8192)
  int height = 512;
  /// Multisampling (clamped to the implementation's maximum; 0 or 1: none). None by default:
  /// a live view redraws every slice within its budget (llvmpipe, 512x512, prostate-sized:
  /// 0.8 ms without, 1.9 ms with 4x); still pictures (`contessa render`) use 4.
  int samples = 0;
  bool wireframe = false;  ///< keep triangle edges (costs 2 line indices per mesh index)
  /// Skip faces seen from behind (GL_CULL_FACE): right for closed, outward surfaces (every
  /// SurfaceBuilder mesh), half the fragment work; turn off for open or inward-wound meshes.
  bool cullBackFaces = true;
  Rgb background{1.0F, 1.0F, 1.0F};
  Rgb surface{0.80F, 0.52F, 0.42F};
  Rgb backFace{0.55F, 0.58F, 0.66F};
  Rgb wire{0.18F, 0.18F, 0.20F};
  Rgb contour{0.05F, 0.28F, 0.80F};
};

class MeshRenderer {
 public:
  /// A renderer drawing into its own `width` x `height` framebuffer of `context`, which must be
  /// current on the calling thread and outlive the renderer.
  /// Errors: BadInput for a size outside 1..8192; Device when the shaders do not compile or the
  /// framebuffer is incomplete (message has the driver's log).
  [[nodiscard]] static Expected<MeshRenderer> create(GlContext& context,
                                                     const RenderOptions& options);

  /// Movable (into an Expected, a member), not assignable: assigning would delete the old GL
  /// objects in whatever context happens to be current.
  MeshRenderer(MeshRenderer&&) noexcept = default;
  MeshRenderer& operator=(MeshRenderer&&) = delete;
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;
  ~MeshRenderer() = default;

  /// Replaces the mesh (the one full upload). Errors: BadInput naming the first index past the
  /// vertex array or a non-finite vertex; the previous mesh stays then.
  [[nodiscard]] Expected<void> setMesh(const recon::StripMesh& mesh);

  /// Applies one delta (recon::MeshDelta's order: clear, truncate, append), uploading only what
  /// it changed. Errors: BadInput when the delta does not fit the mesh (keep sizes past the
  /// arrays, cleared ranges past the keep sizes, an index past the vertex array); nothing is
  /// changed then.
  [[nodiscard]] Expected<void> append(const recon::MeshDelta& delta);

  /// Adds one slice's contours (closed polylines at z = slice.zMm) to the contour overlay.
  void addContours(const recon::SliceContours& slice);
  void clearContours();

  /// Draws the mesh (and overlays) as `camera` sees it into the framebuffer.
  void draw(const Camera& camera);
  /// Waits until the GPU has finished drawing (for timing).
  void finish() const;
  /// Reads back the last draw, top row first.
  [[nodiscard]] RgbaImage snapshot() const;

  /// The CPU mirror of what is on the GPU (what append/setMesh built).
  [[nodiscard]] const recon::StripMesh& mesh() const { return mesh_; }
  /// Box of every vertex ever drawn (mm); fits a camera (fitCamera).
  [[nodiscard]] const Bounds& bounds() const { return bounds_; }
  /// Bytes sent from the CPU to the GPU since create() (vertices, normals, indices, lines,
  /// contours): what the tests check to see that an append uploads only its delta.
  [[nodiscard]] std::size_t uploadedBytes() const;
  [[nodiscard]] const RenderOptions& options() const { return options_; }
  [[nodiscard]] int samples() const { return target_.samples(); }

 private:
  enum class Kind { Strips = 0, Fans = 1, Triangles = 2 };
  MeshRenderer(GlContext& context, const RenderOptions& options, detail::RenderTarget target);

  std::vector<std::uint32_t>& indices(Kind kind);
  void accumulate(Kind kind, std::size_t lo, std::size_t hi, float sign);
  void rebuildLines(Kind kind, std::size_t lo, std::size_t hi);
  void uploadIndices(Kind kind, std::size_t lo, std::size_t hi);
  void clearRange(Kind kind, std::size_t begin, std::size_t end);
  std::size_t tailStart(Kind kind, std::size_t keep);
  void cutTail(Kind kind, std::size_t keep);
  void appendTail(Kind kind, std::span<const std::uint32_t> tail);
  void applyVertices(std::size_t keep, std::span<const recon::Vec3f> added);
  void uploadTouchedNormals();

  GlContext* context_ = nullptr;
  const GlApi* api_ = nullptr;
  RenderOptions options_;
  detail::RenderTarget target_;
  detail::GlProgram program_;
  GLint uModelView_ = -1, uProjection_ = -1, uMode_ = -1, uColor_ = -1, uBackColor_ = -1,
        uLight_ = -1;
  detail::GlVertexArray meshVao_, contourVao_;
  detail::GpuBuffer positions_, normals_;
  detail::GpuBuffer indexBuffers_[3];
  detail::GpuBuffer lineBuffers_[3];
  detail::GpuBuffer contourPositions_, contourIndices_;

  recon::StripMesh mesh_;
  std::vector<recon::Vec3f> normalSum_;
  std::vector<std::uint32_t> lines_[3];
  std::vector<std::uint32_t> touched_;
  std::vector<recon::Vec3f> contourPoints_;
  std::vector<std::uint32_t> contourIndex_;
  Bounds bounds_;
  // Declared last, so destroyed first: makes the context current before the GL objects above
  // are deleted (another context may have been made current since).
  detail::CurrentOnDestroy current_;
};

}  // namespace contessa::gl
