#pragma once

#include <utility>
#include <vector>

// Reading a method's zoom sweep at one kept FOV: the harness compares every method at the FOV
// asked for (--target-fov), never at whatever FOV one zoom happened to keep.
namespace dvs::bench_rm {

// The value at kept FOV `fov` along the curve of (kept FOV, value) points, one per zoom of the
// sweep (any order), linear between neighbours. Below the curve's smallest FOV the path already
// fits (a larger zoom changes nothing but the crop), so the curve extends flat; above its largest
// FOV it is NaN: the method cannot keep that much.
double value_at_fov(std::vector<std::pair<double, double>> points, double fov);

}  // namespace dvs::bench_rm
