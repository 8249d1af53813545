# The fakenect dump's INDEX.txt and wayfinder_camera.txt readers under libFuzzer for 5 s, on seeds that
# make_seeds writes: generated files and, when ../shared/data/kinect1_fakenect is present, the real index.
wayfinder_fuzz_topic(NAME fakenect_index
  SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/fakenect_index_fuzz.cc"
          "${PROJECT_SOURCE_DIR}/sensors/fakenect.cc"
          "${PROJECT_SOURCE_DIR}/sensors/trajectory.cc"
          "${PROJECT_SOURCE_DIR}/sensors/camera_intrinsics.cc"
          "${PROJECT_SOURCE_DIR}/sensors/rgbd_source.cc"
          "${PROJECT_SOURCE_DIR}/common/atomic_file.cc"
  INCLUDES ${WAYFINDER_FUZZ_EIGEN_INCLUDES} ${OpenCV_INCLUDE_DIRS}
  LINK_FLAGS -lopencv_core
  MAX_LEN 4096
  SEED_WRITER make_seeds.cc
  SEED_WRITER_ARGS "${PROJECT_SOURCE_DIR}/../shared/data/kinect1_fakenect")
