// Rigid transforms (a_T_b: the pose of frame b in frame a) with unit quaternions, for the Spot
// frame trees (odom, body, hand, camera).
#ifndef LOSAE_COMMON_GEOMETRY_SE3_H_
#define LOSAE_COMMON_GEOMETRY_SE3_H_

#include <array>

namespace losae::geometry {

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

struct Quat {
  double w = 1;
  double x = 0;
  double y = 0;
  double z = 0;
};

struct Se3 {
  Vec3 t;
  Quat q;

  static Se3 FromYaw(double x, double y, double z, double yaw);
  // From a row-major rotation matrix (columns: the child's axes in the parent).
  static Se3 FromMatrix(const Vec3& t, const std::array<double, 9>& r);
  std::array<double, 9> Matrix() const;

  Se3 operator*(const Se3& other) const;  // a_T_b * b_T_c = a_T_c
  Se3 Inverse() const;
  Vec3 Apply(const Vec3& p) const;
  // Heading of the child's x axis in the parent's x-y plane.
  double Yaw() const;
};

Quat Normalized(const Quat& q);

}  // namespace losae::geometry

#endif  // LOSAE_COMMON_GEOMETRY_SE3_H_
