#include "render/camera.h"

#include <cmath>

namespace mocap {

bool PinholeIntrinsics::Check() const {
  return width > 0 && height > 0 && width <= kMaxSide && height <= kMaxSide &&
         std::isfinite(fx) && std::isfinite(fy) && fx > 0.0f && fy > 0.0f && std::isfinite(cx) &&
         std::isfinite(cy);
}

PinholeIntrinsics PinholeIntrinsics::scaled(int new_width, int new_height) const {
  PinholeIntrinsics out = *this;
  const float sx = static_cast<float>(new_width) / static_cast<float>(width);
  const float sy = static_cast<float>(new_height) / static_cast<float>(height);
  out.width = new_width;
  out.height = new_height;
  out.fx = fx * sx;
  out.fy = fy * sy;
  // Pixel centres sit half a pixel inside the image edge at every resolution.
  out.cx = (cx + 0.5f) * sx - 0.5f;
  out.cy = (cy + 0.5f) * sy - 0.5f;
  return out;
}

bool CameraPlacement::Check() const {
  return std::isfinite(height) && std::isfinite(distance) && std::isfinite(tilt) &&
         std::isfinite(lateral) && distance > 0.0f && std::fabs(tilt) < 90.0f;
}

Camera Camera::standard(int width, int height) {
  Camera camera;
  if (width != camera.intrinsics.width || height != camera.intrinsics.height)
    camera.intrinsics = camera.intrinsics.scaled(width, height);
  return camera;
}

bool Camera::Check() const { return intrinsics.Check() && placement.Check(); }

glm::vec3 Camera::centre() const {
  return glm::vec3(placement.lateral, placement.height, placement.distance);
}

glm::mat4 Camera::camFromWorld() const {
  const float t = glm::radians(placement.tilt);
  const float s = std::sin(t), c = std::cos(t);
  // The camera's axes in world coordinates: x along world +x; forward is −z pitched down by t;
  // down completes the right-handed frame (x = down × forward).
  const glm::vec3 right(1.0f, 0.0f, 0.0f);
  const glm::vec3 down(0.0f, -c, s);
  const glm::vec3 forward(0.0f, -s, -c);
  const glm::vec3 eye = centre();
  glm::mat4 m(1.0f);  // glm is column-major: m[col][row]
  for (int col = 0; col < 3; ++col) {
    m[col][0] = right[col];
    m[col][1] = down[col];
    m[col][2] = forward[col];
  }
  m[3][0] = -glm::dot(right, eye);
  m[3][1] = -glm::dot(down, eye);
  m[3][2] = -glm::dot(forward, eye);
  return m;
}

glm::vec3 Camera::toCamera(const glm::vec3& world) const {
  return glm::vec3(camFromWorld() * glm::vec4(world, 1.0f));
}

glm::vec2 Camera::projectCamera(const glm::vec3& cam) const {
  return glm::vec2(intrinsics.fx * cam.x / cam.z + intrinsics.cx,
                   intrinsics.fy * cam.y / cam.z + intrinsics.cy);
}

glm::vec2 Camera::project(const glm::vec3& world) const { return projectCamera(toCamera(world)); }

Camera Camera::scaled(int new_width, int new_height) const {
  Camera out = *this;
  out.intrinsics = intrinsics.scaled(new_width, new_height);
  return out;
}

}  // namespace mocap
