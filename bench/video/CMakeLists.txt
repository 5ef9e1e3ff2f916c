dvs_add_bench(bench_video_render
  SOURCES render_bench.cpp
  LIBS dvs_video)
