#pragma once

#include "dvs/core/sensors/embedded_log.hpp"

namespace dvs::video {

// The readers of logs stored inside videos that dvs has (core::EmbeddedLogReader): today GoPro's
// GPMF. open_video_recording hands them to core::open_recording when the caller gave none. A new
// camera family is one file in src/telemetry/ (a reader class and its make_ function) and one line
// in embedded_readers.cpp.
core::EmbeddedLogReaders embedded_log_readers();

// GoPro HERO5 and later, MAX, Fusion: the gpmd track (src/telemetry/gpmf_reader.cpp).
std::shared_ptr<const core::EmbeddedLogReader> make_gpmf_reader();

}  // namespace dvs::video
