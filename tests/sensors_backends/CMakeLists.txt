wayfinder_test(NAME sensors_backends_test
  SOURCES kinect_model_test.cc tum_log_test.cc fakenect_test.cc trajectory_eval_test.cc
          sensors_cli_test.cc openni2_test.cc
  LIBS wayfinder::sensors wayfinder::scenarios opencv_imgcodecs
  LABELS data)
add_dependencies(sensors_backends_test wayfinder)

# The libfreenect backend, run for real through libfreenect's replay library: fakenect's libfreenect.so
# (Debian libfreenect-bin) comes first on LD_LIBRARY_PATH, so FreenectSource's calls go to it.
set(fakenect_dir /usr/lib/x86_64-linux-gnu/fakenect)
add_executable(freenect_replay_test freenect_replay_test.cc)
target_link_libraries(freenect_replay_test PRIVATE wayfinder::sensors GTest::gtest GTest::gtest_main)
target_compile_options(freenect_replay_test PRIVATE -Wall -Wextra)
add_test(NAME freenect_absent_device
  COMMAND freenect_replay_test --gtest_filter=FreenectLive.AbsentDeviceIsAClearEnvironmentError)
set_tests_properties(freenect_absent_device PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
if(EXISTS "${fakenect_dir}/libfreenect.so.0.5")
  set(shared_dump "${PROJECT_SOURCE_DIR}/../shared/data/kinect1_fakenect/session")
  add_test(NAME freenect_replay_shared_dump
    COMMAND freenect_replay_test --gtest_filter=FreenectReplay.SharedKinectRecordingThroughLibfreenect)
  set_tests_properties(freenect_replay_shared_dump PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${fakenect_dir};FAKENECT_PATH=${shared_dump}"
    LABELS "data;fakenect" SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  # The command line's `--source kinect` on the same dump: the stream ends where fakenect's index does.
  add_test(NAME sensors_record_kinect_via_fakenect
    COMMAND wayfinder sensors record --source kinect --frames 50 --out
            "${CMAKE_CURRENT_BINARY_DIR}/kinect_as_tum")
  set_tests_properties(sensors_record_kinect_via_fakenect PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${fakenect_dir};FAKENECT_PATH=${shared_dump}"
    PASS_REGULAR_EXPRESSION "recorded 20 frames of kinect:0" LABELS "data;fakenect")
  if(NOT EXISTS "${shared_dump}/INDEX.txt")
    set_tests_properties(freenect_replay_shared_dump sensors_record_kinect_via_fakenect
      PROPERTIES DISABLED TRUE)
  endif()
  # A dump written by FakenectWriter (a fixture), replayed through the same path.
  set(synthetic_dump "${CMAKE_CURRENT_BINARY_DIR}/synthetic_dump")
  add_test(NAME freenect_write_synthetic_dump
    COMMAND sensors_backends_test --gtest_filter=FakenectWriter.WritesReplayFixture)
  set_tests_properties(freenect_write_synthetic_dump PROPERTIES
    ENVIRONMENT "WAYFINDER_SYNTHETIC_DUMP=${synthetic_dump}" FIXTURES_SETUP synthetic_dump)
  add_test(NAME freenect_replay_synthetic_dump
    COMMAND freenect_replay_test --gtest_filter=FreenectReplay.SyntheticDumpThroughLibfreenect)
  add_test(NAME freenect_stop_mid_stream
    COMMAND freenect_replay_test --gtest_filter=FreenectReplay.StopMidStreamEndsCleanly)
  set_tests_properties(freenect_replay_synthetic_dump freenect_stop_mid_stream PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${fakenect_dir};FAKENECT_PATH=${synthetic_dump}"
    FIXTURES_REQUIRED synthetic_dump LABELS fakenect)
endif()
