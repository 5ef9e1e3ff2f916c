// Links dvs::video from an installed dvs (FFmpeg and OpenCV come through the package's
// dependencies): prints a video's size, rate and frame count, as dvs decodes it.
#include <cstdio>
#include <exception>

#include "dvs/video/video_probe.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: probe_video VIDEO\n");
    return 2;
  }
  try {
    const dvs::video::VideoInfo info = dvs::video::probe_video(argv[1]);
    std::printf("%dx%d %.3f fps %ld frames %s\n", info.width, info.height, info.fps,
                info.frame_count, info.codec_name.c_str());
    return info.width > 0 && info.frame_count > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "probe_video: %s\n", e.what());
    return 1;
  }
}
