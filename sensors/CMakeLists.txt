# Plain sensor types, the RgbdSource interface, depth file formats.
wayfinder_module(NAME sensors
  PUBLIC_DEPS wayfinder::common Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
