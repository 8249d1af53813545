wayfinder_test(NAME localization_test
  SOURCES mounted_camera_localizer_test.cc
  LIBS wayfinder::navstack)
