target_sources(dvs_core PRIVATE
  output_file.cpp
)
