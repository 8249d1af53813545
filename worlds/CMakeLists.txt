# Floor-plan generator, building model, MJCF writer, sign textures, assets.
wayfinder_module(NAME worlds
  PUBLIC_DEPS wayfinder::common Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs opencv_freetype nlohmann_json::nlohmann_json
               assimp::assimp)
