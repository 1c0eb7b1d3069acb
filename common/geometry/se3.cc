#include "common/geometry/se3.h"

#include <cmath>

namespace losae::geometry {
namespace {

Quat Multiply(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Vec3 Rotate(const Quat& q, const Vec3& v) {
  const Quat p = {0, v.x, v.y, v.z};
  const Quat r = Multiply(Multiply(q, p), {q.w, -q.x, -q.y, -q.z});
  return {r.x, r.y, r.z};
}

}  // namespace

Quat Normalized(const Quat& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (n <= 0) return {};
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Se3 Se3::FromYaw(double x, double y, double z, double yaw) {
  return {{x, y, z}, {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)}};
}

Se3 Se3::FromMatrix(const Vec3& t, const std::array<double, 9>& m) {
  // Shepperd's method: pick the largest diagonal term for numerical stability.
  const double trace = m[0] + m[4] + m[8];
  Quat q;
  if (trace > 0) {
    const double s = std::sqrt(trace + 1.0) * 2;
    q = {0.25 * s, (m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s};
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const double s = std::sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
    q = {(m[7] - m[5]) / s, 0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s};
  } else if (m[4] > m[8]) {
    const double s = std::sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
    q = {(m[2] - m[6]) / s, (m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
    q = {(m[3] - m[1]) / s, (m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s};
  }
  return {t, Normalized(q)};
}

std::array<double, 9> Se3::Matrix() const {
  const Quat n = Normalized(q);
  const double w = n.w, x = n.x, y = n.y, z = n.z;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

Se3 Se3::operator*(const Se3& other) const {
  const Vec3 moved = Rotate(q, other.t);
  return {{t.x + moved.x, t.y + moved.y, t.z + moved.z}, Normalized(Multiply(q, other.q))};
}

Se3 Se3::Inverse() const {
  const Quat inverse = {q.w, -q.x, -q.y, -q.z};
  const Vec3 back = Rotate(inverse, t);
  return {{-back.x, -back.y, -back.z}, inverse};
}

Vec3 Se3::Apply(const Vec3& p) const {
  const Vec3 r = Rotate(q, p);
  return {t.x + r.x, t.y + r.y, t.z + r.z};
}

double Se3::Yaw() const {
  const Vec3 x_axis = Rotate(q, {1, 0, 0});
  return std::atan2(x_axis.y, x_axis.x);
}

}  // namespace losae::geometry
