#include "render/renderer.h"

#include <GL/osmesa.h>  // also <GL/gl.h> and <GL/glext.h>, for the types and tokens

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace mocap {

// ---------------------------------------------------------------------------------------------
// Meshes, shading, options, part visibility

bool RenderMesh::Check(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (triangle_parts.size() != triangles.size())
    return fail("triangle_parts has " + std::to_string(triangle_parts.size()) + " entries for " +
                std::to_string(triangles.size()) + " triangles");
  if (!normals.empty() && normals.size() != vertices.size())
    return fail("normals has " + std::to_string(normals.size()) + " entries for " +
                std::to_string(vertices.size()) + " vertices");
  const auto finite = [](const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  for (size_t i = 0; i < vertices.size(); ++i)
    if (!finite(vertices[i])) return fail("vertex " + std::to_string(i) + " is not finite");
  for (size_t i = 0; i < normals.size(); ++i)
    if (!finite(normals[i])) return fail("normal " + std::to_string(i) + " is not finite");
  const auto n = static_cast<std::uint64_t>(vertices.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const std::array<std::uint32_t, 3>& tri = triangles[t];
    if (tri[0] >= n || tri[1] >= n || tri[2] >= n)
      return fail("triangle " + std::to_string(t) + " indexes a vertex beyond the " +
                  std::to_string(n) + " there are");
    const int part = index(triangle_parts[t]);
    if (part < 0 || part >= kNumBodyParts)
      return fail("triangle " + std::to_string(t) + " has no valid body part");
  }
  return true;
}

ShadingOptions::ShadingOptions() {
  // A light skin tone; the shading supplies the form.
  colours.fill(glm::vec3(0.93f, 0.76f, 0.64f));
}

ShadingOptions ShadingOptions::distinctParts() {
  ShadingOptions options;
  // Left parts warm, right parts cool, the trunk and head neutral, so that a left/right
  // swap (the front/back ambiguity of §1.8) is visible at a glance.
  const std::array<glm::vec3, kNumBodyParts> colours = {{
      {0.95f, 0.85f, 0.70f},  // head
      {0.70f, 0.70f, 0.70f},  // torso
      {0.90f, 0.20f, 0.15f},  // left upper arm
      {0.95f, 0.55f, 0.10f},  // left lower arm
      {0.95f, 0.90f, 0.15f},  // left hand
      {0.15f, 0.30f, 0.90f},  // right upper arm
      {0.15f, 0.70f, 0.90f},  // right lower arm
      {0.40f, 0.90f, 0.90f},  // right hand
      {0.65f, 0.10f, 0.35f},  // left thigh
      {0.90f, 0.40f, 0.60f},  // left shin
      {0.55f, 0.30f, 0.10f},  // left foot
      {0.10f, 0.55f, 0.25f},  // right thigh
      {0.45f, 0.85f, 0.35f},  // right shin
      {0.30f, 0.25f, 0.60f},  // right foot
  }};
  options.colours = colours;
  return options;
}

bool ShadingOptions::Check() const {
  if (!(ambient >= 0.0f && ambient <= 1.0f)) return false;
  for (const glm::vec3& c : colours)
    for (int k = 0; k < 3; ++k)
      if (!(c[k] >= 0.0f && c[k] <= 1.0f)) return false;
  return true;
}

bool RendererOptions::Check() const {
  return std::isfinite(near_mm) && std::isfinite(far_mm) && near_mm > 0.0f && far_mm > near_mm;
}

std::array<int, kNumBodyParts> partPixelCounts(const cv::Mat& part_ids) {
  if (part_ids.type() != CV_8U) throw std::invalid_argument("partPixelCounts: not a CV_8U image");
  std::array<int, 256> histogram{};
  for (int y = 0; y < part_ids.rows; ++y) {
    const std::uint8_t* row = part_ids.ptr<std::uint8_t>(y);
    for (int x = 0; x < part_ids.cols; ++x) ++histogram[row[x]];
  }
  std::array<int, kNumBodyParts> counts{};
  for (int p = 0; p < kNumBodyParts; ++p) counts[p] = histogram[partIdValue(BodyPart(p))];
  return counts;
}

std::array<bool, kNumBodyParts> visibleParts(const cv::Mat& part_ids, int min_pixels) {
  const std::array<int, kNumBodyParts> counts = partPixelCounts(part_ids);
  std::array<bool, kNumBodyParts> visible{};
  for (int p = 0; p < kNumBodyParts; ++p) visible[p] = counts[p] >= std::max(min_pixels, 1);
  return visible;
}

// ---------------------------------------------------------------------------------------------
// OpenGL

namespace {

// Every GL entry point is fetched with OSMesaGetProcAddress rather than linked: in a GStreamer
// process another library (glimagesink, Qt) may load libGL, whose gl* symbols would then shadow
// OSMesa's and dispatch to the wrong context.
#define MOCAP_GL_FUNCTIONS(X)                                  \
  X(GetString, decltype(&::glGetString))                       \
  X(GetError, decltype(&::glGetError))                         \
  X(GetIntegerv, decltype(&::glGetIntegerv))                   \
  X(Enable, decltype(&::glEnable))                             \
  X(Disable, decltype(&::glDisable))                           \
  X(Viewport, decltype(&::glViewport))                         \
  X(Scissor, decltype(&::glScissor))                           \
  X(ClearColor, decltype(&::glClearColor))                     \
  X(ClearDepth, decltype(&::glClearDepth))                     \
  X(Clear, decltype(&::glClear))                               \
  X(DepthFunc, decltype(&::glDepthFunc))                       \
  X(LogicOp, decltype(&::glLogicOp))                           \
  X(PixelStorei, decltype(&::glPixelStorei))                   \
  X(ReadPixels, decltype(&::glReadPixels))                     \
  X(FrontFace, decltype(&::glFrontFace))                       \
  X(CreateShader, PFNGLCREATESHADERPROC)                       \
  X(ShaderSource, PFNGLSHADERSOURCEPROC)                       \
  X(CompileShader, PFNGLCOMPILESHADERPROC)                     \
  X(GetShaderiv, PFNGLGETSHADERIVPROC)                         \
  X(GetShaderInfoLog, PFNGLGETSHADERINFOLOGPROC)               \
  X(DeleteShader, PFNGLDELETESHADERPROC)                       \
  X(CreateProgram, PFNGLCREATEPROGRAMPROC)                     \
  X(AttachShader, PFNGLATTACHSHADERPROC)                       \
  X(LinkProgram, PFNGLLINKPROGRAMPROC)                         \
  X(GetProgramiv, PFNGLGETPROGRAMIVPROC)                       \
  X(GetProgramInfoLog, PFNGLGETPROGRAMINFOLOGPROC)             \
  X(UseProgram, PFNGLUSEPROGRAMPROC)                           \
  X(GetUniformLocation, PFNGLGETUNIFORMLOCATIONPROC)           \
  X(Uniform1f, PFNGLUNIFORM1FPROC)                             \
  X(Uniform3fv, PFNGLUNIFORM3FVPROC)                           \
  X(UniformMatrix3fv, PFNGLUNIFORMMATRIX3FVPROC)               \
  X(UniformMatrix4fv, PFNGLUNIFORMMATRIX4FVPROC)               \
  X(GenBuffers, PFNGLGENBUFFERSPROC)                           \
  X(BindBuffer, PFNGLBINDBUFFERPROC)                           \
  X(BufferData, PFNGLBUFFERDATAPROC)                           \
  X(BufferSubData, PFNGLBUFFERSUBDATAPROC)                     \
  X(GenVertexArrays, PFNGLGENVERTEXARRAYSPROC)                 \
  X(BindVertexArray, PFNGLBINDVERTEXARRAYPROC)                 \
  X(EnableVertexAttribArray, PFNGLENABLEVERTEXATTRIBARRAYPROC) \
  X(DisableVertexAttribArray, PFNGLDISABLEVERTEXATTRIBARRAYPROC) \
  X(VertexAttribPointer, PFNGLVERTEXATTRIBPOINTERPROC)         \
  X(DrawElementsBaseVertex, PFNGLDRAWELEMENTSBASEVERTEXPROC)   \
  X(GenFramebuffers, PFNGLGENFRAMEBUFFERSPROC)                 \
  X(BindFramebuffer, PFNGLBINDFRAMEBUFFERPROC)                 \
  X(FramebufferRenderbuffer, PFNGLFRAMEBUFFERRENDERBUFFERPROC) \
  X(CheckFramebufferStatus, PFNGLCHECKFRAMEBUFFERSTATUSPROC)   \
  X(GenRenderbuffers, PFNGLGENRENDERBUFFERSPROC)               \
  X(BindRenderbuffer, PFNGLBINDRENDERBUFFERPROC)               \
  X(RenderbufferStorage, PFNGLRENDERBUFFERSTORAGEPROC)

struct Gl {
#define MOCAP_GL_MEMBER(name, type) type name = nullptr;
  MOCAP_GL_FUNCTIONS(MOCAP_GL_MEMBER)
#undef MOCAP_GL_MEMBER

  void load() {
#define MOCAP_GL_LOAD(name, type)                                          \
  name = reinterpret_cast<type>(OSMesaGetProcAddress("gl" #name));        \
  if (!name) throw std::runtime_error("Renderer: OSMesa has no gl" #name);
    MOCAP_GL_FUNCTIONS(MOCAP_GL_LOAD)
#undef MOCAP_GL_LOAD
  }
};

// OSMesa's context creation and destruction touch process-wide state (the gallium screen, the
// GL dispatch); serialise them. Rendering itself runs concurrently.
std::mutex& contextMutex() {
  static std::mutex mutex;
  return mutex;
}

// The OpenGL clip transform equivalent to the pinhole intrinsics. Window x of pixel column u's
// centre is u + ½ (OpenGL samples at pixel centres); image row v is drawn to framebuffer row v
// counted from OpenGL's bottom, so glReadPixels returns the image top row first and no flip is
// needed. Depth maps [near, far] to [−1, 1] with w = z_cam.
glm::mat4 clipFromCamera(const PinholeIntrinsics& k, double near, double far) {
  const double w = k.width, h = k.height;
  glm::dmat4 m(0.0);  // column-major: m[col][row]
  m[0][0] = 2.0 * k.fx / w;
  m[2][0] = 2.0 * (k.cx + 0.5) / w - 1.0;
  m[1][1] = 2.0 * k.fy / h;
  m[2][1] = 2.0 * (k.cy + 0.5) / h - 1.0;
  m[2][2] = (far + near) / (far - near);
  m[3][2] = -2.0 * far * near / (far - near);
  m[2][3] = 1.0;
  return glm::mat4(m);
}

const char* const kPositionVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;  // mm, world frame
uniform mat4 clip_from_world;
void main() { gl_Position = clip_from_world * vec4(position, 1.0); }
)";

const char* const kSilhouetteFragmentShader = R"(#version 330 core
layout(location = 0) out vec4 colour;
void main() { colour = vec4(1.0); }
)";

// The part is a flat vertex attribute: the renderer gives each vertex one part, duplicating
// those where parts meet, so a whole mesh is one draw. (Looking the part up per fragment by
// gl_PrimitiveID costs llvmpipe ~40% more; one draw per part costs it several times more.)
const char* const kPartIdVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;  // mm, world frame
layout(location = 2) in float part_value;  // partIdValue / 255
uniform mat4 clip_from_world;
flat out float part;
void main() {
  gl_Position = clip_from_world * vec4(position, 1.0);
  part = part_value;
}
)";

const char* const kPartIdFragmentShader = R"(#version 330 core
flat in float part;
layout(location = 0) out vec4 colour;  // an R8 target stores round(255 · part) = partIdValue
void main() { colour = vec4(part); }
)";

// Coverage: every fragment writes its part's bit, 1 << index, across the four bytes of an RGBA8
// target, and the framebuffer ORs them (glLogicOp) with no depth test: each pixel ends with the
// set of all parts whose projection covers it, hidden or not.
const char* const kPartCoverageFragmentShader = R"(#version 330 core
flat in float part;
layout(location = 0) out vec4 colour;
void main() {
  uint bit = 1u << uint(int(part * 255.0 + 0.5) - 1);
  colour = vec4(uvec4(bit, bit >> 8u, bit >> 16u, bit >> 24u) & 255u) / 255.0;
}
)";

const char* const kShadedVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;  // mm, world frame
layout(location = 1) in vec3 normal;    // world frame, any length
layout(location = 2) in float part_value;
uniform mat4 clip_from_world;
uniform mat3 cam_from_world_rotation;
uniform vec3 part_colours[14];
out vec3 cam_normal;
flat out vec3 albedo;
void main() {
  gl_Position = clip_from_world * vec4(position, 1.0);
  cam_normal = cam_from_world_rotation * normal;
  albedo = part_colours[int(part_value * 255.0 + 0.5) - 1];
}
)";

// Lambert with the light at the camera, two-sided: |n·z_cam| does not care about winding.
const char* const kShadedFragmentShader = R"(#version 330 core
uniform float ambient;
in vec3 cam_normal;
flat in vec3 albedo;
layout(location = 0) out vec4 colour;
void main() {
  float len = length(cam_normal);
  float lambert = len > 0.0 ? abs(cam_normal.z) / len : 1.0;
  colour = vec4(albedo * (ambient + (1.0 - ambient) * lambert), 1.0);
}
)";

static_assert(kNumBodyParts == 14, "kShadedVertexShader's part_colours has 14 entries");

enum Attribute : GLuint { kPosition = 0, kNormal = 1, kPart = 2 };

}  // namespace

// ---------------------------------------------------------------------------------------------
// Renderer

class Renderer::Impl {
 public:
  enum class Output { kSilhouette, kPartIds, kShaded, kPartCoverage };

  explicit Impl(const RendererOptions& options);
  ~Impl();

  std::vector<cv::Mat> render(Output output, const std::vector<const RenderMesh*>& meshes,
                              const Camera& camera, const ShadingOptions* shading);
  const std::string& driver() const { return driver_; }

 private:
  struct Program {
    GLuint id = 0;
    GLint clip_from_world = -1;
    GLint cam_from_world_rotation = -1;
    GLint part_colours = -1;
    GLint ambient = -1;
  };
  struct Framebuffer {
    GLuint fbo = 0, colour = 0, depth = 0;
    int width = 0, height = 0;
  };

  void makeCurrent();
  void releaseCurrent();
  void destroyContext();
  Program buildProgram(const char* vertex_source, const char* fragment_source);
  GLuint compile(GLenum type, const char* source);
  void validate(const std::vector<const RenderMesh*>& meshes, const Camera& camera,
                const ShadingOptions* shading) const;
  void uploadTopology(const RenderMesh& mesh);
  void ensureFramebuffer(Framebuffer& fb, GLenum colour_format, int width, int height);
  void uploadPositions(const std::vector<const RenderMesh*>& meshes, int begin, int tiles);
  void uploadParts(int tiles);
  void uploadNormals(const RenderMesh& mesh);
  void checkGlError(const char* where);

  RendererOptions options_;
  OSMesaContext context_ = nullptr;
  // The context's own (unused) framebuffer; all drawing goes to our framebuffer objects.
  std::array<std::uint8_t, 4> window_pixel_{};
  Gl gl_;
  std::string driver_;
  GLint max_framebuffer_side_ = 0;

  Program silhouette_program_, part_id_program_, shaded_program_, part_coverage_program_;
  GLuint vertex_array_ = 0, position_buffer_ = 0, normal_buffer_ = 0, part_buffer_ = 0;
  GLuint index_buffer_ = 0;
  GLsizeiptr position_capacity_ = 0;
  Framebuffer mask_fb_;  // R8: silhouettes and part IDs
  Framebuffer rgba_fb_;  // RGBA8: shaded

  // The topology last uploaded, so that a body rendered pose after pose (the usual case)
  // uploads only its vertices.
  std::vector<std::array<std::uint32_t, 3>> topology_triangles_;
  std::vector<BodyPart> topology_parts_;
  bool topology_uploaded_ = false;
  // The drawn vertices: the mesh's, one copy per part that uses it. drawn_source_[i] is the
  // mesh vertex that drawn vertex i copies.
  std::vector<std::uint32_t> drawn_source_;
  std::vector<std::uint8_t> drawn_part_;  // partIdValue of each drawn vertex
  int part_buffer_tiles_ = 0;  // copies of drawn_part_ in part_buffer_, one per tile
  GLsizei index_count_ = 0;
  std::vector<glm::vec3> staging_;         // gathered positions or normals
  std::vector<glm::vec3> normal_scratch_;  // computed normals
};

Renderer::Impl::Impl(const RendererOptions& options) : options_(options) {
  if (!options_.Check())
    throw std::invalid_argument("Renderer: invalid options (need 0 < near_mm < far_mm)");
  {
    std::lock_guard<std::mutex> lock(contextMutex());
    // No depth or stencil in the context's framebuffer: our framebuffer objects have their own.
    const int core[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                        OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = OSMesaCreateContextAttribs(core, nullptr);
  }
  if (!context_)
    throw std::runtime_error(
        "Renderer: OSMesa could not create an OpenGL 3.3 core context (is Mesa's gallium "
        "libOSMesa installed? GALLIUM_DRIVER must name llvmpipe or softpipe)");
  try {
    makeCurrent();
    gl_.load();
    driver_ = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    gl_.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_framebuffer_side_);
    GLint viewport_max[2] = {0, 0};
    gl_.GetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport_max);
    max_framebuffer_side_ = std::min({max_framebuffer_side_, viewport_max[0], viewport_max[1]});
    if (max_framebuffer_side_ <= 0) throw std::runtime_error("Renderer: no framebuffer size");

    silhouette_program_ = buildProgram(kPositionVertexShader, kSilhouetteFragmentShader);
    part_id_program_ = buildProgram(kPartIdVertexShader, kPartIdFragmentShader);
    part_coverage_program_ = buildProgram(kPartIdVertexShader, kPartCoverageFragmentShader);
    shaded_program_ = buildProgram(kShadedVertexShader, kShadedFragmentShader);

    gl_.GenVertexArrays(1, &vertex_array_);
    gl_.BindVertexArray(vertex_array_);
    gl_.GenBuffers(1, &position_buffer_);
    gl_.GenBuffers(1, &normal_buffer_);
    gl_.GenBuffers(1, &part_buffer_);
    gl_.GenBuffers(1, &index_buffer_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, normal_buffer_);
    gl_.VertexAttribPointer(kNormal, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    gl_.BindBuffer(GL_ARRAY_BUFFER, part_buffer_);
    gl_.VertexAttribPointer(kPart, 1, GL_UNSIGNED_BYTE, GL_TRUE, 1, nullptr);
    gl_.BindBuffer(GL_ARRAY_BUFFER, position_buffer_);
    gl_.VertexAttribPointer(kPosition, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    gl_.EnableVertexAttribArray(kPosition);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer_);  // part of the vertex array state

    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.DepthFunc(GL_LESS);
    gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    gl_.ClearDepth(1.0);
    gl_.Enable(GL_SCISSOR_TEST);  // keeps each tile of a batch inside its own rectangle
    // Image rows run down while OpenGL's window y runs up, so a triangle counter-clockwise as
    // the camera sees it is clockwise in window coordinates.
    gl_.FrontFace(GL_CW);
    if (options_.cull_back_faces) gl_.Enable(GL_CULL_FACE);
    checkGlError("setting up");
    releaseCurrent();
  } catch (...) {
    destroyContext();
    throw;
  }
}

Renderer::Impl::~Impl() { destroyContext(); }

void Renderer::Impl::destroyContext() {
  // Destroying the context frees every object in it (nothing is shared).
  std::lock_guard<std::mutex> lock(contextMutex());
  if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(context_);
  context_ = nullptr;
}

// Every call, not only when OSMesa says another context is current: another OpenGL library
// making its own context current on this thread would not tell OSMesa. It costs nothing
// measurable.
void Renderer::Impl::makeCurrent() {
  if (!OSMesaMakeCurrent(context_, window_pixel_.data(), GL_UNSIGNED_BYTE, 1, 1))
    throw std::runtime_error("Renderer: OSMesaMakeCurrent failed");
}

// Left current, a context is bound to a thread that may end (a GStreamer streaming thread
// does, at every state change to NULL) and then be destroyed from another: OSMesa (Mesa 22)
// then crashes in the next context's first OSMesaMakeCurrent on a new thread. So no context
// stays current between calls.
void Renderer::Impl::releaseCurrent() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

void Renderer::Impl::checkGlError(const char* where) {
  const GLenum error = gl_.GetError();
  if (error != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", error);
    throw std::runtime_error(std::string("Renderer: OpenGL error ") + code + " while " + where);
  }
}

GLuint Renderer::Impl::compile(GLenum type, const char* source) {
  const GLuint shader = gl_.CreateShader(type);
  gl_.ShaderSource(shader, 1, &source, nullptr);
  gl_.CompileShader(shader);
  GLint ok = GL_FALSE;
  gl_.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl_.GetShaderInfoLog(shader, sizeof log, nullptr, log);
    gl_.DeleteShader(shader);
    throw std::runtime_error(std::string("Renderer: shader does not compile: ") + log);
  }
  return shader;
}

Renderer::Impl::Program Renderer::Impl::buildProgram(const char* vertex_source,
                                                     const char* fragment_source) {
  const GLuint vertex = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fragment = compile(GL_FRAGMENT_SHADER, fragment_source);
  Program program;
  program.id = gl_.CreateProgram();
  gl_.AttachShader(program.id, vertex);
  gl_.AttachShader(program.id, fragment);
  gl_.LinkProgram(program.id);
  gl_.DeleteShader(vertex);
  gl_.DeleteShader(fragment);
  GLint ok = GL_FALSE;
  gl_.GetProgramiv(program.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl_.GetProgramInfoLog(program.id, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("Renderer: shaders do not link: ") + log);
  }
  program.clip_from_world = gl_.GetUniformLocation(program.id, "clip_from_world");
  program.cam_from_world_rotation = gl_.GetUniformLocation(program.id, "cam_from_world_rotation");
  program.part_colours = gl_.GetUniformLocation(program.id, "part_colours");
  program.ambient = gl_.GetUniformLocation(program.id, "ambient");
  return program;
}

void Renderer::Impl::validate(const std::vector<const RenderMesh*>& meshes, const Camera& camera,
                              const ShadingOptions* shading) const {
  if (!camera.Check())
    throw std::invalid_argument("Renderer: invalid camera (sizes in 1.." +
                                std::to_string(PinholeIntrinsics::kMaxSide) +
                                ", positive focal lengths, distance > 0, |tilt| < 90°)");
  if (camera.intrinsics.width > max_framebuffer_side_ ||
      camera.intrinsics.height > max_framebuffer_side_)
    throw std::invalid_argument("Renderer: image larger than OpenGL's limit of " +
                                std::to_string(max_framebuffer_side_) + " pixels a side");
  if (shading && !shading->Check())
    throw std::invalid_argument("Renderer: invalid shading (colours and ambient in [0, 1])");
  if (meshes.empty()) return;
  for (const RenderMesh* mesh : meshes)
    if (!mesh) throw std::invalid_argument("Renderer: null mesh");
  const RenderMesh& first = *meshes.front();
  std::string why;
  if (!first.Check(&why)) throw std::invalid_argument("Renderer: invalid mesh: " + why);
  for (size_t i = 1; i < meshes.size(); ++i) {
    const RenderMesh& mesh = *meshes[i];
    // The batch shares the first mesh's topology, which was checked; a mesh that shares its
    // vectors' storage or content only needs its vertices checked.
    const bool same_topology =
        mesh.vertices.size() == first.vertices.size() &&
        mesh.triangles.size() == first.triangles.size() &&
        mesh.triangle_parts.size() == first.triangle_parts.size() &&
        (mesh.triangles.data() == first.triangles.data() ||
         std::memcmp(mesh.triangles.data(), first.triangles.data(),
                     mesh.triangles.size() * sizeof(mesh.triangles[0])) == 0) &&
        (mesh.triangle_parts.data() == first.triangle_parts.data() ||
         std::equal(mesh.triangle_parts.begin(), mesh.triangle_parts.end(),
                    first.triangle_parts.begin()));
    if (!same_topology)
      throw std::invalid_argument("Renderer: mesh " + std::to_string(i) +
                                  " of the batch has other vertices, triangles or parts than "
                                  "mesh 0 (a batch is one body in several poses)");
    for (const glm::vec3& v : mesh.vertices)
      if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
        throw std::invalid_argument("Renderer: mesh " + std::to_string(i) +
                                    " has a vertex that is not finite");
  }
}

void Renderer::Impl::uploadTopology(const RenderMesh& mesh) {
  if (topology_uploaded_ && mesh.triangles == topology_triangles_ &&
      mesh.triangle_parts == topology_parts_)
    return;
  // One drawn vertex per (mesh vertex, part) pair in use, so that each triangle's three
  // vertices carry its part.
  constexpr std::uint32_t kUnused = ~std::uint32_t{0};
  std::vector<std::uint32_t> drawn_index(mesh.vertices.size() * kNumBodyParts, kUnused);
  std::vector<std::uint8_t> drawn_part;
  std::vector<std::array<std::uint32_t, 3>> drawn_triangles(mesh.triangles.size());
  drawn_source_.clear();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int part = index(mesh.triangle_parts[t]);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh.triangles[t][k];
      std::uint32_t& drawn = drawn_index[std::size_t{v} * kNumBodyParts + part];
      if (drawn == kUnused) {
        drawn = static_cast<std::uint32_t>(drawn_source_.size());
        drawn_source_.push_back(v);
        drawn_part.push_back(partIdValue(BodyPart(part)));
      }
      drawn_triangles[t][k] = drawn;
    }
  }
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, drawn_triangles.size() * sizeof(drawn_triangles[0]),
                 drawn_triangles.data(), GL_STATIC_DRAW);
  drawn_part_ = std::move(drawn_part);
  part_buffer_tiles_ = 0;
  index_count_ = static_cast<GLsizei>(3 * drawn_triangles.size());
  topology_triangles_ = mesh.triangles;
  topology_parts_ = mesh.triangle_parts;
  topology_uploaded_ = true;
}

void Renderer::Impl::ensureFramebuffer(Framebuffer& fb, GLenum colour_format, int width,
                                       int height) {
  if (fb.fbo && fb.width == width && fb.height >= height) {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fb.fbo);
    return;
  }
  // Grow only in height, so that alternating batch sizes do not reallocate every call.
  const int new_height = fb.width == width ? std::max(height, fb.height) : height;
  if (!fb.fbo) {
    gl_.GenFramebuffers(1, &fb.fbo);
    gl_.GenRenderbuffers(1, &fb.colour);
    gl_.GenRenderbuffers(1, &fb.depth);
  }
  gl_.BindRenderbuffer(GL_RENDERBUFFER, fb.colour);
  gl_.RenderbufferStorage(GL_RENDERBUFFER, colour_format, width, new_height);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, fb.depth);
  gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, new_height);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fb.fbo);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, fb.colour);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, fb.depth);
  const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    fb.width = fb.height = 0;
    throw std::runtime_error("Renderer: framebuffer of " + std::to_string(width) + "x" +
                             std::to_string(new_height) + " is incomplete");
  }
  fb.width = width;
  fb.height = new_height;
}

void Renderer::Impl::uploadPositions(const std::vector<const RenderMesh*>& meshes, int begin,
                                     int tiles) {
  // All positions of the pass in one upload, before any draw reads the buffer (llvmpipe would
  // otherwise flush the pending scene to update a buffer still in use).
  const std::size_t per_mesh = drawn_source_.size();
  staging_.resize(per_mesh * tiles);
  for (int t = 0; t < tiles; ++t) {
    const glm::vec3* source = meshes[begin + t]->vertices.data();
    glm::vec3* drawn = staging_.data() + t * per_mesh;
    for (std::size_t i = 0; i < per_mesh; ++i) drawn[i] = source[drawn_source_[i]];
  }
  const auto bytes = static_cast<GLsizeiptr>(staging_.size() * sizeof(glm::vec3));
  if (bytes > position_capacity_) {
    gl_.BufferData(GL_ARRAY_BUFFER, bytes, staging_.data(), GL_STREAM_DRAW);
    position_capacity_ = bytes;
  } else if (bytes > 0) {
    gl_.BufferSubData(GL_ARRAY_BUFFER, 0, bytes, staging_.data());
  }
}

void Renderer::Impl::uploadParts(int tiles) {
  if (tiles <= part_buffer_tiles_) return;
  // A tile's draw offsets every attribute by its base vertex, so the parts repeat per tile.
  std::vector<std::uint8_t> repeated;
  repeated.reserve(drawn_part_.size() * tiles);
  for (int t = 0; t < tiles; ++t) repeated.insert(repeated.end(), drawn_part_.begin(), drawn_part_.end());
  gl_.BindBuffer(GL_ARRAY_BUFFER, part_buffer_);
  gl_.BufferData(GL_ARRAY_BUFFER, repeated.size(), repeated.data(), GL_STATIC_DRAW);
  gl_.BindBuffer(GL_ARRAY_BUFFER, position_buffer_);
  part_buffer_tiles_ = tiles;
}

void Renderer::Impl::uploadNormals(const RenderMesh& mesh) {
  const std::vector<glm::vec3>* normals = &mesh.normals;
  if (mesh.normals.empty()) {
    // Area-weighted vertex normals (the cross product's length is twice the area), on the
    // mesh's own vertices so that they are smooth across part boundaries. Mixed windings may
    // cancel here and there; the two-sided lighting hides the sign otherwise.
    normal_scratch_.assign(mesh.vertices.size(), glm::vec3(0.0f));
    for (const auto& t : mesh.triangles) {
      const glm::vec3 n = glm::cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                     mesh.vertices[t[2]] - mesh.vertices[t[0]]);
      for (const std::uint32_t v : t) normal_scratch_[v] += n;
    }
    normals = &normal_scratch_;
  }
  staging_.resize(drawn_source_.size());
  for (std::size_t i = 0; i < drawn_source_.size(); ++i) staging_[i] = (*normals)[drawn_source_[i]];
  gl_.BindBuffer(GL_ARRAY_BUFFER, normal_buffer_);
  gl_.BufferData(GL_ARRAY_BUFFER, staging_.size() * sizeof(glm::vec3), staging_.data(),
                 GL_STREAM_DRAW);
  gl_.BindBuffer(GL_ARRAY_BUFFER, position_buffer_);
}

std::vector<cv::Mat> Renderer::Impl::render(Output output,
                                            const std::vector<const RenderMesh*>& meshes,
                                            const Camera& camera, const ShadingOptions* shading) {
  validate(meshes, camera, shading);
  const int width = camera.intrinsics.width, height = camera.intrinsics.height;
  const int count = static_cast<int>(meshes.size());
  const bool rgba = output == Output::kShaded || output == Output::kPartCoverage;
  cv::Mat all(count * height, width, rgba ? CV_8UC4 : CV_8U);
  std::vector<cv::Mat> images(count);
  for (int i = 0; i < count; ++i) images[i] = all.rowRange(i * height, (i + 1) * height);
  if (count == 0) return images;

  makeCurrent();
  const RenderMesh& first = *meshes.front();
  uploadTopology(first);

  const Program& program = output == Output::kSilhouette     ? silhouette_program_
                           : output == Output::kPartIds      ? part_id_program_
                           : output == Output::kPartCoverage ? part_coverage_program_
                                                             : shaded_program_;
  const bool shaded = output == Output::kShaded;
  gl_.UseProgram(program.id);
  const glm::mat4 cam_from_world = camera.camFromWorld();
  const glm::mat4 clip_from_world =
      clipFromCamera(camera.intrinsics, options_.near_mm, options_.far_mm) * cam_from_world;
  gl_.UniformMatrix4fv(program.clip_from_world, 1, GL_FALSE, &clip_from_world[0][0]);
  if (shaded) {
    const glm::mat3 rotation(cam_from_world);
    gl_.UniformMatrix3fv(program.cam_from_world_rotation, 1, GL_FALSE, &rotation[0][0]);
    gl_.Uniform3fv(program.part_colours, kNumBodyParts, &shading->colours[0][0]);
    gl_.Uniform1f(program.ambient, shading->ambient);
    uploadNormals(first);
    gl_.EnableVertexAttribArray(kNormal);
  } else {
    gl_.DisableVertexAttribArray(kNormal);
  }
  // Only what the program reads is fetched.
  if (output == Output::kSilhouette)
    gl_.DisableVertexAttribArray(kPart);
  else
    gl_.EnableVertexAttribArray(kPart);
  // A silhouette is the union of all triangles, coverage that of each part's: no depth needed.
  const bool depth = output != Output::kSilhouette && output != Output::kPartCoverage;
  if (depth)
    gl_.Enable(GL_DEPTH_TEST);
  else
    gl_.Disable(GL_DEPTH_TEST);
  if (output == Output::kPartCoverage) {
    gl_.Enable(GL_COLOR_LOGIC_OP);
    gl_.LogicOp(GL_OR);
  }

  Framebuffer& fb = rgba ? rgba_fb_ : mask_fb_;
  const int tiles_per_pass = std::max(1, max_framebuffer_side_ / height);
  for (int begin = 0; begin < count; begin += tiles_per_pass) {
    const int tiles = std::min(tiles_per_pass, count - begin);
    ensureFramebuffer(fb, rgba ? GL_RGBA8 : GL_R8, width, tiles * height);
    uploadPositions(meshes, begin, tiles);
    if (output != Output::kSilhouette) uploadParts(tiles);
    gl_.Viewport(0, 0, width, tiles * height);
    gl_.Scissor(0, 0, width, tiles * height);
    gl_.Clear(depth ? GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT : GL_COLOR_BUFFER_BIT);
    if (index_count_ > 0) {
      for (int t = 0; t < tiles; ++t) {
        gl_.Viewport(0, t * height, width, height);
        gl_.Scissor(0, t * height, width, height);
        gl_.DrawElementsBaseVertex(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr,
                                   static_cast<GLint>(t * drawn_source_.size()));
      }
    }
    // One read for the whole pass: the tiles are stacked vertically, so they are consecutive
    // rows of `all`, in order.
    gl_.ReadPixels(0, 0, width, tiles * height, rgba ? GL_RGBA : GL_RED, GL_UNSIGNED_BYTE,
                   all.ptr(begin * height));
  }
  if (output == Output::kPartCoverage) gl_.Disable(GL_COLOR_LOGIC_OP);
  checkGlError("rendering");
  releaseCurrent();
  return images;
}

Renderer::Renderer(const RendererOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Renderer::~Renderer() = default;

cv::Mat Renderer::renderSilhouette(const RenderMesh& mesh, const Camera& camera) {
  return impl_->render(Impl::Output::kSilhouette, {&mesh}, camera, nullptr).front();
}

cv::Mat Renderer::renderPartIds(const RenderMesh& mesh, const Camera& camera) {
  return impl_->render(Impl::Output::kPartIds, {&mesh}, camera, nullptr).front();
}

cv::Mat Renderer::renderPartCoverage(const RenderMesh& mesh, const Camera& camera) {
  return impl_->render(Impl::Output::kPartCoverage, {&mesh}, camera, nullptr).front();
}

std::array<int, kNumBodyParts> partCoverageCounts(const cv::Mat& coverage) {
  CV_Assert(coverage.type() == CV_8UC4);
  std::array<int, kNumBodyParts> counts{};
  for (int y = 0; y < coverage.rows; ++y) {
    const cv::Vec4b* row = coverage.ptr<cv::Vec4b>(y);
    for (int x = 0; x < coverage.cols; ++x) {
      std::uint32_t bits = row[x][0] | row[x][1] << 8 | row[x][2] << 16 | std::uint32_t(row[x][3]) << 24;
      while (bits) {
        const int p = __builtin_ctz(bits);
        if (p < kNumBodyParts) ++counts[p];
        bits &= bits - 1;
      }
    }
  }
  return counts;
}

cv::Mat Renderer::renderShaded(const RenderMesh& mesh, const Camera& camera,
                               const ShadingOptions& shading) {
  return impl_->render(Impl::Output::kShaded, {&mesh}, camera, &shading).front();
}

std::vector<cv::Mat> Renderer::renderSilhouettes(const std::vector<const RenderMesh*>& meshes,
                                                 const Camera& camera) {
  return impl_->render(Impl::Output::kSilhouette, meshes, camera, nullptr);
}

std::vector<cv::Mat> Renderer::renderPartIdImages(const std::vector<const RenderMesh*>& meshes,
                                                  const Camera& camera) {
  return impl_->render(Impl::Output::kPartIds, meshes, camera, nullptr);
}

const std::string& Renderer::driver() const { return impl_->driver(); }

}  // namespace mocap
