#include "decoder_frame_pool.hpp"

extern "C" {
#include <libavutil/buffer.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
}

#include <sys/mman.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace dvs::video::av {

struct DecoderFramePool::State {
  std::mutex mutex;  // get_buffer2 may come from the decoder's frame threads
  AVBufferPool* pool = nullptr;
  std::size_t buffer_size = 0;
  std::atomic<std::size_t> mapped{0};
};

namespace {
using PoolState = DecoderFramePool::State;

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr int kPlaneAlign = 64;  // above every SIMD line alignment FFmpeg asks for on x86 / ARM

void unmap_buffer(void* opaque, std::uint8_t* data) {
  munmap(data, reinterpret_cast<std::size_t>(opaque));
}

AVBufferRef* map_buffer(void* opaque, std::size_t size) {
  const std::size_t mapped = (size + kHugePage - 1) / kHugePage * kHugePage;
  void* p = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    return nullptr;
  }
  // Advice only: without huge pages the mapping still works, at 4 KiB pages.
  madvise(p, mapped, MADV_HUGEPAGE);
  AVBufferRef* ref = av_buffer_create(static_cast<std::uint8_t*>(p), size, unmap_buffer,
                                      reinterpret_cast<void*>(mapped), 0);
  if (!ref) {
    munmap(p, mapped);
    return nullptr;
  }
  ++static_cast<PoolState*>(opaque)->mapped;
  return ref;
}

bool served(const AVCodecContext* c, const AVFrame* f) {
  if (!(c->codec->capabilities & AV_CODEC_CAP_DR1) || f->width <= 0 || f->height <= 0) {
    return false;
  }
  const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
  return d &&
         !(d->flags & (AV_PIX_FMT_FLAG_HWACCEL | AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_BITSTREAM));
}

int get_buffer(AVCodecContext* c, AVFrame* f, int flags) {
  auto* state = static_cast<PoolState*>(c->opaque);
  if (!state || !served(c, f)) {
    return avcodec_default_get_buffer2(c, f, flags);
  }
  const auto fmt = static_cast<AVPixelFormat>(f->format);
  // The decoder writes past the visible size (macroblock rounding, edge emulation): the
  // dimensions it asks for, as for FFmpeg's own pool.
  int w = f->width, h = f->height;
  int line_align[AV_NUM_DATA_POINTERS];
  avcodec_align_dimensions2(c, &w, &h, line_align);
  std::array<int, 4> linesize{};
  if (av_image_fill_linesizes(linesize.data(), fmt, w) < 0) {
    return avcodec_default_get_buffer2(c, f, flags);
  }
  std::array<std::ptrdiff_t, 4> line{};
  for (int i = 0; i < 4; ++i) {
    linesize[i] = FFALIGN(linesize[i], kPlaneAlign);
    line[i] = linesize[i];
  }
  std::array<std::size_t, 4> plane{};
  if (av_image_fill_plane_sizes(plane.data(), fmt, h, line.data()) < 0) {
    return avcodec_default_get_buffer2(c, f, flags);
  }
  std::size_t total = 0;
  for (std::size_t& s : plane) {
    s = FFALIGN(s, static_cast<std::size_t>(kPlaneAlign));
    total += s;
  }
  total += 16 + kPlaneAlign;  // SIMD reads past the last line, as FFmpeg's pool allows
  AVBufferRef* buf = nullptr;
  {
    std::lock_guard lock(state->mutex);
    if (!state->pool || state->buffer_size != total) {
      av_buffer_pool_uninit(&state->pool);  // buffers still out are freed when returned
      state->pool = av_buffer_pool_init2(total, state, map_buffer, nullptr);
      state->buffer_size = state->pool ? total : 0;
    }
    if (state->pool) {
      buf = av_buffer_pool_get(state->pool);
    }
  }
  if (!buf) {
    return AVERROR(ENOMEM);
  }
  f->buf[0] = buf;
  std::uint8_t* p = buf->data;
  for (int i = 0; i < 4; ++i) {
    if (plane[i] == 0) {
      break;
    }
    f->data[i] = p;
    f->linesize[i] = linesize[i];
    p += plane[i];
  }
  f->extended_data = f->data;
  return 0;
}

}  // namespace

DecoderFramePool::DecoderFramePool() : state_(std::make_unique<State>()) {}

DecoderFramePool::~DecoderFramePool() {
  av_buffer_pool_uninit(&state_->pool);
}

std::size_t DecoderFramePool::buffers_mapped() const {
  return state_->mapped;
}

void DecoderFramePool::install(AVCodecContext* dec) {
  dec->opaque = state_.get();
  dec->get_buffer2 = get_buffer;
}

}  // namespace dvs::video::av
