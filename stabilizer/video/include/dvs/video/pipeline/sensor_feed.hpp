#pragma once

#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <span>

#include "dvs/core/horizon/horizon_lock.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::video::pipeline {

// Feeds the log's gyro, OIS (scaled to the video) and accelerometer samples to the online
// stabilizer in time order, up to a time the caller moves on, and calls end_sensors() once the
// last sample is in.
class SensorFeed {
 public:
  // `log` has intrinsics; `frame` is the video's size.
  SensorFeed(const core::SensorLog& log, std::span<const core::horizon::AccelSample> accel,
             cv::Size frame);

  // Pushes every sample up to `t`. When the stabilizer refuses one because its frames were not
  // taken out (FramesNotTakenError), calls `take_frames` and pushes it again.
  void feed_until(core::TimeNs t, core::online::OnlineStabilizer& stab,
                  const std::function<void()>& take_frames);
  bool gyro_left() const { return gyro_next_ < log_.gyro.size(); }

 private:
  const core::SensorLog& log_;
  std::span<const core::horizon::AccelSample> accel_;
  // OIS in the log is in pixels of the log's intrinsics; the mesh wants the video's.
  double ois_sx_;
  double ois_sy_;
  std::size_t gyro_next_ = 0;
  std::size_t ois_next_ = 0;
  std::size_t accel_next_ = 0;
  bool ended_ = false;
};

}  // namespace dvs::video::pipeline
