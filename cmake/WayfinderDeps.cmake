# Every third-party dependency is found here, once, so each module's CMakeLists only names targets.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# rgbd (contrib) gives the visual odometry peers; flann the kd-tree of ours.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs freetype rgbd flann video calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# mujoco's config needs Qhull's (libqhull-dev) to be installed.
find_package(mujoco 2.2 REQUIRED CONFIG)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
find_package(glm REQUIRED)
find_package(assimp REQUIRED)

# pkg-config only: OCR, voice, Kinect backends, GPIO on the belt's Raspberry Pi.
pkg_check_modules(TESSERACT REQUIRED IMPORTED_TARGET tesseract lept)
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(FREENECT REQUIRED IMPORTED_TARGET libfreenect)
pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# PCL is found by the few translation units that need it (its headers are heavy): see navstack/.
