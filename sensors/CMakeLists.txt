# Plain sensor types, the RgbdSource interface, depth file formats, the Kinect v1 model, recorded logs
# (TUM, fakenect) and the live Kinect backends. libfreenect is used only by freenect_source.cc, OpenNI2
# only by openni2_source.cc.
wayfinder_module(NAME sensors
  PUBLIC_DEPS wayfinder::common Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs PkgConfig::FREENECT PkgConfig::OPENNI2)
# The model's per-pixel loops: let sqrt inline (no errno) so one frame stays within ~3 ms on one core.
set_source_files_properties(kinect_model.cc PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
