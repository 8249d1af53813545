# Everything that runs on the rig. Never MuJoCo, EGL, GL or sim/.
# Plan parsing reads text with tesseract and images with OpenCV's imgproc; the schema is JSON.
wayfinder_module(NAME navstack
  PUBLIC_DEPS wayfinder::common wayfinder::sensors wayfinder::belt_model Eigen3::Eigen opencv_core
  PRIVATE_DEPS PkgConfig::TESSERACT opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)

# Visual odometry (localization/): ours uses imgproc (corners), video (corner tracking), calib3d (PnP)
# and FLANN's kd-tree; the peers are the OpenCV contrib rgbd module's odometry. wayfinder_module globs only this folder's top level.
file(GLOB localization_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/localization/*.cc")
target_sources(wf_navstack PRIVATE ${localization_sources})
target_link_libraries(wf_navstack PUBLIC opencv_rgbd PRIVATE opencv_flann opencv_video opencv_calib3d)
