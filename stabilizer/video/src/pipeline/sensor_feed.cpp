#include "dvs/video/pipeline/sensor_feed.hpp"

namespace dvs::video::pipeline {

SensorFeed::SensorFeed(const core::SensorLog& log,
                       std::span<const core::horizon::AccelSample> accel, cv::Size frame)
    : log_(log),
      accel_(accel),
      ois_sx_(static_cast<double>(frame.width) / log.intrinsics->width),
      ois_sy_(static_cast<double>(frame.height) / log.intrinsics->height) {}

// A fast gyro can fill the bounded queue within one frame's worth of samples while a frame is
// ready: the stabilizer then refuses the push (FramesNotTakenError) instead of dropping data
// that frame needs, and the frames are taken out before the push is repeated.
void SensorFeed::feed_until(core::TimeNs t, core::online::OnlineStabilizer& stab,
                            const std::function<void()>& take_frames) {
  while (gyro_next_ < log_.gyro.size() && log_.gyro[gyro_next_].t_ns <= t) {
    try {
      stab.push_gyro(log_.gyro[gyro_next_]);
    } catch (const core::online::FramesNotTakenError&) {
      take_frames();
      stab.push_gyro(log_.gyro[gyro_next_]);
    }
    ++gyro_next_;
  }
  while (ois_next_ < log_.ois.size() && log_.ois[ois_next_].t_ns <= t) {
    core::OisSample o = log_.ois[ois_next_];
    o.ox *= ois_sx_;
    o.oy *= ois_sy_;
    try {
      stab.push_ois(o);
    } catch (const core::online::FramesNotTakenError&) {
      take_frames();
      stab.push_ois(o);
    }
    ++ois_next_;
  }
  while (accel_next_ < accel_.size() && accel_[accel_next_].t_ns <= t) {
    stab.push_accel(accel_[accel_next_++]);
  }
  // A log that ends with the video (as a camera's does) runs out before the last frames: they
  // then leave as they come, their look-ahead shrunk to the log (OnlineStabilizer::end_sensors),
  // rather than pile up beyond max_pending_frames at a high frame rate until finish().
  if (gyro_next_ == log_.gyro.size() && ois_next_ == log_.ois.size() &&
      accel_next_ == accel_.size() && !ended_) {
    stab.end_sensors();
    ended_ = true;
  }
}

}  // namespace dvs::video::pipeline
