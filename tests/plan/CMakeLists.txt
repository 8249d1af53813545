wayfinder_test(NAME plan_test
  SOURCES plan_test.cc
  LIBS wayfinder::navstack opencv_imgproc opencv_imgcodecs opencv_freetype
  LABELS data)
wayfinder_test(NAME plan_cli_test
  SOURCES plan_cli_test.cc
  LIBS opencv_imgcodecs opencv_core)
add_dependencies(plan_cli_test wayfinder)
wayfinder_test(NAME plan_generated_test
  SOURCES plan_generated_test.cc
  LIBS wayfinder::scenarios wayfinder::worlds wayfinder::navstack)
wayfinder_test(NAME ocr_test
  SOURCES ocr_test.cc
  LIBS wayfinder::navstack opencv_imgproc opencv_freetype)
wayfinder_test(NAME schema_test
  SOURCES schema_test.cc
  LIBS wayfinder::navstack)
wayfinder_test(NAME plan_scale_test
  SOURCES plan_scale_test.cc
  LIBS wayfinder::worlds wayfinder::navstack opencv_imgcodecs
  LABELS data)
