#pragma once
// A 3-vector and the cell matrix type used across the engine. Eigen's fixed-size types are
// value types with no heap allocation, so they are safe in the step loop.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace flowarrest {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

}  // namespace flowarrest
