# The TUM RGB-D text readers (lists, intrinsics.txt, trajectories) under libFuzzer for 5 s, on seeds
# that make_seeds writes: generated files and, when ../shared/data/tum_fr1_xyz is present, the real ones.
wayfinder_fuzz_topic(NAME tum
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/tum_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/tum_log.cc"
          "${PROJECT_SOURCE_DIR}/sensors/trajectory.cc"
          "${PROJECT_SOURCE_DIR}/sensors/depth_io.cc"
          "${PROJECT_SOURCE_DIR}/sensors/camera_intrinsics.cc"
          "${PROJECT_SOURCE_DIR}/sensors/rgbd_source.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_imgcodecs -lopencv_imgproc -lopencv_core
  MAX_LEN 4096
  SEED_WRITER make_seeds.cc
  SEED_WRITER_LIBS wayfinder::sensors)
