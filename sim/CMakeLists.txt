# MuJoCo world loading, EGL context, RGB-D renderer, sim RgbdSource. The only home of MuJoCo and EGL.
wayfinder_module(NAME sim
  PUBLIC_DEPS wayfinder::common wayfinder::sensors wayfinder::worlds wayfinder::belt_model
              wayfinder::navstack mujoco::mujoco
  PRIVATE_DEPS OpenGL::EGL opencv_imgproc)
