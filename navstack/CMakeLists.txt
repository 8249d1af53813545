# Everything that runs on the rig. Never MuJoCo, EGL, GL or sim/.
wayfinder_module(NAME navstack
  PUBLIC_DEPS wayfinder::common wayfinder::sensors wayfinder::belt_model Eigen3::Eigen opencv_core)
