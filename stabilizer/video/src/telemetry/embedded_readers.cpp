#include "dvs/video/embedded_readers.hpp"

namespace dvs::video {

core::EmbeddedLogReaders embedded_log_readers() {
  return {make_gpmf_reader()};
}

}  // namespace dvs::video
