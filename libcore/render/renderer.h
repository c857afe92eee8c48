// Offscreen rendering of a body mesh seen by a pinhole Camera, with OSMesa (Mesa's software
// OpenGL; no display, no GPU, no window system needed): the binary silhouettes the tree is built
// from (DESIGN.md §1.3), the part-ID image of the occlusion test (§1.5, eq. 9), and a shaded
// picture for poseoverlay and mocapsrc.
//
// Image conventions. Every output has the camera's size, row 0 at the top, and pixel (i, j)
// covered when its centre (u, v) = (i, j) in Camera::project's coordinates lies inside a
// projected triangle (OpenGL's rasterisation rule; no antialiasing). Hence the shaded image's
// alpha is 0 or 255 only, and premultiplied and straight alpha are the same image.
//
// Threads. An OpenGL context is current per thread, so a Renderer must be used by one thread at
// a time; give each thread its own Renderer (they may run concurrently). Each call makes the
// renderer's context current on the calling thread and leaves it so.
//
// Headless machines (CI runs as root without a display): OSMesa needs neither X nor a GPU; the
// package is libosmesa6 (libosmesa6-dev to build), and nothing else needs installing or
// setting. Mesa's environment is honoured, read once when the process creates its first
// context: GALLIUM_DRIVER=llvmpipe (the default: JIT-compiled, multi-threaded) or softpipe
// (slow, for comparison); LP_NUM_THREADS, llvmpipe's rasteriser threads (default: one per CPU).
//
// Speed (render_bench; Debian 12's Mesa 22.3 llvmpipe, 2 cores, proxy741's 1,460 triangles,
// 320×240): with LP_NUM_THREADS=0 a silhouette costs ~0.27 ms of CPU, a part-ID image ~0.29,
// a shaded one ~0.33 (one thread ~3,500 silhouettes/s, two ~5,400/s); with llvmpipe's default
// rasteriser threads ~0.45 ms (~2,200/s and ~4,000/s): at these sizes handing each frame to
// other threads costs more than it saves, so set LP_NUM_THREADS=0 in programs that render a
// lot (the library leaves the environment alone). cull_back_faces roughly halves the cost.
// Batches save little: the cost is in vertex processing, binning and rasterising, not in the
// per-call synchronisation. With many tiles, glibc may also trim and re-fault llvmpipe's
// per-frame memory every frame (M_TRIM_THRESHOLD; see render_bench --keep-heap).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "body/skeleton.h"
#include "render/camera.h"

namespace mocap {

/// @brief A triangle mesh to render, in world millimetres (the frame of body/pose.h).
struct RenderMesh {
  std::vector<glm::vec3> vertices;
  /// Vertex indices, three per triangle; either winding (nothing is culled). The same types as
  /// BodyModel's, so a posed body converts by copying.
  std::vector<std::array<std::uint32_t, 3>> triangles;
  /// The body part of each triangle (same length as `triangles`).
  std::vector<BodyPart> triangle_parts;
  /// Optional normals for shading, one per vertex (either orientation: the lighting is
  /// two-sided); when empty the renderer uses area-weighted averages of the triangle normals.
  /// Only renderShaded uses them.
  std::vector<glm::vec3> normals;

  /// @brief Consistent sizes, indices in range, parts valid, vertices finite. On failure `why`
  /// (when given) says what is wrong.
  bool Check(std::string* why = nullptr) const;
};

/// @brief Colours and light of the shaded image: Lambert with one light at the camera
/// ("head-on"), two-sided, so the intensity is ambient + (1 − ambient)·|n·z_cam|.
struct ShadingOptions {
  /// RGB in [0, 1] for each body part (by index(BodyPart)); all skin by default.
  std::array<glm::vec3, kNumBodyParts> colours;
  float ambient = 0.3f;  ///< the light a surface seen edge-on still gets, in [0, 1]

  ShadingOptions();
  /// @brief Each part its own, clearly distinct colour (for debugging and overlays).
  static ShadingOptions distinctParts();
  bool Check() const;
};

/// @brief Clipping range of the renderer (the pinhole model itself has none).
struct RendererOptions {
  float near_mm = 100.0f;     ///< geometry closer to the camera than this is clipped
  float far_mm = 100000.0f;   ///< and farther than this
  /// Skip triangles that are clockwise as the camera sees them, i.e. facing away for a mesh
  /// wound counter-clockwise seen from outside (as BodyModel's is): up to twice as fast.
  /// Exact for a closed mesh — each pixel of it is covered by a front face. Off by default: a
  /// mesh with holes, or with parts wound the other way, shows holes or insides (proxy741's
  /// eye and mouth openings lose about one silhouette pixel a pose at 320×240).
  bool cull_back_faces = false;
  bool Check() const;
};

/// Part-ID image values: 0 is background, 1 + index(part) a body part.
inline constexpr std::uint8_t kPartIdBackground = 0;
inline constexpr std::uint8_t partIdValue(BodyPart part) {
  return static_cast<std::uint8_t>(1 + index(part));
}

/// @brief How many pixels of a part-ID image (CV_8U) show each part.
std::array<int, kNumBodyParts> partPixelCounts(const cv::Mat& part_ids);

/// @brief Which parts are visible: those covering at least `min_pixels` pixels of the part-ID
/// image. The rest are the occluded parts of DESIGN.md §1.5 ("a part whose projection is
/// assigned to no pixel", eq. 9) — hidden behind another part or outside the image.
std::array<bool, kNumBodyParts> visibleParts(const cv::Mat& part_ids, int min_pixels = 1);

/// @brief How many pixels of a coverage image (Renderer::renderPartCoverage) each part's
/// projection covers, whether it is seen there or hidden behind another part.
std::array<int, kNumBodyParts> partCoverageCounts(const cv::Mat& coverage);

/// @brief An offscreen OSMesa renderer (see the header for threads and the environment).
///
/// Errors: invalid meshes, cameras or options throw std::invalid_argument; a failure of
/// OSMesa/OpenGL (no context, no framebuffer) throws std::runtime_error. The renderer stays
/// usable after an invalid_argument.
class Renderer {
 public:
  /// @brief Creates the OSMesa context (OpenGL 3.3 core) and the shaders.
  /// @throws std::runtime_error when OSMesa cannot create a context.
  explicit Renderer(const RendererOptions& options = RendererOptions());
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// @brief The binary silhouette: CV_8U, 255 where the body is, 0 elsewhere.
  cv::Mat renderSilhouette(const RenderMesh& mesh, const Camera& camera);

  /// @brief The part-ID image: CV_8U, partIdValue(part) of the front-most surface at each
  /// pixel, kPartIdBackground where there is none.
  cv::Mat renderPartIds(const RenderMesh& mesh, const Camera& camera);

  /// @brief The coverage image: CV_8UC4, at each pixel the set of parts whose projection
  /// covers it, seen or hidden — bit index(part) of the pixel's four bytes read as a
  /// little-endian 32-bit word (partCoverageCounts counts them).
  cv::Mat renderPartCoverage(const RenderMesh& mesh, const Camera& camera);

  /// @brief The shaded picture: CV_8UC4 in R, G, B, A byte order (GStreamer's RGBA, not
  /// OpenCV's BGR), alpha 255 on the body and (0, 0, 0, 0) elsewhere.
  cv::Mat renderShaded(const RenderMesh& mesh, const Camera& camera,
                       const ShadingOptions& shading = ShadingOptions());

  /// @brief Silhouettes of several meshes at once — the same body (same vertex count,
  /// triangles and parts) in different poses, as the tree builder renders them. They are
  /// drawn as tiles of one framebuffer and read back together: one call, one allocation, one
  /// synchronisation (see the header for what that saves). The results are disjoint row
  /// ranges of one allocation, each continuous. They equal one renderSilhouette per mesh but
  /// for a rare edge pixel: a tile's window coordinates are offset by its place in the
  /// framebuffer, which can round an edge passing exactly through a pixel centre the other way.
  std::vector<cv::Mat> renderSilhouettes(const std::vector<const RenderMesh*>& meshes,
                                         const Camera& camera);

  /// @brief Part-ID images of several meshes at once, as renderSilhouettes. Labels may also
  /// differ from renderPartIds' in a few pixels where two parts' surfaces meet (a depth
  /// near-tie broken the other way).
  std::vector<cv::Mat> renderPartIdImages(const std::vector<const RenderMesh*>& meshes,
                                          const Camera& camera);

  /// @brief The OpenGL renderer string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& driver() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap
