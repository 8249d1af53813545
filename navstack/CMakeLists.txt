# Everything that runs on the rig. Never MuJoCo, EGL, GL or sim/.
# Plan parsing reads text with tesseract and images with OpenCV's imgproc; the schema is JSON.
wayfinder_module(NAME navstack
  PUBLIC_DEPS wayfinder::common wayfinder::sensors wayfinder::belt_model Eigen3::Eigen opencv_core
  PRIVATE_DEPS PkgConfig::TESSERACT opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
