# Belt geometry, cue policies, the Belt interface, wire protocol, human cue perception.
# Private dependencies of the belt protocol and server: zlib (the frames' CRC-32), nettle (HMAC-SHA256
# for client authentication), libgpiod (only gpio_motor_driver.cc), threads (its PWM thread).
find_package(ZLIB REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
wayfinder_module(NAME belt_model
  PUBLIC_DEPS wayfinder::common Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB PkgConfig::NETTLE PkgConfig::GPIOD Threads::Threads)
