// Vector types shared by every room of scatter: double precision Eigen value types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace scatter {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

}  // namespace scatter
