# The depth PNG reader under libFuzzer for 5 s, on seeds that make_seeds writes: generated PNGs and, when
# ../shared/data/tum_fr1_xyz is present, real depth from it.
wayfinder_fuzz_topic(NAME depth_png
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/depth_png_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/depth_io.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_imgcodecs -lopencv_imgproc -lopencv_core
  MAX_LEN 16384
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS opencv_imgcodecs opencv_core z
  SEED_WRITER_ARGS "${PROJECT_SOURCE_DIR}/../shared/data/tum_fr1_xyz")
