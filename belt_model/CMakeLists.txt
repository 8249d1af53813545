# Belt geometry, cue policies, the Belt interface, wire protocol, human cue perception.
wayfinder_module(NAME belt_model
  PUBLIC_DEPS wayfinder::common Eigen3::Eigen)
