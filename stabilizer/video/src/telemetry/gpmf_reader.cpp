// GoPro's embedded gyro as an EmbeddedLogReader: the gpmd track demuxed here, parsed and
// converted by dvs_core (sensors/gpmf/).
#include "dvs/core/sensors/gpmf_log.hpp"
#include "dvs/video/embedded_readers.hpp"
#include "dvs/video/gpmf_demux.hpp"

namespace dvs::video {
namespace {

class GpmfReader final : public core::EmbeddedLogReader {
 public:
  std::string name() const override { return "GoPro GPMF (gpmd track)"; }

  std::optional<core::EmbeddedLog> read(const std::string& video) const override {
    std::optional<core::GpmfTelemetry> t = read_gpmf_file(video);
    if (!t) {
      return std::nullopt;
    }
    core::EmbeddedLog e = core::gpmf_embedded_log(*t);
    if (const auto it = t->settings.find("firmware"); it != t->settings.end()) {
      e.metadata["firmware"] = it->second;
    }
    return e;
  }
};

}  // namespace

std::shared_ptr<const core::EmbeddedLogReader> make_gpmf_reader() {
  return std::make_shared<GpmfReader>();
}

}  // namespace dvs::video
