#pragma once

#include <string>
#include <vector>

#include "dvs/core/horizon/horizon_lock.hpp"
#include "dvs/core/lens/lens_profile.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/recording/recording.hpp"

// What the tools' lens and horizon options mean, in one place (dvs_run, dvs_sync, dvs_synth), so
// that each front only declares the option and calls these.
namespace dvs::video {

// --lens FILE: a Gyroflow lens profile, scaled to a w x h video (the aspect ratio must match).
// Throws std::runtime_error "--lens FILE: ..." naming the field or the sizes.
core::LensModel lens_option(const std::string& file, int w, int h);

// The lens profile file a log names (`lensprofile` key), when it is one: a name ending in .json
// that exists as given or relative to the log's folder (dvs_synth writes NAME.lens.json and names
// it). Empty otherwise: Gyroflow's own logs name an entry of its profile database, not a file.
std::string lens_profile_named_by_log(const core::Recording& recording);

// --lens-output pinhole|same. Throws std::invalid_argument naming the option.
core::LensOutput lens_output_option(const std::string& name);

// --horizon-lock [DEG]: empty = level (0); otherwise the roll to hold, in degrees within +-45.
// Throws std::invalid_argument naming the option.
core::horizon::HorizonLockOptions horizon_lock_option(const std::string& degrees);

// The recording's accelerometer (camera frame, one per gyro sample) as timed samples on the
// gyro's clock (call after any time shift of the gyro). Empty when the log has none; throws
// std::runtime_error when the counts do not match.
std::vector<core::horizon::AccelSample> accel_samples(const core::Recording& recording);

// Points of a distorting lens moved to where a pinhole with the same K would image their rays
// (what a pinhole-model consumer such as the time sync needs). Points the lens cannot unproject
// are left as they are and counted in the return value.
int undistort_to_pinhole(const core::LensModel& lens, double& x, double& y);

}  // namespace dvs::video
